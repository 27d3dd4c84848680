// The command topic for a trajectory controller (the node's command_mode "trajectory"): the 1 kHz
// stream as trajectory_msgs/JointTrajectory for ros_controllers' joint_trajectory_controller,
// which executes timestamped points on the robot's own clock. A message holds the sample just
// emitted and the stream's whole future if no command came (rg_interpolator_preview): it always
// ends at rest inside the limits, so a late or lost message leaves the controller on a smooth stop,
// never on a held velocity. One is sent after a command changed the future (a setpoint, a stop; the
// node sends one per wake-up of its 1 kHz thread), stamped `lead` ahead of the sample's time: a
// delivery delay up to the lead reaches no joint.
//
// It starts `overlap` samples before the last one, with the samples the stream emitted since: the
// controller switches to a new message at its first point, and whichever earlier message it still
// follows agrees with the stream there as long as the first command it has not seen is no older
// than the overlap. That matters: joint_trajectory_controller subscribes with a queue of one, so a
// message that the next one overtakes before the controller's callback ran is dropped silently;
// had the next message started at its own command, the controller would jump from the older
// message's future to the newer one's there (a velocity step of their difference).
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
  /// `horizon` samples of future per message, each starting `overlap` (at least 1) samples before
  /// the last one emitted. Allocates; the stream starts at rest at `q0_rad`.
  TrajectoryCommand(const std::vector<std::string>& joint_names, double dt_s, std::size_t horizon, std::size_t overlap,
                    const double* q0_rad);

  /// One emitted sample (dof values): advances the position of the stream by the trapezoid rule.
  void advance(const double* qd_rad_s) noexcept;

  /// The message for the stream's current state, whose last sample (the one advance() took last)
  /// is due at `stamp`: the `overlap` samples before it (the first at time_from_start 0, the header
  /// stamped `overlap` periods before `stamp`), the last one, then `stream`'s preview. Returns
  /// false (and leaves the message) if the preview failed.
  bool build(RealtimeStream& stream, const ros::Time& stamp);

  std::size_t overlap() const noexcept { return overlap_; }

  const trajectory_msgs::JointTrajectory& message() const noexcept { return msg_; }
  /// Whether the last message's future ended at rest (false: the horizon was too short).
  bool ends_at_rest() const noexcept { return ends_at_rest_; }

 private:
  std::size_t dof_;
  double dt_s_;
  std::size_t overlap_;
  // The last overlap + 1 samples and the stream's position at each (trapezoidal integral), a ring
  // of dof-sized rows; `newest_` is the row of the last one.
  std::vector<double> q_hist_rad_, qd_hist_rad_s_, future_;
  std::size_t newest_ = 0;
  trajectory_msgs::JointTrajectory msg_;
  bool ends_at_rest_ = true;
};

}  // namespace reactive_grasp_ros
