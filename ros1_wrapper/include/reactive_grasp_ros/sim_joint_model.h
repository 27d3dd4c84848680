// The simulated Panda's joints, shared by sim_robot_node (commands from a topic) and sim_hw_node
// (a ros_control RobotHW): commanded joint velocities tracked through a first-order lag,
//   qd += (cmd - qd)(1 - exp(-dt/lag)),   q += qd dt,
// with q clamped at the URDF's position limits (where the velocity is zeroed, as the robot's own
// limits would stop it). Header-only and allocation-free after construction.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include <ros/node_handle.h>
#include <urdf/model.h>

namespace reactive_grasp_ros {

struct SimJointModel {
  std::vector<std::string> names;
  std::vector<double> q, qd, cmd;
  std::vector<double> q_min, q_max;  ///< position limits (±1e9 where none)

  /// `n` joints at `q0`, at rest, without position limits.
  SimJointModel(std::vector<std::string> joint_names, std::vector<double> q0)
      : names(std::move(joint_names)), q(std::move(q0)) {
    const std::size_t n = names.size();
    qd.assign(n, 0.0);
    cmd.assign(n, 0.0);
    q_min.assign(n, -1e9);
    q_max.assign(n, 1e9);
  }

  /// The joints from a simulator's private parameters: ~joint_names (default panda_joint1..7) at
  /// ~initial_positions (default franka_ros' "ready" pose). Throws std::invalid_argument when the
  /// two lengths differ.
  static SimJointModel from_params(const ros::NodeHandle& pnh) {
    std::vector<std::string> names;
    std::vector<double> q0;
    pnh.param<std::vector<std::string>>("joint_names", names,
                                        {"panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4", "panda_joint5",
                                         "panda_joint6", "panda_joint7"});
    pnh.param<std::vector<double>>("initial_positions", q0, {0.0, -M_PI_4, 0.0, -3.0 * M_PI_4, 0.0, M_PI_2, M_PI_4});
    if (q0.size() != names.size()) {
      throw std::invalid_argument("~initial_positions must have one entry per ~joint_names entry");
    }
    return SimJointModel(std::move(names), std::move(q0));
  }

  /// Position limits from the URDF (continuous joints stay unlimited). False, with the joint's
  /// name in `*missing`, when a joint is not in it.
  bool set_limits(const urdf::Model& urdf, std::string* missing) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto j = urdf.getJoint(names[i]);
      if (!j) {
        *missing = names[i];
        return false;
      }
      if (j->limits && j->type != urdf::Joint::CONTINUOUS) {
        q_min[i] = j->limits->lower;
        q_max[i] = j->limits->upper;
      }
    }
    return true;
  }

  /// The lag's factor for a step of `dt_s` (1: no lag).
  static double lag_factor(double dt_s, double lag_s) { return lag_s > 0.0 ? 1.0 - std::exp(-dt_s / lag_s) : 1.0; }

  /// One step of `dt_s` toward the commands `c` (cmd when null); returns the index of a joint that
  /// hit a position limit in this step, or -1.
  int step(double dt_s, double lag_factor, const double* c = nullptr) {
    int hit = -1;
    for (std::size_t i = 0; i < q.size(); ++i) {
      qd[i] += ((c != nullptr ? c[i] : cmd[i]) - qd[i]) * lag_factor;
      q[i] += qd[i] * dt_s;
      if (q[i] < q_min[i] || q[i] > q_max[i]) {
        q[i] = std::min(std::max(q[i], q_min[i]), q_max[i]);
        qd[i] = 0.0;
        hit = static_cast<int>(i);
      }
    }
    return hit;
  }
};

}  // namespace reactive_grasp_ros
