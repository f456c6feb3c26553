#include "sonarmap/sim/scene_yaml.h"

#include <filesystem>
#include <numbers>
#include <set>

#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/detail/yaml_fields.h"
#include "sonarmap/sim/detail/scene_yaml_node.h"

namespace sonarmap::sim {
namespace {

namespace fs = std::filesystem;
using io::YamlError;
constexpr double kDeg = std::numbers::pi / 180.0;

Vec3 readVec3(const YAML::Node& node, const std::string& key, const std::string& ctx) {
  const auto v = io::readDoubles(node, key, ctx);
  if (v.size() != 3) throw YamlError(io::withLine(node[key], ctx + "." + key) + ": expected 3 numbers");
  return {v[0], v[1], v[2]};
}
Vec2 readVec2(const YAML::Node& node, const std::string& key, const std::string& ctx) {
  const auto v = io::readDoubles(node, key, ctx);
  if (v.size() != 2) throw YamlError(io::withLine(node[key], ctx + "." + key) + ": expected 2 numbers");
  return {v[0], v[1]};
}
Quat readRpy(const YAML::Node& node, const std::string& ctx) {
  if (!node["rpy_deg"].IsDefined()) return Quat::Identity();
  const Vec3 r = readVec3(node, "rpy_deg", ctx) * kDeg;
  return quaternionFromRollPitchYaw({r.x(), r.y(), r.z()});
}
double positive(const YAML::Node& node, const std::string& key, const std::string& ctx) {
  const double v = io::readDouble(node, key, ctx);
  if (!(v > 0)) throw YamlError(io::withLine(node[key], ctx + "." + key) + ": must be positive");
  return v;
}

Floor parseFloor(const YAML::Node& n, const std::string& ctx) {
  io::requireKeys(n, {"type", "z_m", "extent_m", "resolution_m", "reflectivity", "dunes", "ridges", "grid_m"}, ctx);
  Floor f;
  const std::string type = io::readString(n, "type", ctx, "plane");
  if (type == "plane") f.type = Floor::Type::kPlane;
  else if (type == "height_field") f.type = Floor::Type::kHeightField;
  else throw YamlError(io::withLine(n["type"], ctx + ".type") + ": unknown floor type '" + type + "' (plane, height_field)");
  f.z = io::readDouble(n, "z_m", ctx, 0.0);
  if (n["extent_m"].IsDefined()) {
    const auto e = io::readDoubles(n, "extent_m", ctx);
    if (e.size() != 4 || !(e[1] > e[0]) || !(e[3] > e[2]))
      throw YamlError(io::withLine(n["extent_m"], ctx + ".extent_m") + ": expected [x_min, x_max, y_min, y_max] with max > min");
    f.x_min = e[0];
    f.x_max = e[1];
    f.y_min = e[2];
    f.y_max = e[3];
  }
  if (n["resolution_m"].IsDefined()) f.resolution = positive(n, "resolution_m", ctx);
  f.reflectivity = io::readDouble(n, "reflectivity", ctx, f.reflectivity);
  const bool relief = n["dunes"].IsDefined() || n["ridges"].IsDefined() || n["grid_m"].IsDefined();
  if (relief && f.type == Floor::Type::kPlane)
    throw YamlError(io::withLine(n, ctx) + ": dunes, ridges and grid_m need type: height_field");
  if (n["dunes"].IsDefined()) {
    const YAML::Node d = n["dunes"];
    const std::string dctx = ctx + ".dunes";
    io::requireKeys(d, {"seed", "amplitude_m", "wavelength_min_m", "wavelength_max_m", "components", "direction_spread_deg"}, dctx);
    DuneField dunes;
    dunes.seed = static_cast<std::uint64_t>(io::readInt(d, "seed", dctx, 1));
    dunes.amplitude = io::readDouble(d, "amplitude_m", dctx, dunes.amplitude);
    dunes.wavelength_min = io::readDouble(d, "wavelength_min_m", dctx, dunes.wavelength_min);
    dunes.wavelength_max = io::readDouble(d, "wavelength_max_m", dctx, dunes.wavelength_max);
    dunes.components = io::readInt(d, "components", dctx, dunes.components);
    dunes.direction_spread = io::readDouble(d, "direction_spread_deg", dctx, dunes.direction_spread / kDeg) * kDeg;
    if (!(dunes.wavelength_min > 0) || dunes.wavelength_max < dunes.wavelength_min)
      throw YamlError(io::withLine(d, dctx) + ": need 0 < wavelength_min_m <= wavelength_max_m");
    if (dunes.components < 0) throw YamlError(io::withLine(d, dctx) + ".components: must not be negative");
    f.dunes = dunes;
  }
  if (n["ridges"].IsDefined()) {
    const YAML::Node rs = n["ridges"];
    if (!rs.IsSequence()) throw YamlError(io::withLine(rs, ctx + ".ridges") + ": expected a list");
    for (size_t i = 0; i < rs.size(); ++i) {
      const std::string rctx = ctx + ".ridges[" + std::to_string(i) + "]";
      io::requireKeys(rs[i], {"from_m", "to_m", "height_m", "width_m"}, rctx);
      Ridge r;
      r.from = readVec2(rs[i], "from_m", rctx);
      r.to = readVec2(rs[i], "to_m", rctx);
      r.height = io::readDouble(rs[i], "height_m", rctx);
      r.width = positive(rs[i], "width_m", rctx);
      f.ridges.push_back(r);
    }
  }
  if (n["grid_m"].IsDefined()) {
    const YAML::Node g = n["grid_m"];
    if (!g.IsSequence() || g.size() == 0) throw YamlError(io::withLine(g, ctx + ".grid_m") + ": expected a list of rows");
    f.grid_rows = static_cast<int>(g.size());
    for (size_t r = 0; r < g.size(); ++r) {
      if (!g[r].IsSequence()) throw YamlError(io::withLine(g[r], ctx + ".grid_m[" + std::to_string(r) + "]") + ": expected a list of numbers");
      YAML::Node holder;
      holder["row"] = g[r];
      const auto row = io::readDoubles(holder, "row", ctx + ".grid_m[" + std::to_string(r) + "]");
      if (r == 0) f.grid_cols = static_cast<int>(row.size());
      if (static_cast<int>(row.size()) != f.grid_cols || row.empty())
        throw YamlError(io::withLine(g[r], ctx + ".grid_m[" + std::to_string(r) + "]") + ": all rows need the same, non-zero length");
      f.grid.insert(f.grid.end(), row.begin(), row.end());
    }
  }
  return f;
}

Primitive parsePrimitive(const YAML::Node& n, const std::string& type, const std::string& ctx, const std::string& base_dir) {
  Primitive p;
  if (type == "box") {
    io::requireKeys(n, {"name", "type", "reflectivity", "reference_m", "centre_m", "size_m", "rpy_deg"}, ctx);
    p.type = Primitive::Type::kBox;
    p.centre = readVec3(n, "centre_m", ctx);
    p.size = readVec3(n, "size_m", ctx);
    if (!(p.size.minCoeff() > 0)) throw YamlError(io::withLine(n["size_m"], ctx + ".size_m") + ": sizes must be positive");
    p.rotation = readRpy(n, ctx);
  } else if (type == "cylinder" || type == "bar") {
    io::requireKeys(n, {"name", "type", "reflectivity", "reference_m", "from_m", "to_m", "base_m", "height_m", "radius_m"}, ctx);
    p.type = type == "bar" ? Primitive::Type::kBar : Primitive::Type::kCylinder;
    const bool ends = n["from_m"].IsDefined() || n["to_m"].IsDefined();
    const bool vertical = n["base_m"].IsDefined() || n["height_m"].IsDefined();
    if (ends == vertical) throw YamlError(io::withLine(n, ctx) + ": give either from_m and to_m, or base_m and height_m (vertical)");
    if (ends) {
      p.from = readVec3(n, "from_m", ctx);
      p.to = readVec3(n, "to_m", ctx);
    } else {
      p.from = readVec3(n, "base_m", ctx);
      p.to = p.from + Vec3(0, 0, positive(n, "height_m", ctx));
    }
    if (!((p.to - p.from).norm() > 0)) throw YamlError(io::withLine(n, ctx) + ": the axis has zero length");
    p.radius = positive(n, "radius_m", ctx);
  } else if (type == "sphere") {
    io::requireKeys(n, {"name", "type", "reflectivity", "reference_m", "centre_m", "radius_m"}, ctx);
    p.type = Primitive::Type::kSphere;
    p.centre = readVec3(n, "centre_m", ctx);
    p.radius = positive(n, "radius_m", ctx);
  } else if (type == "mesh") {
    io::requireKeys(n, {"name", "type", "reflectivity", "reference_m", "file", "position_m", "rpy_deg", "scale"}, ctx);
    p.type = Primitive::Type::kMesh;
    p.mesh_file = io::readString(n, "file", ctx);
    p.mesh_base_dir = base_dir;
    if (n["position_m"].IsDefined()) p.centre = readVec3(n, "position_m", ctx);
    p.rotation = readRpy(n, ctx);
    p.scale = n["scale"].IsDefined() ? positive(n, "scale", ctx) : 1.0;
    try {
      TriangleMesh raw = loadMeshFile(p.meshPath());
      for (Vec3& v : raw.vertices) v = p.centre + p.rotation * (p.scale * v);
      p.mesh = std::move(raw);
    } catch (const std::runtime_error& e) {
      throw YamlError(io::withLine(n["file"], ctx + ".file") + ": " + e.what());
    }
  } else {
    throw YamlError(io::withLine(n["type"], ctx + ".type") + ": unknown object type '" + type + "' (box, cylinder, bar, sphere, mesh, group)");
  }
  return p;
}

SceneObject parseObject(const YAML::Node& n, const std::string& ctx, const std::string& base_dir) {
  if (!n.IsMap()) throw YamlError(io::withLine(n, ctx) + ": expected a mapping");
  SceneObject o;
  o.name = io::readString(n, "name", ctx);
  const std::string octx = ctx + " ('" + o.name + "')";
  const std::string type = io::readString(n, "type", octx);
  if (type == "group") {
    io::requireKeys(n, {"name", "type", "reflectivity", "reference_m", "parts"}, octx);
    o.group = true;
    const YAML::Node parts = n["parts"];
    if (!parts.IsSequence() || parts.size() == 0) throw YamlError(io::withLine(parts.IsDefined() ? parts : n, octx + ".parts") + ": expected a non-empty list");
    for (size_t i = 0; i < parts.size(); ++i) {
      const std::string pctx = octx + ".parts[" + std::to_string(i) + "]";
      if (!parts[i].IsMap()) throw YamlError(io::withLine(parts[i], pctx) + ": expected a mapping");
      const std::string ptype = io::readString(parts[i], "type", pctx);
      if (ptype == "group") throw YamlError(io::withLine(parts[i], pctx) + ": groups cannot be nested");
      if (parts[i]["name"].IsDefined() || parts[i]["reflectivity"].IsDefined() || parts[i]["reference_m"].IsDefined())
        throw YamlError(io::withLine(parts[i], pctx) + ": parts take no name, reflectivity or reference_m (give them on the group)");
      o.parts.push_back(parsePrimitive(parts[i], ptype, pctx, base_dir));
    }
  } else {
    o.parts.push_back(parsePrimitive(n, type, octx, base_dir));
  }
  o.reflectivity = io::readDouble(n, "reflectivity", octx, 1.0);
  if (o.reflectivity < 0) throw YamlError(io::withLine(n["reflectivity"], octx + ".reflectivity") + ": must not be negative");
  if (n["reference_m"].IsDefined()) o.reference = readVec3(n, "reference_m", octx);
  return o;
}

YAML::Node flow(const Vec3& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (int i = 0; i < 3; ++i) n.push_back(v[i]);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}
YAML::Node flow(const std::vector<double>& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (double x : v) n.push_back(x);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}
YAML::Node rpyNode(const Quat& q) {
  const RollPitchYaw r = rollPitchYawFromQuaternion(q);
  return flow(Vec3(r.roll / kDeg, r.pitch / kDeg, r.yaw / kDeg));
}

YAML::Node primitiveToYaml(const Primitive& p, const std::string& mesh_dir_name) {
  YAML::Node n;
  switch (p.type) {
    case Primitive::Type::kBox:
      n["type"] = "box";
      n["centre_m"] = flow(p.centre);
      n["size_m"] = flow(p.size);
      n["rpy_deg"] = rpyNode(p.rotation);
      break;
    case Primitive::Type::kCylinder:
    case Primitive::Type::kBar:
      n["type"] = p.type == Primitive::Type::kBar ? "bar" : "cylinder";
      n["from_m"] = flow(p.from);
      n["to_m"] = flow(p.to);
      n["radius_m"] = p.radius;
      break;
    case Primitive::Type::kSphere:
      n["type"] = "sphere";
      n["centre_m"] = flow(p.centre);
      n["radius_m"] = p.radius;
      break;
    case Primitive::Type::kMesh:
      n["type"] = "mesh";
      n["file"] = mesh_dir_name.empty() ? p.meshPath() : mesh_dir_name + "/" + fs::path(p.mesh_file).filename().string();
      n["position_m"] = flow(p.centre);
      n["rpy_deg"] = rpyNode(p.rotation);
      n["scale"] = p.scale;
      break;
  }
  return n;
}

}  // namespace

Scene parseScene(const YAML::Node& node, const std::string& context, const std::string& base_dir) {
  io::requireKeys(node, {"world_frame", "floor", "objects"}, context);
  Scene scene;
  const std::string frame = io::readString(node, "world_frame", context, "ENU");
  if (frame == "ENU") scene.world_frame = WorldFrame::kENU;
  else if (frame == "NED") scene.world_frame = WorldFrame::kNED;
  else throw YamlError(io::withLine(node["world_frame"], context + ".world_frame") + ": expected ENU or NED, got '" + frame + "'");
  if (node["floor"].IsDefined()) {
    try {
      scene.setFloor(parseFloor(node["floor"], context + ".floor"));
    } catch (const std::invalid_argument& e) {
      throw YamlError(io::withLine(node["floor"], context + ".floor") + ": " + e.what());
    }
  }
  if (node["objects"].IsDefined()) {
    const YAML::Node objs = node["objects"];
    if (!objs.IsSequence()) throw YamlError(io::withLine(objs, context + ".objects") + ": expected a list");
    std::set<std::string> names;
    for (size_t i = 0; i < objs.size(); ++i) {
      const std::string octx = context + ".objects[" + std::to_string(i) + "]";
      SceneObject o = parseObject(objs[i], octx, base_dir);
      if (!names.insert(o.name).second) throw YamlError(io::withLine(objs[i], octx) + ": duplicate object name '" + o.name + "'");
      try {
        scene.addObject(std::move(o));
      } catch (const std::exception& e) {
        throw YamlError(io::withLine(objs[i], octx) + ": " + e.what());
      }
    }
  }
  return scene;
}

Scene parseSceneYaml(const std::string& yaml_text, const std::string& context, const std::string& base_dir) {
  return parseScene(io::loadYamlText(yaml_text, context), context, base_dir);
}

Scene loadScene(const std::string& path) {
  Scene s = parseScene(io::loadYamlFile(path), path, fs::path(path).parent_path().string());
  s.commit();
  return s;
}

YAML::Node sceneToYaml(const Scene& scene, const std::string& mesh_dir_name) {
  YAML::Node n;
  n["world_frame"] = scene.world_frame == WorldFrame::kENU ? "ENU" : "NED";
  if (scene.floor()) {
    const Floor& f = *scene.floor();
    YAML::Node fl;
    fl["type"] = f.type == Floor::Type::kPlane ? "plane" : "height_field";
    fl["z_m"] = f.z;
    fl["extent_m"] = flow(std::vector<double>{f.x_min, f.x_max, f.y_min, f.y_max});
    fl["resolution_m"] = f.resolution;
    fl["reflectivity"] = f.reflectivity;
    if (f.dunes) {
      YAML::Node d;
      d["seed"] = static_cast<long long>(f.dunes->seed);
      d["amplitude_m"] = f.dunes->amplitude;
      d["wavelength_min_m"] = f.dunes->wavelength_min;
      d["wavelength_max_m"] = f.dunes->wavelength_max;
      d["components"] = f.dunes->components;
      d["direction_spread_deg"] = f.dunes->direction_spread / kDeg;
      fl["dunes"] = d;
    }
    for (const Ridge& r : f.ridges) {
      YAML::Node rn;
      rn["from_m"] = flow(std::vector<double>{r.from.x(), r.from.y()});
      rn["to_m"] = flow(std::vector<double>{r.to.x(), r.to.y()});
      rn["height_m"] = r.height;
      rn["width_m"] = r.width;
      fl["ridges"].push_back(rn);
    }
    if (f.grid_rows > 0) {
      for (int r = 0; r < f.grid_rows; ++r) {
        std::vector<double> row(f.grid.begin() + static_cast<std::ptrdiff_t>(r) * f.grid_cols,
                                f.grid.begin() + static_cast<std::ptrdiff_t>(r + 1) * f.grid_cols);
        fl["grid_m"].push_back(flow(row));
      }
    }
    n["floor"] = fl;
  }
  YAML::Node objs(YAML::NodeType::Sequence);
  for (const SceneObject& o : scene.items()) {
    YAML::Node on;
    if (o.group) {
      on["name"] = o.name;
      on["type"] = "group";
      for (const Primitive& p : o.parts) on["parts"].push_back(primitiveToYaml(p, mesh_dir_name));
    } else {
      on = primitiveToYaml(o.parts.front(), mesh_dir_name);
      YAML::Node named;
      named["name"] = o.name;
      for (const auto& kv : on) named[kv.first] = kv.second;
      on = named;
    }
    on["reflectivity"] = o.reflectivity;
    if (o.reference) on["reference_m"] = flow(*o.reference);
    objs.push_back(on);
  }
  n["objects"] = objs;
  return n;
}

std::string sceneToYamlText(const Scene& scene, const std::string& mesh_dir_name) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);  // doubles at full precision: a written scene reads back to the same numbers
  e << sceneToYaml(scene, mesh_dir_name);
  return std::string(e.c_str()) + "\n";
}

void writeScene(const Scene& scene, const std::string& path) {
  const fs::path dir = fs::path(path).parent_path();
  bool meshes = false;
  for (const SceneObject& o : scene.items())
    for (const Primitive& p : o.parts)
      if (p.type == Primitive::Type::kMesh) {
        if (!meshes) fs::create_directories(dir / "meshes");
        meshes = true;
        const fs::path src = p.meshPath(), dst = dir / "meshes" / fs::path(p.mesh_file).filename();
        if (fs::exists(src) && fs::absolute(src) != fs::absolute(dst)) fs::copy_file(src, dst, fs::copy_options::overwrite_existing);
      }
  const std::string text = sceneToYamlText(scene, "meshes");
  io::writeFileAtomically(path, [&](std::ostream& o) { o << "# sonarmap simulator scene (docs/simulator.md, \"Scene format\")\n" << text; });
}

}  // namespace sonarmap::sim
