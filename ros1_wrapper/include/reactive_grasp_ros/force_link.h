// The external force on the tool (the pick's compliant closure), as reactive_grasp_node
// and the ros_control plugin JointVelocityController both take it (one implementation: the two
// cannot drift):
//
//   in: external_force/topic (geometry_msgs/WrenchStamped, any tf2 frame; "" = none, the core's
//       closure without force feedback, the previous behaviour): force_in_base (tf2 at the stamp,
//       external_force/sign) on the caller's spinner threads, then GraspSession::set_external_force,
//       which the planner cycle hands to the core (rg_controller_set_external_force). A report
//       that cannot be converted (unknown frame, not finite, ...) is dropped: counted and named in
//       ~status, logged (throttled).
//
// Nothing here is for a real-time loop (the plugin's update() never calls it).
#pragma once

#include <string>

#include <geometry_msgs/WrenchStamped.h>
#include <ros/ros.h>

#include "reactive_grasp_ros/conversions.h"
#include "reactive_grasp_ros/grasp_session.h"
#include "reactive_grasp_ros/parameters.h"

namespace reactive_grasp_ros {

class ExternalForceLink {
 public:
  /// With a non-empty external_force/topic, subscribes it on `nh` (a relative name resolves in
  /// `nh`'s namespace, as joint_state_topic). `frames` and `session` must outlive this.
  /// `log_name` starts each log line.
  ExternalForceLink(const WrapperParams& p, const FrameResolver& frames, GraspSession& session, ros::NodeHandle& nh,
                    std::string log_name);
  ExternalForceLink(const ExternalForceLink&) = delete;
  ExternalForceLink& operator=(const ExternalForceLink&) = delete;

  /// "external force from <topic> (sign -1)" or "no external force (external_force/topic empty)".
  const std::string& description() const { return description_; }

 private:
  void on_wrench(const geometry_msgs::WrenchStamped::ConstPtr& msg);

  const FrameResolver& frames_;
  GraspSession& session_;
  int sign_;
  std::string log_name_, description_;
  // Last: unsubscribed first when destroyed, before what the callback uses.
  ros::Subscriber sub_;
};

}  // namespace reactive_grasp_ros
