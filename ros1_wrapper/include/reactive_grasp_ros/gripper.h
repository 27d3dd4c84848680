// The gripper around the core's pick phases, shared by the node and its tests: the
// command out (the planner output's gripper fields -> reactive_grasp_ros/GripperCommand), the
// state in (the finger joints of a sensor_msgs/JointState, or reactive_grasp_ros/GripperState)
// -> rg::GripperState for rg_controller_set_gripper_state, and the check of the gripper parameters.
// No ROS communication (that is gripper_link.h's).
//
// The holding rule (finger joints carry no force; a driver that knows better, e.g. franka_gripper's
// grasp result, sends GripperState.holding and the node takes it as given):
//
//   moving   =  a command was sent and the fingers have not moved since (unless the width is
//               already where it leads: the opening for OPEN, <= min_width_m for CLOSE), or
//               the width changed by more than stall_tolerance_m within the last stall_time_s
//   holding  =  the last command sent was CLOSE and not moving
//           and min_width_m < width < open_width - open_margin_m
//
// So the fingers' state before a new command has taken effect never reads as its outcome (the
// core judges a closure by the first settled report after it); fingers that never move after a
// command stay "moving" and the core's gripper_timeout_s decides.
//
// Closed on nothing, the Franka Hand's fingers meet (width ~ 0 <= min_width_m): empty. Still at
// the opening (a CLOSE not started yet, or an object as wide as the opening): not holding. The
// open width is that of the last OPEN command (the hand's maximum before any).
#pragma once

#include <cstdint>
#include <string>

#include <sensor_msgs/JointState.h>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/GripperCommand.h"
#include "reactive_grasp_ros/GripperState.h"
#include "reactive_grasp_ros/parameters.h"

namespace reactive_grasp_ros {

/// The thresholds of the holding rule: the wrapper parameters gripper/* (holding_rule()).
struct HoldingRule {
  double min_width_m = 0, open_margin_m = 0, stall_time_s = 0, stall_tolerance_m = 0;
  double max_width_m = 0;  ///< the open width before any OPEN command
};

/// The rule's thresholds from the parameters (their defaults: the wrapper's table).
HoldingRule holding_rule(const WrapperParams& p);

/// The JointState topic the finger joints are read from: gripper/joint_state_topic, or
/// joint_state_topic when that is "".
std::string finger_joint_state_topic(const WrapperParams& p);

/// Why the gripper parameters cannot work with the core's configuration `core`, or "": the pick
/// on (pick_enabled) with gripper/enabled false (nothing would be closed, no state reported: every
/// closure would time out empty); with state_source joint_states, an empty topic or finger joint,
/// the two finger joints the same, no width that can read as holding (min_width >= max_width -
/// open_margin), or a closure that cannot settle before the core gives up on it (gripper_timeout_s
/// <= stall_time). `prefix` goes before the parameter names ("~", "/controller/"). The node exits
/// on it, the plugin's init() fails.
std::string gripper_config_problem(const WrapperParams& p, const rg_config& core, const std::string& prefix);

/// moving / holding from a stream of measured widths (one per joint state), by the rule above.
class FingerStateTracker {
 public:
  explicit FingerStateTracker(const HoldingRule& rule) : rule_(rule), open_width_m_(rule.max_width_m) {}

  /// The command that was sent last (OPEN's width becomes the open width).
  void on_command(const GripperCommand& command);

  /// The width measured at `t_s` (controller clock, non-decreasing): the state to report.
  /// Precondition: `width_m` finite (finger_width() checked it).
  rg_gripper_state update(double t_s, double width_m);

 private:
  HoldingRule rule_;
  double open_width_m_;
  bool close_commanded_ = false;
  bool awaiting_motion_ = false;
  bool have_anchor_ = false;
  double anchor_t_s_ = 0.0, anchor_width_m_ = 0.0;
};

/// The width between the fingers in `msg`: the sum of the positions of `joint1` and `joint2`
/// (panda_finger_joint1/2: each finger's travel from the centre). Returns false when `msg` has
/// neither (an arm-only joint state: not an error, `*error` stays empty), and false with `*error`
/// when only one is there, one is there twice, a position is missing or not finite, or the width
/// is negative.
bool finger_width(const sensor_msgs::JointState& msg, const std::string& joint1, const std::string& joint2,
                  double* width_m, std::string* error);

/// A GripperState message at controller time `t_s` as the core takes it. False with `*error` for
/// a non-finite or negative width.
bool gripper_state_from_msg(const GripperState& msg, double t_s, rg_gripper_state* state, std::string* error);

/// The planner output's gripper fields as a message (header left to the caller).
GripperCommand gripper_command_from_output(const rg_planner_output& out);

/// Whether `a` and `b` ask the gripper for the same thing (command, width, speed, force, attempt).
bool same_gripper_command(const GripperCommand& a, const GripperCommand& b);

/// "none", "open", "close".
const char* gripper_command_name(std::uint8_t command);

}  // namespace reactive_grasp_ros
