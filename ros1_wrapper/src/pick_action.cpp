#include "reactive_grasp_ros/pick_action.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace reactive_grasp_ros {

std::string pick_failed_line(const std::string& reason) {
  const std::string prefix = "pick failed";
  return reason.rfind(prefix, 0) == 0 ? reason : prefix + ": " + reason;  // the core's text may say it already
}

PickOutcome pick_outcome(const Status& status, bool grasp_event, bool pick_enabled) {
  PickOutcome o;
  if (status.phase == Status::PHASE_DONE || status.stop_reason == Status::STOP_PICK_DONE) {
    o = {true, true, "pick done"};
  } else if (status.phase == Status::PHASE_FAILED || status.stop_reason == Status::STOP_PICK_FAILED) {
    o = {true, false, status.stop_reason_text.empty() ? std::string("the pick failed") : status.stop_reason_text};
  } else if (!pick_enabled && (grasp_event || status.grasped)) {
    o = {true, true, "grasp event (pick_enabled is false: the hand is not closed)"};
  } else if (status.aborted) {
    o = {true, false, "stopped by ~abort"};
  }
  return o;
}

PickActionServer::PickActionServer(ros::NodeHandle& pnh, GraspSession& session, bool pick_enabled,
                                   TargetSink set_target, std::string log_name)
    : session_(session),
      pick_enabled_(pick_enabled),
      set_target_(std::move(set_target)),
      log_name_(std::move(log_name)),
      server_(pnh, "pick", false) {
  server_.start();
}

PickActionServer::~PickActionServer() { server_.shutdown(); }

double PickActionServer::before_cycle() {
  if (server_.isNewGoalAvailable()) {
    accept_goal();  // the active goal, if any, is preempted by actionlib
  } else if (active_ && server_.isPreemptRequested()) {
    session_.stop();
    PickResult r;
    r.reason = "cancelled";
    r.duration = (ros::WallTime::now() - goal_start_).toSec();
    server_.setPreempted(r, r.reason);
    active_ = false;
    ROS_INFO("%s: pick goal cancelled: stopping smoothly", log_name_.c_str());
  }
  if (active_ && !server_.isActive()) active_ = false;
  return active_ ? speed_scale_ : 1.0;
}

void PickActionServer::accept_goal() {
  const auto goal = server_.acceptNewGoal();
  active_ = false;
  if (!goal) return;
  const auto reject = [&](const std::string& why) {
    PickResult r;
    r.reason = why;
    server_.setAborted(r, why);
    ROS_WARN("%s: pick goal refused: %s", log_name_.c_str(), why.c_str());
  };
  if (!(std::isfinite(goal->timeout) && goal->timeout >= 0.0)) {
    return reject("timeout must be finite and >= 0 s (0: no limit), got " + std::to_string(goal->timeout));
  }
  if (!(std::isfinite(goal->speed_scale) && goal->speed_scale >= 0.0 && goal->speed_scale <= 1.0)) {
    return reject("speed_scale must be in [0, 1] (0: 1), got " + std::to_string(goal->speed_scale));
  }
  session_.clear_target();  // a new object: forget the last one's target, path and grasp latch
  const bool has_object = !goal->object.header.frame_id.empty();
  if (has_object) {
    const std::string refused = set_target_(goal->object);
    if (!refused.empty()) return reject("the goal's object pose was refused: " + refused);
  }
  session_.start();
  active_ = true;
  armed_ = false;
  speed_scale_ = goal->speed_scale > 0.0 ? goal->speed_scale : 1.0;
  timeout_s_ = goal->timeout;
  goal_start_ = ros::WallTime::now();
  last_phase_ = 255;
  last_attempt_ = 0;
  const std::string object =
      has_object ? "the object in " + goal->object.header.frame_id + ", then ~target" : "the object's poses on ~target";
  const std::string timeout = timeout_s_ > 0.0 ? std::to_string(timeout_s_) + " s" : "none";
  ROS_INFO("%s: pick goal accepted (%s, timeout %s, speed scale %.2f)", log_name_.c_str(), object.c_str(),
           timeout.c_str(), speed_scale_);
}

void PickActionServer::finish(bool done, const PickResult& result) {
  if (done) {
    server_.setSucceeded(result, result.reason);
  } else {
    server_.setAborted(result, result.reason);
  }
  active_ = false;
}

void PickActionServer::on_cycle(const Status& status, bool grasp_event) {
  // The log lines, once per pick, with or without a goal.
  if (status.phase != logged_phase_) {
    if (status.phase == Status::PHASE_DONE) {
      ROS_INFO("%s: pick done (attempt %u)", log_name_.c_str(), status.attempt);
    } else if (status.phase == Status::PHASE_FAILED) {
      ROS_WARN("%s: %s", log_name_.c_str(), pick_failed_line(status.stop_reason_text).c_str());
    }
    logged_phase_ = status.phase;
  }
  if (!active_) return;
  const ros::WallTime now = ros::WallTime::now();
  PickResult r;
  r.stop_reason = status.stop_reason;
  r.attempts = status.attempt;
  r.duration = (now - goal_start_).toSec();
  if (timeout_s_ > 0.0 && r.duration > timeout_s_) {
    session_.stop();
    char why[160];
    std::snprintf(why, sizeof why, "timeout after %.1f s (phase %s, attempt %u)", timeout_s_, status.phase_name.c_str(),
                  status.attempt);
    r.reason = why;
    finish(false, r);
    ROS_WARN("%s: %s", log_name_.c_str(), pick_failed_line(why).c_str());
    return;
  }
  const PickOutcome outcome = pick_outcome(status, grasp_event, pick_enabled_);
  if (!armed_) {
    // A status computed before the goal cleared the target and started the controller may still
    // show the last pick's end (or ~abort): this goal's statuses begin with one that is started.
    if (outcome.ended || !status.started) return;
    armed_ = true;
  }
  if (status.phase != last_phase_ || status.attempt != last_attempt_ || (now - last_feedback_).toSec() >= 0.1) {
    PickFeedback f;
    f.phase = status.phase;
    f.phase_name = status.phase_name;
    f.attempt = status.attempt;
    f.distance_to_target = status.distance_to_target;
    f.speed_scale = status.velocity_scale;
    server_.publishFeedback(f);
    last_feedback_ = now;
    last_phase_ = status.phase;
    last_attempt_ = status.attempt;
  }
  if (outcome.ended) {
    r.done = outcome.done;
    r.reason = outcome.reason;
    finish(outcome.done, r);
  }
}

}  // namespace reactive_grasp_ros
