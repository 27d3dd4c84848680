#include "reactive_grasp_ros/parameters.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>

namespace reactive_grasp_ros {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using W = WrapperParams;

/// A number as short as it can be and still read back to the same double ("0.1", not
/// "0.10000000000000001"): the YAML and the messages show what the tables hold.
std::string shortest(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  if (v == std::floor(v) && std::fabs(v) < 1e15) {  // 10, not 1e+01
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string range_text(double lo, double hi, bool lo_excl, bool hi_excl) {
  return std::string(lo_excl ? "(" : "[") + shortest(lo) + ", " + shortest(hi) + (hi_excl ? ")" : "]");
}

bool in_range(double v, double lo, double hi, bool lo_excl, bool hi_excl) {
  return (lo_excl ? v > lo : v >= lo) && (hi_excl ? v < hi : v <= hi);
}

const char* type_name(XmlRpc::XmlRpcValue::Type t) {
  switch (t) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return "a bool";
    case XmlRpc::XmlRpcValue::TypeInt: return "an integer";
    case XmlRpc::XmlRpcValue::TypeDouble: return "a number";
    case XmlRpc::XmlRpcValue::TypeString: return "a string";
    case XmlRpc::XmlRpcValue::TypeArray: return "a list";
    case XmlRpc::XmlRpcValue::TypeStruct: return "a map";
    default: return "not a plain value";
  }
}

/// ns["a"]["b"] for "a/b", or nullptr.
const XmlRpc::XmlRpcValue* find(const XmlRpc::XmlRpcValue& ns, const std::string& path) {
  const XmlRpc::XmlRpcValue* v = &ns;
  std::size_t from = 0;
  while (true) {
    const std::size_t slash = path.find('/', from);
    const std::string key = path.substr(from, slash == std::string::npos ? std::string::npos : slash - from);
    if (v->getType() != XmlRpc::XmlRpcValue::TypeStruct || !v->hasMember(key)) return nullptr;
    v = &(*const_cast<XmlRpc::XmlRpcValue*>(v))[key];  // operator[] is non-const; the member exists
    if (slash == std::string::npos) return v;
    from = slash + 1;
  }
}

bool as_number(const XmlRpc::XmlRpcValue& v, double* out) {
  XmlRpc::XmlRpcValue& m = const_cast<XmlRpc::XmlRpcValue&>(v);  // the conversions are non-const
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) {
    *out = static_cast<double>(m);
    return true;
  }
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
    *out = static_cast<int>(m);
    return true;
  }
  return false;
}

double number(const XmlRpc::XmlRpcValue& v, const std::string& name, const char* unit) {
  double d = 0;
  if (!as_number(v, &d)) {
    throw ParamError(name + " must be a number" + (unit[0] ? std::string(" [") + unit + "]" : "") + ", not " +
                     type_name(v.getType()));
  }
  return d;
}

bool boolean(const XmlRpc::XmlRpcValue& v, const std::string& name) {
  if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean) {
    throw ParamError(name + " must be true or false, not " + type_name(v.getType()));
  }
  return static_cast<bool>(const_cast<XmlRpc::XmlRpcValue&>(v));
}

void check_range(double v, const WrapperParamInfo& row, const std::string& name) {
  if (!std::isfinite(v) || !in_range(v, row.min_value, row.max_value, row.min_exclusive, row.max_exclusive)) {
    throw ParamError(name + " = " + shortest(v) + " is out of range " +
                     range_text(row.min_value, row.max_value, row.min_exclusive, row.max_exclusive) +
                     (row.unit[0] ? std::string(" ") + row.unit : ""));
  }
}

struct Reader {
  const XmlRpc::XmlRpcValue& v;
  const WrapperParamInfo& row;
  std::string name;
  WrapperParams& p;

  void operator()(bool W::*m) const { p.*m = boolean(v, name); }
  void operator()(int W::*m) const {
    const double d = number(v, name, row.unit);
    if (d != std::floor(d)) throw ParamError(name + " = " + shortest(d) + " must be an integer");
    check_range(d, row, name);
    p.*m = static_cast<int>(d);
  }
  void operator()(double W::*m) const {
    const double d = number(v, name, row.unit);
    check_range(d, row, name);
    p.*m = d;
  }
  void operator()(std::string W::*m) const {
    if (v.getType() != XmlRpc::XmlRpcValue::TypeString) {
      throw ParamError(name + " must be a string, not " + type_name(v.getType()));
    }
    const std::string s = static_cast<std::string>(const_cast<XmlRpc::XmlRpcValue&>(v));
    if (row.choices != nullptr && ("|" + std::string(row.choices) + "|").find("|" + s + "|") == std::string::npos) {
      throw ParamError(name + " must be one of " + row.choices + ", not '" + s + "'");
    }
    p.*m = s;
  }
  void operator()(Vec3 W::*m) const {
    if (v.getType() != XmlRpc::XmlRpcValue::TypeArray || v.size() != 3) {
      throw ParamError(name + " must be a list [x, y, z]" + (row.unit[0] ? std::string(" [") + row.unit + "]" : ""));
    }
    Vec3 out{};
    for (int i = 0; i < 3; ++i) {
      out[i] = number(const_cast<XmlRpc::XmlRpcValue&>(v)[i], name + "[" + std::to_string(i) + "]", row.unit);
      if (!std::isfinite(out[i])) throw ParamError(name + "[" + std::to_string(i) + "] is not finite");
    }
    p.*m = out;
  }
};

std::string yaml_value(const WrapperParamInfo::Value& v) {
  struct V {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(int i) const { return std::to_string(i); }
    std::string operator()(double d) const { return shortest(d); }
    std::string operator()(const std::string& s) const { return "\"" + s + "\""; }
    std::string operator()(const Vec3& a) const {
      return "[" + shortest(a[0]) + ", " + shortest(a[1]) + ", " + shortest(a[2]) + "]";
    }
  };
  return std::visit(V{}, v);
}

std::string wrapper_comment(const WrapperParamInfo& row) {
  std::string c = row.doc;
  const bool numeric =
      std::holds_alternative<int>(row.default_value) || std::holds_alternative<double>(row.default_value);
  if (numeric) c += "; " + range_text(row.min_value, row.max_value, row.min_exclusive, row.max_exclusive);
  if (row.unit[0]) c += std::string(numeric ? " " : "; ") + row.unit;
  if (row.choices != nullptr) c += std::string("; one of ") + row.choices;
  if (row.node_only) c += " (node only)";
  return c;
}

/// One row of the core's table (rg_config_param_info) with owned strings.
struct CoreRow {
  std::string name, unit, doc;
  std::int32_t kind;
  double default_value, min_value, max_value;
  bool min_exclusive, max_exclusive;
};

std::vector<CoreRow> core_rows() {
  std::vector<CoreRow> rows;
  const std::size_t n = rg_config_param_count();
  for (std::size_t i = 0; i < n; ++i) {
    rg_param_info info{};
    if (rg_config_param_info(i, &info) != RG_OK)
      throw ParamError(std::string("rg_config_param_info: ") + rg_last_error());
    rows.push_back({info.name, info.unit, info.doc, info.kind, info.default_value, info.min_value, info.max_value,
                    info.min_exclusive, info.max_exclusive});
  }
  return rows;
}

std::string core_value_text(const CoreRow& r, double v) {
  if (r.kind == RG_PARAM_BOOL) return v != 0.0 ? "true" : "false";
  return shortest(v);
}

}  // namespace

const std::vector<WrapperParamInfo>& wrapper_parameter_table() {
  // clang-format off
  static const std::vector<WrapperParamInfo> table = {
    {"robot_description_param", "", "global parameter holding the URDF", false, &W::robot_description_param, std::string("robot_description"), 0, 0, false, false, nullptr},
    {"base_link", "", "first link of the chain: the base frame of targets, clouds and ~status", false, &W::base_link, std::string("panda_link0"), 0, 0, false, false, nullptr},
    {"tip_link", "", "last link of the chain: the tool frame", false, &W::tip_link, std::string("panda_hand_tcp"), 0, 0, false, false, nullptr},
    {"joint_state_topic", "", "sensor_msgs/JointState input (the plugin reads only the finger joints from it, when gripper/joint_state_topic is \"\")", false, &W::joint_state_topic, std::string("/joint_states"), 0, 0, false, false, nullptr},
    {"joint_state_timeout", "s", "an older joint state holds the output at zero", false, &W::joint_state_timeout_s, 0.1, 0, kInf, true, true, nullptr},
    {"command_topic", "", "std_msgs/Float64MultiArray joint velocities at 1 kHz", true, &W::command_topic, std::string("/joint_group_velocity_controller/command"), 0, 0, false, false, nullptr},
    {"publish_stream_diagnostics", "", "publish ~stream (every sample with its index)", true, &W::publish_stream_diagnostics, true, 0, 0, false, false, nullptr},
    {"tf_timeout", "s", "wait for a target's, cloud's or hand's transform at its stamp", false, &W::tf_timeout_s, 0.05, 0, 10, false, false, nullptr},
    {"tf_tolerance", "s", "else use the newest transform if it is at most this far from the stamp", false, &W::tf_tolerance_s, 0.5, 0, kInf, false, true, nullptr},
    {"autostart", "", "track as soon as a target comes (false: hold still until ~start)", false, &W::autostart, true, 0, 0, false, false, nullptr},
    {"realtime_priority", "", "> 0: SCHED_FIFO priority of the 1 kHz thread", true, &W::realtime_priority, 0, 0, 99, false, false, nullptr},
    {"max_catch_up", "", "samples emitted back to back after a late wake-up, then resynchronise", true, &W::max_catch_up, 10, 1, 1000, false, false, nullptr},
    {"command_mode", "", "velocity: std_msgs/Float64MultiArray per sample (JointGroupVelocityController; delivery jitter reaches the joints); trajectory: trajectory_msgs/JointTrajectory (joint_trajectory_controller), samples stamped trajectory/lead ahead, each message ending at rest", true, &W::command_mode, std::string("velocity"), 0, 0, false, false, "velocity|trajectory"},
    {"trajectory/lead", "s", "command_mode trajectory: samples are stamped this far ahead of their computation (delivery delays up to it reach no joint; it adds as much latency)", true, &W::trajectory_lead_s, 0.1, 0.001, 10, false, false, nullptr},
    {"trajectory/overlap", "s", "command_mode trajectory: each message starts this far before its newest sample, with the samples since (joint_trajectory_controller drops a message that the next one overtakes: the next still starts where the one it follows agrees with the stream, for drops within this span); below trajectory/lead", true, &W::trajectory_overlap_s, 0.05, 0.001, 10, false, false, nullptr},
    {"trajectory/horizon", "s", "command_mode trajectory: the longest future a message carries (the stream's ramp to rest must fit)", true, &W::trajectory_horizon_s, 3.0, 0.1, 10, false, false, nullptr},
    {"marker_rate", "Hz", "~markers: EE-, EE+, blocked waypoint, interaction cylinder", true, &W::marker_rate_hz, 10.0, 0, 1000, true, false, nullptr},
    {"map_marker_rate", "Hz", "~markers: occupied voxels (0: never)", true, &W::map_marker_rate_hz, 2.0, 0, 1000, false, false, nullptr},
    {"map/enabled", "", "answer the clearance query from the OctoMap", false, &W::map_enabled, true, 0, 0, false, false, nullptr},
    {"map/resolution", "m", "voxel size", false, &W::map_resolution_m, 0.02, 0.001, 1, true, true, nullptr},
    {"map/max_range", "m", "sensor rays are clipped (and clear free space) at this range", false, &W::map_max_range_m, 3.0, 0, kInf, true, true, nullptr},
    {"map/forget_after", "clouds", "an occupied cell no point of the last this many clouds fell in is freed, seen through or not (0: only rays through it free it)", false, &W::map_forget_after_clouds, 10, 0, 100000, false, false, nullptr},
    {"map/clearance_margin", "m", "the neighbourhood search radius is d_max_m + this", false, &W::map_clearance_margin_m, 0.05, 0, kInf, false, true, nullptr},
    {"map/file", "", "a .bt / .ot map to start from (\"\": empty)", false, &W::map_file, std::string(""), 0, 0, false, false, nullptr},
    {"map/backend", "", "octree: bounded search over occupied leaves; edt: DynamicEDT3D of the box below", false, &W::map_backend, std::string("octree"), 0, 0, false, false, "octree|edt"},
    {"map/edt_min", "m", "lower corner of the distance transform's box, base frame", false, &W::map_edt_min_m, Vec3{{-0.5, -1.0, -0.3}}, 0, 0, false, false, nullptr},
    {"map/edt_max", "m", "upper corner of the distance transform's box, base frame", false, &W::map_edt_max_m, Vec3{{1.2, 1.0, 1.3}}, 0, 0, false, false, nullptr},
    {"interaction/enabled", "", "a static interaction cylinder (else only one following ~operator_hand)", false, &W::interaction_enabled, false, 0, 0, false, false, nullptr},
    {"interaction/center", "m", "centre of the cylinder's base, base frame", false, &W::interaction_center_m, Vec3{{0.5, 0.5, 0.0}}, 0, 0, false, false, nullptr},
    {"interaction/radius", "m", "cylinder radius", false, &W::interaction_radius_m, 0.3, 0, kInf, false, true, nullptr},
    {"interaction/height", "m", "cylinder height", false, &W::interaction_height_m, 2.0, 0, kInf, false, true, nullptr},
    {"interaction/slow_distance", "m", "speed scale 1 beyond this distance from the cylinder", false, &W::interaction_slow_distance_m, 0.5, 0, kInf, true, true, nullptr},
    {"interaction/min_scale", "", "speed scale at the cylinder's surface", false, &W::interaction_min_scale, 0.0, 0, 1, false, false, nullptr},
    {"interaction/hand_timeout", "s", "without a hand message for this long the static cylinder (if enabled) applies", false, &W::interaction_hand_timeout_s, 1.0, 0, kInf, false, true, nullptr},
    {"gripper/enabled", "", "publish ~gripper_command (reactive_grasp_ros/GripperCommand) and report the gripper's state to the core", false, &W::gripper_enabled, true, 0, 0, false, false, nullptr},
    {"gripper/state_source", "", "joint_states: the finger joints of gripper/joint_state_topic, holding by the rule (README); topic: reactive_grasp_ros/GripperState on ~gripper_state", false, &W::gripper_state_source, std::string("joint_states"), 0, 0, false, false, "joint_states|topic"},
    {"gripper/joint_state_topic", "", "sensor_msgs/JointState with the finger joints (state_source joint_states; \"\": joint_state_topic; franka_gripper: /franka_gripper/joint_states)", false, &W::gripper_joint_state_topic, std::string(""), 0, 0, false, false, nullptr},
    {"gripper/finger_joint1", "", "first finger joint (the width is the sum of the two positions)", false, &W::gripper_finger_joint1, std::string("panda_finger_joint1"), 0, 0, false, false, nullptr},
    {"gripper/finger_joint2", "", "second finger joint", false, &W::gripper_finger_joint2, std::string("panda_finger_joint2"), 0, 0, false, false, nullptr},
    {"gripper/min_width", "m", "holding needs a stalled width above this (below: the fingers met, empty)", false, &W::gripper_min_width_m, 0.002, 0, 1, false, true, nullptr},
    {"gripper/open_margin", "m", "... and below the open width (the last OPEN's) minus this", false, &W::gripper_open_margin_m, 0.003, 0, 1, false, true, nullptr},
    {"gripper/stall_time", "s", "the width within stall_tolerance this long: stalled (not moving)", false, &W::gripper_stall_time_s, 0.1, 0, kInf, true, true, nullptr},
    {"gripper/stall_tolerance", "m", "width change that counts as moving", false, &W::gripper_stall_tolerance_m, 0.0005, 0, 1, false, true, nullptr},
    {"gripper/max_width", "m", "the open width before any OPEN command (Franka Hand: 80 mm)", false, &W::gripper_max_width_m, 0.08, 0, 1, true, false, nullptr},
    {"external_force/topic", "", "geometry_msgs/WrenchStamped, the force on the tool for the pick's compliant closure (rg_controller_set_external_force), any tf2 frame (\"\": no reports, the closure without force feedback; franka_ros: /franka_state_controller/F_ext)", false, &W::external_force_topic, std::string(""), 0, 0, false, false, nullptr},
    {"external_force/sign", "", "+1: the message is the force the environment exerts on the robot (a wrist sensor's convention); -1: the force the robot exerts (franka_ros' F_ext)", false, &W::external_force_sign, 1, -1, 1, false, false, nullptr},
  };
  // clang-format on
  return table;
}

Parameters default_parameters() {
  Parameters p;
  for (const WrapperParamInfo& row : wrapper_parameter_table()) {
    std::visit(
        [&](auto member) {
          using T = std::remove_reference_t<decltype(p.wrapper.*member)>;
          p.wrapper.*member = std::get<T>(row.default_value);
        },
        row.member);
  }
  p.wrapper.joint_limits = franka_extra_limits();
  return p;
}

void set_core_parameter(rg_config& config, const std::string& name, double value, const std::string& prefix) {
  if (rg_config_set_param(&config, name.c_str(), value) != RG_OK) throw ParamError(prefix + rg_last_error());
}

Parameters load_parameters(const XmlRpc::XmlRpcValue& ns, const std::string& prefix) {
  Parameters p = default_parameters();
  if (ns.getType() != XmlRpc::XmlRpcValue::TypeStruct && ns.valid()) {
    throw ParamError(prefix + " must be a namespace of parameters");
  }
  std::set<std::string> known = {"joint_limits", "type", "joints"};  // type, joints: ros_control's
  for (const WrapperParamInfo& row : wrapper_parameter_table()) {
    known.insert(row.name);
    known.insert(std::string(row.name).substr(0, std::string(row.name).find('/')));
    if (const XmlRpc::XmlRpcValue* v = find(ns, row.name))
      std::visit(Reader{*v, row, prefix + row.name, p.wrapper}, row.member);
  }

  // A message's first point must still be ahead of the controller when it arrives.
  if (p.wrapper.command_mode == "trajectory" && !(p.wrapper.trajectory_overlap_s < p.wrapper.trajectory_lead_s)) {
    throw ParamError(prefix + "trajectory/overlap = " + shortest(p.wrapper.trajectory_overlap_s) +
                     " must be below trajectory/lead = " + shortest(p.wrapper.trajectory_lead_s) +
                     " (a message would start in the controller's past)");
  }

  // Only the two conventions: a 0 would silently drop every force.
  if (p.wrapper.external_force_sign != 1 && p.wrapper.external_force_sign != -1) {
    throw ParamError(prefix + "external_force/sign = " + std::to_string(p.wrapper.external_force_sign) +
                     " must be +1 (the force on the robot) or -1 (the force the robot exerts: franka_ros' F_ext)");
  }

  // joint_limits: {<joint>: {max_acceleration: a, max_jerk: j}}, each key optional.
  if (const XmlRpc::XmlRpcValue* limits = find(ns, "joint_limits")) {
    if (limits->getType() != XmlRpc::XmlRpcValue::TypeStruct) {
      throw ParamError(prefix + "joint_limits must be a map <joint>: {max_acceleration, max_jerk}");
    }
    for (const auto& kv : *const_cast<XmlRpc::XmlRpcValue*>(limits)) {
      const std::string base = prefix + "joint_limits/" + kv.first;
      ExtraLimits e = p.wrapper.joint_limits.count(kv.first) ? p.wrapper.joint_limits[kv.first] : ExtraLimits{};
      if (kv.second.getType() != XmlRpc::XmlRpcValue::TypeStruct) throw ParamError(base + " must be a map");
      for (const auto& field : const_cast<XmlRpc::XmlRpcValue&>(kv.second)) {
        double* dst = field.first == "max_acceleration" ? &e.qdd_max
                      : field.first == "max_jerk"       ? &e.qddd_max
                                                        : nullptr;
        if (dst == nullptr) throw ParamError(base + "/" + field.first + " is unknown (max_acceleration, max_jerk)");
        *dst = number(field.second, base + "/" + field.first, field.first == "max_jerk" ? "rad/s^3" : "rad/s^2");
        if (!(std::isfinite(*dst) && *dst > 0)) throw ParamError(base + "/" + field.first + " must be finite and > 0");
      }
      p.wrapper.joint_limits[kv.first] = e;
    }
  }

  // The core's configuration, row by row from its own table.
  if (find(ns, "planner_rate") != nullptr) {
    throw ParamError(prefix + "planner_rate is no longer read: set " + prefix +
                     "setpoint_period_s (the core's planner period, 1 / rate) instead");
  }
  for (const CoreRow& row : core_rows()) {
    known.insert(row.name);
    const XmlRpc::XmlRpcValue* v = find(ns, row.name);
    if (v == nullptr) continue;
    const std::string name = prefix + row.name;
    const double value =
        row.kind == RG_PARAM_BOOL ? (boolean(*v, name) ? 1.0 : 0.0) : number(*v, name, row.unit.c_str());
    set_core_parameter(p.core, row.name, value, prefix);
  }
  if (rg_config_validate(&p.core) != RG_OK) throw ParamError("invalid configuration: " + std::string(rg_last_error()));

  if (ns.getType() == XmlRpc::XmlRpcValue::TypeStruct) {
    for (const auto& kv : const_cast<XmlRpc::XmlRpcValue&>(ns)) {
      if (known.count(kv.first) == 0) p.warnings.push_back(prefix + kv.first + " is not a parameter (ignored)");
    }
    for (const char* group : {"map", "interaction", "gripper", "external_force"}) {
      const XmlRpc::XmlRpcValue* g = find(ns, group);
      if (g == nullptr || g->getType() != XmlRpc::XmlRpcValue::TypeStruct) continue;
      for (const auto& kv : *const_cast<XmlRpc::XmlRpcValue*>(g)) {
        if (known.count(std::string(group) + "/" + kv.first) == 0) {
          p.warnings.push_back(prefix + group + "/" + kv.first + " is not a parameter (ignored)");
        }
      }
    }
  }
  return p;
}

std::string generate_controller_yaml() {
  std::ostringstream y;
  y << "# Parameters of reactive_grasp_node and of the ros_control plugin JointVelocityController, with\n"
       "# their defaults: loading this file changes nothing; copy it to change values (a parameter\n"
       "# not given keeps its default).\n"
       "#\n"
       "# GENERATED from the two parameter tables (the core's rg_config table, rg_config_param_info;\n"
       "# the wrapper's, src/parameters.cpp): do not edit. Regenerate with\n"
       "#   devel/lib/reactive_grasp_ros/rg_param_table --write <repo>/ros1_wrapper\n"
       "# (test_parameters fails when this file differs from what the tables give.)\n"
       "# Each comment: documentation; valid range and unit.\n\n"
       "# --- the wrapper (chain, topics, timing, tf, obstacle map, interaction area, gripper, external force) ---\n";
  std::string group;
  for (const WrapperParamInfo& row : wrapper_parameter_table()) {
    const std::string name = row.name;
    const std::size_t slash = name.find('/');
    const std::string g = slash == std::string::npos ? "" : name.substr(0, slash);
    if (g != group && !g.empty()) y << g << ":\n";
    group = g;
    y << (g.empty() ? "" : "  ") << name.substr(slash == std::string::npos ? 0 : slash + 1) << ": "
      << yaml_value(row.default_value) << "  # " << wrapper_comment(row) << "\n";
  }
  y << "# Acceleration and jerk limits per actuated joint (a URDF carries only position and velocity\n"
       "# limits): franka_limits.md (Franka Control Interface). Joints of another robot are added here.\n"
       "joint_limits:\n";
  for (const auto& kv : franka_extra_limits()) {
    y << "  " << kv.first << ": {max_acceleration: " << shortest(kv.second.qdd_max)
      << ", max_jerk: " << shortest(kv.second.qddd_max) << "}\n";
  }
  y << "\n# --- the core's configuration (rg_config, one parameter per field) ---\n";
  for (const CoreRow& r : core_rows()) {
    std::string doc = r.doc;
    if (!doc.empty() && doc.back() == '.') doc.pop_back();
    y << r.name << ": " << core_value_text(r, r.default_value) << "  # " << doc;
    if (r.kind != RG_PARAM_BOOL) {
      y << "; " << range_text(r.min_value, r.max_value, r.min_exclusive, r.max_exclusive);
      if (!r.unit.empty()) y << " " << r.unit;
    }
    if (r.kind == RG_PARAM_INTEGER || r.kind == RG_PARAM_ENUM) y << " (integer)";
    y << "\n";
  }
  return y.str();
}

std::string generate_core_params_py() {
  std::ostringstream y;
  y << "# The core's configuration table (rg_config_param_info) for cfg/ReactiveGrasp.cfg.\n"
       "# GENERATED by rg_param_table from the built library: do not edit. Regenerate with\n"
       "#   devel/lib/reactive_grasp_ros/rg_param_table --write <repo>/ros1_wrapper\n"
       "# (test_parameters fails when this file differs from what the library gives.)\n"
       "# (name, kind, unit, doc, default, min, max, min_exclusive, max_exclusive); kind: real, integer, bool;\n"
       "# an infinite bound is None.\n"
       "CORE_PARAMS = [\n";
  auto bound = [](double v) { return std::isinf(v) ? std::string("None") : shortest(v); };
  auto quote = [](const std::string& s) {
    std::string q = "\"";
    for (char c : s) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    return q + "\"";
  };
  for (const CoreRow& r : core_rows()) {
    // An enum (rg_control_law, ...) is its integer values, which the range spans.
    const char* kind = r.kind == RG_PARAM_BOOL                                 ? "bool"
                       : r.kind == RG_PARAM_INTEGER || r.kind == RG_PARAM_ENUM ? "integer"
                                                                               : "real";
    y << "    (" << quote(r.name) << ", \"" << kind << "\", " << quote(r.unit) << ", " << quote(r.doc) << ", "
      << shortest(r.default_value) << ", " << bound(r.min_value) << ", " << bound(r.max_value) << ", "
      << (r.min_exclusive ? "True" : "False") << ", " << (r.max_exclusive ? "True" : "False") << "),\n";
  }
  y << "]\n";
  return y.str();
}

}  // namespace reactive_grasp_ros
