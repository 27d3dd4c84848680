// The simulated Franka Hand, shared by sim_robot_node and sim_hw_node: two coupled fingers (one
// motor, panda_finger_joint1 = panda_finger_joint2 = width / 2), 0..80 mm between them, the width
// moving at the commanded speed capped at the hand's (0.1 m/s of width, 50 mm/s per finger: the
// Franka Hand's datasheet; franka_gripper's Move/Grasp take the width's speed).
//
//   OPEN  width w, speed v: the width goes to w (clamped to [0, max]); an object held is released.
//   CLOSE speed v:          the width goes to 0, unless an object is between the fingers when the
//                           closing width reaches the object's width: then the fingers stall there
//                           (the object is held, until the next OPEN).
//
// Whether an object is between the fingers is the caller's (the tool within the simulated
// object's extent, object_between_fingers() below), asked while the fingers close. Slip is not
// modelled: a held object stays held until OPEN. Header-only, allocation-free.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>

#include <tf2/LinearMath/Transform.h>
#include <urdf/model.h>

namespace reactive_grasp_ros {

class SimHand {
 public:
  enum class Command : std::uint8_t { kNone = 0, kOpen = 1, kClose = 2 };  // GripperCommand.msg's values

  static constexpr double kMaxWidthM = 0.08;       ///< Franka Hand stroke
  static constexpr double kMaxSpeedMS = 0.1;       ///< width speed
  static constexpr double kDefaultSpeedMS = 0.05;  ///< when a command gives none (0 or not finite)

  explicit SimHand(double width_m = kMaxWidthM) : width_m_(clamp_width(width_m)), target_m_(width_m_) {}

  /// A new command (NONE keeps the current one). Returns false, changing nothing, for a
  /// non-finite width of an OPEN.
  bool command(Command c, double width_m, double speed_m_s) {
    if (c == Command::kNone) return true;
    if (c == Command::kOpen && !std::isfinite(width_m)) return false;
    speed_m_s_ = std::isfinite(speed_m_s) && speed_m_s > 0.0 ? std::min(speed_m_s, kMaxSpeedMS) : kDefaultSpeedMS;
    command_ = c;
    if (c == Command::kOpen) {
      target_m_ = clamp_width(width_m);
      holding_ = false;  // the object is released
    } else {
      target_m_ = 0.0;
    }
    return true;
  }

  /// True while the fingers close and have not stalled on an object: the caller then says
  /// whether an object is between them (step()'s argument).
  bool closing() const { return command_ == Command::kClose && !holding_ && width_m_ > 0.0; }

  /// One step of `dt_s`. `object_width_m`: the width of the object between the fingers now, or
  /// a negative / non-finite value when there is none (only read while closing()).
  void step(double dt_s, double object_width_m) {
    const double before = width_m_;
    if (!holding_) {
      const double max_step = speed_m_s_ * dt_s;
      const double next = width_m_ + std::min(std::max(target_m_ - width_m_, -max_step), max_step);
      const bool object = std::isfinite(object_width_m) && object_width_m >= 0.0;
      if (command_ == Command::kClose && object && width_m_ >= object_width_m && next <= object_width_m) {
        width_m_ = object_width_m;  // stalled on the object
        holding_ = true;
      } else {
        width_m_ = next;
      }
    }
    width_speed_m_s_ = dt_s > 0.0 ? (width_m_ - before) / dt_s : 0.0;
  }

  double width_m() const { return width_m_; }
  double width_speed_m_s() const { return width_speed_m_s_; }
  double finger_position_m() const { return 0.5 * width_m_; }
  bool holding() const { return holding_; }
  Command last_command() const { return command_; }

 private:
  static double clamp_width(double w) { return std::min(std::max(w, 0.0), kMaxWidthM); }

  double width_m_, target_m_;
  double speed_m_s_ = kDefaultSpeedMS;
  double width_speed_m_s_ = 0.0;
  bool holding_ = false;
  Command command_ = Command::kNone;
};

/// The simulated object: a box of `size_m` (its own axes) at `base_T_object`.
struct SimObject {
  tf2::Transform base_T_object = tf2::Transform::getIdentity();
  std::array<double, 3> size_m{{0.05, 0.05, 0.05}};
};

/// The width the fingers close to on `object` when the tool is within its extent (the tool
/// frame's origin inside the box), else -1. The fingers close along the tool's y axis: the width
/// is the box's size along its axis most aligned with it.
inline double object_between_fingers(const tf2::Transform& base_T_tool, const SimObject& object) {
  const tf2::Transform object_T_tool = object.base_T_object.inverseTimes(base_T_tool);
  const tf2::Vector3 p = object_T_tool.getOrigin();
  for (int i = 0; i < 3; ++i) {
    if (!(std::fabs(p[i]) <= 0.5 * object.size_m[static_cast<std::size_t>(i)])) return -1.0;
  }
  const tf2::Vector3 finger_axis = object_T_tool.getBasis().getColumn(1);
  int best = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::fabs(finger_axis[i]) > std::fabs(finger_axis[best])) best = i;
  }
  return object.size_m[static_cast<std::size_t>(best)];
}

/// parent_T_child of joint `j` at position `q` (its origin, then its motion).
inline tf2::Transform joint_transform(const urdf::Joint& j, double q) {
  const urdf::Pose& o = j.parent_to_joint_origin_transform;
  const tf2::Transform origin(tf2::Quaternion(o.rotation.x, o.rotation.y, o.rotation.z, o.rotation.w),
                              tf2::Vector3(o.position.x, o.position.y, o.position.z));
  const tf2::Vector3 axis(j.axis.x, j.axis.y, j.axis.z);
  tf2::Transform motion = tf2::Transform::getIdentity();
  if (j.type == urdf::Joint::PRISMATIC) {
    motion.setOrigin(axis * q);
  } else if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS) {
    motion.setRotation(tf2::Quaternion(axis, q));
  }
  return origin * motion;
}

/// base_T_tip of `urdf` at the joint positions `q` (a missing joint is at 0): the chain from
/// `tip` up to `base`. False when `tip` does not hang below `base`.
inline bool urdf_forward_kinematics(const urdf::Model& urdf, const std::string& base, const std::string& tip,
                                    const std::map<std::string, double>& q, tf2::Transform* base_T_tip) {
  tf2::Transform t = tf2::Transform::getIdentity();
  urdf::LinkConstSharedPtr link = urdf.getLink(tip);
  while (link && link->name != base) {
    const urdf::JointConstSharedPtr j = link->parent_joint;
    if (!j) return false;
    const auto it = q.find(j->name);
    t = joint_transform(*j, it != q.end() ? it->second : 0.0) * t;
    link = urdf.getLink(j->parent_link_name);
  }
  if (!link) return false;
  *base_T_tip = t;
  return true;
}

}  // namespace reactive_grasp_ros
