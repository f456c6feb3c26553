// The parts of MapperFacade that need io (the config parser, track.csv), apart from mapper_facade.cpp
// so that the facade's ESDF and planning can be built and tested on the engine alone (the
// ThreadSanitizer build, tests/node_facade_test.cpp).
#include "mapper_facade.h"

#include "sonarmap/engine/mapping_config.h"
#include "sonarmap/io/config.h"
#include "sonarmap/io/esdf_file.h"

namespace sonarmap::ros1 {

void writeTrackFile(const std::vector<Vec3>& track, const std::string& path) { io::writeTrackCsv(track, path); }
std::vector<Vec3> readTrackFile(const std::string& path) { return io::readTrackCsv(path); }

MapperFacade::MapperFacade(const std::string& config_yaml, const std::string& context, std::vector<SonarDescription> sensors,
                           bool keep_esdf)
    : MapperFacade(io::parseMappingConfig(config_yaml, context), std::move(sensors), keep_esdf) {}

}  // namespace sonarmap::ros1
