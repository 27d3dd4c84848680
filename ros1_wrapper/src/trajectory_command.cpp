#include "reactive_grasp_ros/trajectory_command.h"

#include <algorithm>
#include <stdexcept>

namespace reactive_grasp_ros {

TrajectoryCommand::TrajectoryCommand(const std::vector<std::string>& joint_names, double dt_s, std::size_t horizon,
                                     std::size_t overlap, const double* q0_rad)
    : dof_(joint_names.size()),
      dt_s_(dt_s),
      overlap_(overlap),
      q_hist_rad_((overlap + 1) * joint_names.size()),
      qd_hist_rad_s_((overlap + 1) * joint_names.size(), 0.0),
      future_(horizon * joint_names.size(), 0.0) {
  if (overlap_ < 1) throw std::invalid_argument("TrajectoryCommand: overlap must be at least one sample");
  // At rest at q0 for as long as the history reaches back.
  for (std::size_t r = 0; r <= overlap_; ++r) std::copy(q0_rad, q0_rad + dof_, &q_hist_rad_[r * dof_]);
  msg_.joint_names = joint_names;
  msg_.points.reserve(horizon + overlap_ + 1);
}

void TrajectoryCommand::advance(const double* qd_rad_s) noexcept {
  const std::size_t prev = newest_;
  newest_ = (newest_ + 1) % (overlap_ + 1);
  const double* q_prev = &q_hist_rad_[prev * dof_];
  const double* qd_prev = &qd_hist_rad_s_[prev * dof_];
  double* q = &q_hist_rad_[newest_ * dof_];
  double* qd = &qd_hist_rad_s_[newest_ * dof_];
  for (std::size_t i = 0; i < dof_; ++i) {
    q[i] = q_prev[i] + 0.5 * (qd_prev[i] + qd_rad_s[i]) * dt_s_;
    qd[i] = qd_rad_s[i];
  }
}

bool TrajectoryCommand::build(RealtimeStream& stream, const ros::Time& stamp) {
  rg_stream_state state = RG_STREAM_STOPPED;
  const std::size_t n = stream.preview(future_.data(), future_.size() / dof_, &state);
  if (n == 0) return false;
  ends_at_rest_ = state == RG_STREAM_STOPPED;
  const std::size_t h = overlap_ + 1;  // history points, the last sample included
  msg_.header.stamp = stamp - ros::Duration(static_cast<double>(overlap_) * dt_s_);
  msg_.points.resize(h + n);
  // The oldest row of the ring follows the newest.
  for (std::size_t k = 0; k < h; ++k) {
    const std::size_t row = (newest_ + 1 + k) % h;
    msg_.points[k].positions.assign(&q_hist_rad_[row * dof_], &q_hist_rad_[row * dof_] + dof_);
    msg_.points[k].velocities.assign(&qd_hist_rad_s_[row * dof_], &qd_hist_rad_s_[row * dof_] + dof_);
  }
  for (std::size_t k = h; k < h + n; ++k) {
    const std::vector<double>& q_before = msg_.points[k - 1].positions;
    const std::vector<double>& v_before = msg_.points[k - 1].velocities;
    const double* v = &future_[(k - h) * dof_];
    trajectory_msgs::JointTrajectoryPoint& p = msg_.points[k];
    p.positions.resize(dof_);
    for (std::size_t i = 0; i < dof_; ++i) p.positions[i] = q_before[i] + 0.5 * (v_before[i] + v[i]) * dt_s_;
    p.velocities.assign(v, v + dof_);
  }
  for (std::size_t k = 0; k < h + n; ++k) {
    msg_.points[k].accelerations.clear();
    msg_.points[k].time_from_start = ros::Duration(static_cast<double>(k) * dt_s_);
  }
  return true;
}

}  // namespace reactive_grasp_ros
