// The one YAML config: defaults print and reload to themselves, overrides, strict keys.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "sonarmap/io/config.h"
#include "sonarmap/io/yaml_error.h"

namespace sonarmap {
namespace {

namespace fs = std::filesystem;

std::string writeTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("sonarmap_config_test_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p.string();
}

std::string errorOf(const std::string& text) {
  const std::string path = writeTemp("bad.yaml", text);
  try {
    io::loadMappingConfig(path);
  } catch (const std::exception& e) {
    fs::remove(path);
    return e.what();
  }
  fs::remove(path);
  return "";
}

TEST(Config, PrintedDefaultsReloadToTheDefaults) {
  const io::MappingConfig defaults;
  const std::string text = io::mappingConfigToYaml(defaults);
  const std::string path = writeTemp("defaults.yaml", text);
  const io::MappingConfig back = io::loadMappingConfig(path);
  fs::remove(path);
  EXPECT_EQ(io::mappingConfigToJson(back), io::mappingConfigToJson(defaults));
  EXPECT_EQ(io::mappingConfigToYaml(back), text);
  // Spot checks against the library's own defaults (the text must stay true to them).
  EXPECT_EQ(back.integrator.model.lambda, model::SensorModelConfig{}.lambda);
  EXPECT_EQ(back.integrator.free_space, integrate::TensorIntegratorConfig{}.free_space);
  EXPECT_EQ(back.map.voxel_size, map::OccupancyMapConfig{}.voxel_size);
  EXPECT_EQ(back.map.clamp_high, map::OccupancyMapConfig{}.clamp_high);
  EXPECT_EQ(back.integrator.preprocess.percentile, PreprocessConfig{}.percentile);
  EXPECT_EQ(back.esdf.max_distance, esdf::EsdfConfig{}.max_distance);
  EXPECT_EQ(back.esdf.max_negative_distance, esdf::EsdfConfig{}.max_negative_distance);
  EXPECT_EQ(back.esdf.unknown_is_occupied, esdf::EsdfConfig{}.unknown_is_occupied);
  EXPECT_EQ(back.esdf.track_radius, esdf::EsdfConfig{}.track_radius);
  EXPECT_EQ(back.esdf.local_radius, esdf::EsdfConfig{}.local_radius);
  // Every field line has a comment.
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line))
    if (!line.empty() && line[0] != '#') {
      EXPECT_NE(line.find(" # "), std::string::npos) << line;
    }
}

TEST(Config, EmptyFileIsTheDefaults) {
  const std::string path = writeTemp("empty.yaml", "");
  EXPECT_EQ(io::mappingConfigToJson(io::loadMappingConfig(path)), io::mappingConfigToJson(io::MappingConfig{}));
  fs::remove(path);
}

TEST(Config, ValuesUnitsAndOverrides) {
  const std::string path = writeTemp("custom.yaml", R"(
preprocess: {detector: floor, floor_threshold: 12, downsample: 2, pooling: max}
model:
  mode: carving
  lambda: 0.3
  sigma_azimuth_deg: 1.5
  sigma_range_m: 0.05
map: {voxel_size_m: 0.05, block_size: 8}
integrator: {free_space: whole_fov, free_space_log_odds: 0.1}
navigation: {clock_offset_s: -0.25, max_pose_gap_s: 0.2}
fusion: {mode: per_sensor_layers}
esdf: {max_distance_m: 3.5, max_negative_distance_m: 1.25, unknown_is_occupied: false, track_radius_m: 0.75, local_radius_m: 20}
sensors:
  vertical:
    model: {sigma_elevation_deg: 2}
)");
  const io::MappingConfig c = io::loadMappingConfig(path);
  fs::remove(path);
  EXPECT_EQ(c.integrator.preprocess.detection.detector, DetectorKind::kFloor);
  EXPECT_EQ(c.integrator.preprocess.detection.floor_threshold, 12.0);
  EXPECT_EQ(c.integrator.preprocess.downsample, 2);
  EXPECT_EQ(c.integrator.preprocess.pooling, PoolingMode::kMax);
  EXPECT_EQ(c.integrator.model.mode, model::CarvingMode::kCarving);
  EXPECT_NEAR(c.integrator.model.sigma_azimuth, 1.5 * M_PI / 180.0, 1e-15);
  EXPECT_EQ(c.integrator.model.sigma_range, 0.05);
  EXPECT_EQ(c.map.threshold_lambda, 0.3);  // follows model.lambda when not given
  EXPECT_EQ(c.map.block_size, 8);
  EXPECT_EQ(c.integrator.free_space, integrate::FreeSpaceMode::kWholeFieldOfView);
  EXPECT_EQ(c.navigation.clock_offset_s, -0.25);
  EXPECT_EQ(c.fusion, integrate::FusionMode::kPerSensorLayers);
  EXPECT_EQ(c.esdf.max_distance, 3.5);
  EXPECT_EQ(c.esdf.max_negative_distance, 1.25);
  EXPECT_FALSE(c.esdf.unknown_is_occupied);
  EXPECT_EQ(c.esdf.track_radius, 0.75);
  EXPECT_EQ(c.esdf.local_radius, 20.0);
  const auto& v = c.integratorFor("vertical");
  EXPECT_NEAR(v.model.sigma_elevation, 2.0 * M_PI / 180.0, 1e-15);
  EXPECT_EQ(v.model.mode, model::CarvingMode::kCarving);  // inherits the global sections
  EXPECT_EQ(v.preprocess.downsample, 2);
  EXPECT_EQ(c.integratorFor("horizontal").model.sigma_elevation, 0.0);
  // Round trip of a non-default config through its own YAML.
  const std::string again = writeTemp("again.yaml", io::mappingConfigToYaml(c));
  const io::MappingConfig c2 = io::loadMappingConfig(again);
  fs::remove(again);
  EXPECT_EQ(io::mappingConfigToYaml(c2), io::mappingConfigToYaml(c));
}

TEST(Config, ErrorsNameFileLineAndField) {
  std::string e = errorOf("model:\n  lambda: 0.5\n  sigma_azimuth: 1\n");
  EXPECT_NE(e.find("bad.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("sigma_azimuth"), std::string::npos) << e;
  EXPECT_NE(e.find("line 3"), std::string::npos) << e;
  e = errorOf("mapp: {}\n");
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("line 1"), std::string::npos) << e;
  e = errorOf("model: {lambda: 2}\n");
  EXPECT_NE(e.find("model.lambda"), std::string::npos) << e;
  e = errorOf("model: {mode: sculpting}\n");
  EXPECT_NE(e.find("mode"), std::string::npos) << e;
  e = errorOf("map: {block_size: 3}\n");
  EXPECT_NE(e.find("block_size"), std::string::npos) << e;
  e = errorOf("navigation: {max_pose_gap_s: 0}\n");
  EXPECT_NE(e.find("max_pose_gap_s"), std::string::npos) << e;
  e = errorOf("sensors: {vertical: {modle: {}}}\n");
  EXPECT_NE(e.find("sensors.vertical"), std::string::npos) << e;
  e = errorOf("fusion: {mode: average}\n");
  EXPECT_NE(e.find("fusion"), std::string::npos) << e;
  e = errorOf("model: [1, 2\n");
  EXPECT_NE(e.find("bad.yaml"), std::string::npos) << e;
  e = errorOf("preprocess: {detector: cfar}\n");
  EXPECT_NE(e.find("preprocess.detector"), std::string::npos) << e;
  e = errorOf("model: {silent_beams: always}\n");
  EXPECT_NE(e.find("silent_beams"), std::string::npos) << e;
  e = errorOf("integrator: {max_free_log_odds_per_frame: -1}\n");
  EXPECT_NE(e.find("max_free_log_odds_per_frame"), std::string::npos) << e;
  e = errorOf("esdf: {max_distance_m: 0}\n");
  EXPECT_NE(e.find("esdf.max_distance_m"), std::string::npos) << e;
  e = errorOf("esdf: {max_negative_distance_m: -1}\n");
  EXPECT_NE(e.find("esdf.max_negative_distance_m"), std::string::npos) << e;
  e = errorOf("esdf:\n  max_distance: 3\n");
  EXPECT_NE(e.find("max_distance"), std::string::npos) << e;
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
}

// YAML is Unicode and the printer writes strings as JSON, so bytes that are not UTF-8 are refused on
// reading, naming the file and line (config_fuzz found the printer throwing on an accepted config).
TEST(Config, TextThatIsNotUtf8IsAnErrorNamingTheLine) {
  std::string e = errorOf("model:\n  learned_model_file: \"m\xff.json\"\n");
  EXPECT_NE(e.find("bad.yaml: line 2"), std::string::npos) << e;
  EXPECT_NE(e.find("0xff"), std::string::npos) << e;
  e = errorOf("sensors:\n  \xc0\xaf: {}\n");  // an overlong '/'
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
  try {  // text, not a file (config_fuzz's entry point)
    io::parseMappingConfig("map: {voxel_size_m: 0.2}\nmodel:\n  learned_model_file: \"m\xff.json\"\n", "node params");
    ADD_FAILURE() << "no error for text that is not UTF-8";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("node params: line 3"), std::string::npos) << error.what();
  }
  e = errorOf("model: {learned_model_file: \"a\\ud800b\"}\n");  // a lone surrogate, as an escape (yaml-cpp's check)
  EXPECT_NE(e.find("bad.yaml: line 1"), std::string::npos) << e;
  // Well-formed UTF-8, up to four bytes, is a path like any other and prints back unchanged.
  const io::MappingConfig c = io::parseMappingConfig("model: {learned_model_file: \"m\u00e9\u4e2d\U0001F41F.json\"}\n", "<utf8>");
  EXPECT_EQ(c.chain.learned_model_file, "m\xc3\xa9\xe4\xb8\xad\xf0\x9f\x90\x9f.json");
  const std::string yaml = io::mappingConfigToYaml(c, false);
  EXPECT_EQ(io::parseMappingConfig(yaml, "<printed>").chain.learned_model_file, c.chain.learned_model_file);
}

// parseMappingConfig takes text (config.h exposes no parser types): empty text is the defaults, the
// same text as a file gives the same config, and a syntax error names the context and its line.
TEST(Config, TextParsesLikeTheFile) {
  EXPECT_EQ(io::mappingConfigToJson(io::parseMappingConfig("", "<empty>")), io::mappingConfigToJson(io::MappingConfig{}));
  const std::string text = "map: {voxel_size_m: 0.25}\nmapper:\n  queue_capacity: 3\n";
  const std::string path = writeTemp("text.yaml", text);
  EXPECT_EQ(io::mappingConfigToJson(io::parseMappingConfig(text, "<text>")), io::mappingConfigToJson(io::loadMappingConfig(path)));
  fs::remove(path);
  EXPECT_EQ(io::parseMappingConfig(text, "<text>").mapper.queue_capacity, 3u);
  try {
    io::parseMappingConfig("map:\n  voxel_size_m: [0.1,\n", "node params");
    FAIL() << "no error for a YAML syntax error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("node params: line "), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sonarmap
