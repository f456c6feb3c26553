#pragma once
// A minimal HTTP/1.0 file server on the loopback interface, for `sonarmap view`: it serves the files
// of one folder (GET only, no directory listing, nothing outside the folder) until stopped.
#include <atomic>
#include <string>

namespace sonarmap::report {

class StaticServer {
 public:
  // Binds 127.0.0.1:port (0 = any free port). Throws std::runtime_error when the port is taken.
  StaticServer(std::string root, int port);
  ~StaticServer();
  StaticServer(const StaticServer&) = delete;
  StaticServer& operator=(const StaticServer&) = delete;

  int port() const { return port_; }
  // Serves requests until `stop` becomes true (checked at least every 200 ms) or max_requests have
  // been answered (0 = no limit).
  void serve(const std::atomic<bool>& stop, long max_requests = 0);

 private:
  void answer(int client) const;
  std::string root_;
  int socket_ = -1;
  int port_ = 0;
};

}  // namespace sonarmap::report
