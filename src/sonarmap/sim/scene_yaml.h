#pragma once
// The simulator's scene file (documented in docs/simulator.md, "Scene format"). Unknown keys are
// errors naming the file and line.
//
//   world_frame: ENU                       # or NED
//   floor:
//     type: height_field                   # or plane
//     z_m: 0.0                             # base height
//     extent_m: [-5, 35, -15, 15]          # x_min, x_max, y_min, y_max
//     resolution_m: 0.1                    # height-field grid spacing
//     reflectivity: 0.3
//     dunes: {seed: 7, amplitude_m: 0.08, wavelength_min_m: 1.5, wavelength_max_m: 6, components: 8, direction_spread_deg: 30}
//     ridges: [{from_m: [50, -40], to_m: [50, 40], height_m: 3, width_m: 10}]
//     grid_m: [[0, 0.1], [0.2, 0.3]]       # optional heights above z_m, row 0 at y_min
//   objects:
//     - {name: cube, type: box, centre_m: [10, -2, 0.5], size_m: [1, 1, 1], rpy_deg: [0, 0, 20]}
//     - {name: pylon_1, type: cylinder, base_m: [60, 0, -9], height_m: 10, radius_m: 0.9}
//     - {name: bar, type: bar, from_m: [0, 0, 0], to_m: [1, 0, 0], radius_m: 0.02}
//     - {name: ball, type: sphere, centre_m: [0, 0, 1], radius_m: 0.5}
//     - {name: wreck, type: mesh, file: wreck.obj, position_m: [0, 0, 0], rpy_deg: [0, 0, 0], scale: 1}
//     - {name: cage, type: group, parts: [{type: bar, ...}, ...]}
//   (every object may also give reflectivity and reference_m)
//
// This header takes text and paths; the yaml-cpp node forms (for documents that embed a scene, such
// as scenarios) are in sonarmap/sim/detail/scene_yaml_node.h, internal and not installed.
#include <string>

#include "sonarmap/sim/scene.h"

namespace sonarmap::sim {

// A scene document as YAML text. `base_dir` resolves relative mesh paths; `context` names the source
// in errors. Not committed (Scene::commit) yet, as a scene built in code.
Scene parseSceneYaml(const std::string& yaml_text, const std::string& context, const std::string& base_dir);
// Loads and commits a scene file.
Scene loadScene(const std::string& path);

// Mesh files are copied next to `path` (into meshes/) and referenced relatively, so the written
// scene is self-contained. Written atomically.
void writeScene(const Scene& scene, const std::string& path);
// The scene as YAML text (what writeScene writes, without the mesh copies); meshes are referenced as
// `mesh_dir_name`/FILE, or by their own path when `mesh_dir_name` is empty.
std::string sceneToYamlText(const Scene& scene, const std::string& mesh_dir_name = "meshes");

}  // namespace sonarmap::sim
