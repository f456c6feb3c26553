#pragma once
// `sonarmap map` on a SPEC §8 dataset directory: the engine's runMapping (engine/mapping_run.h, the
// orchestration) over the dataset's frames and PNG images (io::DatasetSource), and the run's outputs
// (map file, exports, track, run.json). The parsers (nlohmann) stay in the .cpp: this header is
// structs and text only.
#include <string>

#include "sonarmap/engine/mapping_run.h"
#include "sonarmap/io/config.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/io/map_file.h"

namespace sonarmap::io {

inline constexpr const char* kSoftwareVersion = "0.1.0";

using engine::FrameCallback;
using engine::FrameRecord;
using engine::MappingResult;
using engine::MappingRunOptions;
using engine::ProgressCallback;

// engine::runMapping over io::DatasetSource(dataset): frames in frames.csv order, errors naming
// frames.csv's line, the time and the image. With mapper.max_block_distance_from_vehicle_m > 0 and no
// options.block_store, evicted blocks go to a temporary directory (removed afterwards), so the bound
// holds for the process's memory.
MappingResult runMapping(const Dataset& dataset, const MappingConfig& config, const ProgressCallback& progress = {},
                         const MappingRunOptions& options = {});

// run.json (JSON text): dataset, frame count, per-frame times by stage, totals and means, map counts,
// every parameter used (the config, and the σ each sensor's model resolved to), software version.
std::string mappingReportJson(const MappingResult& result, const Dataset& dataset, const MappingConfig& config);

struct MappingOutputOptions {
  // OUT/voxels.csv holds every observed voxel as text (~36 B each): 720 MB for the lakebed, 11.8 GB
  // for the 0.1 m bridge, so it is opt-in (`sonarmap map --voxels-csv`). When false it is not written,
  // and a voxels.csv left in OUT by an earlier run is removed so that the directory never mixes two runs.
  bool voxels_csv = false;
};

// Writes OUT/map.vdb, OUT/occupied.ply, OUT/track.csv (the vehicle track, for `sonarmap esdf` and
// `sonarmap plan`), OUT/voxels.csv (when options ask for it) and OUT/run.json
// (directory created if needed), each atomically. Returns the map's summary (summarizeMap), which
// run.json reports, so that a caller printing it need not pass over the map again.
MapSummary writeMappingOutputs(const MappingResult& result, const Dataset& dataset, const MappingConfig& config,
                               const std::string& out_dir, const MappingOutputOptions& options = {});

}  // namespace sonarmap::io
