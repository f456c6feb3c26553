#pragma once
// Strict YAML reading: every error names the file (or context) and the field, and unknown keys
// are errors, so a typo in a config never silently falls back to a default.
//
// Internal to sonarmap's readers (io, sim): yaml-cpp types stay out of the public headers, which take
// text or paths and give structs. Not installed.
#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>
#include <vector>

#include "sonarmap/io/yaml_error.h"

namespace sonarmap::io {

// "context (line N)" for a node that came from a file (line numbers are 1-based); just `context`
// for a node built in memory.
std::string withLine(const YAML::Node& node, const std::string& context);

// Loads a YAML file; parse errors, and bytes that are not UTF-8, carry the file name and line.
YAML::Node loadYamlFile(const std::string& path);
// Parses YAML text; parse errors, and bytes that are not UTF-8, carry `context` and the line.
YAML::Node loadYamlText(const std::string& text, const std::string& context);

// Throws if `node` is not a mapping or has a key outside `allowed`.
void requireKeys(const YAML::Node& node, std::initializer_list<const char*> allowed, const std::string& context);

double readDouble(const YAML::Node& node, const std::string& key, const std::string& context);
double readDouble(const YAML::Node& node, const std::string& key, const std::string& context, double fallback);
int readInt(const YAML::Node& node, const std::string& key, const std::string& context);
int readInt(const YAML::Node& node, const std::string& key, const std::string& context, int fallback);
bool readBool(const YAML::Node& node, const std::string& key, const std::string& context, bool fallback);
std::string readString(const YAML::Node& node, const std::string& key, const std::string& context);
std::string readString(const YAML::Node& node, const std::string& key, const std::string& context,
                       const std::string& fallback);
std::vector<double> readDoubles(const YAML::Node& node, const std::string& key, const std::string& context);

}  // namespace sonarmap::io
