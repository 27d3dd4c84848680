// Checks of incoming poses before they reach the core (which rejects them too, with less
// context): finite values and a unit quaternion.
#pragma once

#include <cmath>
#include <string>

#include <geometry_msgs/Pose.h>

namespace reactive_grasp_ros {

/// "" if `pose` is usable as a grasp target; else why not. The quaternion must have a norm
/// within `quat_tolerance` of 1 (the core's tolerance is 1e-3); it is not renormalised, because a
/// far-from-unit quaternion is a sign of a broken publisher rather than of rounding.
inline std::string check_pose(const geometry_msgs::Pose& pose, double quat_tolerance = 1e-3) {
  const auto& p = pose.position;
  const auto& q = pose.orientation;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return "position is not finite";
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w)) {
    return "orientation is not finite";
  }
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (std::fabs(norm - 1.0) > quat_tolerance) {
    return "orientation quaternion has norm " + std::to_string(norm) + " (must be 1)";
  }
  return "";
}

}  // namespace reactive_grasp_ros
