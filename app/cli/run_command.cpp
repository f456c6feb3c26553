#include "run_command.h"

#include <algorithm>
#include <stdexcept>

#include "command.h"

namespace sonarmap::cli {

int runCommand(const std::vector<std::string>& args) {
  if (args.empty()) throw std::invalid_argument("runCommand: no sub-command");
  const auto& registry = commandRegistry();
  const auto entry = std::find_if(registry.begin(), registry.end(), [&](const CommandEntry& e) { return e.name == args[0]; });
  if (entry == registry.end()) throw std::invalid_argument("no sub-command '" + args[0] + "'");
  CLI::App app{entry->description, entry->name};
  const std::function<int()> action = entry->setup(app);
  std::vector<std::string> reversed(args.rbegin(), args.rend() - 1);  // CLI11 takes them last-first
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw std::invalid_argument("sonarmap " + args[0] + ": " + e.what());
  }
  return action();
}

}  // namespace sonarmap::cli
