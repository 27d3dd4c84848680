// Messages in, core types out: frames through tf2 into the chain's base frame, targets, point
// clouds, the operator's hand and the external force on the tool. Shared by reactive_grasp_node and the ros_control
// plugin; no ROS communication (a tf2_ros::Buffer filled by the caller's listener), so it is unit-tested.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/time.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2_ros/buffer.h>

#include "reactive_grasp.hpp"

namespace reactive_grasp_ros {

/// base_T_frame for messages stamped in any tf2 frame.
///
/// The transform is looked up at the message's stamp (waiting up to `timeout_s`). If tf2 has no
/// transform at that stamp (the stamp is newer than the last one published, or older than the
/// buffer), the newest transform is used when it is at most `tolerance_s` away from the stamp, or
/// when the frame is static (stamp 0). A zero stamp means "the newest".
class FrameResolver {
 public:
  FrameResolver(const tf2_ros::Buffer& buffer, std::string base_frame, double timeout_s, double tolerance_s);

  const std::string& base_frame() const { return base_frame_; }

  /// base_T_frame at `stamp`; false (and `*error` says why) if there is none within the tolerance.
  /// An empty `frame` is an error; `frame == base_frame()` is the identity.
  bool lookup(const std::string& frame, const ros::Time& stamp, tf2::Transform* base_T_frame, std::string* error) const;

 private:
  const tf2_ros::Buffer& buffer_;
  std::string base_frame_;
  double timeout_s_, tolerance_s_;
};

/// The stamp data is taken at: `stamp`, or `now` if it is zero or ahead of `now` (a publisher's
/// clock slightly ahead). Targets, gripper states and force reports alike.
ros::Time stamp_or_now(const ros::Time& stamp, const ros::Time& now);

/// A target pose, checked and in the base frame.
struct TargetInBase {
  bool ok = false;
  std::string error;                 ///< why not (when !ok)
  ros::Time stamp;                   ///< the message's stamp, "now" if it is zero or in the future
  reactive_grasp::Pose base_T_goal;  ///< unit quaternion
};

/// Checks `msg` (finite values, unit quaternion, a frame) and transforms it into the base frame.
/// `now` replaces a zero stamp and a stamp ahead of it (a publisher's clock slightly ahead).
TargetInBase target_in_base(const geometry_msgs::PoseStamped& msg, const FrameResolver& frames, const ros::Time& now);

/// A point cloud in the base frame: the x/y/z float fields of every point, and the sensor's
/// origin (the cloud frame's origin), from which the map casts its rays.
struct CloudInBase {
  bool ok = false;
  std::string error;
  std::vector<float> points_xyz_m;  ///< 3 per point
  std::array<double, 3> sensor_origin_m{};
};
CloudInBase cloud_in_base(const sensor_msgs::PointCloud2& msg, const FrameResolver& frames);

/// A point in the base frame (an empty frame_id means the base frame). False with `*error` if it
/// is not finite or its frame is unknown.
bool point_in_base(const geometry_msgs::PointStamped& msg, const FrameResolver& frames, std::array<double, 3>* base_p,
                   std::string* error);

/// An external force report, checked and in the base frame.
struct ForceInBase {
  bool ok = false;
  std::string error;                     ///< why not (when !ok)
  ros::Time stamp;                       ///< stamp_or_now of the message's stamp
  std::array<double, 3> base_force_n{};  ///< the force the environment exerts on the robot [N]
};

/// The force of `msg` (its torque is not used: the core needs the force at the tool) rotated from
/// header.frame_id into the base frame (tf2 at the stamp, as targets) and multiplied by `sign`:
/// +1 when the message is the force on the robot, -1 when it is the force the robot exerts
/// (franka_ros' F_ext, K_F_ext_hat_K in panda_K). Refuses a sign other than +-1, a non-finite
/// force and an unknown frame (the magnitude is the core's to check, when the session hands it over).
ForceInBase force_in_base(const geometry_msgs::WrenchStamped& msg, const FrameResolver& frames, int sign,
                          const ros::Time& now);

/// geometry_msgs::Point from 3 doubles.
geometry_msgs::Point to_point(const double* xyz);

}  // namespace reactive_grasp_ros
