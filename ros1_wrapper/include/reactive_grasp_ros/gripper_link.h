// The gripper's ROS side of the pick phases, as reactive_grasp_node and the ros_control
// plugin JointVelocityController both run it (one implementation: the two cannot drift):
//
//   out: ~gripper_command (reactive_grasp_ros/GripperCommand, latched), the planner output's
//        gripper fields whenever they change (a level; NONE is never sent); where control_msgs
//        was found at build time (REACTIVE_GRASP_ROS_HAVE_CONTROL_MSGS), the same command also
//        as a control_msgs/GripperCommand on ~gripper_command_position (latched): position = half
//        the opening (the finger joint of a two-finger hand, franka_gripper's gripper_action
//        convention), 0 for CLOSE; max_effort = the grasp force (CLOSE) or 0 (OPEN);
//   in:  gripper/state_source joint_states: the finger joints of finger_joint_state_topic(), moving
//        and holding by the rule of gripper.h (FingerStateTracker); topic: GripperState on
//        ~gripper_state, taken as given. Either way GraspSession::set_gripper_state
//        (rg_controller_set_gripper_state), a broken message refused and counted.
//
// Threads: the state callbacks run on the caller's spinner threads, on_planner_output on the
// planner thread; the tracker they share has its own mutex. Nothing here is for a real-time loop
// (the plugin's update() never calls it).
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/GripperCommand.h"
#include "reactive_grasp_ros/GripperState.h"
#include "reactive_grasp_ros/grasp_session.h"
#include "reactive_grasp_ros/gripper.h"
#include "reactive_grasp_ros/parameters.h"
#ifdef REACTIVE_GRASP_ROS_HAVE_CONTROL_MSGS
#include <control_msgs/GripperCommand.h>
#endif

namespace reactive_grasp_ros {

#ifdef REACTIVE_GRASP_ROS_HAVE_CONTROL_MSGS
/// The control_msgs form of a gripper command (see the file comment).
control_msgs::GripperCommand to_control_msgs(const GripperCommand& cmd);
#endif

class GripperLink {
 public:
  /// Checks the parameters against the core's configuration (gripper_config_problem: throws
  /// ParamError with the reason); with gripper/enabled, advertises `pnh`'s gripper_command and
  /// subscribes the state source (the finger joints' topic on `nh`, or `pnh`'s gripper_state).
  /// Reports go to `session`, which must outlive this. `log_name` starts each log line.
  GripperLink(const WrapperParams& p, const rg_config& core, GraspSession& session, ros::NodeHandle& nh,
              ros::NodeHandle& pnh, const std::string& prefix, std::string log_name);
  GripperLink(const GripperLink&) = delete;
  GripperLink& operator=(const GripperLink&) = delete;

  /// Planner thread, after a cycle that planned (`out` valid): publishes the core's gripper
  /// command when it changed (and tells the holding rule which command is under way).
  void on_planner_output(const rg_planner_output& out);

  /// "gripper commands on <topic>, its state from <topic> (...)" or "gripper off", for the log.
  const std::string& description() const { return description_; }

 private:
  void on_finger_joints(const sensor_msgs::JointState::ConstPtr& msg);
  void on_gripper_state(const GripperState::ConstPtr& msg);
  /// The controller time of a state's stamp (zero or ahead of now: now, as for targets).
  double state_time(const ros::Time& stamp) const;
  void report(const rg_gripper_state& state);

  WrapperParams params_;
  GraspSession& session_;
  std::string log_name_, description_;
  std::mutex mutex_;  // the tracker: state callbacks and the planner's commands
  FingerStateTracker tracker_;
  GripperCommand last_command_;  // planner thread only
  ros::Publisher command_pub_;
  ros::Publisher control_msgs_pub_;  // ~gripper_command_position, where control_msgs was found
  // Last: unsubscribed first when destroyed, before what the callbacks use.
  ros::Subscriber state_sub_;
};

}  // namespace reactive_grasp_ros
