#include "reactive_grasp_ros/grasp_session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "reactive_grasp_ros/status.h"

namespace rg = reactive_grasp;

namespace reactive_grasp_ros {

std::string joint_state_age_problem(double age_s, double timeout_s) {
  if (!(age_s > timeout_s)) return "";
  char buf[128];
  std::snprintf(buf, sizeof buf, "joint state stale: last one %.3f s ago (timeout %.3f s)", age_s, timeout_s);
  return buf;
}

GraspSession::GraspSession(rg::Controller controller, const ros::Time& t0, bool autostart)
    : controller_(std::move(controller)), t0_(t0), started_(autostart) {
  if (!started_) controller_.request_stop();  // hold still until ~start
}

std::string GraspSession::set_target(const TargetInBase& target) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string error = target.error;
  if (target.ok) {
    const rg::Status s = controller_.try_set_target(controller_time(target.stamp), rg::base_frame, target.base_T_goal);
    if (s.ok()) {
      target_ok_ = true;
      ++targets_accepted_;
      return "";
    }
    error = std::string("the core refused it: ") + s.message();
  }
  target_ok_ = false;
  last_target_error_ = error;
  ++targets_rejected_;
  return error;
}

std::string GraspSession::set_gripper_state(const rg_gripper_state& state) {
  std::lock_guard<std::mutex> lock(mutex_);
  const rg::Status s = controller_.try_set_gripper_state(state);
  if (!s.ok()) {
    ++gripper_states_rejected_;
    return std::string("the core refused the gripper state: ") + s.message();
  }
  have_gripper_state_ = true;
  gripper_state_ = state;
  return "";
}

std::string GraspSession::set_external_force(const ForceInBase& force) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!force.ok) {
    ++forces_rejected_;
    last_force_error_ = force.error;
    return force.error;
  }
  pending_force_.stamp_s = controller_time(force.stamp);
  for (int i = 0; i < 3; ++i) pending_force_.base_force_n[i] = force.base_force_n[i];
  force_pending_ = true;
  return "";
}

void GraspSession::hand_over_force() {
  if (!force_pending_) return;
  force_pending_ = false;
  const rg::Status s = controller_.try_set_external_force(pending_force_);
  if (!s.ok()) {
    ++forces_rejected_;
    last_force_error_ = std::string("the core refused it: ") + s.message();
    return;
  }
  ++forces_accepted_;
  have_force_ = true;
  force_ = pending_force_;
}

void GraspSession::reject_gripper_state() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++gripper_states_rejected_;
}

std::string GraspSession::start() {
  std::lock_guard<std::mutex> lock(mutex_);
  (void)controller_.try_resume();
  started_ = true;
  aborted_ = false;
  return "started";
}

std::string GraspSession::stop() {
  std::lock_guard<std::mutex> lock(mutex_);
  (void)controller_.try_request_stop();  // the core ramps its setpoints to zero
  started_ = false;
  return "stopping smoothly; call ~start to resume";
}

std::string GraspSession::abort() {
  std::lock_guard<std::mutex> lock(mutex_);
  (void)controller_.try_request_stop();
  (void)controller_.try_clear_target();
  started_ = false;
  aborted_ = true;               // no setpoints until ~start: the stream's stop is not overridden
  abort_requested_.store(true);  // the next cycle sends the stream a stop
  grasped_ = false;
  return "aborted: ramping to zero now, target forgotten; call ~start to resume";
}

std::string GraspSession::clear_target() {
  std::lock_guard<std::mutex> lock(mutex_);
  (void)controller_.try_clear_target();
  grasped_ = false;
  return "target, path and grasp latch cleared";
}

rg::Status GraspSession::set_config(const rg_config& config) {
  std::lock_guard<std::mutex> lock(mutex_);
  return controller_.try_set_config(config);
}

rg_config GraspSession::config() {
  std::lock_guard<std::mutex> lock(mutex_);
  return controller_.config();
}

void GraspSession::paths(std::vector<double>* plus, std::size_t* n_plus, std::vector<double>* minus,
                         std::size_t* n_minus) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!controller_.try_path_plus(rg::Span<double>(plus->data(), plus->size()), *n_plus).ok()) *n_plus = 0;
  if (!controller_.try_path_minus(rg::Span<double>(minus->data(), minus->size()), *n_minus).ok()) *n_minus = 0;
}

void GraspSession::fill_session(double t_s, Status& status) {
  status.started = started_;
  status.aborted = aborted_;
  status.grasped = grasped_;
  status.target_ok = target_ok_;
  status.last_target_error = last_target_error_;
  status.targets_accepted = targets_accepted_;
  status.targets_rejected = targets_rejected_;
  status.gripper_width = have_gripper_state_ ? gripper_state_.width_m : -1.0;
  status.gripper_moving = have_gripper_state_ && gripper_state_.moving;
  status.gripper_holding = have_gripper_state_ && gripper_state_.holding;
  status.gripper_states_rejected = gripper_states_rejected_;
  status.external_force.x = have_force_ ? force_.base_force_n[0] : 0.0;
  status.external_force.y = have_force_ ? force_.base_force_n[1] : 0.0;
  status.external_force.z = have_force_ ? force_.base_force_n[2] : 0.0;
  status.external_force_age = have_force_ ? t_s - force_.stamp_s : -1.0;
  rg_config config{};
  status.external_force_fresh = have_force_ && controller_.try_get_config(config).ok() &&
                                std::fabs(t_s - force_.stamp_s) <= config.external_force_timeout_s;
  status.external_forces_accepted = forces_accepted_;
  status.external_forces_rejected = forces_rejected_;
  status.last_external_force_error = last_force_error_;
}

GraspSession::Cycle GraspSession::cycle(double t_s, const JointInput& joint, double speed_scale, RealtimeStream& stream,
                                        std::uint64_t overruns, Status& status, rg_planner_output& out) {
  Cycle c;
  const double scale = std::min(1.0, std::max(0.0, speed_scale));  // NaN -> 0
  status.speed_scale = scale;
  status.planner_ok = true;
  if (abort_requested_.exchange(false)) stream.send_stop();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    hand_over_force();  // before rg_controller_update, in this (the planner's) thread
  }
  if (!joint.problem.empty()) {
    // No trustworthy q: the core cannot plan. Ramp the stream to zero now (once).
    if (!stopped_for_joint_state_) stream.send_stop();
    stopped_for_joint_state_ = true;
    status.joint_state_ok = false;
    fill_held(RG_PHASE_STOPPING, joint.problem, status);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fill_session(t_s, status);
    }
    fill_stream(stream, overruns, status);
    return c;
  }
  stopped_for_joint_state_ = false;
  status.joint_state_ok = true;
  const std::size_t dof = stream.dof();
  bool aborted = false;
  rg::Status s;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    (void)controller_.try_set_speed_scale(scale);
    rg::PlannerOutput o;
    const rg::Span<const double> q(joint.q_rad, dof);
    s = joint.qd_rad_s != nullptr ? controller_.try_update(t_s, q, rg::Span<const double>(joint.qd_rad_s, dof), o)
                                  : controller_.try_update(t_s, q, o);
    if (s.ok()) {
      out = o;
      if (o.grasp_event) grasped_ = true;
    }
    aborted = aborted_;
    fill_session(t_s, status);
    if (!s.ok()) {
      // Keep the last setpoint: the stream ramps down by itself (stale_after_s) if this persists.
      status.planner_ok = false;
      fill_held(RG_PHASE_STOPPING, std::string("planner error: ") + s.message(), status);
    }
  }
  if (s.ok()) {
    c.planned = true;
    c.grasp_event = out.grasp_event;
    if (!aborted) stream.send_setpoint(out.qd_setpoint_rad_s, joint.q_rad);
    fill_from_output(out, status);
    if (!status.started && (out.stop_reason == RG_STOP_REQUESTED || status.aborted)) {
      status.stop_reason_text = status.aborted ? "aborted by ~abort: call ~start" : "stopped by ~stop: call ~start";
    }
  }
  fill_stream(stream, overruns, status);
  return c;
}

void GraspSession::waiting_status(double t_s, const std::string& problem, Status& status) {
  fill_held(RG_PHASE_IDLE, "waiting for a usable joint state: " + problem, status);
  status.joint_state_ok = false;
  status.planner_ok = true;
  status.stream_state = Status::STREAM_STOPPED;
  std::lock_guard<std::mutex> lock(mutex_);
  fill_session(t_s, status);
}

}  // namespace reactive_grasp_ros
