#pragma once
// The one YAML configuration of a mapping run: preprocessing, sensor model, integrator, map,
// navigation and fusion parameters, with optional per-sensor overrides. `sonarmap config --defaults`
// prints mappingConfigToYaml(MappingConfig{}) — every field with its unit, meaning and default;
// that text is the reference documentation of this file.
//
// Units in the YAML: lengths in metres (`_m`), angles in degrees (`_deg`), times in seconds (`_s`);
// in the structs angles are radians. Unknown keys are errors naming the file and line, so a typo never
// silently falls back to a default. Every section and key is optional.
//
// The parsers (yaml-cpp, nlohmann) stay inside config.cpp: this header is text and structs only.
#include <string>

#include "sonarmap/engine/mapping_config.h"

namespace sonarmap::io {

using engine::MappingConfig;
using engine::NavigationConfig;

// Parses YAML text (empty = all defaults). `context` names the source in errors (usually the file
// name); errors (io::YamlError) give the line.
MappingConfig parseMappingConfig(const std::string& yaml_text, const std::string& context);
// Loads a file; errors name the file and line (unknown keys, bad values, out-of-range parameters).
// It also reads the learned models it names (model.kind learned; relative paths from the file's
// directory): a missing, unreadable or damaged model file is an error naming the config field.
MappingConfig loadMappingConfig(const std::string& path);
// For a config parsed from text: reads the learned models it names (relative paths from `base_dir`,
// "" = the working directory) into its chains. Throws io::YamlError naming the field and the file.
void loadLearnedModels(MappingConfig& config, const std::string& base_dir);

// The YAML text of a config; with `comments`, one comment per field (unit, meaning, default reason).
std::string mappingConfigToYaml(const MappingConfig& config, bool comments = true);
// The same fields as JSON text (for run.json), in YAML units; keys sorted, so equal configs give
// equal text.
std::string mappingConfigToJson(const MappingConfig& config);

}  // namespace sonarmap::io
