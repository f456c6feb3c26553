// Image formation: geometry (facet → predicted bin and beam, SPEC §1 floor test), propagation
// terms, leakage, noise statistics, reproducibility; the dataset writer end to end.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "sonarmap/io/dataset.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/io/yaml_error.h"
#include "sonarmap/sim/example_image.h"
#include "sonarmap/sim/random.h"
#include "sonarmap/sim/scenario.h"
#include "sonarmap/sim/scene_yaml.h"
#include "sonarmap/sim/sonar_simulator.h"

namespace sonarmap::sim {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

// Centre beams narrower than the edges (as the Oculus tables are).
SonarDescription nonUniformSonar(int beams, double fov, int bins, double rmin, double rmax, double aperture) {
  SonarDescription s = SonarDescription::Uniform("nu", beams, fov, bins, rmin, rmax, aperture);
  for (int b = 0; b < beams; ++b) {
    const double u = -1.0 + (2.0 * b + 1.0) / beams;
    s.bearings[static_cast<size_t>(b)] = 0.5 * fov * (0.6 * u + 0.4 * u * u * u);
  }
  s.validate();
  return s;
}

SimulatorConfig quiet() {
  SimulatorConfig c;
  c.speckle = false;
  c.noise_floor = 0.0;
  c.side_lobe_fraction = 0.0;
  return c;
}

std::pair<int, int> argmax(const PolarImage& im) {
  int br = 0, bc = 0;
  for (int r = 0; r < im.rows(); ++r)
    for (int c = 0; c < im.cols(); ++c)
      if (im.at(r, c) > im.at(br, bc)) {
        br = r;
        bc = c;
      }
  return {br, bc};
}

SceneObject facet(const Vec3& face_centre, double azimuth, double width, double height) {
  // A thin plate whose front face (towards the origin) is centred on face_centre.
  Primitive p;
  p.type = Primitive::Type::kBox;
  p.size = Vec3(0.004, width, height);
  p.rotation = quaternionFromRollPitchYaw({0, 0, azimuth});
  p.centre = face_centre + p.rotation * Vec3(0.002, 0, 0);
  SceneObject o;
  o.name = "facet";
  o.parts.push_back(p);
  return o;
}

TEST(Simulator, FacetAppearsAtPredictedBinAndBeamThroughANonUniformTable) {
  const SonarDescription sonar = nonUniformSonar(96, 90 * kDeg, 200, 0.5, 10.5, 12 * kDeg);
  for (const auto& [beam, bin] : std::vector<std::pair<int, int>>{{48, 90}, {70, 150}, {5, 40}, {90, 199}}) {
    const double az = sonar.bearings[static_cast<size_t>(beam)];
    const double r = sonar.binCentre(bin);
    // Local beam spacing (non-uniform), so the facet stays inside its beam.
    const double spacing = sonar.bearings[static_cast<size_t>(beam + 1)] - sonar.bearings[static_cast<size_t>(beam)];
    Scene scene;
    scene.addObject(facet(r * Vec3(std::cos(az), std::sin(az), 0), az, 0.8 * spacing * r, 0.2 * r * 0.2));
    scene.commit();
    const SonarSimulator sim(scene, quiet());
    const PolarImage I = sim.renderIntensity(sonar, Pose());
    const auto [row, col] = argmax(I);
    EXPECT_EQ(col, beam) << "beam " << beam << " bin " << bin;
    EXPECT_EQ(row, bin) << "beam " << beam << " bin " << bin;
    EXPECT_GT(I.at(row, col), 0.0f);
    // Nothing leaks into other beams before the leakage stage.
    for (int c = 0; c < I.cols(); ++c)
      if (c != beam) {
        EXPECT_EQ(I.at(row, c), 0.0f);
      }
    // The full chain (no noise) puts its peak there too.
    const auto [r2, c2] = argmax(sim.render(sonar, Pose(), 0));
    EXPECT_EQ(r2, bin);
    EXPECT_EQ(c2, beam);
  }
}

TEST(Simulator, SpecFloorTestThroughTheSimulator) {
  // SPEC §1: a sonar 1 m above a flat floor, tilted 30° down (positive pitch in ENU/FLU), sees the
  // floor at range 2 m on its centre beam. A narrow aperture makes "the centre beam's strongest
  // return" the centre ray's range.
  Scene scene;
  Floor f;
  f.z = 0;
  scene.setFloor(f);
  scene.commit();
  const Pose vehicle = Pose::FromRollPitchYaw(Vec3(0, 0, 1), {0, 0, 0});
  SonarDescription sonar = SonarDescription::Uniform("s", 65, 60 * kDeg, 80, 0.5, 4.5, 2 * kDeg, 8,
                                                     Pose::FromRollPitchYaw(Vec3::Zero(), {0, 30 * kDeg, 0}));
  const SonarSimulator sim(scene, quiet());
  const PolarImage I = sim.renderIntensity(sonar, vehicle * sonar.mounting);
  int best = 0;
  for (int r = 0; r < I.rows(); ++r)
    if (I.at(r, 32) > I.at(best, 32)) best = r;
  EXPECT_NEAR(best, sonar.rangeToBin(2.0), 1.0);
  EXPECT_GT(I.at(best, 32), 0.0f);

  // With a 20° aperture the floor spans h/sin(40°) … h/sin(20°) on the centre beam (and, Lambertian
  // with spreading, its energy peaks towards the steeper, nearer edge).
  sonar.elevation_aperture = 20 * kDeg;
  const PolarImage W = sim.renderIntensity(sonar, vehicle * sonar.mounting);
  int first = -1, last = -1;
  for (int r = 0; r < W.rows(); ++r)
    if (W.at(r, 32) > 0) {
      if (first < 0) first = r;
      last = r;
    }
  EXPECT_NEAR(first, sonar.rangeToBin(1.0 / std::sin(40 * kDeg)), 1.5);
  EXPECT_NEAR(last, sonar.rangeToBin(1.0 / std::sin(20 * kDeg)), 1.5);
  // No holes between the first and last bin (footprint spreading).
  for (int r = first; r <= last; ++r) EXPECT_GT(W.at(r, 32), 0.0f) << r;
  // A negative pitch looks up: no floor at all.
  sonar.mounting = Pose::FromRollPitchYaw(Vec3::Zero(), {0, -30 * kDeg, 0});
  EXPECT_EQ(sim.renderIntensity(sonar, vehicle * sonar.mounting).countNonZero(), 0u);
}

TEST(Simulator, LambertSpreadingAndAbsorptionValues) {
  // One ray per beam (at elevation 0) onto a wall at range R, yawed by β: e = ρ·cos β·(1/R)²·10^(−2αR/10).
  const SonarDescription sonar = SonarDescription::Uniform("s", 9, 40 * kDeg, 100, 0.0, 20.0, 10 * kDeg);
  SimulatorConfig c = quiet();
  c.rays_azimuth = 1;
  c.rays_elevation = 1;
  c.absorption_db_per_m = 0.25;
  for (const auto& [R, beta] : std::vector<std::pair<double, double>>{{4.1, 0.0}, {8.1, 0.0}, {8.1, 30 * kDeg}, {15.3, 50 * kDeg}}) {
    Scene scene;
    Primitive p;
    p.type = Primitive::Type::kBox;
    p.size = Vec3(0.1, 3, 3);
    p.rotation = quaternionFromRollPitchYaw({0, 0, beta});
    p.centre = Vec3(R, 0, 0) + p.rotation * Vec3(0.05, 0, 0);
    SceneObject o;
    o.name = "wall";
    o.reflectivity = 0.8;
    o.parts.push_back(p);
    scene.addObject(o);
    scene.commit();
    const PolarImage I = SonarSimulator(scene, c).renderIntensity(sonar, Pose());
    const int bin = static_cast<int>(std::floor(R / sonar.binSize()));
    const double expected = 0.8 * std::cos(beta) / (R * R) * std::pow(10.0, -2 * 0.25 * R / 10);
    EXPECT_NEAR(I.at(bin, 4), expected, 1e-4 * expected) << R << " " << beta;
  }
}

TEST(Simulator, CrossBeamLeakageGainAndQuantisation) {
  Scene scene;
  scene.commit();
  const SonarDescription sonar = SonarDescription::Uniform("s", 21, 40 * kDeg, 10, 1.0, 11.0, 10 * kDeg, 16);
  SimulatorConfig c = quiet();
  c.side_lobe_fraction = 0.05;
  c.side_lobe_beams = 3;
  c.side_lobe_decay = 0.5;
  c.gamma = 1.0;
  c.saturation = 1.0;
  c.gain_db = 3.0;
  PolarImage in(10, 21);
  in.at(4, 10) = 0.25f;
  const PolarImage out = SonarSimulator(scene, c).formImage(sonar, in, 0);
  const double g = std::pow(10.0, 0.3), full = 65535;
  const double kept = 1.0 - 2 * 0.05 * (1 + 0.5 + 0.25);
  EXPECT_NEAR(out.at(4, 10), std::round(full * g * 0.25 * kept), 0.5);
  for (int k = 1; k <= 3; ++k) {
    const double share = 0.05 * std::pow(0.5, k - 1);
    EXPECT_NEAR(out.at(4, 10 + k), std::round(full * g * 0.25 * share), 0.5) << k;
    EXPECT_NEAR(out.at(4, 10 - k), std::round(full * g * 0.25 * share), 0.5) << k;
  }
  EXPECT_EQ(out.at(4, 14), 0.0f);
  EXPECT_EQ(out.at(3, 10), 0.0f);
  // Time-varying gain: (r / r_ref)^g on each row's bin centre; values are integers clamped to the bit depth.
  c.side_lobe_fraction = 0.0;
  c.gain_db = 0.0;
  c.tvg_exponent = 2.0;
  PolarImage flat(10, 21, 0.001f);
  const PolarImage tvg = SonarSimulator(scene, c).formImage(sonar, flat, 0);
  for (int r = 0; r < 10; ++r) {
    const double bc = sonar.binCentre(r);
    EXPECT_NEAR(tvg.at(r, 0), std::min(full, std::round(full * 0.001f * bc * bc)), 0.5) << r;
    EXPECT_EQ(tvg.at(r, 0), std::round(tvg.at(r, 0)));
  }
  PolarImage hot(10, 21, 5.0f);
  const PolarImage saturated = SonarSimulator(scene, c).formImage(sonar, hot, 0);
  for (float v : saturated.data()) EXPECT_EQ(v, 65535.0f);
}

// Kolmogorov–Smirnov distance of samples against the Rayleigh CDF with the given mean.
double ksRayleigh(std::vector<float> v, double mean) {
  std::sort(v.begin(), v.end());
  const double sigma = mean / std::sqrt(0.5 * std::numbers::pi);
  double d = 0.0;
  const double n = static_cast<double>(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    const double F = 1.0 - std::exp(-0.5 * v[i] * v[i] / (sigma * sigma));
    d = std::max({d, std::abs(F - i / n), std::abs(F - (i + 1) / n)});
  }
  return d;
}

TEST(Simulator, SpeckleIsUnitMeanRayleigh) {
  Scene scene;
  scene.commit();
  const SonarDescription sonar = SonarDescription::Uniform("s", 256, 90 * kDeg, 256, 1.0, 11.0, 10 * kDeg, 16);
  SimulatorConfig c = quiet();
  c.speckle = true;
  c.gamma = 1.0;
  c.saturation = 1.0;
  const double level = 1000.0;
  const PolarImage out = SonarSimulator(scene, c).formImage(sonar, PolarImage(256, 256, static_cast<float>(level / 65535.0)), 9);
  double sum = 0, sum2 = 0;
  for (float v : out.data()) {
    sum += v;
    sum2 += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(out.data().size());
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, level, 0.01 * level);
  EXPECT_NEAR(var, (4.0 / std::numbers::pi - 1.0) * level * level, 0.03 * (4.0 / std::numbers::pi - 1.0) * level * level);
  EXPECT_LT(ksRayleigh(out.data(), level), 1.63 / std::sqrt(n));  // KS at α = 1 %
  // A wrong distribution fails the same test (the test has power): exponential with the same mean.
  std::vector<float> expo(out.data().size());
  Rng rng(3);
  for (float& v : expo) v = static_cast<float>(-level * std::log(1.0 - rng.uniform()));
  EXPECT_GT(ksRayleigh(expo, level), 1.63 / std::sqrt(n));
}

TEST(Simulator, NoiseFloorIsRayleighWithTheConfiguredMean) {
  Scene scene;
  scene.commit();
  const SonarDescription sonar = SonarDescription::Uniform("s", 256, 90 * kDeg, 256, 1.0, 11.0, 10 * kDeg, 16);
  SimulatorConfig c = quiet();
  c.noise_floor = 0.05;
  const PolarImage out = SonarSimulator(scene, c).formImage(sonar, PolarImage(256, 256), 2);
  const double expected = 0.05 * 65535;
  double sum = 0;
  for (float v : out.data()) sum += v;
  const double n = static_cast<double>(out.data().size());
  EXPECT_NEAR(sum / n, expected, 0.01 * expected);
  EXPECT_LT(ksRayleigh(out.data(), expected), 1.63 / std::sqrt(n));
  // 8-bit: the same fraction of the (smaller) full scale.
  SonarDescription s8 = sonar;
  s8.intensity_bits = 8;
  const PolarImage o8 = SonarSimulator(scene, c).formImage(s8, PolarImage(256, 256), 2);
  double s = 0;
  for (float v : o8.data()) s += v;
  EXPECT_NEAR(s / n, 0.05 * 255, 0.3);
}

Scene testScene() {
  Scene scene;
  Floor f;
  f.type = Floor::Type::kHeightField;
  f.x_min = -2;
  f.x_max = 20;
  f.y_min = -10;
  f.y_max = 10;
  f.resolution = 0.2;
  f.dunes = DuneField{};
  scene.setFloor(f);
  SceneObject o;
  o.name = "box";
  Primitive p;
  p.centre = Vec3(6, 0, 0.5);
  o.parts.push_back(p);
  scene.addObject(o);
  scene.commit();
  return scene;
}

TEST(Simulator, SeedReproducesBitForBit) {
  const Scene scene = testScene();
  const SonarDescription sonar = SonarDescription::Uniform("s", 128, 90 * kDeg, 200, 0.5, 12.0, 20 * kDeg, 8,
                                                           Pose::FromRollPitchYaw(Vec3::Zero(), {0, 20 * kDeg, 0}));
  const Pose pose = Pose::FromRollPitchYaw(Vec3(0, 0, 2), {0, 0, 0}) * sonar.mounting;
  SimulatorConfig c;
  c.seed = 7;
  const PolarImage a = SonarSimulator(scene, c).render(sonar, pose, 3);
  const PolarImage b = SonarSimulator(scene, c).render(sonar, pose, 3);
  EXPECT_EQ(a, b);
  EXPECT_GT(a.countNonZero(), 1000u);
  c.seed = 8;
  const PolarImage other_seed = SonarSimulator(scene, c).render(sonar, pose, 3);
  EXPECT_NE(a, other_seed);
  c.seed = 7;
  EXPECT_NE(a, SonarSimulator(scene, c).render(sonar, pose, 4));  // another frame, other noise
  // Same geometry underneath: the noise-free intensities agree.
  EXPECT_EQ(SonarSimulator(scene, c).renderIntensity(sonar, pose), SonarSimulator(scene, quiet()).renderIntensity(sonar, pose));
}

TEST(Simulator, ConfigValidation) {
  SimulatorConfig c;
  c.rays_azimuth = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = SimulatorConfig{};
  c.side_lobe_fraction = 0.3;
  c.side_lobe_beams = 4;
  c.side_lobe_decay = 1.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = SimulatorConfig{};
  c.saturation = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  EXPECT_NO_THROW(SimulatorConfig{}.validate());
}

TEST(Simulator, ExampleImageStillWorks) {
  const ExampleImage ex = makeExampleImage();
  EXPECT_EQ(ex.image.rows(), ex.sonar.range_bins);
  EXPECT_EQ(ex.image.cols(), ex.sonar.beams);
  EXPECT_GT(ex.image.countNonZero(), 100u);
}

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sonarmap_sim_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

constexpr const char* kScenario = R"(name: tiny
seed: 3
frames: 4
scene:
  floor: {type: plane, z_m: 0, extent_m: [-5, 30, -10, 10]}
  objects:
    - {name: post, type: cylinder, base_m: [10, 1, -0.5], height_m: 3, radius_m: 0.3}
sensors:
  - {id: fls, beams: 32, range_bins: 50, range_min_m: 0.5, range_max_m: 10, fov_deg: 60, elevation_aperture_deg: 12, intensity_bits: 8,
     mounting: {xyz_m: [0.2, 0, 0], rpy_deg: [0, 15, 0]}}
  - {id: up, beams: 16, range_bins: 40, range_min_m: 0.5, range_max_m: 10, fov_deg: 40, elevation_aperture_deg: 12, intensity_bits: 16,
     mounting: {xyz_m: [0.2, 0, 0], rpy_deg: [90, 0, 0]}}
trajectory: {type: waypoints, waypoints_m: [[0, 0, 1.5], [20, 0, 1.5]], speed_mps: 1.0, frame_rate_hz: 1}
navigation_drift: {fraction_of_distance: 0.005}
simulator: {rays_elevation: 24, saturation: 0.01}
sensor_simulator:
  up: {noise_floor: 0.0}
)";

TEST(Simulator, ScenarioToDatasetEndToEnd) {
  const fs::path dir = tempDir("dataset");
  { std::ofstream(dir / "tiny.yaml") << kScenario; }
  Scenario sc = loadScenario((dir / "tiny.yaml").string());
  EXPECT_EQ(sc.sensors.size(), 2u);
  EXPECT_EQ(sc.simulatorFor("up").noise_floor, 0.0);
  EXPECT_GT(sc.simulatorFor("fls").noise_floor, 0.0);
  const SimulationSummary s = simulateDataset(sc, (dir / "out").string());
  EXPECT_EQ(s.frames, 4);
  EXPECT_EQ(s.images, 8);
  EXPECT_NEAR(s.path_length, 20.0, 1e-12);
  EXPECT_GT(s.max_drift, 0.0);
  EXPECT_LE(s.max_drift, 0.005 * 20.0 + 1e-12);
  const io::Dataset d = io::readDataset((dir / "out").string());
  EXPECT_EQ(d.frames.size(), 8u);
  ASSERT_EQ(d.sensors.size(), 2u);
  EXPECT_EQ(d.sensor("fls").beams, 32);
  for (const auto& f : d.frames) {
    const io::GreyPng png = io::readGreyPng(d.imagePath(f));
    EXPECT_EQ(png.image.cols(), d.sensor(f.sensor).beams);
    EXPECT_EQ(png.image.rows(), d.sensor(f.sensor).range_bins);
    EXPECT_EQ(png.bit_depth, d.sensor(f.sensor).intensity_bits);
    EXPECT_NO_THROW(d.poses.at(f.time, 100.0));
  }
  EXPECT_TRUE(fs::exists(dir / "out" / "ground_truth" / "true_poses.csv"));
  std::ifstream objs(dir / "out" / "ground_truth" / "objects.csv");
  std::string header, line;
  std::getline(objs, header);
  std::getline(objs, line);
  EXPECT_EQ(header, "name,x,y,z");
  EXPECT_EQ(line, "post,10,1,0");  // the pylon axis at floor height
  // The written scene and scenario load again; the scenario reproduces the images bit for bit.
  EXPECT_NO_THROW(loadScene((dir / "out" / "ground_truth" / "scene.yaml").string()));
  Scenario again = loadScenario((dir / "out" / "ground_truth" / "scenario.yaml").string());
  simulateDataset(again, (dir / "again").string());
  for (const auto& f : d.frames)
    EXPECT_EQ(io::readGreyPng(d.imagePath(f)).image, io::readGreyPng((dir / "again" / f.image).string()).image) << f.image;
  // --seed changes the noise.
  SimulationOptions o;
  o.seed = 4;
  simulateDataset(again, (dir / "seed4").string(), o);
  EXPECT_NE(io::readGreyPng(d.imagePath(d.frames[0])).image, io::readGreyPng((dir / "seed4" / d.frames[0].image).string()).image);
  fs::remove_all(dir);
}

// parseScenarioYaml is loadScenario without the file: the same scenario, and errors name the context.
TEST(Simulator, ScenarioFromTextEqualsScenarioFromFile) {
  const fs::path dir = tempDir("text");
  { std::ofstream(dir / "tiny.yaml") << kScenario; }
  const Scenario file = loadScenario((dir / "tiny.yaml").string());
  const Scenario text = parseScenarioYaml(kScenario, "tiny text", dir.string());
  EXPECT_EQ(text.source_yaml, file.source_yaml);
  EXPECT_EQ(text.name, "tiny");
  EXPECT_EQ(text.seed, 3u);
  ASSERT_EQ(text.sensors.size(), file.sensors.size());
  for (size_t k = 0; k < text.sensors.size(); ++k) EXPECT_EQ(text.sensors[k].mounting.position(), file.sensors[k].mounting.position());
  EXPECT_EQ(text.simulatorFor("up").noise_floor, 0.0);
  EXPECT_EQ(text.scene.objects().size(), 1u);
  // The document is kept as YAML text with its scalars as written.
  EXPECT_NE(text.source_yaml.find("fraction_of_distance: 0.005"), std::string::npos) << text.source_yaml;
  try {
    parseScenarioYaml(std::string(kScenario) + "colour: red\n", "tiny text", dir.string());
    ADD_FAILURE() << "no error for an unknown key";
  } catch (const io::YamlError& e) {
    EXPECT_NE(std::string(e.what()).find("tiny text"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("colour"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(Simulator, BuiltinScenariosParse) {
  for (const auto& name : builtinScenarioNames()) {
    const Scenario s = loadScenario(name);
    EXPECT_EQ(s.name, name);
    EXPECT_FALSE(s.sensors.empty());
    EXPECT_GT(s.scene.triangleCount(), 0u);
  }
  const Scenario bridge = loadScenario("bridge");
  EXPECT_GE(bridge.scene.objects().size(), 6u);
  EXPECT_NEAR(bridge.drift.fraction_of_distance, 0.005, 1e-12);
  const Scenario lake = loadScenario("lakebed");
  EXPECT_EQ(lake.sensors.at(0).beams, 512);
  // Its bearing table is non-uniform: centre spacing narrower than the edges.
  const auto& b = lake.sensors.at(0).bearings;
  EXPECT_LT(b[256] - b[255], 0.8 * (b[1] - b[0]));
  EXPECT_THROW(loadScenario("no_such_scenario"), std::invalid_argument);
}

// The validation scenario differs from the other two in bit depth, geometry, noise and gain.
TEST(Simulator, HarbourIsTheValidationScenario) {
  const Scenario h = loadScenario("harbour"), lake = loadScenario("lakebed"), bridge = loadScenario("bridge");
  ASSERT_EQ(h.sensors.size(), 2u);
  for (const auto& s : h.sensors) {
    EXPECT_EQ(s.intensity_bits, 8);  // bridge: 16
    EXPECT_EQ(s.beams, 256);
    EXPECT_EQ(s.range_bins, 400);
  }
  int piles = 0;
  for (const auto& o : h.scene.objects()) piles += o.vertical_axis;
  EXPECT_EQ(piles, 6);
  EXPECT_EQ(h.scene.objects().size(), 8u);  // + the quay wall and the mooring block
  // The bed slopes: 5 m up over the 50 m towards the wall.
  EXPECT_NEAR(h.scene.floorHeight(40, 0) - h.scene.floorHeight(0, 0), 4.0, 0.3);
  EXPECT_GE(h.simulator.noise_floor, 2.0 * lake.simulator.noise_floor);
  EXPECT_GE(h.simulator.noise_floor, 2.0 * bridge.simulator.noise_floor);
  EXPECT_NE(h.simulator.tvg_exponent, lake.simulator.tvg_exponent);
  EXPECT_NE(h.simulator.tvg_exponent, bridge.simulator.tvg_exponent);
  EXPECT_NE(h.simulator.gain_db, lake.simulator.gain_db);
  // Its images are as noisy as the issue's independently simulated harbour (median ≈ 20, p90 ≈ 60
  // of 255): the middle frame of each sonar, every pixel.
  SimulatorConfig c = h.simulator;
  const SonarSimulator sim(h.scene, c);
  const auto truth = sampleTrajectory(h.trajectory, 0);
  std::vector<float> values;
  for (const auto& sonar : h.sensors) {
    const PolarImage img = sim.render(sonar, truth[truth.size() / 2].pose * sonar.mounting, 20);
    for (int r = 0; r < img.rows(); ++r)
      for (int col = 0; col < img.cols(); ++col) values.push_back(img.at(r, col));
  }
  std::sort(values.begin(), values.end());
  const double median = values[values.size() / 2], p90 = values[values.size() * 9 / 10];
  EXPECT_GT(median, 15.0);
  EXPECT_LT(median, 28.0);
  EXPECT_GT(p90, 45.0);
  EXPECT_LT(p90, 80.0);
}

TEST(Simulator, ScenarioErrorsNameTheLine) {
  const fs::path dir = tempDir("badscenario");
  std::string bad = kScenario;
  bad.replace(bad.find("speed_mps"), 9, "sped_mps");
  { std::ofstream(dir / "bad.yaml") << bad; }
  try {
    loadScenario((dir / "bad.yaml").string());
    FAIL() << "expected an error";
  } catch (const io::YamlError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("sped_mps"), std::string::npos) << msg;
    EXPECT_NE(msg.find("line 13"), std::string::npos) << msg;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sonarmap::sim
