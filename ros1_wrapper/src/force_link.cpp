#include "reactive_grasp_ros/force_link.h"

#include <utility>

namespace reactive_grasp_ros {

ExternalForceLink::ExternalForceLink(const WrapperParams& p, const FrameResolver& frames, GraspSession& session,
                                     ros::NodeHandle& nh, std::string log_name)
    : frames_(frames), session_(session), sign_(p.external_force_sign), log_name_(std::move(log_name)) {
  if (p.external_force_topic.empty()) {
    description_ = "no external force (external_force/topic empty)";
    return;
  }
  // franka_state_controller publishes F_ext at its publish_rate (30 Hz by default); the core uses
  // a report for external_force_timeout_s: no queue beyond a few, no Nagle delay.
  sub_ =
      nh.subscribe(p.external_force_topic, 5, &ExternalForceLink::on_wrench, this, ros::TransportHints().tcpNoDelay());
  description_ = "external force from " + sub_.getTopic() + " (sign " + (sign_ > 0 ? "+1" : "-1") + ")";
}

void ExternalForceLink::on_wrench(const geometry_msgs::WrenchStamped::ConstPtr& msg) {
  const std::string dropped = session_.set_external_force(force_in_base(*msg, frames_, sign_, ros::Time::now()));
  if (!dropped.empty()) ROS_WARN_THROTTLE(1.0, "%s: external force dropped: %s", log_name_.c_str(), dropped.c_str());
}

}  // namespace reactive_grasp_ros
