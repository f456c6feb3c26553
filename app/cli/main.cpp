// The `sonarmap` command-line program: one sub-command per job (see `sonarmap --help`).
#include <algorithm>
#include <exception>
#include <iostream>

#include "command.h"
#include "progress.h"

namespace sonarmap::cli {

std::vector<CommandEntry>& commandRegistry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

bool registerCommand(std::string name, std::string description, CommandSetup setup) {
  commandRegistry().push_back({std::move(name), std::move(description), std::move(setup)});
  return true;
}

}  // namespace sonarmap::cli

namespace {
constexpr int kExitError = 1;  // documented in the help footer and docs/bad_input.md
constexpr int kExitUsage = 2;
}  // namespace

int main(int argc, char** argv) {
  using namespace sonarmap::cli;
  CLI::App app{"sonarmap: probabilistic 3-D occupancy maps from forward-looking imaging sonar"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "sonarmap 0.1.0");
  bool quiet = false, verbose = false;
  app.add_flag("-q,--quiet", quiet, "No progress bars or per-item lines, for every command (before the command: sonarmap -q map ...)");
  app.add_flag("-v,--verbose", verbose, "Per-item lines (e.g. one per mapped frame) on stderr, for the commands that have them");
  app.footer(
      "Exit codes: 0 success; 1 an error (bad input, a file that cannot be read or written: the message names\n"
      "the file, line or field, and no output is left half-written); 2 a usage error (unknown option, missing\n"
      "argument); 3 `plan`: no path; 130 interrupted (Ctrl-C; `map` saves what it has). See docs/bad_input.md.\n"
      "Progress bars are drawn on a terminal only (stderr), never in a pipe or a log.\n"
      "`sonarmap COMMAND --help` describes each command; docs/tutorial.md starts from a fresh machine.");
  auto& registry = commandRegistry();
  std::sort(registry.begin(), registry.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::vector<std::pair<CLI::App*, std::function<int()>>> actions;
  for (const auto& entry : registry) {
    CLI::App* sub = app.add_subcommand(entry.name, entry.description);
    actions.emplace_back(sub, entry.setup(*sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every other parse error is a usage error (CLI11's own codes vary).
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }
  if (quiet && verbose) {
    std::cerr << "sonarmap: error: --quiet and --verbose exclude each other\n";
    return kExitUsage;
  }
  setGlobalVerbosity(quiet ? Verbosity::kQuiet : verbose ? Verbosity::kVerbose : Verbosity::kNormal);
  try {
    for (auto& [sub, action] : actions)
      if (sub->parsed()) return action();
  } catch (const std::exception& e) {
    std::cerr << "sonarmap: error: " << e.what() << "\n";
    return kExitError;
  }
  return kExitError;
}
