#include "sonarmap/perf/bench_cases.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "sonarmap/sim/scene.h"
#include "sonarmap/sim/sonar_simulator.h"

namespace sonarmap::perf {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Height of the vehicle above the floor and the range at which the lower edge of the aperture meets
// the floor, both as fractions of the maximum range: the floor then fills the far third of the image.
constexpr double kHeightFraction = 0.2;
constexpr double kFloorHitFraction = 0.7;

// Boresight pitch (positive = down) that puts the aperture's lower edge on the floor at 0.7 × range.
double floorPitch(double elevation_aperture) {
  return std::asin(kHeightFraction / kFloorHitFraction) - 0.5 * elevation_aperture;
}

BenchCase single(std::string name, std::string description, int beams, double fov_deg, int bins, double range,
                 double aperture_deg, double voxel) {
  BenchCase c;
  c.name = std::move(name);
  c.description = std::move(description);
  const double aperture = aperture_deg * kDeg;
  c.sonars.push_back(SonarDescription::Uniform(c.name, beams, fov_deg * kDeg, bins, 0.0, range, aperture, 8,
                                               Pose::FromRollPitchYaw(Vec3::Zero(), {0.0, floorPitch(aperture), 0.0})));
  c.vehicle = Pose(Vec3(0.0, 0.0, kHeightFraction * range), Quat::Identity());
  c.voxel_size = voxel;
  return c;
}

BenchCase dualCase() {
  BenchCase c;
  c.name = "dual";
  c.description = "horizontal 2048 x 461, 90 x 15 deg + vertical 1024 x 461, 45 x 15 deg (rolled 90 deg), 90 m, 0.5 m voxels";
  const double range = 90.0, aperture = 15.0 * kDeg;
  c.sonars.push_back(SonarDescription::Uniform("horizontal", 2048, 90.0 * kDeg, 461, 0.0, range, aperture, 8,
                                               Pose::FromRollPitchYaw(Vec3(0.5, 0.0, 0.1), {0.0, floorPitch(aperture), 0.0})));
  // The vertical fan spans 2.5° … 42.5° below the horizon ahead of the vehicle.
  c.sonars.push_back(SonarDescription::Uniform("vertical", 1024, 45.0 * kDeg, 461, 0.0, range, aperture, 8,
                                               Pose::FromRollPitchYaw(Vec3(0.6, 0.0, 0.2), {90.0 * kDeg, 22.5 * kDeg, 0.0})));
  c.vehicle = Pose(Vec3(0.0, 0.0, kHeightFraction * range), Quat::Identity());
  c.voxel_size = 0.5;
  return c;
}

// Objects scaled to the range R, between 0.4 R and 0.65 R ahead, standing on the floor (z = 0).
sim::Scene benchScene(double range) {
  sim::Scene scene;
  sim::Floor floor;
  floor.z = 0.0;
  floor.x_min = -1.5 * range, floor.x_max = 1.5 * range, floor.y_min = -1.5 * range, floor.y_max = 1.5 * range;
  scene.setFloor(floor);
  auto add = [&](const std::string& name, const sim::Primitive& p) {
    sim::SceneObject o;
    o.name = name;
    o.parts.push_back(p);
    scene.addObject(o);
  };
  const double R = range;
  for (int i = 0; i < 3; ++i) {
    sim::Primitive box;
    box.type = sim::Primitive::Type::kBox;
    box.size = Vec3(0.08 * R, 0.05 * R, 0.12 * R);
    box.centre = Vec3((0.45 + 0.08 * i) * R, (-0.2 + 0.2 * i) * R, 0.06 * R);
    box.rotation = Quat(Eigen::AngleAxisd(0.4 * i, Vec3::UnitZ()));
    add("box" + std::to_string(i), box);
  }
  sim::Primitive pylon;
  pylon.type = sim::Primitive::Type::kCylinder;
  pylon.from = Vec3(0.6 * R, 0.1 * R, 0.0);
  pylon.to = Vec3(0.6 * R, 0.1 * R, 0.3 * R);
  pylon.radius = 0.03 * R;
  add("pylon", pylon);
  sim::Primitive sphere;
  sphere.type = sim::Primitive::Type::kSphere;
  sphere.centre = Vec3(0.5 * R, -0.08 * R, 0.04 * R);
  sphere.radius = 0.04 * R;
  add("sphere", sphere);
  scene.commit();
  return scene;
}

}  // namespace

std::vector<BenchCase> benchCases() {
  return {
      single("oculus_hf", "512 x 720, 60 x 12 deg, 10 m, 5 cm voxels", 512, 60.0, 720, 10.0, 12.0, 0.05),
      single("oculus_lf_20cm", "512 x 500, 130 x 20 deg, 30 m, 20 cm voxels", 512, 130.0, 500, 30.0, 20.0, 0.2),
      single("oculus_lf_10cm", "512 x 500, 130 x 20 deg, 30 m, 10 cm voxels", 512, 130.0, 500, 30.0, 20.0, 0.1),
      single("seed_b_50cm", "2048 x 461, 90 x 15 deg, 90 m, 0.5 m voxels", 2048, 90.0, 461, 90.0, 15.0, 0.5),
      single("seed_b_25cm", "2048 x 461, 90 x 15 deg, 90 m, 0.25 m voxels", 2048, 90.0, 461, 90.0, 15.0, 0.25),
      dualCase(),
  };
}

std::vector<std::string> benchCaseNames() {
  std::vector<std::string> names;
  for (const BenchCase& c : benchCases()) names.push_back(c.name);
  return names;
}

BenchCase findBenchCase(const std::string& name) {
  std::string known;
  for (const BenchCase& c : benchCases()) {
    if (c.name == name) return c;
    known += (known.empty() ? "" : ", ") + c.name;
  }
  throw std::invalid_argument("bench: unknown configuration '" + name + "' (known: " + known + ")");
}

BenchFrame renderBenchFrame(const BenchCase& bench) {
  BenchFrame frame;
  frame.bench = bench;
  double range = 0.0;
  for (const SonarDescription& s : bench.sonars) range = std::max(range, s.range_max);
  const sim::Scene scene = benchScene(range);
  sim::SimulatorConfig sim;
  // Spreading and absorption compensated by the receiver's time-varying gain, as sonars do: the floor
  // and the objects have the same brightness at every range of every case.
  sim.tvg_exponent = 2.0;
  sim.tvg_absorption = true;
  sim.saturation = 0.02;
  sim.seed = 12;
  const sim::SonarSimulator simulator(scene, sim);
  std::uint64_t key = 0;
  for (const SonarDescription& s : bench.sonars) frame.images.push_back(simulator.render(s, bench.vehicle * s.mounting, key++));
  return frame;
}

}  // namespace sonarmap::perf
