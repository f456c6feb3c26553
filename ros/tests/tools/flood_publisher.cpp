// sonarmap_ros_flood: the publisher of the overload and bad-input test (scripts/node_overload.sh).
//   sonarmap_ros_flood SONAR.yaml IMAGE_TOPIC POSE_TOPIC FRAMES
// 1. waits for sonarmap_node to subscribe to both topics;
// 2. publishes two poses of a motionless vehicle (t = 0 and t = FRAMES·0.1 + 1: run the node with a
//    navigation.max_pose_gap_s above that), then FRAMES images
//    (t = 0.1, 0.2, …) as fast as roscpp can send them — far faster than the node integrates;
// 3. after a pause, one batch of each kind of bad input (counts printed as JSON on stdout):
//    3 images of the wrong size, 2 with an unknown frame_id, 2 poses with NaN, 2 with a non-unit
//    quaternion, 2 images whose stamp goes backwards, 2 poses whose stamp goes backwards;
// 4. then one more valid pose and image, to show that the node still maps after all of it.
// Every image carries header.seq (consecutive over the topic), so the node can count what the
// transport lost. Exits 1 if the node never subscribes (20 s).
#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "sonarmap/io/sonar_yaml.h"
#include "sonarmap/ros1/messages.h"

namespace {
using namespace sonarmap;

sensor_msgs::Image image(const SonarDescription& s, int rows, int cols, double t, std::uint32_t seq, const std::string& frame) {
  PolarImage img(rows, cols);
  for (int r = rows / 2; r < rows / 2 + 3 && r < rows; ++r)
    for (int c = 0; c < cols; ++c) img.at(r, c) = 200.0f;  // an arc of returns at half range
  sensor_msgs::Image m = ros1::polarImageToMsg(img, s.intensity_bits);
  m.header.stamp = ros1::toRosTime(t);
  m.header.seq = seq;
  m.header.frame_id = frame;
  return m;
}

geometry_msgs::PoseStamped pose(double t, double x, double qw, double qz) {
  geometry_msgs::PoseStamped p;
  p.header.stamp = ros1::toRosTime(t);
  p.header.frame_id = "world";
  p.pose.position.x = x;
  p.pose.position.z = -2.0;
  p.pose.orientation.w = qw;
  p.pose.orientation.z = qz;
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "sonarmap_ros_flood", ros::init_options::AnonymousName);
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s SONAR.yaml IMAGE_TOPIC POSE_TOPIC FRAMES\n", argv[0]);
    return 2;
  }
  const SonarDescription s = io::loadSonarFile(argv[1]);
  const int frames = std::stoi(argv[4]);
  ros::NodeHandle nh;
  ros::Publisher images = nh.advertise<sensor_msgs::Image>(argv[2], 1000);
  ros::Publisher poses = nh.advertise<geometry_msgs::PoseStamped>(argv[3], 100);
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20.0);
  while (ros::ok() && (images.getNumSubscribers() == 0 || poses.getNumSubscribers() == 0)) {
    if (ros::WallTime::now() > deadline) {
      std::fprintf(stderr, "sonarmap_ros_flood: nobody subscribed to %s and %s within 20 s\n", argv[2], argv[3]);
      return 1;
    }
    ros::WallDuration(0.05).sleep();
  }
  ros::WallDuration(0.5).sleep();  // let the connections settle
  std::uint32_t seq = 0;
  const double t_end = frames * 0.1 + 1.0;
  poses.publish(pose(0.0, 0.0, 1.0, 0.0));
  poses.publish(pose(t_end, 0.0, 1.0, 0.0));
  for (int i = 0; i < frames && ros::ok(); ++i) images.publish(image(s, s.range_bins, s.beams, 0.1 * (i + 1), seq++, s.id));
  const std::uint32_t flood_sent = seq;
  ros::WallDuration(3.0).sleep();  // the node drains its queue (it drops the oldest frames)

  const double t_last = frames * 0.1;
  for (int i = 0; i < 3; ++i) images.publish(image(s, s.range_bins, s.beams + 1, t_last + 0.01 * (i + 1), seq++, s.id));
  for (int i = 0; i < 2; ++i) images.publish(image(s, s.range_bins, s.beams, t_last + 0.04 + 0.01 * i, seq++, "not_a_sensor"));
  for (int i = 0; i < 2; ++i) images.publish(image(s, s.range_bins, s.beams, 0.05 + 0.01 * i, seq++, s.id));  // before the last frame
  poses.publish(pose(t_end + 1.0, std::nan(""), 1.0, 0.0));
  poses.publish(pose(t_end + 1.1, 0.0, std::nan(""), 0.0));
  poses.publish(pose(t_end + 1.2, 0.0, 1.0, 0.5));   // norm 1.118
  poses.publish(pose(t_end + 1.3, 0.0, 0.5, 0.0));   // norm 0.5
  poses.publish(pose(t_end - 0.5, 0.0, 1.0, 0.0));   // before the last pose
  poses.publish(pose(t_end, 0.0, 1.0, 0.0));         // equal to the last pose
  ros::WallDuration(1.0).sleep();
  // Still alive: a pose after the next frame, and the frame.
  poses.publish(pose(t_end + 0.9, 0.0, 1.0, 0.0));
  images.publish(image(s, s.range_bins, s.beams, t_end + 0.5, seq++, s.id));
  ros::WallDuration(1.0).sleep();
  std::printf("{\"flood_frames\": %u, \"images_sent\": %u, \"size_mismatch\": 3, \"unknown_sensor\": 2, \"frame_time_backwards\": 2, "
              "\"bad_pose\": 4, \"pose_time_backwards\": 2}\n",
              flood_sent, seq);
  return 0;
}
