#include "reactive_grasp_ros/gripper_link.h"

#include <utility>

namespace reactive_grasp_ros {

#ifdef REACTIVE_GRASP_ROS_HAVE_CONTROL_MSGS
control_msgs::GripperCommand to_control_msgs(const GripperCommand& cmd) {
  control_msgs::GripperCommand c;
  c.position = cmd.command == GripperCommand::CLOSE ? 0.0 : 0.5 * cmd.width_m;
  c.max_effort = cmd.command == GripperCommand::CLOSE ? cmd.force_n : 0.0;
  return c;
}
#endif

GripperLink::GripperLink(const WrapperParams& p, const rg_config& core, GraspSession& session, ros::NodeHandle& nh,
                         ros::NodeHandle& pnh, const std::string& prefix, std::string log_name)
    : params_(p), session_(session), log_name_(std::move(log_name)), tracker_(holding_rule(p)) {
  const std::string problem = gripper_config_problem(p, core, prefix);
  if (!problem.empty()) throw ParamError(problem);
  if (!p.gripper_enabled) {
    description_ = "gripper off";
    return;
  }
  command_pub_ = pnh.advertise<GripperCommand>("gripper_command", 10, /*latch=*/true);
#ifdef REACTIVE_GRASP_ROS_HAVE_CONTROL_MSGS
  control_msgs_pub_ = pnh.advertise<control_msgs::GripperCommand>("gripper_command_position", 10, /*latch=*/true);
#endif
  // Gripper states come at tens of Hz; TCP_NODELAY as for the joint states.
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  if (p.gripper_state_source == "topic") {
    state_sub_ = pnh.subscribe("gripper_state", 20, &GripperLink::on_gripper_state, this, hints);
    description_ = "gripper commands on " + command_pub_.getTopic() + ", its state from " + state_sub_.getTopic();
  } else {
    state_sub_ = nh.subscribe(finger_joint_state_topic(p), 20, &GripperLink::on_finger_joints, this, hints);
    description_ = "gripper commands on " + command_pub_.getTopic() + ", its state from " + state_sub_.getTopic() +
                   " (" + p.gripper_finger_joint1 + " + " + p.gripper_finger_joint2 + ")";
  }
}

double GripperLink::state_time(const ros::Time& stamp) const {
  return session_.controller_time(stamp_or_now(stamp, ros::Time::now()));
}

void GripperLink::report(const rg_gripper_state& state) {
  const std::string refused = session_.set_gripper_state(state);
  if (!refused.empty()) ROS_WARN_THROTTLE(1.0, "%s: gripper state: %s", log_name_.c_str(), refused.c_str());
}

void GripperLink::on_finger_joints(const sensor_msgs::JointState::ConstPtr& msg) {
  double width = 0.0;
  std::string error;
  if (!finger_width(*msg, params_.gripper_finger_joint1, params_.gripper_finger_joint2, &width, &error)) {
    if (!error.empty()) {
      session_.reject_gripper_state();
      ROS_WARN_THROTTLE(1.0, "%s: gripper state dropped: %s", log_name_.c_str(), error.c_str());
    }
    return;  // no finger joints in this message (an arm-only joint state)
  }
  rg_gripper_state state{};
  {
    std::lock_guard<std::mutex> lock(mutex_);
    state = tracker_.update(state_time(msg->header.stamp), width);
  }
  report(state);
}

void GripperLink::on_gripper_state(const GripperState::ConstPtr& msg) {
  rg_gripper_state state{};
  std::string error;
  if (!gripper_state_from_msg(*msg, state_time(msg->header.stamp), &state, &error)) {
    session_.reject_gripper_state();
    ROS_WARN_THROTTLE(1.0, "%s: gripper state dropped: %s", log_name_.c_str(), error.c_str());
    return;
  }
  report(state);
}

void GripperLink::on_planner_output(const rg_planner_output& out) {
  if (!params_.gripper_enabled) return;
  GripperCommand cmd = gripper_command_from_output(out);
  if (cmd.command == GripperCommand::NONE || same_gripper_command(cmd, last_command_)) return;
  cmd.header.stamp = ros::Time::now();
  cmd.header.frame_id = params_.base_link;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    tracker_.on_command(cmd);
  }
  command_pub_.publish(cmd);
#ifdef REACTIVE_GRASP_ROS_HAVE_CONTROL_MSGS
  control_msgs_pub_.publish(to_control_msgs(cmd));
#endif
  last_command_ = cmd;
  ROS_INFO("%s: gripper %s (width %.3f m, speed %.3f m/s, force %.1f N), attempt %u", log_name_.c_str(),
           gripper_command_name(cmd.command), cmd.width_m, cmd.speed_m_s, cmd.force_n, cmd.attempt);
}

}  // namespace reactive_grasp_ros
