#include "reactive_grasp_ros/trajectory_command.h"

namespace reactive_grasp_ros {

TrajectoryCommand::TrajectoryCommand(const std::vector<std::string>& joint_names, double dt_s, std::size_t horizon,
                                     const double* q0_rad)
    : dof_(joint_names.size()),
      dt_s_(dt_s),
      q_prev_rad_(q0_rad, q0_rad + joint_names.size()),
      qd_prev_rad_s_(joint_names.size(), 0.0),
      q_rad_(q_prev_rad_),
      qd_rad_s_(joint_names.size(), 0.0),
      future_(horizon * joint_names.size(), 0.0) {
  msg_.joint_names = joint_names;
  msg_.points.reserve(horizon + 2);
}

void TrajectoryCommand::advance(const double* qd_rad_s) noexcept {
  q_prev_rad_.swap(q_rad_);
  qd_prev_rad_s_.swap(qd_rad_s_);
  for (std::size_t i = 0; i < dof_; ++i) {
    q_rad_[i] = q_prev_rad_[i] + 0.5 * (qd_prev_rad_s_[i] + qd_rad_s[i]) * dt_s_;
    qd_rad_s_[i] = qd_rad_s[i];
  }
}

bool TrajectoryCommand::build(RealtimeStream& stream, const ros::Time& stamp) {
  rg_stream_state state = RG_STREAM_STOPPED;
  const std::size_t n = stream.preview(future_.data(), future_.size() / dof_, &state);
  if (n == 0) return false;
  ends_at_rest_ = state == RG_STREAM_STOPPED;
  msg_.header.stamp = stamp - ros::Duration(dt_s_);
  msg_.points.resize(n + 2);
  msg_.points[0].positions = q_prev_rad_;
  msg_.points[0].velocities = qd_prev_rad_s_;
  msg_.points[1].positions = q_rad_;
  msg_.points[1].velocities = qd_rad_s_;
  for (std::size_t k = 2; k < n + 2; ++k) {
    const std::vector<double>& q_before = msg_.points[k - 1].positions;
    const std::vector<double>& v_before = msg_.points[k - 1].velocities;
    const double* v = &future_[(k - 2) * dof_];
    trajectory_msgs::JointTrajectoryPoint& p = msg_.points[k];
    p.positions.resize(dof_);
    for (std::size_t i = 0; i < dof_; ++i) p.positions[i] = q_before[i] + 0.5 * (v_before[i] + v[i]) * dt_s_;
    p.velocities.assign(v, v + dof_);
  }
  for (std::size_t k = 0; k < n + 2; ++k) {
    msg_.points[k].accelerations.clear();
    msg_.points[k].time_from_start = ros::Duration(static_cast<double>(k) * dt_s_);
  }
  return true;
}

}  // namespace reactive_grasp_ros
