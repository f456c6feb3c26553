#include "sonarmap/io/esdf_file.h"

#include <openvdb/openvdb.h>

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/colormap.h"
#include "sonarmap/io/csv.h"
#include "sonarmap/io/png_image.h"

namespace sonarmap::io {
namespace {

void initializeVdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

openvdb::Coord coord(const map::Index3& i, const std::string& path) {
  constexpr std::int64_t kLimit = std::numeric_limits<std::int32_t>::max() / 2;
  if ((i.array().abs() > kLimit).any()) throw std::runtime_error(path + ": voxel index out of OpenVDB's 32-bit coordinate range");
  return {static_cast<std::int32_t>(i.x()), static_cast<std::int32_t>(i.y()), static_cast<std::int32_t>(i.z())};
}

}  // namespace

void saveEsdf(const esdf::EsdfMap& esdf, const std::string& path) {
  initializeVdb();
  const auto& cfg = esdf.config();
  const float background = static_cast<float>(esdf.unallocatedDistance());
  auto grid = openvdb::FloatGrid::create(background);
  grid->setName("distance");
  auto t = openvdb::math::Transform::createLinearTransform(esdf.voxelSize());
  t->postTranslate(openvdb::Vec3d(0.5 * esdf.voxelSize()));
  grid->setTransform(t);
  auto acc = grid->getAccessor();
  esdf.layer().forEachVoxel([&](const map::Index3& v, const esdf::EsdfVoxel&) {
    acc.setValue(coord(v, path), static_cast<float>(esdf.distance(v)));
  });
  grid->insertMeta("sonarmap_format", openvdb::StringMetadata(kEsdfFormat));
  grid->insertMeta("sonarmap_format_version", openvdb::Int32Metadata(kEsdfFormatVersion));
  grid->insertMeta("voxel_size_m", openvdb::DoubleMetadata(esdf.voxelSize()));
  grid->insertMeta("max_distance_m", openvdb::DoubleMetadata(cfg.max_distance));
  grid->insertMeta("max_negative_distance_m", openvdb::DoubleMetadata(std::min(cfg.max_negative_distance, cfg.max_distance)));
  grid->insertMeta("unknown_is_occupied", openvdb::BoolMetadata(cfg.unknown_is_occupied));
  grid->insertMeta("track_radius_m", openvdb::DoubleMetadata(cfg.track_radius));
  grid->setGridClass(openvdb::GRID_UNKNOWN);
  writeFileAtomicallyByName(path, [&](const std::string& tmp) {
    try {
      openvdb::io::File file(tmp);
      file.write({grid});
      file.close();
    } catch (const openvdb::Exception& e) {
      throw std::runtime_error(path + ": cannot write OpenVDB file: " + e.what());
    }
  });
}

EsdfFileContents loadEsdf(const std::string& path) {
  initializeVdb();
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + ": no such ESDF file");
  openvdb::GridPtrVecPtr grids;
  try {
    openvdb::io::File file(path);
    file.open(false);
    grids = file.getGrids();
    file.close();
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot read OpenVDB file: " + e.what());
  }
  openvdb::FloatGrid::Ptr grid;
  for (const auto& g : *grids)
    if (g->getName() == "distance") grid = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
  if (!grid) throw std::runtime_error(path + ": not a sonarmap ESDF file (no float grid 'distance')");
  const auto format = grid->getMetadata<openvdb::StringMetadata>("sonarmap_format");
  if (!format || format->value() != kEsdfFormat) throw std::runtime_error(path + ": not a sonarmap ESDF file (format metadata)");
  EsdfFileContents out;
  auto num = [&](const char* key) {
    const auto m = grid->getMetadata<openvdb::DoubleMetadata>(key);
    if (!m) throw std::runtime_error(path + ": ESDF file lacks metadata '" + std::string(key) + "'");
    return m->value();
  };
  out.voxel_size = num("voxel_size_m");
  out.max_distance = num("max_distance_m");
  // Written since the negative side is capped; before, both sides reached max_distance.
  out.max_negative_distance = grid->getMetadata<openvdb::DoubleMetadata>("max_negative_distance_m") ? num("max_negative_distance_m") : out.max_distance;
  out.background = static_cast<double>(grid->background());
  if (const auto u = grid->getMetadata<openvdb::BoolMetadata>("unknown_is_occupied")) out.unknown_is_occupied = u->value();
  for (auto it = grid->cbeginValueOn(); it; ++it) {
    const openvdb::Coord c = it.getCoord();
    out.voxels.emplace_back(map::Index3(c.x(), c.y(), c.z()), *it);
  }
  std::sort(out.voxels.begin(), out.voxels.end(), [](const auto& a, const auto& b) {
    return std::tie(a.first.z(), a.first.y(), a.first.x()) < std::tie(b.first.z(), b.first.y(), b.first.x());
  });
  return out;
}

EsdfSliceImage esdfSliceImage(const esdf::EsdfMap& esdf, double z) {
  const auto& layer = esdf.layer();
  const AlignedBox box = layer.allocatedBox();
  if (box.empty() || z < box.min.z() || z >= box.max.z()) {
    std::ostringstream o;
    o << "--slice-z " << z << " m lies outside the ESDF";
    if (!box.empty()) o << " (z from " << box.min.z() << " to " << box.max.z() << " m)";
    throw std::runtime_error(o.str());
  }
  const map::Index3 lo = layer.pointToVoxel(box.min), hi = layer.pointToVoxel(box.max - Vec3::Constant(1e-9));
  const std::int64_t vz = layer.pointToVoxel(Vec3(0, 0, z)).z();
  const double clearance_scale = esdf.config().max_distance;
  const double obstacle_scale = std::min(esdf.config().max_negative_distance, esdf.config().max_distance);
  EsdfSliceImage image;
  image.cols = static_cast<int>(hi.x() - lo.x() + 1);
  image.rows = static_cast<int>(hi.y() - lo.y() + 1);
  image.rgb.resize(static_cast<size_t>(image.rows) * static_cast<size_t>(image.cols) * 3);
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c) {
      const double d = esdf.distance(map::Index3(lo.x() + c, hi.y() - r, vz));
      // divergingColour: positive → red, negative → blue, each full at ±1.
      const auto px = divergingColour(d < 0 ? -d / obstacle_scale : -d / clearance_scale, 1.0);
      std::copy(px.begin(), px.end(),
                image.rgb.begin() + 3 * (static_cast<size_t>(r) * static_cast<size_t>(image.cols) + static_cast<size_t>(c)));
    }
  return image;
}

std::pair<int, int> writeEsdfSlicePng(const esdf::EsdfMap& esdf, double z, const std::string& path) {
  EsdfSliceImage image;
  try {
    image = esdfSliceImage(esdf, z);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  writeRgbPng(path, image.rows, image.cols, image.rgb);
  return {image.cols, image.rows};
}

void writeTrackCsv(const std::vector<Vec3>& track, const std::string& path) {
  writeFileAtomically(path, [&](std::ostream& o) {
    o << "x,y,z\n" << std::setprecision(10);
    for (const Vec3& p : track) o << p.x() << ',' << p.y() << ',' << p.z() << '\n';
  });
}

std::vector<Vec3> readTrackCsv(const std::string& path) {
  const CsvTable t = readCsv(path);
  const int x = t.column("x"), y = t.column("y"), z = t.column("z");
  if (x < 0 || y < 0 || z < 0) throw std::runtime_error(path + ": a track file needs columns x, y, z");
  std::vector<Vec3> out;
  for (size_t i = 0; i < t.rows.size(); ++i) out.emplace_back(t.number(i, x), t.number(i, y), t.number(i, z));
  return out;
}

}  // namespace sonarmap::io
