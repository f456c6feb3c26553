#pragma once
// The simulator's scene file as yaml-cpp nodes, for the readers and writers that embed a scene in a
// larger document (scenarios). Internal (not installed): the public interface is
// sonarmap/sim/scene_yaml.h (text and paths).
#include <yaml-cpp/yaml.h>

#include <string>

#include "sonarmap/sim/scene.h"

namespace sonarmap::sim {

// `base_dir` resolves relative mesh paths; `context` names the source in errors.
Scene parseScene(const YAML::Node& node, const std::string& context, const std::string& base_dir);
YAML::Node sceneToYaml(const Scene& scene, const std::string& mesh_dir_name = "meshes");

}  // namespace sonarmap::sim
