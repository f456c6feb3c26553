#include "occupancy_server.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sonarmap/io/map_file.h"
#include "sonarmap/ros1/messages.h"
#include "sonarmap/ros1/sonar_match.h"

namespace sonarmap::ros1 {
namespace {

std::vector<SonarDescription> sensorsOf(const NodeConfig& c) {
  std::vector<SonarDescription> out;
  for (const SonarInput& s : c.sonars) out.push_back(s.sonar);
  return out;
}

// mounting_from_tf: H_RS = vehicle_frame → the sensor's frame, from tf (usually /tf_static).
void mountingsFromTf(NodeConfig& c, ros::NodeHandle& nh) {
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer, nh);
  for (SonarInput& s : c.sonars) {
    const std::string frame = s.frame_id.empty() ? s.sonar.id : s.frame_id;
    try {
      const auto t = buffer.lookupTransform(c.vehicle_frame, frame, ros::Time(0), ros::Duration(c.mounting_wait_s));
      s.sonar.mounting = poseFromMsg(t.transform);
      ROS_INFO("sensor '%s': mounting from tf %s → %s", s.sonar.id.c_str(), c.vehicle_frame.c_str(), frame.c_str());
    } catch (const std::exception& e) {
      throw std::runtime_error("~mounting_from_tf: no transform " + c.vehicle_frame + " → " + frame + " within " +
                               std::to_string(c.mounting_wait_s) + " s: " + e.what());
    }
  }
}

// `sonarmap map` writes the vehicle track beside its map, where `sonarmap esdf` and `plan` look for it.
std::string trackPathBeside(const std::string& map_path) {
  const std::filesystem::path dir = std::filesystem::path(map_path).parent_path();
  return (dir.empty() ? std::filesystem::path("track.csv") : dir / "track.csv").string();
}

sensor_msgs::PointCloud2 sliceCloud(const std::vector<SlicePoint>& points, const std::string& frame_id, const ros::Time& stamp) {
  std::vector<ros1::ValuedPoint> valued;
  valued.reserve(points.size());
  for (const SlicePoint& q : points) valued.push_back({q.x, q.y, q.z, q.distance});
  return ros1::pointCloud(valued, "distance", frame_id, stamp);
}

}  // namespace

OccupancyServer::OccupancyServer(ros::NodeHandle nh, ros::NodeHandle private_nh, NodeConfig config)
    : config_(std::move(config)), nh_(nh), pnh_(private_nh), tf_buffer_(ros::Duration(30.0)) {
  if (config_.mounting_from_tf) mountingsFromTf(config_, nh_);
  mapper_ = std::make_unique<MapperFacade>(config_.mapping_yaml, config_.mapping_context, sensorsOf(config_), config_.esdf_enabled);
  if (config_.esdf_enabled && !mapper_->hasEsdf())
    ROS_WARN("~esdf_enabled: the ESDF needs fusion.mode shared_map; ~esdf_slice and ~plan are off");
  sensors_.resize(config_.sonars.size());

  // Output side first, so that nothing published by the input is missed.
  ros::NodeHandle out(pnh_);
  out.setCallbackQueue(&output_queue_);
  auto join = [this](const ros::SingleSubscriberPublisher&) { full_resend_ = true; };
  cloud_pub_ = out.advertise<sensor_msgs::PointCloud2>("occupied", 1, join, ros::SubscriberStatusCallback(), ros::VoidConstPtr(), true);
  cloud_updates_pub_ = out.advertise<sensor_msgs::PointCloud2>("occupied_updates", 10, join);
  markers_pub_ = out.advertise<visualization_msgs::MarkerArray>("markers", 10, join);
  diagnostics_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  save_srv_ = out.advertiseService("save_map", &OccupancyServer::saveMap, this);
  load_srv_ = out.advertiseService("load_map", &OccupancyServer::loadMap, this);
  clear_srv_ = out.advertiseService("clear_map", &OccupancyServer::clearMap, this);
  stats_srv_ = out.advertiseService("stats", &OccupancyServer::stats, this);
  if (mapper_->hasEsdf()) {
    esdf_slice_pub_ = out.advertise<sensor_msgs::PointCloud2>("esdf_slice", 1);
    path_pub_ = out.advertise<nav_msgs::Path>("path", 1, true);
    plan_srv_ = out.advertiseService("plan", &OccupancyServer::planPath, this);
    esdf_timer_ = out.createTimer(ros::Duration(config_.esdf_slice_period_s), &OccupancyServer::publishEsdfSlice, this);
  }
  publish_timer_ = out.createTimer(ros::Duration(config_.publish_period_s), &OccupancyServer::publish, this);
  diagnostics_timer_ = out.createTimer(ros::Duration(config_.diagnostics_period_s), &OccupancyServer::publishDiagnostics, this);
  output_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &output_queue_);
  output_spinner_->start();

  // Input side: the global queue.
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  for (std::size_t k = 0; k < config_.sonars.size(); ++k) {
    const SonarInput& s = config_.sonars[k];
    if (s.type == ImageType::kImage)
      subscribers_.push_back(nh_.subscribe<sensor_msgs::Image>(
          s.topic, static_cast<std::uint32_t>(config_.subscriber_queue),
          boost::function<void(const sensor_msgs::ImageConstPtr&)>([this, k](const sensor_msgs::ImageConstPtr& m) { onImage(k, m); }),
          ros::VoidConstPtr(), hints));
    else
      subscribers_.push_back(nh_.subscribe<marine_acoustic_msgs::ProjectedSonarImage>(
          s.topic, static_cast<std::uint32_t>(config_.subscriber_queue),
          boost::function<void(const marine_acoustic_msgs::ProjectedSonarImageConstPtr&)>(
              [this, k](const marine_acoustic_msgs::ProjectedSonarImageConstPtr& m) { onProjected(k, m); }),
          ros::VoidConstPtr(), hints));
    ROS_INFO("sensor '%s' (%d × %d) on %s", s.sonar.id.c_str(), s.sonar.range_bins, s.sonar.beams, s.topic.c_str());
  }
  switch (config_.pose_source) {
    case PoseSource::kPoseStamped:
      subscribers_.push_back(nh_.subscribe(config_.pose_topic, 100, &OccupancyServer::onPoseStamped, this, hints));
      break;
    case PoseSource::kOdometry:
      subscribers_.push_back(nh_.subscribe(config_.pose_topic, 100, &OccupancyServer::onOdometry, this, hints));
      break;
    case PoseSource::kTf:
      subscribers_.push_back(nh_.subscribe<tf2_msgs::TFMessage>(
          "/tf", 100, boost::function<void(const tf2_msgs::TFMessageConstPtr&)>([this](const tf2_msgs::TFMessageConstPtr& m) { onTf(m, false); }),
          ros::VoidConstPtr(), hints));
      subscribers_.push_back(nh_.subscribe<tf2_msgs::TFMessage>(
          "/tf_static", 100,
          boost::function<void(const tf2_msgs::TFMessageConstPtr&)>([this](const tf2_msgs::TFMessageConstPtr& m) { onTf(m, true); }),
          ros::VoidConstPtr(), hints));
      break;
  }
}

OccupancyServer::~OccupancyServer() {
  for (auto& s : subscribers_) s.shutdown();
  output_spinner_->stop();
  publish_timer_.stop();
  diagnostics_timer_.stop();
  esdf_timer_.stop();
}

void OccupancyServer::report(InputProblem problem, const std::string& detail, std::uint64_t n) {
  if (problems_.add(problem, n))
    ROS_WARN("sonarmap_node: %s: %s (logged once; further occurrences are counted in /diagnostics and ~stats)", toString(problem),
             detail.c_str());
}

template <class Decode>
void OccupancyServer::handleFrame(std::size_t k, const std_msgs::Header& header, Decode&& decode) {
  const SonarInput& in = config_.sonars[k];
  double t = 0;
  {
    const std::lock_guard lock(sensor_mutex_);
    SensorState& st = sensors_[k];
    if (!in.frame_id.empty() && normalizeFrameId(header.frame_id) != normalizeFrameId(in.frame_id)) {
      report(InputProblem::kUnknownSensor, in.topic + ": frame_id '" + header.frame_id + "' is not sensor '" + in.sonar.id +
                                               "' (frame_id '" + in.frame_id + "')");
      return;
    }
    t = header.stamp.toSec();
    if (st.last_time >= 0 && !(t > st.last_time)) {
      report(InputProblem::kFrameTimeBackwards, in.topic + ": stamp " + std::to_string(t) + " s is not after the previous frame's " +
                                                    std::to_string(st.last_time) + " s");
      return;
    }
  }
  PolarImage image;
  try {
    image = decode();
  } catch (const std::exception& e) {
    report(InputProblem::kUndecodable, in.topic + ": " + e.what());
    return;
  }
  try {
    mapper_->pushFrame(k, t, std::move(image));
  } catch (const std::exception& e) {
    report(InputProblem::kRejected, in.topic + ": " + e.what());
    return;
  }
  const std::size_t queued = mapper_->stats().sensors[k].queued;
  const std::lock_guard lock(sensor_mutex_);
  sensors_[k].last_time = t;
  sensors_[k].max_queued = std::max(sensors_[k].max_queued, queued);
}

void OccupancyServer::trackSequence(std::size_t k, const std_msgs::Header& header) {
  const std::lock_guard lock(sensor_mutex_);
  SensorState& st = sensors_[k];
  if (st.seen && header.seq > st.last_seq + 1)
    report(InputProblem::kTransportGap,
           config_.sonars[k].topic + ": header.seq jumped from " + std::to_string(st.last_seq) + " to " + std::to_string(header.seq),
           header.seq - st.last_seq - 1);
  if (!st.seen) st.first_seq = header.seq;
  st.last_seq = header.seq;
  st.seen = true;
}

void OccupancyServer::onImage(std::size_t k, const sensor_msgs::ImageConstPtr& msg) {
  trackSequence(k, msg->header);
  const SonarDescription& s = config_.sonars[k].sonar;
  if (static_cast<int>(msg->height) != s.range_bins || static_cast<int>(msg->width) != s.beams) {
    report(InputProblem::kSizeMismatch, config_.sonars[k].topic + ": image " + std::to_string(msg->height) + " × " + std::to_string(msg->width) +
                                            ", sensor '" + s.id + "' " + std::to_string(s.range_bins) + " × " + std::to_string(s.beams));
    return;
  }
  handleFrame(k, msg->header, [&] { return polarImageFromMsg(*msg, s); });
}

void OccupancyServer::onProjected(std::size_t k, const marine_acoustic_msgs::ProjectedSonarImageConstPtr& msg) {
  trackSequence(k, msg->header);
  const SonarDescription& s = config_.sonars[k].sonar;
  if (static_cast<int>(msg->ranges.size()) != s.range_bins || static_cast<int>(msg->beam_directions.size()) != s.beams) {
    report(InputProblem::kSizeMismatch, config_.sonars[k].topic + ": " + std::to_string(msg->ranges.size()) + " ranges × " +
                                            std::to_string(msg->beam_directions.size()) + " beams, sensor '" + s.id + "' " +
                                            std::to_string(s.range_bins) + " × " + std::to_string(s.beams));
    return;
  }
  handleFrame(k, msg->header, [&] {
    ProjectedFrame f = projectedSonarImageFromMsg(*msg, s);
    requireSameGeometry(s, f.sonar);
    return std::move(f.image);
  });
}

void OccupancyServer::pushPose(const ros::Time& stamp, const Pose& pose) {
  const double t = stamp.toSec();
  if (last_pose_time_ >= 0 && !(t > last_pose_time_)) {
    report(InputProblem::kPoseTimeBackwards,
           "pose stamp " + std::to_string(t) + " s is not after the previous pose's " + std::to_string(last_pose_time_) + " s");
    return;
  }
  try {
    mapper_->pushPose(t, pose);
    last_pose_time_ = t;
  } catch (const std::exception& e) {
    report(InputProblem::kRejected, std::string("pose: ") + e.what());
  }
}

void OccupancyServer::onPoseStamped(const geometry_msgs::PoseStampedConstPtr& msg) {
  try {
    pushPose(msg->header.stamp, poseFromMsg(msg->pose));
  } catch (const std::invalid_argument& e) {
    report(InputProblem::kBadPose, config_.pose_topic + ": " + e.what());
  }
}

void OccupancyServer::onOdometry(const nav_msgs::OdometryConstPtr& msg) {
  try {
    pushPose(msg->header.stamp, poseFromMsg(msg->pose.pose));
  } catch (const std::invalid_argument& e) {
    report(InputProblem::kBadPose, config_.pose_topic + ": " + e.what());
  }
}

void OccupancyServer::onTf(const tf2_msgs::TFMessageConstPtr& msg, bool is_static) {
  const std::string vehicle = normalizeFrameId(config_.vehicle_frame);
  for (const geometry_msgs::TransformStamped& tr : msg->transforms) {
    const std::string pair = normalizeFrameId(tr.header.frame_id) + " → " + normalizeFrameId(tr.child_frame_id);
    try {
      poseFromMsg(tr.transform);  // tf2 would log NaN / unnormalised input itself, once per message
    } catch (const std::invalid_argument& e) {
      report(InputProblem::kBadPose, "tf " + pair + ": " + e.what());
      continue;
    }
    const bool vehicle_pose = !is_static && normalizeFrameId(tr.child_frame_id) == vehicle;
    if (vehicle_pose && last_pose_time_ >= 0 && !(tr.header.stamp.toSec() > last_pose_time_)) {
      report(InputProblem::kPoseTimeBackwards, "tf " + pair + ": stamp " + std::to_string(tr.header.stamp.toSec()) +
                                                   " s is not after the previous pose's " + std::to_string(last_pose_time_) + " s");
      continue;
    }
    if (!tf_buffer_.setTransform(tr, "sonarmap_node", is_static)) {
      report(InputProblem::kBadPose, "tf " + pair + ": rejected by tf2");
      continue;
    }
    if (!vehicle_pose) continue;
    try {
      const geometry_msgs::TransformStamped w = tf_buffer_.lookupTransform(config_.world_frame, vehicle, tr.header.stamp);
      pushPose(tr.header.stamp, poseFromMsg(w.transform));
    } catch (const tf2::TransformException& e) {
      report(InputProblem::kPoseLookupFailed, "tf " + config_.world_frame + " → " + vehicle + ": " + e.what());
    }
  }
}

void OccupancyServer::publish(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  bool full = full_resend_.exchange(false);
  const bool periodic = config_.full_cloud_period_s > 0 && (now - last_full_cloud_).toSec() >= config_.full_cloud_period_s;
  const ros::WallTime t0 = ros::WallTime::now();
  std::vector<map::Index3> changed = mapper_->takeChangedBlocks();
  if (full || periodic) {
    const map::OccupancyMap all = mapper_->snapshot(false);
    cloud_pub_.publish(occupiedCloud(all, nullptr, config_.world_frame, now));
    last_full_cloud_ = now;
    if (full) markers_pub_.publish(markers_.update(all, {}, true, config_.world_frame, now));
    full_timing_.add((ros::WallTime::now() - t0).toSec());
    if (full) {
      ++full_resends_;
      return;
    }
  }
  if (changed.empty()) return;
  const ros::WallTime t1 = ros::WallTime::now();
  const map::OccupancyMap part = mapper_->snapshotBlocks(changed);
  if (cloud_updates_pub_.getNumSubscribers() > 0) cloud_updates_pub_.publish(occupiedCloud(part, &changed, config_.world_frame, now));
  if (markers_pub_.getNumSubscribers() > 0) markers_pub_.publish(markers_.update(part, changed, false, config_.world_frame, now));
  update_timing_.add((ros::WallTime::now() - t1).toSec());
  updated_blocks_ += changed.size();
  ++published_updates_;
}

std::string OccupancyServer::statsJson() const {
  const EngineStats s = mapper_->stats();
  nlohmann::json j;
  j["poses"] = s.poses;
  j["poses_rejected"] = s.poses_rejected;
  j["pose_buffer"] = s.pose_buffer;
  j["queue_capacity"] = mapper_->queueCapacity();
  j["resident_blocks"] = s.resident_blocks;
  j["stored_blocks"] = s.stored_blocks;
  j["latency_mean_s"] = s.latency_mean_s;
  j["latency_max_s"] = s.latency_max_s;
  j["latency_count"] = s.latency_count;
  j["published_updates"] = published_updates_;
  j["full_resends"] = full_resends_;
  j["queued_mean_s"] = s.queued_mean_s;
  j["prepare_mean_s"] = s.prepare_mean_s;
  j["wait_mean_s"] = s.wait_mean_s;
  j["apply_mean_s"] = s.apply_mean_s;
  j["update_publish_mean_s"] = update_timing_.mean();
  j["update_publish_max_s"] = update_timing_.max_s;
  j["update_blocks_mean"] = published_updates_ ? static_cast<double>(updated_blocks_) / static_cast<double>(published_updates_) : 0.0;
  j["full_publish_mean_s"] = full_timing_.mean();
  j["full_publish_max_s"] = full_timing_.max_s;
  j["esdf"] = mapper_->hasEsdf();
  j["esdf_blocks"] = s.esdf_blocks;                      // 0 while a plan holds the field
  j["esdf_deferred_frames"] = s.esdf_deferred_frames;    // frames applied while a plan held the ESDF
  j["esdf_recentres"] = s.esdf_recentres;                // rebuilds by the memory bound
  j["esdf_slices"] = esdf_slices_;
  j["plans"] = plans_;
  if (plans_ > 0) {
    nlohmann::json path = nlohmann::json::array();
    for (const Vec3& p : last_plan_.path) path.push_back({p.x(), p.y(), p.z()});
    j["last_plan"] = {{"success", last_plan_.success},           {"message", last_plan_.message},
                      {"path_length_m", last_plan_.length_m},    {"straight_line_length_m", last_plan_.straight_line_m},
                      {"clearance_min_m", last_plan_.clearance_min_m}, {"clearance_mean_m", last_plan_.clearance_mean_m},
                      {"planning_time_s", last_plan_.planning_time_s}, {"expanded", last_plan_.expanded},
                      {"radius_m", config_.plan_radius_m},       {"margin_m", config_.plan_margin_m},
                      {"waypoints", path}};
  }
  {
    const std::lock_guard lock(sensor_mutex_);
    for (std::size_t k = 0; k < s.sensors.size(); ++k) {
      const SensorQueueStats& q = s.sensors[k];
      j["sensors"][q.sensor] = {{"queued", q.queued},
                                {"max_queued", sensors_[k].max_queued},
                                {"first_seq", sensors_[k].first_seq},
                                {"pushed", q.pushed},
                                {"applied", q.applied},
                                {"dropped_overload", q.dropped_overload},
                                {"dropped_pose_timeout", q.dropped_pose_timeout},
                                {"dropped_no_pose", q.dropped_no_pose},
                                {"rejected", q.rejected}};
    }
  }
  for (std::size_t p = 0; p < static_cast<std::size_t>(InputProblem::kCount); ++p)
    j["input_problems"][toString(static_cast<InputProblem>(p))] = problems_.get(static_cast<InputProblem>(p));
  return j.dump();
}

void OccupancyServer::publishDiagnostics(const ros::TimerEvent&) {
  const EngineStats s = mapper_->stats();
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time::now();
  diagnostic_msgs::DiagnosticStatus status;
  status.name = ros::this_node::getName() + ": mapper";
  status.hardware_id = "sonarmap";
  std::uint64_t drops = 0;
  auto kv = [&](const std::string& key, const auto& value) {
    diagnostic_msgs::KeyValue k;
    k.key = key;
    std::ostringstream o;
    o << value;
    k.value = o.str();
    status.values.push_back(k);
  };
  {
    const std::lock_guard lock(sensor_mutex_);
    for (std::size_t k = 0; k < s.sensors.size(); ++k) {
      const SensorQueueStats& q = s.sensors[k];
      const std::string p = q.sensor + ".";
      kv(p + "queued", q.queued);
      kv(p + "max_queued", sensors_[k].max_queued);
      kv(p + "pushed", q.pushed);
      kv(p + "applied", q.applied);
      kv(p + "dropped_overload", q.dropped_overload);
      kv(p + "dropped_pose_timeout", q.dropped_pose_timeout);
      kv(p + "dropped_no_pose", q.dropped_no_pose);
      drops += q.dropped_overload + q.dropped_pose_timeout + q.dropped_no_pose;
    }
  }
  kv("poses", s.poses);
  kv("latency_mean_s", s.latency_mean_s);
  kv("latency_max_s", s.latency_max_s);
  kv("queued_mean_s", s.queued_mean_s);
  kv("prepare_mean_s", s.prepare_mean_s);
  kv("wait_mean_s", s.wait_mean_s);
  kv("apply_mean_s", s.apply_mean_s);
  kv("resident_blocks", s.resident_blocks);
  kv("update_publish_mean_s", update_timing_.mean());
  kv("update_publish_max_s", update_timing_.max_s);
  kv("full_publish_max_s", full_timing_.max_s);
  for (std::size_t p = 0; p < static_cast<std::size_t>(InputProblem::kCount); ++p)
    kv(std::string("input.") + toString(static_cast<InputProblem>(p)), problems_.get(static_cast<InputProblem>(p)));
  const std::uint64_t bad = problems_.total();
  status.level = drops || bad ? diagnostic_msgs::DiagnosticStatus::WARN : diagnostic_msgs::DiagnosticStatus::OK;
  status.message = drops || bad ? std::to_string(drops) + " frame(s) dropped, " + std::to_string(bad) + " bad input message(s)" : "ok";
  array.status.push_back(status);
  diagnostics_pub_.publish(array);
}

bool OccupancyServer::saveMap(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const std::string path = pnh_.param("map_path", config_.map_path);
  try {
    const map::OccupancyMap map = mapper_->snapshot(true);
    const std::vector<Vec3> track = mapper_->track();
    io::saveMap(map, path);
    writeTrackFile(track, trackPathBeside(path));
    const io::MapSummary summary = io::summarizeMap(map);
    res.success = true;
    res.message = "saved " + std::to_string(summary.observed) + " observed voxels (" + std::to_string(summary.blocks) + " blocks) to " + path +
                  ", the track (" + std::to_string(track.size()) + " positions) to " + trackPathBeside(path);
  } catch (const std::exception& e) {
    res.success = false;
    res.message = path + ": " + e.what();
  }
  ROS_INFO("~save_map: %s", res.message.c_str());
  return true;
}

bool OccupancyServer::loadMap(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const std::string path = pnh_.param("map_path", config_.map_path);
  try {
    map::OccupancyMap map = io::loadMap(path);
    const io::MapSummary summary = io::summarizeMap(map);
    // The track beside the map (if any) is free space for the ESDF, as for `sonarmap plan MAP`.
    const std::string track_path = trackPathBeside(path);
    const std::vector<Vec3> track = std::filesystem::exists(track_path) ? readTrackFile(track_path) : std::vector<Vec3>{};
    mapper_->resetMap(std::move(map), track);
    full_resend_ = true;
    res.success = true;
    res.message = "loaded " + std::to_string(summary.observed) + " observed voxels (" + std::to_string(summary.blocks) + " blocks) from " + path;
  } catch (const std::exception& e) {
    res.success = false;
    res.message = path + ": " + e.what();
  }
  ROS_INFO("~load_map: %s", res.message.c_str());
  return true;
}

bool OccupancyServer::clearMap(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  mapper_->clearMap();
  full_resend_ = true;
  res.success = true;
  res.message = "map cleared";
  return true;
}

void OccupancyServer::publishEsdfSlice(const ros::TimerEvent&) {
  if (esdf_slice_pub_.getNumSubscribers() == 0) return;
  const std::vector<SlicePoint> points = mapper_->esdfSlice(config_.esdf_slice_z_m);
  if (points.empty()) return;
  esdf_slice_pub_.publish(sliceCloud(points, config_.world_frame, ros::Time::now()));
  ++esdf_slices_;
}

bool OccupancyServer::planPath(nav_msgs::GetPlan::Request& req, nav_msgs::GetPlan::Response& res) {
  auto position = [](const geometry_msgs::PoseStamped& p) { return Vec3(p.pose.position.x, p.pose.position.y, p.pose.position.z); };
  for (const auto* end : {&req.start, &req.goal})
    if (!end->header.frame_id.empty() && end->header.frame_id != config_.world_frame) {
      last_plan_ = PlanReply{};
      last_plan_.message = "start and goal must be in " + config_.world_frame + ", not '" + end->header.frame_id + "'";
      ++plans_;
      ROS_WARN("~plan: %s", last_plan_.message.c_str());
      return true;
    }
  last_plan_ = mapper_->plan(position(req.start), position(req.goal), config_.plan_radius_m, config_.plan_margin_m);
  ++plans_;
  res.plan.header.frame_id = config_.world_frame;
  res.plan.header.stamp = ros::Time::now();
  for (const Vec3& p : last_plan_.path) {
    geometry_msgs::PoseStamped pose;
    pose.header = res.plan.header;
    pose.pose.position.x = p.x(), pose.pose.position.y = p.y(), pose.pose.position.z = p.z();
    pose.pose.orientation.w = 1.0;
    res.plan.poses.push_back(pose);
  }
  if (last_plan_.success) {
    path_pub_.publish(res.plan);
    ROS_INFO("~plan: %zu waypoints, %.2f m (straight %.2f m), clearance min %.2f m, %.3f s", last_plan_.path.size(), last_plan_.length_m,
             last_plan_.straight_line_m, last_plan_.clearance_min_m, last_plan_.planning_time_s);
  } else {
    ROS_WARN("~plan: no path: %s", last_plan_.message.c_str());
  }
  return true;
}

bool OccupancyServer::stats(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  res.success = true;
  res.message = statsJson();
  return true;
}

}  // namespace sonarmap::ros1
