// sonarmap convert: a sonar recording (Oculus .raw, ARIS .aris, DIDSON PNG+JSON folder, Cartesian fan
// images) to a SPEC §8 dataset directory; a ROS bag (when built with ROS 1) through bag_input.h.
#include <iostream>

#include "bag_input.h"
#include "command.h"
#include "sonarmap/io/convert_dataset.h"
#include "sonarmap/io/sonar_reader.h"

namespace sonarmap::cli {
namespace {

struct ConvertCommand {
  std::string input, output;
  io::ConvertOptions options;
  BagInputOptions bag;
};

int run(ConvertCommand& c) {
  if (isBagPath(c.input)) {
    if (!c.options.poses_path.empty()) throw std::invalid_argument("--poses: a bag carries its poses (use --pose-topic)");
    std::cout << requireBagInput(c.input).convert(c.input, c.output, c.bag, c.options.max_frames, c.options.overwrite) << "\n";
    return 0;
  }
  auto reader = io::openSonarReader(c.input);
  const io::ConvertResult r = io::convertToDataset(*reader, c.output, c.options);
  std::cout << "converted " << r.frames << " " << reader->format() << " frame(s) from " << c.input << " → " << c.output
            << " (sensors:";
  for (const auto& id : r.sensor_ids) std::cout << " " << id;
  std::cout << "; t = " << r.t_first << " … " << r.t_last << " s)\n";
  if (r.static_pose)
    std::cout << "note: no --poses given and the input has no navigation: wrote a static identity pose covering all "
                 "frame times to poses.csv (stated in dataset.yaml)\n";
  return 0;
}

const bool registered = registerCommand(
    "convert", "Convert a sonar recording (Oculus .raw, ARIS .aris, DIDSON folder, Cartesian fan images, ROS bag) to a dataset directory",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<ConvertCommand>();
      sub.add_option("input", c->input, "Recording: Oculus .raw stream, ARIS .aris file, DIDSON PNG+JSON folder, a folder of Cartesian fan images with a fan.yaml (docs/formats.md), or ROS 1 .bag")->required();
      sub.add_option("-o,--output", c->output, "Dataset directory to write")->required();
      sub.add_option("--poses", c->options.poses_path, "Vehicle poses CSV (t,x,y,z,qw,qx,qy,qz or t,x,y,z,roll,pitch,yaw) to copy");
      sub.add_option("--sensor-id", c->options.sensor_id, "Sensor id in dataset.yaml (default: the format name)");
      sub.add_option("--max-frames", c->options.max_frames, "Convert at most this many frames (0 = all)");
      sub.add_flag("--overwrite", c->options.overwrite, "Replace an existing dataset in the output directory");
      addBagOptions(sub, c->bag);
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
