// The command topic for a trajectory controller (the node's command_mode "trajectory"): the 1 kHz
// stream as trajectory_msgs/JointTrajectory for ros_controllers' joint_trajectory_controller,
// which executes timestamped points on the robot's own clock. A message holds the sample just
// emitted and the stream's whole future if no command came (rg_interpolator_preview): it always
// ends at rest inside the limits, so a late or lost message leaves the controller on a smooth stop,
// never on a held velocity. One is sent whenever a command changed the future (a setpoint, a stop),
// stamped `lead` ahead of the sample's time: a delivery delay up to the lead reaches no joint. It
// starts at the sample before the command's first (the last one the previous message and this one
// share), so the controller's switch from one to the next happens where the two agree.
//
// Points carry positions and velocities and no accelerations: the controller then interpolates
// each 1 ms interval with a cubic, and positions that are the trapezoidal integral of the
// velocities make that cubic a quadratic whose velocity is the straight line between the two
// samples. Sampled at any phase, that velocity's finite differences are weighted means of the
// stream's own: inside the same limits.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <ros/time.h>
#include <trajectory_msgs/JointTrajectory.h>

#include "reactive_grasp_ros/realtime_stream.h"

namespace reactive_grasp_ros {

class TrajectoryCommand {
 public:
  /// `joint_names` in the chain's order (the controller's joints), samples `dt_s` apart, at most
  /// `horizon` samples of future per message. Allocates; the stream starts at rest at `q0_rad`.
  TrajectoryCommand(const std::vector<std::string>& joint_names, double dt_s, std::size_t horizon,
                    const double* q0_rad);

  /// One emitted sample (dof values): advances the position of the stream by the trapezoid rule.
  void advance(const double* qd_rad_s) noexcept;

  /// The message for the stream's current state, whose last sample (the one advance() took last)
  /// is due at `stamp`: the sample before it (time_from_start 0, the header stamped one period
  /// before `stamp`), the last one, then `stream`'s preview. Returns false (and leaves the message)
  /// if the preview failed.
  bool build(RealtimeStream& stream, const ros::Time& stamp);

  const trajectory_msgs::JointTrajectory& message() const noexcept { return msg_; }
  /// Whether the last message's future ended at rest (false: the horizon was too short).
  bool ends_at_rest() const noexcept { return ends_at_rest_; }

 private:
  std::size_t dof_;
  double dt_s_;
  // The last two samples and the stream's position at each (trapezoidal integral).
  std::vector<double> q_prev_rad_, qd_prev_rad_s_, q_rad_, qd_rad_s_, future_;
  trajectory_msgs::JointTrajectory msg_;
  bool ends_at_rest_ = true;
};

}  // namespace reactive_grasp_ros
