// sonarmap view: serves a run's report on 127.0.0.1 and prints the URL (builds report.html first
// when it is missing). Ctrl-C stops it.
#include <csignal>
#include <filesystem>
#include <iostream>

#include "command.h"
#include "report_data.h"
#include "report_html.h"
#include "static_server.h"

namespace sonarmap::cli {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) { g_stop = true; }

struct ViewCommand {
  std::string run_dir;
  int port = 8765;
  long max_requests = 0;
};

int run(const ViewCommand& c) {
  if (!std::filesystem::exists(c.run_dir + "/report.html")) {
    report::ReportOptions o;
    o.run_dir = c.run_dir;
    report::writeReport(o);
  }
  report::StaticServer server(c.run_dir, c.port);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::cout << "http://127.0.0.1:" << server.port() << "/report.html  (Ctrl-C stops)" << std::endl;
  server.serve(g_stop, c.max_requests);
  return 0;
}

const bool registered = registerCommand(
    "view", "Serve a run's report.html on 127.0.0.1 and print its URL (writes the report first if missing)",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<ViewCommand>();
      sub.add_option("run", c->run_dir, "Output folder of `sonarmap map` or `sonarmap demo`")->required()->check(CLI::ExistingDirectory);
      sub.add_option("--port", c->port, "TCP port on 127.0.0.1 (0 = any free port)")->check(CLI::Range(0, 65535));
      sub.add_option("--max-requests", c->max_requests, "Stop after answering this many requests (0 = serve until Ctrl-C)")
          ->check(CLI::NonNegativeNumber);
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
