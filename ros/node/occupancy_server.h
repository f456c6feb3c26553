#pragma once
// sonarmap_node: source A's occupancy server (A ch. 7.2) on the streaming Mapper. Input callbacks
// (images, poses, tf) run on one thread and only check and push into the Mapper's bounded queues;
// integration runs on the Mapper's threads; publishing, diagnostics and services run on a second ROS
// callback queue, so a slow subscriber or a full resend never stalls the input. See ros/README.md.
#include <marine_acoustic_msgs/ProjectedSonarImage.h>
#include <nav_msgs/GetPlan.h>
#include <nav_msgs/Odometry.h>
#include <geometry_msgs/PoseStamped.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_srvs/Trigger.h>
#include <tf2/buffer_core.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "input_counters.h"
#include "node_config.h"
#include "mapper_facade.h"
#include "sonarmap/ros1/map_messages.h"

namespace sonarmap::ros1 {

class OccupancyServer {
 public:
  // Subscribes, advertises and starts the publishing thread. Throws std::invalid_argument for a bad
  // configuration and std::runtime_error when mounting_from_tf cannot find a mounting in time.
  OccupancyServer(ros::NodeHandle nh, ros::NodeHandle private_nh, NodeConfig config);
  ~OccupancyServer();

  // The counters as JSON (the ~stats service's message).
  std::string statsJson() const;

 private:
  struct SensorState {
    std::uint32_t last_seq = 0;
    // header.seq of the first message received: what was lost before it (e.g. the subscriber queue
    // overflowing before the first callback) is invisible to the gap count, so ~stats reports it.
    std::uint32_t first_seq = 0;
    bool seen = false;
    double last_time = -1.0;
    std::size_t max_queued = 0;  // high-water mark of the Mapper's queue for this sensor
  };

  void onImage(std::size_t sensor, const sensor_msgs::ImageConstPtr& msg);
  void onProjected(std::size_t sensor, const marine_acoustic_msgs::ProjectedSonarImageConstPtr& msg);
  // Counts messages lost before the node saw them (header.seq gaps); every message of the topic.
  void trackSequence(std::size_t sensor, const std_msgs::Header& header);
  // Common checks (frame id, time order) and the push; `decode` builds the image.
  template <class Decode>
  void handleFrame(std::size_t sensor, const std_msgs::Header& header, Decode&& decode);
  void onPoseStamped(const geometry_msgs::PoseStampedConstPtr& msg);
  void onOdometry(const nav_msgs::OdometryConstPtr& msg);
  void onTf(const tf2_msgs::TFMessageConstPtr& msg, bool is_static);
  void pushPose(const ros::Time& stamp, const Pose& pose);
  void report(InputProblem problem, const std::string& detail, std::uint64_t n = 1);

  void publish(const ros::TimerEvent&);
  void publishDiagnostics(const ros::TimerEvent&);
  bool saveMap(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool loadMap(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool clearMap(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool stats(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  // The ESDF's horizontal slice at ~esdf_slice_z_m as a PointCloud2 (x, y, z, distance).
  void publishEsdfSlice(const ros::TimerEvent&);
  // nav_msgs/GetPlan: the planner from start to goal (positions, world frame) for ~plan/radius_m; an
  // empty plan when there is none (the reason is logged and in ~stats' last_plan). Also on ~path.
  bool planPath(nav_msgs::GetPlan::Request& req, nav_msgs::GetPlan::Response& res);

  NodeConfig config_;
  ros::NodeHandle nh_, pnh_;
  std::unique_ptr<MapperFacade> mapper_;

  // Input side (the global callback queue, one thread).
  std::vector<ros::Subscriber> subscribers_;
  tf2::BufferCore tf_buffer_;
  double last_pose_time_ = -1.0;
  mutable std::mutex sensor_mutex_;  // sensors_ is read by statsJson on the output thread
  std::vector<SensorState> sensors_;
  InputCounters problems_;

  // Output side (its own callback queue and thread).
  ros::CallbackQueue output_queue_;
  std::unique_ptr<ros::AsyncSpinner> output_spinner_;
  ros::Publisher cloud_pub_, cloud_updates_pub_, markers_pub_, diagnostics_pub_, esdf_slice_pub_, path_pub_;
  ros::Timer publish_timer_, diagnostics_timer_, esdf_timer_;
  ros::ServiceServer save_srv_, load_srv_, clear_srv_, stats_srv_, plan_srv_;
  PlanReply last_plan_;  // the last ~plan call's report (output queue only)
  std::uint64_t plans_ = 0, esdf_slices_ = 0;
  std::atomic<bool> full_resend_{true};
  ros::Time last_full_cloud_;
  ClassMarkers markers_;
  std::uint64_t published_updates_ = 0, full_resends_ = 0;
  // Wall time of publish() (snapshot, messages, publish calls), s: incremental updates and full
  // resends apart, and the changed blocks per update. Written and read on the output queue only.
  struct Timing {
    std::uint64_t count = 0;
    double sum_s = 0, max_s = 0;
    void add(double s) { ++count, sum_s += s, max_s = std::max(max_s, s); }
    double mean() const { return count ? sum_s / static_cast<double>(count) : 0.0; }
  };
  Timing update_timing_, full_timing_;
  std::uint64_t updated_blocks_ = 0;
};

}  // namespace sonarmap::ros1
