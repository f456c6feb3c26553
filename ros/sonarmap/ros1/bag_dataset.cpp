#include "sonarmap/ros1/bag_dataset.h"

#include <geometry_msgs/PoseStamped.h>
#include <rosbag/bag.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "sonarmap/io/png_image.h"
#include "sonarmap/ros1/messages.h"

namespace sonarmap::ros1 {
namespace fs = std::filesystem;
namespace {
// A bag cannot record a message at time 0 (rosbag's TIME_MIN is 1 ns); the stamps keep their values.
::ros::Time recordTime(const ::ros::Time& stamp) { return std::max(stamp, ::ros::TIME_MIN); }
}  // namespace

BagConvertResult convertBagToDataset(const std::string& bag_path, const std::string& out_dir, const BagConvertOptions& options) {
  const fs::path dir(out_dir);
  if (fs::exists(dir / "dataset.yaml") && !options.overwrite)
    throw std::runtime_error(out_dir + ": already holds a dataset.yaml (use --overwrite to replace it)");
  BagConvertResult result;
  const BagPoses poses = readBagPoses(bag_path, options.read);
  result.poses = poses.record.samples().size();
  result.pose_repeats_skipped = poses.repeats_skipped;
  result.pose_type = poses.message_type;

  BagSonarReader reader(bag_path, options.read);
  io::Dataset dataset;
  dataset.directory = out_dir;
  dataset.world_frame = options.world_frame;
  dataset.poses = poses.record;
  fs::create_directories(dir / "images");
  BagFrame frame;
  while ((options.max_frames == 0 || result.frames < options.max_frames) && reader.next(frame)) {
    char name[32];
    std::snprintf(name, sizeof name, "images/%06zu.png", result.frames);
    io::writeGreyPng((dir / name).string(), frame.image, frame.sonar.intensity_bits);
    dataset.frames.push_back({frame.time, frame.sonar.id, name});
    if (result.frames == 0) result.t_first = frame.time;
    result.t_first = std::min(result.t_first, frame.time);
    result.t_last = std::max(result.t_last, frame.time);
    ++result.frames;
  }
  if (result.frames == 0) throw std::runtime_error(bag_path + ": no frames on the image topic(s)");
  for (const BagImageTopic& t : reader.topics()) {
    if (!t.has_sonar) continue;  // a ProjectedSonarImage topic without messages
    for (const SonarDescription& s : dataset.sensors)
      if (s.id == t.sonar.id) throw std::runtime_error(bag_path + ": two image topics map to sensor id '" + s.id + "'");
    dataset.sensors.push_back(t.sonar);
    result.sensor_ids.push_back(t.sonar.id);
  }
  io::writeDatasetIndex(dataset);
  return result;
}

std::string imageTopicFor(const BagWriteOptions& options, const std::string& sensor_id) {
  return options.topic_prefix + "/" + sensor_id + "/image";
}

void writeDatasetBag(const io::Dataset& dataset, const std::string& bag_path, const BagWriteOptions& options) {
  const std::string tmp = bag_path + ".partial";
  try {
    rosbag::Bag bag;
    try {
      bag.open(tmp, rosbag::bagmode::Write);
    } catch (const std::exception& e) {
      throw std::runtime_error(bag_path + ": cannot write: " + e.what());
    }
    // Poses and frames merged in time order (frames first at equal times is irrelevant: the bag
    // orders by record time and readers bracket frames with the poses around them).
    std::size_t p = 0;
    const auto& samples = dataset.poses.samples();
    std::uint32_t seq = 0;
    auto writePose = [&](const TimedPose& s) {
      const ::ros::Time stamp = toRosTime(s.time);
      if (!options.pose_topic.empty()) {
        geometry_msgs::PoseStamped m;
        m.header.stamp = stamp;
        m.header.frame_id = options.world_frame;
        m.header.seq = seq;
        m.pose = poseToMsg(s.pose);
        bag.write(options.pose_topic, recordTime(stamp), m);
      }
      if (options.tf) {
        tf2_msgs::TFMessage tf;
        geometry_msgs::TransformStamped t;
        t.header.stamp = stamp;
        t.header.frame_id = options.world_frame;
        t.header.seq = seq;
        t.child_frame_id = options.vehicle_frame;
        t.transform = transformToMsg(s.pose);
        tf.transforms.push_back(t);
        bag.write("/tf", recordTime(stamp), tf);
      }
      ++seq;
    };
    if (options.tf) {
      tf2_msgs::TFMessage statics;
      for (const SonarDescription& s : dataset.sensors) {
        geometry_msgs::TransformStamped t;
        t.header.stamp = toRosTime(samples.empty() ? 0.0 : samples.front().time);
        t.header.frame_id = options.vehicle_frame;
        t.child_frame_id = s.id;
        t.transform = transformToMsg(s.mounting);
        statics.transforms.push_back(t);
      }
      bag.write("/tf_static", recordTime(toRosTime(samples.empty() ? 0.0 : samples.front().time)), statics);
    }
    std::uint32_t frame_seq = 0;
    for (const io::FrameEntry& f : dataset.frames) {
      while (p < samples.size() && samples[p].time <= f.time) writePose(samples[p++]);
      const SonarDescription& sonar = dataset.sensor(f.sensor);
      const io::GreyPng png = io::readGreyPng(dataset.imagePath(f));
      const PolarImage& image = png.image;
      const ::ros::Time stamp = toRosTime(f.time);
      const std::string topic = imageTopicFor(options, f.sensor);
      if (options.image_type == BagImageType::kImage) {
        sensor_msgs::Image m = polarImageToMsg(image, sonar.intensity_bits);
        m.header.stamp = stamp;
        m.header.frame_id = f.sensor;
        m.header.seq = frame_seq++;
        bag.write(topic, recordTime(stamp), m);
      } else {
        marine_acoustic_msgs::ProjectedSonarImage m = projectedSonarImageToMsg(sonar, image);
        m.header.stamp = stamp;
        m.header.frame_id = f.sensor;
        m.header.seq = frame_seq++;
        bag.write(topic, recordTime(stamp), m);
      }
    }
    while (p < samples.size()) writePose(samples[p++]);
    bag.close();
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);  // no half-written bag
    throw;
  }
  fs::rename(tmp, bag_path);
}

}  // namespace sonarmap::ros1
