#include "sonarmap/ros1/bag_reader.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <map>
#include <optional>
#include <stdexcept>

#include "sonarmap/ros1/messages.h"
#include "sonarmap/ros1/sonar_match.h"

namespace sonarmap::ros1 {
namespace {

std::string where(const std::string& bag, const std::string& topic, std::uint64_t index) {
  return bag + ": " + topic + " message " + std::to_string(index);
}

void openBag(rosbag::Bag& bag, const std::string& path) {
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot open as a ROS bag: " + e.what());
  }
}

// topic → datatype of the bag's connections.
std::map<std::string, std::string> topicTypes(rosbag::Bag& bag) {
  rosbag::View all(bag);
  std::map<std::string, std::string> types;
  for (const rosbag::ConnectionInfo* c : all.getConnections()) types[c->topic] = c->datatype;
  return types;
}

std::string listTopics(const std::map<std::string, std::string>& types) {
  std::string s;
  for (const auto& [topic, type] : types) s += (s.empty() ? "" : ", ") + topic + " (" + type + ")";
  return s.empty() ? "none" : s;
}

const std::string& requireTopic(const std::map<std::string, std::string>& types, const std::string& bag, const std::string& topic) {
  const auto it = types.find(topic);
  if (it == types.end()) throw std::runtime_error(bag + ": no topic '" + topic + "' (topics: " + listTopics(types) + ")");
  return it->second;
}

}  // namespace

BagPoses readBagPoses(const std::string& bag_path, const BagReadOptions& options) {
  if (options.pose_topic.empty()) throw std::runtime_error(bag_path + ": no pose topic given");
  rosbag::Bag bag;
  openBag(bag, bag_path);
  const auto types = topicTypes(bag);
  BagPoses out;
  out.message_type = requireTopic(types, bag_path, options.pose_topic);
  const std::string& type = out.message_type;
  if (type != "geometry_msgs/PoseStamped" && type != "geometry_msgs/PoseWithCovarianceStamped" && type != "nav_msgs/Odometry" &&
      type != "tf2_msgs/TFMessage")
    throw std::runtime_error(bag_path + ": pose topic " + options.pose_topic + " has type " + type +
                             "; supported: geometry_msgs/PoseStamped, geometry_msgs/PoseWithCovarianceStamped, "
                             "nav_msgs/Odometry, tf2_msgs/TFMessage");
  const std::string world = normalizeFrameId(options.world_frame), vehicle = normalizeFrameId(options.vehicle_frame);
  std::vector<TimedPose> samples;
  std::map<std::string, int> pairs_seen;  // for the error message when tf never has world → vehicle
  std::uint64_t index = 0;
  auto add = [&](const ::ros::Time& stamp, const Pose& pose) {
    const double t = toSeconds(stamp);
    if (!samples.empty()) {
      const TimedPose& last = samples.back();
      if (t == last.time && last.pose.position() == pose.position() && last.pose.rotation().coeffs() == pose.rotation().coeffs()) {
        ++out.repeats_skipped;
        return;
      }
      if (!(t > last.time))
        throw std::runtime_error(where(bag_path, options.pose_topic, index) + ": stamp " + std::to_string(t) +
                                 " s is not after the previous pose's " + std::to_string(last.time) + " s");
    }
    samples.push_back({t, pose});
  };
  rosbag::View view(bag, rosbag::TopicQuery(options.pose_topic));
  for (const rosbag::MessageInstance& m : view) {
    try {
      if (auto p = m.instantiate<geometry_msgs::PoseStamped>()) add(p->header.stamp, poseFromMsg(p->pose));
      else if (auto c = m.instantiate<geometry_msgs::PoseWithCovarianceStamped>()) add(c->header.stamp, poseFromMsg(c->pose.pose));
      else if (auto o = m.instantiate<nav_msgs::Odometry>()) add(o->header.stamp, poseFromMsg(o->pose.pose));
      else if (auto tf = m.instantiate<tf2_msgs::TFMessage>()) {
        for (const auto& tr : tf->transforms) {
          const std::string parent = normalizeFrameId(tr.header.frame_id), child = normalizeFrameId(tr.child_frame_id);
          if (parent == world && child == vehicle) add(tr.header.stamp, poseFromMsg(tr.transform));
          else ++pairs_seen[parent + " → " + child];
        }
      } else {
        throw std::invalid_argument("cannot decode as " + type + " (message definition differs)");
      }
    } catch (const std::runtime_error&) {
      throw;
    } catch (const std::exception& e) {
      throw std::runtime_error(where(bag_path, options.pose_topic, index) + ": " + e.what());
    }
    ++index;
  }
  if (samples.empty()) {
    std::string msg = bag_path + ": no poses on " + options.pose_topic;
    if (type == "tf2_msgs/TFMessage") {
      msg += " from '" + world + "' to '" + vehicle + "' (set --world-frame/--vehicle-frame; transforms seen:";
      for (const auto& [pair, n] : pairs_seen) msg += " " + pair;
      msg += ")";
    }
    throw std::runtime_error(msg);
  }
  out.record = PoseRecord(std::move(samples));
  return out;
}

struct BagSonarReader::State {
  std::string path;
  BagReadOptions options;
  rosbag::Bag bag;
  std::optional<rosbag::View> view;
  rosbag::View::iterator it;
  std::map<std::string, std::size_t> topic_index;
  std::map<std::string, std::string> types;
  std::vector<double> last_time;
  std::vector<std::uint64_t> count;
  std::uint64_t frames = 0;
  // Messages recorded at the same time, in --image-topic order (the bag's own order of ties is not
  // the order they were written in).
  std::vector<rosbag::MessageInstance> group;  // (not assignable: sorted through `order`)
  std::vector<std::size_t> order;
  std::size_t group_next = 0;
};

BagSonarReader::BagSonarReader(const std::string& bag_path, BagReadOptions options) : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.path = bag_path;
  s.options = std::move(options);
  if (s.options.images.empty()) throw std::runtime_error(bag_path + ": no image topic given");
  openBag(s.bag, bag_path);
  s.types = topicTypes(s.bag);
  std::vector<std::string> topics;
  for (std::size_t i = 0; i < s.options.images.size(); ++i) {
    const BagImageTopic& t = s.options.images[i];
    const std::string& type = requireTopic(s.types, bag_path, t.topic);
    if (type == "sensor_msgs/Image") {
      if (!t.has_sonar)
        throw std::runtime_error(bag_path + ": " + t.topic + " carries sensor_msgs/Image, which needs a sonar description (--sonar FILE.yaml)");
    } else if (type != "marine_acoustic_msgs/ProjectedSonarImage") {
      throw std::runtime_error(bag_path + ": image topic " + t.topic + " has type " + type +
                               "; supported: sensor_msgs/Image, marine_acoustic_msgs/ProjectedSonarImage");
    }
    if (!s.topic_index.emplace(t.topic, i).second) throw std::runtime_error(bag_path + ": image topic " + t.topic + " given twice");
    topics.push_back(t.topic);
  }
  s.last_time.assign(s.options.images.size(), -1.0);
  s.count.assign(s.options.images.size(), 0);
  s.view.emplace(s.bag, rosbag::TopicQuery(topics));
  s.it = s.view->begin();
}

BagSonarReader::~BagSonarReader() = default;

const std::vector<BagImageTopic>& BagSonarReader::topics() const { return state_->options.images; }

bool BagSonarReader::next(BagFrame& frame) {
  State& s = *state_;
  if (s.group_next == s.group.size()) {
    s.group.clear();
    s.group_next = 0;
    if (s.it == s.view->end()) return false;
    const ::ros::Time t = s.it->getTime();
    while (s.it != s.view->end() && s.it->getTime() == t) s.group.push_back(*s.it++);
    s.order.resize(s.group.size());
    for (std::size_t i = 0; i < s.order.size(); ++i) s.order[i] = i;
    std::stable_sort(s.order.begin(), s.order.end(), [&](std::size_t a, std::size_t b) {
      return s.topic_index.at(s.group[a].getTopic()) < s.topic_index.at(s.group[b].getTopic());
    });
  }
  const rosbag::MessageInstance& m = s.group[s.order[s.group_next++]];
  const std::size_t k = s.topic_index.at(m.getTopic());
  BagImageTopic& topic = s.options.images[k];
  const std::string at = where(s.path, topic.topic, s.count[k]);
  try {
    if (auto img = m.instantiate<sensor_msgs::Image>()) {
      frame.sonar = topic.sonar;
      frame.image = polarImageFromMsg(*img, topic.sonar);
      frame.time = toSeconds(img->header.stamp);
    } else if (auto p = m.instantiate<marine_acoustic_msgs::ProjectedSonarImage>()) {
      SonarDescription base = topic.sonar;
      if (!topic.has_sonar) base.id = sensorIdFromTopic(topic.topic);
      ProjectedFrame f = projectedSonarImageFromMsg(*p, base);
      if (topic.has_sonar) requireSameGeometry(topic.sonar, f.sonar);
      else if (s.count[k] == 0) topic.sonar = f.sonar, topic.has_sonar = true;  // the first message defines the sensor
      else requireSameGeometry(topic.sonar, f.sonar);
      frame.sonar = topic.sonar;
      frame.image = std::move(f.image);
      frame.time = toSeconds(p->header.stamp);
    } else {
      throw std::runtime_error("cannot decode as " + s.types.at(topic.topic) + " (message definition differs)");
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(at + ": " + e.what());
  }
  if (!(frame.time > s.last_time[k]) && s.count[k] > 0)
    throw std::runtime_error(at + ": stamp " + std::to_string(frame.time) + " s is not after the previous frame's " +
                             std::to_string(s.last_time[k]) + " s");
  s.last_time[k] = frame.time;
  ++s.frames;
  frame.source = s.path + ":" + topic.topic + "#" + std::to_string(s.count[k]++);
  return true;
}

}  // namespace sonarmap::ros1
