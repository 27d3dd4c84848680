#include "reactive_grasp_ros/gripper.h"

#include <cmath>

namespace reactive_grasp_ros {

// GripperCommand.msg restates rg_gripper_command: the build fails here if they differ. (Compared
// as integers: they are different enums.)
static_assert(int{GripperCommand::NONE} == int{RG_GRIPPER_NONE},
              "GripperCommand.msg NONE differs from reactive_grasp.h");
static_assert(int{GripperCommand::OPEN} == int{RG_GRIPPER_OPEN},
              "GripperCommand.msg OPEN differs from reactive_grasp.h");
static_assert(int{GripperCommand::CLOSE} == int{RG_GRIPPER_CLOSE},
              "GripperCommand.msg CLOSE differs from reactive_grasp.h");

HoldingRule holding_rule(const WrapperParams& p) {
  HoldingRule r;
  r.min_width_m = p.gripper_min_width_m;
  r.open_margin_m = p.gripper_open_margin_m;
  r.stall_time_s = p.gripper_stall_time_s;
  r.stall_tolerance_m = p.gripper_stall_tolerance_m;
  r.max_width_m = p.gripper_max_width_m;
  return r;
}

std::string finger_joint_state_topic(const WrapperParams& p) {
  return p.gripper_joint_state_topic.empty() ? p.joint_state_topic : p.gripper_joint_state_topic;
}

std::string gripper_config_problem(const WrapperParams& p, const rg_config& core, const std::string& prefix) {
  if (!p.gripper_enabled) {
    if (!core.pick_enabled) return "";
    return prefix + "pick_enabled is true but " + prefix +
           "gripper/enabled is false: the pick would close no gripper and hear no state (every closure times out "
           "empty); enable the gripper or set pick_enabled false (the paper's behaviour)";
  }
  if (p.gripper_state_source != "joint_states") return "";  // topic: the driver judges holding itself
  if (finger_joint_state_topic(p).empty()) {
    return prefix + "gripper/joint_state_topic and " + prefix + "joint_state_topic are both empty";
  }
  if (p.gripper_finger_joint1.empty() || p.gripper_finger_joint2.empty() ||
      p.gripper_finger_joint1 == p.gripper_finger_joint2) {
    return prefix + "gripper/finger_joint1 ('" + p.gripper_finger_joint1 + "') and " + prefix +
           "gripper/finger_joint2 ('" + p.gripper_finger_joint2 + "') must be two different joints";
  }
  if (!(p.gripper_min_width_m < p.gripper_max_width_m - p.gripper_open_margin_m)) {
    return prefix + "gripper/min_width (" + std::to_string(p.gripper_min_width_m) + " m) must be below " + prefix +
           "gripper/max_width - gripper/open_margin (" +
           std::to_string(p.gripper_max_width_m - p.gripper_open_margin_m) + " m): no width could read as holding";
  }
  if (core.pick_enabled && !(core.gripper_timeout_s > p.gripper_stall_time_s)) {
    return prefix + "gripper_timeout_s (" + std::to_string(core.gripper_timeout_s) + " s) must exceed " + prefix +
           "gripper/stall_time (" + std::to_string(p.gripper_stall_time_s) +
           " s): a closure could never settle before the core counts it empty";
  }
  return "";
}

void FingerStateTracker::on_command(const GripperCommand& command) {
  if (command.command == GripperCommand::NONE) return;  // no change requested
  close_commanded_ = command.command == GripperCommand::CLOSE;
  if (command.command == GripperCommand::OPEN && std::isfinite(command.width_m) && command.width_m > 0.0) {
    open_width_m_ = std::min(command.width_m, rule_.max_width_m);
  }
  awaiting_motion_ = true;
}

rg_gripper_state FingerStateTracker::update(double t_s, double width_m) {
  if (awaiting_motion_) {
    // Already where the command leads (open at the opening, closed on nothing): no motion comes.
    const bool there =
        close_commanded_ ? width_m <= rule_.min_width_m : std::fabs(width_m - open_width_m_) <= rule_.stall_tolerance_m;
    if (there) awaiting_motion_ = false;
  }
  if (!have_anchor_ || std::fabs(width_m - anchor_width_m_) > rule_.stall_tolerance_m || t_s < anchor_t_s_) {
    if (have_anchor_) awaiting_motion_ = false;  // the fingers moved: the command is under way
    have_anchor_ = true;                         // moved (or the first sample): the stall time starts again
    anchor_t_s_ = t_s;
    anchor_width_m_ = width_m;
  }
  rg_gripper_state s{};
  s.stamp_s = t_s;
  s.width_m = width_m;
  s.moving = awaiting_motion_ || t_s - anchor_t_s_ < rule_.stall_time_s;
  s.holding =
      close_commanded_ && !s.moving && width_m > rule_.min_width_m && width_m < open_width_m_ - rule_.open_margin_m;
  return s;
}

bool finger_width(const sensor_msgs::JointState& msg, const std::string& joint1, const std::string& joint2,
                  double* width_m, std::string* error) {
  error->clear();
  int found = 0;
  bool seen1 = false, seen2 = false;
  double sum = 0.0;
  for (std::size_t i = 0; i < msg.name.size(); ++i) {
    if (msg.name[i] != joint1 && msg.name[i] != joint2) continue;
    bool& seen = msg.name[i] == joint1 ? seen1 : seen2;
    if (seen) {
      *error = "finger joint '" + msg.name[i] + "' appears twice";
      return false;
    }
    seen = true;
    if (i >= msg.position.size()) {
      *error = "finger joint '" + msg.name[i] + "' has no position";
      return false;
    }
    if (!std::isfinite(msg.position[i])) {
      *error = "finger joint '" + msg.name[i] + "' is not finite";
      return false;
    }
    sum += msg.position[i];
    ++found;
  }
  if (found == 0) return false;
  if (found != 2) {
    *error = "the joint state has one finger joint of '" + joint1 + "', '" + joint2 + "'";
    return false;
  }
  if (sum < -1e-4) {  // a calibration offset of a fraction of a millimetre is tolerated (clamped)
    *error = "the finger joints give a negative width (" + std::to_string(sum) + " m)";
    return false;
  }
  *width_m = std::max(sum, 0.0);
  return true;
}

bool gripper_state_from_msg(const GripperState& msg, double t_s, rg_gripper_state* state, std::string* error) {
  if (!std::isfinite(msg.width_m) || msg.width_m < 0.0) {
    *error = "gripper state width " + std::to_string(msg.width_m) + " m is not a finite, non-negative number";
    return false;
  }
  if (!std::isfinite(t_s)) {
    *error = "gripper state stamp is not finite";
    return false;
  }
  *state = rg_gripper_state{};
  state->stamp_s = t_s;
  state->width_m = msg.width_m;
  state->moving = msg.moving;
  state->holding = msg.holding;
  return true;
}

GripperCommand gripper_command_from_output(const rg_planner_output& out) {
  GripperCommand c;
  c.command = out.gripper_command >= RG_GRIPPER_NONE && out.gripper_command <= RG_GRIPPER_CLOSE
                  ? static_cast<std::uint8_t>(out.gripper_command)
                  : static_cast<std::uint8_t>(GripperCommand::NONE);  // a value this build does not know
  c.width_m = out.gripper_width_m;
  c.speed_m_s = out.gripper_speed_m_s;
  c.force_n = out.gripper_force_n;
  c.attempt = out.attempt;
  return c;
}

bool same_gripper_command(const GripperCommand& a, const GripperCommand& b) {
  return a.command == b.command && a.width_m == b.width_m && a.speed_m_s == b.speed_m_s && a.force_n == b.force_n &&
         a.attempt == b.attempt;
}

const char* gripper_command_name(std::uint8_t command) {
  switch (command) {
    case GripperCommand::NONE: return "none";
    case GripperCommand::OPEN: return "open";
    case GripperCommand::CLOSE: return "close";
    default: return "unknown";
  }
}

}  // namespace reactive_grasp_ros
