// The simulated Franka Hand (sim_hand.h) as sim_robot_node and sim_hw_node run it: the gripper
// commands it takes, the simulated object it may close on, and its finger joints for /joint_states.
//
// Private parameters of the simulator:
//   ~hand (true)                    simulate the hand (false: nothing is subscribed, the caller
//                                   keeps its fixed finger joints)
//   ~gripper_command_topic          reactive_grasp_ros/GripperCommand (/reactive_grasp/gripper_command)
//   ~object_topic (/grasp_target)   geometry_msgs/PoseStamped in any tf2 frame: the simulated object's pose
//   ~object_size ([0.05]*3)         the object's box [m], its own axes (a 5 cm cube)
//   ~object_timeout (0.5)           [s] the object is gone this long after its last pose
//   ~base_link, ~tool_link          panda_link0, panda_hand_tcp: the tool whose origin must be in the box
//   ~finger_joints                  [panda_finger_joint1, panda_finger_joint2]: each at width / 2
//   ~initial_width (0.08)           [m]
// The callbacks may run on any thread (one mutex, a simulator's).
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <urdf/model.h>

#include "reactive_grasp_ros/GripperCommand.h"
#include "reactive_grasp_ros/sim_hand.h"

namespace reactive_grasp_ros {

class SimHandDriver {
 public:
  /// `urdf` (may be null: the hand then never finds the object) must outlive the driver;
  /// `arm_names` are the joints of the q given to step(). Throws std::invalid_argument.
  SimHandDriver(ros::NodeHandle& nh, const ros::NodeHandle& pnh, const urdf::Model* urdf,
                std::vector<std::string> arm_names)
      : urdf_(urdf), arm_names_(std::move(arm_names)) {
    pnh.param("hand", enabled_, enabled_);
    std::string gripper_topic, object_topic;
    pnh.param<std::string>("gripper_command_topic", gripper_topic, "/reactive_grasp/gripper_command");
    pnh.param<std::string>("object_topic", object_topic, "/grasp_target");
    pnh.param<std::string>("base_link", base_link_, "panda_link0");
    pnh.param<std::string>("tool_link", tool_link_, "panda_hand_tcp");
    pnh.param<std::vector<std::string>>("finger_joints", finger_names_, {"panda_finger_joint1", "panda_finger_joint2"});
    std::vector<double> size{0.05, 0.05, 0.05};
    pnh.param("object_size", size, size);
    double initial_width = SimHand::kMaxWidthM;
    pnh.param("object_timeout", object_timeout_s_, object_timeout_s_);
    pnh.param("initial_width", initial_width, initial_width);
    if (size.size() != 3 || !(size[0] > 0.0 && size[1] > 0.0 && size[2] > 0.0) || !std::isfinite(initial_width)) {
      throw std::invalid_argument("~object_size must be 3 positive sizes [m], ~initial_width a number [m]");
    }
    std::copy(size.begin(), size.end(), object_.size_m.begin());
    hand_ = SimHand(initial_width);
    for (const std::string& name : arm_names_) fk_q_[name] = 0.0;
    if (!enabled_) return;
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_);
    object_sub_ = nh.subscribe(object_topic, 10, &SimHandDriver::on_object, this);
    command_sub_ = nh.subscribe(gripper_topic, 10, &SimHandDriver::on_command, this);
    ROS_INFO("sim hand: Franka Hand on %s (width %.3f m), object %.3f x %.3f x %.3f m from %s",
             command_sub_.getTopic().c_str(), hand_.width_m(), size[0], size[1], size[2],
             object_sub_.getTopic().c_str());
  }

  bool enabled() const { return enabled_; }
  const std::vector<std::string>& finger_names() const { return finger_names_; }

  /// One step of `dt_s` with the arm at `q_arm` (arm_names' order) at `now`.
  void step(double dt_s, const double* q_arm, const ros::Time& now) {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    double object_width = -1.0;
    if (hand_.closing() && urdf_ != nullptr && !object_seen_.isZero() &&
        (now - object_seen_).toSec() < object_timeout_s_) {
      for (std::size_t i = 0; i < arm_names_.size(); ++i) fk_q_[arm_names_[i]] = q_arm[i];
      tf2::Transform base_T_tool;
      if (urdf_forward_kinematics(*urdf_, base_link_, tool_link_, fk_q_, &base_T_tool)) {
        object_width = object_between_fingers(base_T_tool, object_);
      }
    }
    hand_.step(dt_s, object_width);
    if (hand_.holding() != was_holding_) {
      ROS_INFO("sim hand: %s (width %.4f m)", hand_.holding() ? "holding the object" : "released the object",
               hand_.width_m());
      was_holding_ = hand_.holding();
    }
  }

  /// Each finger joint's position [m] and velocity [m/s].
  double finger_position_m() {
    std::lock_guard<std::mutex> lock(mutex_);
    return hand_.finger_position_m();
  }
  double finger_velocity_m_s() {
    std::lock_guard<std::mutex> lock(mutex_);
    return 0.5 * hand_.width_speed_m_s();
  }

 private:
  void on_object(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    tf2::Transform frame_T_object, base_T_frame = tf2::Transform::getIdentity();
    tf2::fromMsg(msg->pose, frame_T_object);
    if (!msg->header.frame_id.empty() && msg->header.frame_id != base_link_) {
      try {
        tf2::fromMsg(tf_buffer_.lookupTransform(base_link_, msg->header.frame_id, ros::Time(0)).transform,
                     base_T_frame);
      } catch (const tf2::TransformException& e) {
        ROS_WARN_THROTTLE(1.0, "sim hand: simulated object dropped: %s", e.what());
        return;
      }
    }
    std::lock_guard<std::mutex> lock(mutex_);
    object_.base_T_object = base_T_frame * frame_T_object;
    object_seen_ = ros::Time::now();
  }

  void on_command(const GripperCommand::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (msg->command > GripperCommand::CLOSE ||
        !hand_.command(static_cast<SimHand::Command>(msg->command), msg->width_m, msg->speed_m_s)) {
      ROS_WARN_THROTTLE(1.0, "sim hand: gripper command %u (width %g) ignored", msg->command, msg->width_m);
      return;
    }
    if (msg->command != GripperCommand::NONE) {
      ROS_INFO("sim hand: %s (width %.3f m, speed %.3f m/s), attempt %u",
               msg->command == GripperCommand::CLOSE ? "closing" : "opening", msg->width_m, msg->speed_m_s,
               msg->attempt);
    }
  }

  const urdf::Model* urdf_;
  std::vector<std::string> arm_names_;
  bool enabled_ = true;
  std::string base_link_, tool_link_;
  std::vector<std::string> finger_names_;
  double object_timeout_s_ = 0.5;
  std::mutex mutex_;
  SimHand hand_;
  SimObject object_;
  ros::Time object_seen_{0};
  bool was_holding_ = false;
  std::map<std::string, double> fk_q_;
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber object_sub_, command_sub_;
};

}  // namespace reactive_grasp_ros
