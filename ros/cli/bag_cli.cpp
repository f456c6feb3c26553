// The ROS 1 side of the CLI (compiled into `sonarmap` only when ROS is found): bag input for
// `convert` and `map` (app/cli/bag_input.h), and `sonarmap bag` (dataset → bag).
#include <iostream>
#include <sstream>

#include "bag_input.h"
#include "command.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/io/sonar_yaml.h"
#include "sonarmap/ros1/bag_dataset.h"

namespace sonarmap::cli {
namespace {

ros1::BagConvertOptions toConvertOptions(const BagInputOptions& in, std::size_t max_frames, bool overwrite) {
  if (in.image_topics.empty()) throw std::invalid_argument("--image-topic: a bag needs at least one image topic");
  if (in.pose_topic.empty()) throw std::invalid_argument("--pose-topic: a bag needs a pose topic (PoseStamped, Odometry or /tf)");
  if (in.sonar_files.size() > in.image_topics.size())
    throw std::invalid_argument("--sonar: " + std::to_string(in.sonar_files.size()) + " sensor files for " +
                                std::to_string(in.image_topics.size()) + " image topic(s)");
  ros1::BagConvertOptions o;
  for (std::size_t i = 0; i < in.image_topics.size(); ++i) {
    ros1::BagImageTopic t;
    t.topic = in.image_topics[i];
    if (i < in.sonar_files.size()) {
      t.sonar = io::loadSonarFile(in.sonar_files[i]);
      t.has_sonar = true;
    }
    o.read.images.push_back(std::move(t));
  }
  o.read.pose_topic = in.pose_topic;
  o.read.world_frame = in.world_frame;
  o.read.vehicle_frame = in.vehicle_frame;
  o.world_frame = in.ned ? WorldFrame::kNED : WorldFrame::kENU;
  o.max_frames = max_frames;
  o.overwrite = overwrite;
  return o;
}

std::string convertBag(const std::string& bag, const std::string& out, const BagInputOptions& in, std::size_t max_frames, bool overwrite) {
  const ros1::BagConvertResult r = ros1::convertBagToDataset(bag, out, toConvertOptions(in, max_frames, overwrite));
  std::ostringstream s;
  s << "converted " << r.frames << " frame(s) and " << r.poses << " pose(s) (" << r.pose_type << ") from " << bag << " → " << out
    << " (sensors:";
  for (const auto& id : r.sensor_ids) s << " " << id;
  s << "; t = " << r.t_first << " … " << r.t_last << " s)";
  if (r.pose_repeats_skipped) s << "; skipped " << r.pose_repeats_skipped << " repeated pose(s)";
  return s.str();
}

const bool bag_input_registered = registerBagInput({convertBag});

struct BagCommand {
  std::string dataset, output, image_type = "image";
  ros1::BagWriteOptions options;
  bool no_tf = false;
};

int runBag(BagCommand& c) {
  const io::Dataset dataset = io::readDataset(c.dataset);
  c.options.image_type = c.image_type == "projected" ? ros1::BagImageType::kProjectedSonarImage : ros1::BagImageType::kImage;
  c.options.tf = !c.no_tf;
  ros1::writeDatasetBag(dataset, c.output, c.options);
  std::cout << "wrote " << dataset.frames.size() << " frame(s) and " << dataset.poses.samples().size() << " pose(s) → " << c.output
            << " (images:";
  for (const auto& s : dataset.sensors) std::cout << " " << ros1::imageTopicFor(c.options, s.id);
  std::cout << (c.options.pose_topic.empty() ? "" : "; poses: " + c.options.pose_topic) << (c.options.tf ? "; /tf, /tf_static" : "")
            << ")\n";
  return 0;
}

const bool registered = registerCommand(
    "bag", "Write a dataset directory as a ROS 1 bag (images, poses, tf) — to replay to sonarmap_node",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<BagCommand>();
      sub.add_option("dataset", c->dataset, "Dataset directory")->required();
      sub.add_option("-o,--output", c->output, "Bag file to write")->required();
      sub.add_option("--image-type", c->image_type, "Message type of the images: image (sensor_msgs/Image) or projected "
                                                    "(marine_acoustic_msgs/ProjectedSonarImage)")
          ->check(CLI::IsMember({"image", "projected"}))
          ->capture_default_str();
      sub.add_option("--topic-prefix", c->options.topic_prefix, "Image topic of sensor S: PREFIX/S/image")->capture_default_str();
      sub.add_option("--pose-topic", c->options.pose_topic, "geometry_msgs/PoseStamped topic (empty: none)")->capture_default_str();
      sub.add_flag("--no-tf", c->no_tf, "Do not write /tf (world → vehicle) and /tf_static (vehicle → sensor mounting)");
      sub.add_option("--world-frame", c->options.world_frame, "tf world frame")->capture_default_str();
      sub.add_option("--vehicle-frame", c->options.vehicle_frame, "tf vehicle frame")->capture_default_str();
      return [c] { return runBag(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
