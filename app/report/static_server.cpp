#include "static_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sonarmap::report {
namespace fs = std::filesystem;

namespace {

std::string contentType(const fs::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".png") return "image/png";
  if (ext == ".json") return "application/json";
  if (ext == ".js") return "text/javascript";
  if (ext == ".csv") return "text/csv";
  return "application/octet-stream";
}

void sendAll(int fd, const std::string& data) {
  std::size_t sent = 0;
  while (sent < data.size()) {
    const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return;  // the client went away; nothing to recover
    sent += static_cast<std::size_t>(n);
  }
}

void reply(int fd, const std::string& status, const std::string& type, const std::string& body) {
  std::ostringstream head;
  head << "HTTP/1.0 " << status << "\r\nContent-Type: " << type << "\r\nContent-Length: " << body.size()
       << "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n";
  sendAll(fd, head.str());
  sendAll(fd, body);
}

}  // namespace

StaticServer::StaticServer(std::string root, int port) : root_(std::move(root)) {
  socket_ = ::socket(AF_INET, SOCK_STREAM, 0);
  if (socket_ < 0) throw std::runtime_error(std::string("view: cannot open a socket: ") + std::strerror(errno));
  const int yes = 1;
  ::setsockopt(socket_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(socket_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(socket_, 16) != 0) {
    const std::string why = std::strerror(errno);
    ::close(socket_);
    throw std::runtime_error("view: cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + why);
  }
  socklen_t len = sizeof addr;
  ::getsockname(socket_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
}

StaticServer::~StaticServer() {
  if (socket_ >= 0) ::close(socket_);
}

void StaticServer::serve(const std::atomic<bool>& stop, long max_requests) {
  long answered = 0;
  while (!stop && (max_requests == 0 || answered < max_requests)) {
    pollfd p{socket_, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) continue;
    const int client = ::accept(socket_, nullptr, nullptr);
    if (client < 0) continue;
    answer(client);
    ::close(client);
    ++answered;
  }
}

void StaticServer::answer(int client) const {
  std::string request;
  char buf[4096];
  while (request.find("\r\n\r\n") == std::string::npos && request.size() < 65536) {
    pollfd p{client, POLLIN, 0};
    if (::poll(&p, 1, 2000) <= 0) return;
    const ssize_t n = ::recv(client, buf, sizeof buf, 0);
    if (n <= 0) return;
    request.append(buf, static_cast<std::size_t>(n));
  }
  std::istringstream line(request.substr(0, request.find("\r\n")));
  std::string method, target;
  line >> method >> target;
  if (method != "GET" && method != "HEAD") return reply(client, "405 Method Not Allowed", "text/plain", "GET only\n");
  target = target.substr(0, target.find('?'));
  if (target == "/") target = "/report.html";
  const fs::path root = fs::weakly_canonical(root_);
  const fs::path file = fs::weakly_canonical(root / target.substr(1));
  const std::string rel = fs::relative(file, root).string();
  if (rel.empty() || rel.rfind("..", 0) == 0 || !fs::is_regular_file(file))
    return reply(client, "404 Not Found", "text/plain", target + ": not found\n");
  std::ifstream in(file, std::ios::binary);
  std::ostringstream body;
  body << in.rdbuf();
  reply(client, "200 OK", contentType(file), method == "HEAD" ? std::string() : body.str());
}

}  // namespace sonarmap::report
