#include "apps/ros/ros_params.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "common/errors.h"

namespace trolleybot::apps::ros {

namespace {

std::string where(const ::ros::NodeHandle& pnh, const std::string& name) { return pnh.getNamespace() + "/" + name; }

std::string valueText(XmlRpc::XmlRpcValue& v, const std::string& name) {
  std::ostringstream os;
  os.precision(17);
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return static_cast<bool>(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt: return std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble: os << static_cast<double>(v); return os.str();
    case XmlRpc::XmlRpcValue::TypeString: return static_cast<std::string>(v);
    case XmlRpc::XmlRpcValue::TypeArray: {
      os << '[';
      for (int i = 0; i < v.size(); ++i) os << (i ? ", " : "") << valueText(v[i], name);
      os << ']';
      return os.str();
    }
    default: throw InputError(name, "expects a number, a boolean, a string or a list");
  }
}

}  // namespace

std::vector<std::string> parameterOverrides(const ::ros::NodeHandle& pnh) {
  std::vector<std::string> names;
  pnh.getParamNames(names);
  std::sort(names.begin(), names.end());
  const std::string ns = pnh.getNamespace() + "/";
  std::vector<std::string> out;
  for (const std::string& full : names) {
    if (full.rfind(ns, 0) != 0) continue;
    std::string key = full.substr(ns.size());
    const std::string section = key.substr(0, key.find('/'));
    if (section != "robot" && section != "world_model" && section != "skills" && section != "sim") continue;
    XmlRpc::XmlRpcValue v;
    if (!pnh.getParam(key, v) || v.getType() == XmlRpc::XmlRpcValue::TypeStruct) continue;
    std::replace(key.begin(), key.end(), '/', '.');
    out.push_back(key + "=" + valueText(v, full));
  }
  return out;
}

std::string stringParam(const ::ros::NodeHandle& pnh, const std::string& name, const std::string& fallback) {
  if (!pnh.hasParam(name)) return fallback;
  std::string s;
  if (!pnh.getParam(name, s)) throw InputError(where(pnh, name), "expects a string");
  return s;
}

double doubleParam(const ::ros::NodeHandle& pnh, const std::string& name, double fallback) {
  if (!pnh.hasParam(name)) return fallback;
  double d;
  if (pnh.getParam(name, d)) return d;
  int i;
  if (pnh.getParam(name, i)) return i;
  throw InputError(where(pnh, name), "expects a number");
}

bool boolParam(const ::ros::NodeHandle& pnh, const std::string& name, bool fallback) {
  if (!pnh.hasParam(name)) return fallback;
  bool b;
  if (!pnh.getParam(name, b)) throw InputError(where(pnh, name), "expects true or false");
  return b;
}

std::vector<double> listParam(const ::ros::NodeHandle& pnh, const std::string& name,
                              const std::vector<double>& fallback, size_t size) {
  if (!pnh.hasParam(name)) return fallback;
  XmlRpc::XmlRpcValue v;
  pnh.getParam(name, v);
  std::vector<double> out;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
    // From a command line (_dock:="[1, 2, 0]") or a launch file's value: "[a, b, c]" or "a,b,c".
    std::string text = static_cast<std::string>(v);
    for (char& c : text)
      if (c == '[' || c == ']' || c == ',') c = ' ';
    std::istringstream in(text);
    std::string tok;
    while (in >> tok) {
      char* end = nullptr;
      const double d = std::strtod(tok.c_str(), &end);
      if (*end != '\0' || !std::isfinite(d))
        throw InputError(where(pnh, name), "expects a list of numbers, got '" + static_cast<std::string>(v) + "'");
      out.push_back(d);
    }
    if (size && out.size() != size)
      throw InputError(where(pnh, name),
                       "expects " + std::to_string(size) + " numbers, got " + std::to_string(out.size()));
    return out;
  }
  if (v.getType() != XmlRpc::XmlRpcValue::TypeArray) throw InputError(where(pnh, name), "expects a list of numbers");
  for (int i = 0; i < v.size(); ++i) {
    if (v[i].getType() == XmlRpc::XmlRpcValue::TypeDouble)
      out.push_back(static_cast<double>(v[i]));
    else if (v[i].getType() == XmlRpc::XmlRpcValue::TypeInt)
      out.push_back(static_cast<int>(v[i]));
    else
      throw InputError(where(pnh, name), "entry " + std::to_string(i) + " is not a number");
    if (!std::isfinite(out.back())) throw InputError(where(pnh, name), "entry " + std::to_string(i) + " is not finite");
  }
  if (size && out.size() != size)
    throw InputError(where(pnh, name),
                     "expects " + std::to_string(size) + " numbers, got " + std::to_string(out.size()));
  return out;
}

Eigen::Isometry3d transformParam(const ::ros::NodeHandle& pnh, const std::string& name,
                                 const Eigen::Isometry3d& fallback) {
  if (!pnh.hasParam(name)) return fallback;
  const std::vector<double> v = listParam(pnh, name, {}, 6);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  T.linear() = (Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return T;
}

hw::ros::RosRobotOptions robotOptions(const ::ros::NodeHandle& pnh, const RobotModel& model) {
  hw::ros::RosRobotOptions o;
  hw::ros::RosTopics& t = o.topics;
  t.cloud = stringParam(pnh, "topics/cloud", t.cloud);
  t.odometry = stringParam(pnh, "topics/odometry", t.odometry);
  t.detections = stringParam(pnh, "topics/detections", t.detections);
  t.dock_marker = stringParam(pnh, "topics/dock_marker", t.dock_marker);
  t.cmd_vel = stringParam(pnh, "topics/cmd_vel", t.cmd_vel);
  t.estop = stringParam(pnh, "topics/estop", t.estop);
  t.gripper_state = stringParam(pnh, "topics/gripper_state", t.gripper_state);
  {
    const std::string type = stringParam(pnh, "topics/gripper_state_type", "string");
    if (type != "string" && type != "int8")
      throw InputError(pnh.getNamespace() + "/topics/gripper_state_type", "expects string or int8, got '" + type + "'");
    t.gripper_state_int8 = type == "int8";
  }
  t.lidar_metadata = stringParam(pnh, "topics/lidar_metadata", t.lidar_metadata);
  t.grasp_service = stringParam(pnh, "topics/grasp_service", t.grasp_service);
  t.release_service = stringParam(pnh, "topics/release_service", t.release_service);
  t.joint_states = stringParam(pnh, "topics/joint_states", t.joint_states);
  t.steering_joint = stringParam(pnh, "topics/steering_joint", t.steering_joint);
  t.lockstep = stringParam(pnh, "topics/lockstep", t.lockstep);
  hw::ros::RosFrames& f = o.frames;
  f.map = stringParam(pnh, "frames/map", f.map);
  f.odom = stringParam(pnh, "frames/odom", f.odom);
  f.body = stringParam(pnh, "frames/body", f.body);
  f.base = stringParam(pnh, "frames/base", f.base);
  f.lidar = stringParam(pnh, "frames/lidar", f.lidar);
  Eigen::Isometry3d base_in_body = Eigen::Isometry3d::Identity();
  base_in_body.translation() = Eigen::Vector3d(-model.lidar.x, 0.0, -model.lidar.height);
  f.body_to_base = transformParam(pnh, "frames/body_to_base", base_in_body);
  f.body_to_lidar = transformParam(pnh, "frames/body_to_lidar", Eigen::Isometry3d::Identity());
  const std::string pace = stringParam(pnh, "pace", "realtime");
  if (pace == "realtime")
    o.pace = hw::ros::Pace::kRealtime;
  else if (pace == "lockstep")
    o.pace = hw::ros::Pace::kLockstep;
  else
    throw InputError(where(pnh, "pace"), "expects realtime or lockstep, got '" + pace + "'");
  o.control_rate = doubleParam(pnh, "control_rate", o.control_rate);
  o.publish_map_to_odom = boolParam(pnh, "publish_map_to_odom", o.publish_map_to_odom);
  o.publish_body_to_base = boolParam(pnh, "publish_body_to_base", o.publish_body_to_base);
  o.publish_body_to_lidar = boolParam(pnh, "publish_body_to_lidar", o.publish_body_to_lidar);
  o.sensor_timeout = doubleParam(pnh, "sensor_timeout", o.sensor_timeout);
  o.cmd_angle_instead_rotvel = boolParam(pnh, "cmd_angle_instead_rotvel", o.cmd_angle_instead_rotvel);
  o.max_future = doubleParam(pnh, "max_future", o.max_future);
  o.sweep_duration = doubleParam(pnh, "sweep_duration", o.sweep_duration);
  o.deskew_wait = doubleParam(pnh, "deskew_wait", o.deskew_wait);
  o.ingest.columns = static_cast<int>(doubleParam(pnh, "cloud/columns", o.ingest.columns));
  o.ingest.max_points =
      static_cast<size_t>(doubleParam(pnh, "cloud/max_points", static_cast<double>(o.ingest.max_points)));
  o.ingest.min_range = doubleParam(pnh, "cloud/min_range", o.ingest.min_range);
  o.ingest.max_range = doubleParam(pnh, "cloud/max_range", o.ingest.max_range);
  o.ingest.deskew = boolParam(pnh, "cloud/deskew", o.ingest.deskew);
  o.ingest.sensor_height = model.lidar.height;
  for (double deg : listParam(pnh, "cloud/beam_altitude_angles", {}, 0))
    o.ingest.beam_elevation.push_back(static_cast<float>(deg * M_PI / 180.0));
  std::string why;
  if (!o.isValid(&why)) throw InputError(pnh.getNamespace(), why);
  return o;
}

}  // namespace trolleybot::apps::ros
