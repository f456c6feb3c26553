#pragma once
// The node's parameters. The mapping parameters use the YAML config's names (`sonarmap config
// --defaults`): ~config_file names a mapping YAML, and any of its sections given as private
// parameters (~map/voxel_size_m, ~mapper/queue_capacity, …) override the file, so a launch file can
// `rosparam load` the same YAML. The ROS side:
//   ~sonars               list of {sonar_file: sensor YAML, topic, type: image|projected, frame_id}
//                         (frame_id: the header.frame_id its messages carry; default the sensor id;
//                         "" accepts any)
//   ~world_frame          world (ENU, REP 103)            ~vehicle_frame   base_link
//   ~pose_source          tf | pose_stamped | odometry     ~pose_topic      /pose (pose_stamped/odometry)
//   ~mounting_from_tf     false: mounting from the sensor YAML; true: vehicle_frame → frame_id from tf
//   ~publish_period_s     0.5  changed blocks → ~occupied_updates, ~markers
//   ~full_cloud_period_s  0    > 0: also resend the whole ~occupied cloud that often (0: on subscription only)
//   ~diagnostics_period_s 1.0  /diagnostics
//   ~map_path             sonarmap_map.vdb  file of ~save_map / ~load_map
//   ~subscriber_queue     10   ROS transport queue per image topic (the Mapper's queue is mapper.queue_capacity)
//   ~esdf_enabled         false  keep the ESDF (the config's esdf section) after every frame: ~esdf_slice, ~plan
//   ~esdf_slice_z_m       0    height of the ~esdf_slice cloud (world, m)
//   ~esdf_slice_period_s  1.0  ~esdf_slice is published this often while someone subscribes
//   ~plan/radius_m        0.5  the vehicle's radius R for ~plan (plan.radius_m)
//   ~plan/margin_m        0.2  added to R for validity (plan.margin_m)
#include <ros/node_handle.h>

#include <string>
#include <vector>

#include "sonarmap/geometry/sonar.h"

namespace sonarmap::ros1 {

enum class PoseSource { kTf, kPoseStamped, kOdometry };
enum class ImageType { kImage, kProjected };

struct SonarInput {
  SonarDescription sonar;
  std::string topic;
  ImageType type = ImageType::kImage;
  std::string frame_id;  // expected header.frame_id; empty = any
};

struct NodeConfig {
  // The mapping config as a YAML document (the file merged with the private parameters); parsed by
  // the Mapper's config parser (MapperFacade), whose errors name `mapping_context`.
  std::string mapping_yaml;
  std::string mapping_context;
  std::vector<SonarInput> sonars;
  std::string world_frame = "world";
  std::string vehicle_frame = "base_link";
  PoseSource pose_source = PoseSource::kTf;
  std::string pose_topic = "/pose";
  bool mounting_from_tf = false;
  double mounting_wait_s = 5.0;
  double publish_period_s = 0.5;
  double full_cloud_period_s = 0.0;
  double diagnostics_period_s = 1.0;
  std::string map_path = "sonarmap_map.vdb";
  int subscriber_queue = 10;
  bool esdf_enabled = false;
  double esdf_slice_z_m = 0.0;
  double esdf_slice_period_s = 1.0;
  double plan_radius_m = 0.5;  // plan::PlannerConfig's defaults (a REMUS-class vehicle; ≥ one voxel diagonal)
  double plan_margin_m = 0.2;
};

// Reads the private parameters of `private_nh`; throws std::invalid_argument naming the parameter.
NodeConfig loadNodeConfig(const ros::NodeHandle& private_nh);

}  // namespace sonarmap::ros1
