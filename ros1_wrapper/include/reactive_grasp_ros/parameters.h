// The parameters of reactive_grasp_node and of the ros_control plugin, read in one place.
//
// Two tables, each the only definition of its parameters:
//   - the core's configuration (rg_config): the library's own table, iterated through the ABI
//     (rg_config_param_count / _info / _set_param / rg_config_validate): names, units, kinds,
//     defaults and ranges are never restated here; an invalid value is refused by the core with
//     a message that names the parameter;
//   - the wrapper's own parameters (chain, topics, timeouts, tf, map, interaction area, gripper,
//     external force):
//     wrapper_parameter_table() below, with name, unit, default, range and one line of doc.
// Both are read from the private namespace as one XmlRpcValue (ros::NodeHandle::getParam of the
// namespace), so loading is a pure function, unit-tested without a master. config/controller.yaml
// and cfg/core_params.py are generated from the two tables (rg_param_table, checked for drift by
// test_parameters).
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <xmlrpcpp/XmlRpcValue.h>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/urdf_chain.h"

namespace reactive_grasp_ros {

/// An invalid parameter; the message names it ("~joint_state_timeout = -1 is out of range ...").
struct ParamError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using Vec3 = std::array<double, 3>;

/// The wrapper's own parameters (defaults: wrapper_parameter_table()).
struct WrapperParams {
  std::string robot_description_param, base_link, tip_link;
  std::string joint_state_topic, command_topic;
  double joint_state_timeout_s = 0, tf_timeout_s = 0, tf_tolerance_s = 0;
  bool publish_stream_diagnostics = false, autostart = false;
  int realtime_priority = 0, max_catch_up = 0;
  /// The command topic's message: "velocity" or "trajectory" (trajectory_command.h).
  std::string command_mode;
  double trajectory_lead_s = 0, trajectory_horizon_s = 0, trajectory_overlap_s = 0;
  double marker_rate_hz = 0, map_marker_rate_hz = 0;
  bool map_enabled = false;
  double map_resolution_m = 0, map_max_range_m = 0, map_clearance_margin_m = 0;
  int map_forget_after_clouds = 0;
  std::string map_file, map_backend;
  Vec3 map_edt_min_m{}, map_edt_max_m{};
  bool interaction_enabled = false;
  Vec3 interaction_center_m{};
  double interaction_radius_m = 0, interaction_height_m = 0, interaction_slow_distance_m = 0;
  double interaction_min_scale = 0, interaction_hand_timeout_s = 0;
  /// The gripper of the pick phases (gripper.h, gripper_link.h; the node and the plugin).
  bool gripper_enabled = false;
  std::string gripper_state_source, gripper_joint_state_topic, gripper_finger_joint1, gripper_finger_joint2;
  double gripper_min_width_m = 0, gripper_open_margin_m = 0, gripper_stall_time_s = 0, gripper_stall_tolerance_m = 0;
  double gripper_max_width_m = 0;
  /// The external force on the tool (force_link.h; the node and the plugin): "" = no reports.
  std::string external_force_topic;
  int external_force_sign = 0;  ///< +1 or -1 (load_parameters refuses anything else)
  /// joint_limits/<joint>/{max_acceleration, max_jerk}: franka_limits.md, overridable per joint.
  ExtraLimitsMap joint_limits;
};

/// One row of the wrapper's table.
struct WrapperParamInfo {
  using Member = std::variant<bool WrapperParams::*, int WrapperParams::*, double WrapperParams::*,
                              std::string WrapperParams::*, Vec3 WrapperParams::*>;
  using Value = std::variant<bool, int, double, std::string, Vec3>;
  const char* name;  ///< under the private namespace, '/' for nesting ("map/resolution")
  const char* unit;  ///< "s", "m", "Hz", "" for none
  const char* doc;   ///< one line
  bool node_only;    ///< read by reactive_grasp_node only (the plugin has no topics of its own)
  Member member;
  Value default_value;
  double min_value, max_value;  ///< numbers: the valid range
  bool min_exclusive, max_exclusive;
  const char* choices;  ///< strings: "a|b" if only these are valid, else nullptr
};

const std::vector<WrapperParamInfo>& wrapper_parameter_table();

/// Everything the node or the plugin reads.
struct Parameters {
  WrapperParams wrapper;
  reactive_grasp::Config core;        ///< validated by rg_config_validate
  std::vector<std::string> warnings;  ///< unknown names (a typo is otherwise silent)
};

/// The defaults of both tables (what an empty namespace gives).
Parameters default_parameters();

/// Reads `ns` (the private namespace as a struct; a missing name keeps its default). `prefix` is
/// put before names in messages ("~" for the node, "/controller/" for the plugin). Throws
/// ParamError naming the first invalid parameter.
Parameters load_parameters(const XmlRpc::XmlRpcValue& ns, const std::string& prefix = "~");

/// The dynamic_reconfigure level of a change (unused) and its application: each name in `values`
/// is a core parameter set through rg_config_set_param on a copy of `config`. Throws ParamError.
void set_core_parameter(rg_config& config, const std::string& name, double value, const std::string& prefix = "~");

/// The generated files (rg_param_table writes them; test_parameters checks the committed ones).
std::string generate_controller_yaml();  ///< config/controller.yaml: every parameter, its default and doc
std::string generate_core_params_py();   ///< cfg/core_params.py: the core's table for ReactiveGrasp.cfg

}  // namespace reactive_grasp_ros
