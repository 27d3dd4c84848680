// franka_gripper_bridge: the reactive grasp node's gripper command to franka_gripper's actions
// (franka_ros), and the gripper's state back (built only where franka_gripper's messages are
// found: CMakeLists.txt).
//
//   ~gripper_command (reactive_grasp_ros/GripperCommand, remap to /reactive_grasp/gripper_command)
//     OPEN  -> <action_ns>/move  {width_m, speed_m_s}
//     CLOSE -> <action_ns>/grasp {width_m (the expected object width), epsilon (~epsilon_inner,
//              ~epsilon_outer), speed_m_s, force_n}
//   <action_ns>/joint_states (franka_gripper_node's finger joints) -> ~gripper_state
//     (reactive_grasp_ros/GripperState: the node reads it with gripper/state_source "topic")
//
// holding = the last CLOSE's grasp action succeeded (libfranka: the fingers stopped within the
// epsilon of the width, under force), no OPEN since, and the measured width is above ~min_width
// and still within the grasp's band, width - epsilon_inner .. width + epsilon_outer (the gripper's
// own is_grasped rule: below it the object slipped out; above it the fingers were pushed open);
// moving = a goal is pending or active
// (a command not finished yet never reads as its outcome).
// A command arriving while the other action's goal is active cancels that goal first.
#include <cmath>
#include <memory>
#include <mutex>
#include <string>

#include <actionlib/client/simple_action_client.h>
#include <franka_gripper/GraspAction.h>
#include <franka_gripper/MoveAction.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include "reactive_grasp_ros/GripperCommand.h"
#include "reactive_grasp_ros/GripperState.h"
#include "reactive_grasp_ros/gripper.h"

namespace reactive_grasp_ros {
namespace {

class FrankaGripperBridge {
 public:
  FrankaGripperBridge(ros::NodeHandle& nh, ros::NodeHandle& pnh) {
    std::string ns;
    pnh.param<std::string>("action_ns", ns, "/franka_gripper");
    pnh.param<std::string>("finger_joint1", joint1_, "panda_finger_joint1");
    pnh.param<std::string>("finger_joint2", joint2_, "panda_finger_joint2");
    pnh.param("epsilon_inner", epsilon_inner_m_, epsilon_inner_m_);
    pnh.param("epsilon_outer", epsilon_outer_m_, epsilon_outer_m_);
    pnh.param("min_width", min_width_m_, min_width_m_);
    move_ = std::make_unique<actionlib::SimpleActionClient<franka_gripper::MoveAction>>(ns + "/move", true);
    grasp_ = std::make_unique<actionlib::SimpleActionClient<franka_gripper::GraspAction>>(ns + "/grasp", true);
    state_pub_ = pnh.advertise<GripperState>("gripper_state", 20);
    command_sub_ = pnh.subscribe("gripper_command", 10, &FrankaGripperBridge::on_command, this);
    joint_sub_ = nh.subscribe(ns + "/joint_states", 20, &FrankaGripperBridge::on_joint_state, this);
    ROS_INFO("franka_gripper_bridge: %s -> %s/move, %s/grasp; %s/joint_states -> %s", command_sub_.getTopic().c_str(),
             ns.c_str(), ns.c_str(), ns.c_str(), state_pub_.getTopic().c_str());
  }

 private:
  void on_command(const GripperCommand::ConstPtr& msg) {
    if (!std::isfinite(msg->width_m) || !std::isfinite(msg->speed_m_s) || !std::isfinite(msg->force_n)) {
      ROS_WARN_THROTTLE(1.0, "franka_gripper_bridge: a command with non-finite values ignored");
      return;
    }
    // The flags under the lock; the goals outside it (actionlib may call back on its own thread).
    {
      std::lock_guard<std::mutex> lock(mutex_);
      grasped_ = false;
      grasping_ = msg->command == GripperCommand::CLOSE;
      if (grasping_) grasp_width_m_ = msg->width_m;
    }
    if (msg->command == GripperCommand::OPEN) {
      if (busy(grasp_->getState())) grasp_->cancelGoal();  // the gripper does one thing at a time
      franka_gripper::MoveGoal goal;
      goal.width = msg->width_m;
      goal.speed = msg->speed_m_s;
      move_->sendGoal(goal);
      ROS_INFO("franka_gripper_bridge: move to %.3f m at %.3f m/s", goal.width, goal.speed);
    } else if (msg->command == GripperCommand::CLOSE) {
      if (busy(move_->getState())) move_->cancelGoal();
      franka_gripper::GraspGoal goal;
      goal.width = msg->width_m;
      goal.epsilon.inner = epsilon_inner_m_;
      goal.epsilon.outer = epsilon_outer_m_;
      goal.speed = msg->speed_m_s;
      goal.force = msg->force_n;
      grasp_->sendGoal(goal, [this](const actionlib::SimpleClientGoalState& s,
                                    const franka_gripper::GraspResultConstPtr& result) { on_grasp_done(s, result); });
      ROS_INFO("franka_gripper_bridge: grasp %.3f m (-%.3f/+%.3f) at %.3f m/s, %.1f N", goal.width, goal.epsilon.inner,
               goal.epsilon.outer, goal.speed, goal.force);
    }
  }

  void on_grasp_done(const actionlib::SimpleClientGoalState& s, const franka_gripper::GraspResultConstPtr& result) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!grasping_) return;  // an OPEN came since
    grasped_ = s == actionlib::SimpleClientGoalState::SUCCEEDED && result && result->success;
    if (!grasped_) {
      ROS_INFO("franka_gripper_bridge: grasp failed (%s%s)", s.toString().c_str(),
               result && !result->error.empty() ? (": " + result->error).c_str() : "");
    }
  }

  /// A goal sent and not finished (PENDING: not accepted yet; the fingers have not moved).
  static bool busy(const actionlib::SimpleClientGoalState& s) {
    return s == actionlib::SimpleClientGoalState::PENDING || s == actionlib::SimpleClientGoalState::ACTIVE;
  }

  void on_joint_state(const sensor_msgs::JointState::ConstPtr& msg) {
    double width = 0.0;
    std::string error;
    if (!finger_width(*msg, joint1_, joint2_, &width, &error)) {
      if (!error.empty()) ROS_WARN_THROTTLE(1.0, "franka_gripper_bridge: %s", error.c_str());
      return;
    }
    GripperState out;
    out.header.stamp = msg->header.stamp;
    out.width_m = width;
    out.moving = busy(move_->getState()) || busy(grasp_->getState());  // outside mutex_ (actionlib's own lock)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      out.holding = grasped_ && width > min_width_m_ && width >= grasp_width_m_ - epsilon_inner_m_ &&
                    width <= grasp_width_m_ + epsilon_outer_m_;
    }
    state_pub_.publish(out);
  }

  std::string joint1_, joint2_;
  double epsilon_inner_m_ = 0.01, epsilon_outer_m_ = 0.01, min_width_m_ = 0.002;
  std::mutex mutex_;
  bool grasping_ = false, grasped_ = false;
  double grasp_width_m_ = 0.0;
  std::unique_ptr<actionlib::SimpleActionClient<franka_gripper::MoveAction>> move_;
  std::unique_ptr<actionlib::SimpleActionClient<franka_gripper::GraspAction>> grasp_;
  ros::Publisher state_pub_;
  ros::Subscriber command_sub_, joint_sub_;
};

}  // namespace
}  // namespace reactive_grasp_ros

int main(int argc, char** argv) {
  ros::init(argc, argv, "franka_gripper_bridge");
  ros::NodeHandle nh, pnh("~");
  reactive_grasp_ros::FrankaGripperBridge bridge(nh, pnh);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  ros::waitForShutdown();
  return 0;
}
