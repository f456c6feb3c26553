#include "node_config.h"

#include <xmlrpcpp/XmlRpcValue.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <stdexcept>

#include "sonarmap/io/sonar_yaml.h"

namespace sonarmap::ros1 {
namespace {

// XmlRpc (the parameter server's types) → YAML, so that the config parser (and its error messages)
// is the one `sonarmap map -c` uses.
YAML::Node toYaml(XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return YAML::Node(static_cast<bool>(v));
    case XmlRpc::XmlRpcValue::TypeInt: return YAML::Node(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble: return YAML::Node(static_cast<double>(v));
    case XmlRpc::XmlRpcValue::TypeString: return YAML::Node(static_cast<std::string>(v));
    case XmlRpc::XmlRpcValue::TypeArray: {
      YAML::Node n(YAML::NodeType::Sequence);
      for (int i = 0; i < v.size(); ++i) n.push_back(toYaml(v[i]));
      return n;
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      YAML::Node n(YAML::NodeType::Map);
      for (auto& [key, value] : v) n[key] = toYaml(value);
      return n;
    }
    default: throw std::invalid_argument("unsupported parameter type");
  }
}

// Deep merge: `over` wins.
void merge(YAML::Node base, const YAML::Node& over) {
  for (const auto& kv : over) {
    const std::string key = kv.first.as<std::string>();
    if (kv.second.IsMap() && base[key] && base[key].IsMap()) merge(base[key], kv.second);
    else base[key] = kv.second;
  }
}

template <class T>
T param(const ros::NodeHandle& nh, const std::string& name, const T& fallback) {
  T v = fallback;
  nh.param(name, v, fallback);
  return v;
}

}  // namespace

NodeConfig loadNodeConfig(const ros::NodeHandle& nh) {
  NodeConfig c;
  // Mapping parameters: the file, then the private parameters with the same section names.
  YAML::Node mapping(YAML::NodeType::Map);
  const std::string file = param<std::string>(nh, "config_file", "");
  if (!file.empty()) {
    try {
      mapping = YAML::LoadFile(file);
    } catch (const std::exception& e) {
      throw std::invalid_argument("~config_file " + file + ": " + e.what());
    }
    if (mapping.IsNull()) mapping = YAML::Node(YAML::NodeType::Map);
  }
  for (const char* section : {"preprocess", "model", "integrator", "map", "navigation", "fusion", "mapper", "esdf", "sensors"}) {
    XmlRpc::XmlRpcValue v;
    if (nh.getParam(section, v)) {
      YAML::Node over(YAML::NodeType::Map);
      over[section] = toYaml(v);
      merge(mapping, over);
    }
  }
  YAML::Emitter emitter;
  emitter << mapping;
  c.mapping_yaml = emitter.c_str();
  c.mapping_context = file.empty() ? "~ (parameters)" : file + " + ~ (parameters)";

  XmlRpc::XmlRpcValue sonars;
  if (!nh.getParam("sonars", sonars) || sonars.getType() != XmlRpc::XmlRpcValue::TypeArray || sonars.size() == 0)
    throw std::invalid_argument("~sonars: a non-empty list of {sonar_file, topic, type} is required");
  for (int i = 0; i < sonars.size(); ++i) {
    const std::string at = "~sonars[" + std::to_string(i) + "]";
    YAML::Node s = toYaml(sonars[i]);
    if (!s.IsMap() || !s["sonar_file"] || !s["topic"]) throw std::invalid_argument(at + ": needs sonar_file and topic");
    for (const auto& kv : s) {
      const std::string key = kv.first.as<std::string>();
      if (key != "sonar_file" && key != "topic" && key != "type" && key != "frame_id" && key != "id")
        throw std::invalid_argument(at + ": unknown key '" + key + "' (sonar_file, topic, type, frame_id, id)");
    }
    SonarInput in;
    in.sonar = io::loadSonarFile(s["sonar_file"].as<std::string>());
    if (s["id"]) in.sonar.id = s["id"].as<std::string>();
    in.topic = s["topic"].as<std::string>();
    const std::string type = s["type"] ? s["type"].as<std::string>() : "image";
    if (type == "image") in.type = ImageType::kImage;
    else if (type == "projected") in.type = ImageType::kProjected;
    else throw std::invalid_argument(at + ".type: '" + type + "' (image | projected)");
    in.frame_id = s["frame_id"] ? s["frame_id"].as<std::string>() : in.sonar.id;
    c.sonars.push_back(std::move(in));
  }
  c.world_frame = param<std::string>(nh, "world_frame", c.world_frame);
  c.vehicle_frame = param<std::string>(nh, "vehicle_frame", c.vehicle_frame);
  const std::string source = param<std::string>(nh, "pose_source", "tf");
  if (source == "tf") c.pose_source = PoseSource::kTf;
  else if (source == "pose_stamped") c.pose_source = PoseSource::kPoseStamped;
  else if (source == "odometry") c.pose_source = PoseSource::kOdometry;
  else throw std::invalid_argument("~pose_source: '" + source + "' (tf | pose_stamped | odometry)");
  c.pose_topic = param<std::string>(nh, "pose_topic", c.pose_topic);
  c.mounting_from_tf = param<bool>(nh, "mounting_from_tf", c.mounting_from_tf);
  c.mounting_wait_s = param<double>(nh, "mounting_wait_s", c.mounting_wait_s);
  c.publish_period_s = param<double>(nh, "publish_period_s", c.publish_period_s);
  c.full_cloud_period_s = param<double>(nh, "full_cloud_period_s", c.full_cloud_period_s);
  c.diagnostics_period_s = param<double>(nh, "diagnostics_period_s", c.diagnostics_period_s);
  c.map_path = param<std::string>(nh, "map_path", c.map_path);
  c.subscriber_queue = param<int>(nh, "subscriber_queue", c.subscriber_queue);
  if (!(c.publish_period_s > 0)) throw std::invalid_argument("~publish_period_s: must be > 0");
  if (!(c.diagnostics_period_s > 0)) throw std::invalid_argument("~diagnostics_period_s: must be > 0");
  if (c.full_cloud_period_s < 0) throw std::invalid_argument("~full_cloud_period_s: must be ≥ 0");
  if (c.subscriber_queue < 1) throw std::invalid_argument("~subscriber_queue: must be ≥ 1");
  c.esdf_enabled = param<bool>(nh, "esdf_enabled", c.esdf_enabled);
  c.esdf_slice_z_m = param<double>(nh, "esdf_slice_z_m", c.esdf_slice_z_m);
  c.esdf_slice_period_s = param<double>(nh, "esdf_slice_period_s", c.esdf_slice_period_s);
  c.plan_radius_m = param<double>(nh, "plan/radius_m", c.plan_radius_m);
  c.plan_margin_m = param<double>(nh, "plan/margin_m", c.plan_margin_m);
  if (!(c.esdf_slice_period_s > 0)) throw std::invalid_argument("~esdf_slice_period_s: must be > 0");
  if (!std::isfinite(c.esdf_slice_z_m)) throw std::invalid_argument("~esdf_slice_z_m: must be finite");
  if (!(c.plan_radius_m > 0) || !std::isfinite(c.plan_radius_m)) throw std::invalid_argument("~plan/radius_m: must be > 0");
  if (!(c.plan_margin_m >= 0) || !std::isfinite(c.plan_margin_m)) throw std::invalid_argument("~plan/margin_m: must be ≥ 0");
  return c;
}

}  // namespace sonarmap::ros1
