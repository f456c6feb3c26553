#pragma once
// Runs a registered sub-command in-process with the arguments a user would type, so that composite
// commands (`sonarmap demo`) take exactly the code path, options and checks of the commands they chain.
#include <string>
#include <vector>

namespace sonarmap::cli {

// args[0] is the sub-command's name. Returns its exit code; parse errors throw std::invalid_argument
// with CLI11's message.
int runCommand(const std::vector<std::string>& args);

}  // namespace sonarmap::cli
