#include "reactive_grasp_ros/conversions.h"

#include <cmath>
#include <exception>
#include <utility>

#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include "reactive_grasp_ros/pose_checks.h"

namespace reactive_grasp_ros {

FrameResolver::FrameResolver(const tf2_ros::Buffer& buffer, std::string base_frame, double timeout_s,
                             double tolerance_s)
    : buffer_(buffer), base_frame_(std::move(base_frame)), timeout_s_(timeout_s), tolerance_s_(tolerance_s) {}

bool FrameResolver::lookup(const std::string& frame, const ros::Time& stamp, tf2::Transform* base_T_frame,
                           std::string* error) const {
  if (frame.empty()) {
    *error = "header.frame_id is empty (give the frame of the data)";
    return false;
  }
  if (frame == base_frame_) {
    base_T_frame->setIdentity();
    return true;
  }
  geometry_msgs::TransformStamped t;
  try {
    t = buffer_.lookupTransform(base_frame_, frame, stamp, ros::Duration(timeout_s_));
  } catch (const tf2::TransformException& at_stamp) {
    // Not known at the stamp: the newest transform, if it is close enough in time (or static).
    try {
      t = buffer_.lookupTransform(base_frame_, frame, ros::Time(0));
    } catch (const tf2::TransformException&) {
      *error = "no transform " + base_frame_ + " <- " + frame + ": " + at_stamp.what();
      return false;
    }
    const double gap_s = std::fabs((t.header.stamp - stamp).toSec());
    if (!(stamp.isZero() || t.header.stamp.isZero() || gap_s <= tolerance_s_)) {
      *error = "no transform " + base_frame_ + " <- " + frame + " at the stamp: the newest is " +
               std::to_string(gap_s) + " s away (tf_tolerance " + std::to_string(tolerance_s_) +
               " s): " + at_stamp.what();
      return false;
    }
  }
  tf2::fromMsg(t.transform, *base_T_frame);
  return true;
}

ros::Time stamp_or_now(const ros::Time& stamp, const ros::Time& now) {
  return stamp.isZero() || stamp > now ? now : stamp;
}

TargetInBase target_in_base(const geometry_msgs::PoseStamped& msg, const FrameResolver& frames, const ros::Time& now) {
  TargetInBase r;
  r.error = check_pose(msg.pose);
  if (!r.error.empty()) return r;
  r.stamp = stamp_or_now(msg.header.stamp, now);
  tf2::Transform base_T_frame;
  if (!frames.lookup(msg.header.frame_id, r.stamp, &base_T_frame, &r.error)) return r;
  tf2::Transform frame_T_goal;
  tf2::fromMsg(msg.pose, frame_T_goal);
  const tf2::Transform base_T_goal = base_T_frame * frame_T_goal;
  const tf2::Vector3& p = base_T_goal.getOrigin();
  tf2::Quaternion q = base_T_goal.getRotation();
  q.normalize();  // only the transform's rounding is left: check_pose refused non-unit inputs
  r.base_T_goal.position_m = {{p.x(), p.y(), p.z()}};
  r.base_T_goal.quat_xyzw = {{q.x(), q.y(), q.z(), q.w()}};
  r.ok = true;
  return r;
}

CloudInBase cloud_in_base(const sensor_msgs::PointCloud2& msg, const FrameResolver& frames) {
  CloudInBase r;
  tf2::Transform base_T_sensor;
  if (!frames.lookup(msg.header.frame_id, msg.header.stamp, &base_T_sensor, &r.error)) return r;
  r.points_xyz_m.reserve(3 * static_cast<std::size_t>(msg.width) * msg.height);
  try {
    sensor_msgs::PointCloud2ConstIterator<float> x(msg, "x"), y(msg, "y"), z(msg, "z");
    for (; x != x.end(); ++x, ++y, ++z) {
      const tf2::Vector3 p = base_T_sensor * tf2::Vector3(*x, *y, *z);
      r.points_xyz_m.push_back(static_cast<float>(p.x()));
      r.points_xyz_m.push_back(static_cast<float>(p.y()));
      r.points_xyz_m.push_back(static_cast<float>(p.z()));
    }
  } catch (const std::exception& e) {
    r.points_xyz_m.clear();
    r.error = std::string("point cloud without float x/y/z fields (") + e.what() + ")";
    return r;
  }
  const tf2::Vector3& o = base_T_sensor.getOrigin();
  r.sensor_origin_m = {{o.x(), o.y(), o.z()}};
  r.ok = true;
  return r;
}

bool point_in_base(const geometry_msgs::PointStamped& msg, const FrameResolver& frames, std::array<double, 3>* base_p,
                   std::string* error) {
  const auto& p = msg.point;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
    *error = "position is not finite";
    return false;
  }
  tf2::Transform base_T_frame;
  const std::string& frame = msg.header.frame_id.empty() ? frames.base_frame() : msg.header.frame_id;
  if (!frames.lookup(frame, msg.header.stamp, &base_T_frame, error)) return false;
  const tf2::Vector3 b = base_T_frame * tf2::Vector3(p.x, p.y, p.z);
  *base_p = {{b.x(), b.y(), b.z()}};
  return true;
}

ForceInBase force_in_base(const geometry_msgs::WrenchStamped& msg, const FrameResolver& frames, int sign,
                          const ros::Time& now) {
  ForceInBase r;
  if (sign != 1 && sign != -1) {
    r.error = "sign " + std::to_string(sign) + " is neither +1 nor -1";
    return r;
  }
  const geometry_msgs::Vector3& f = msg.wrench.force;
  if (!std::isfinite(f.x) || !std::isfinite(f.y) || !std::isfinite(f.z)) {
    r.error = "force is not finite";
    return r;
  }
  r.stamp = stamp_or_now(msg.header.stamp, now);
  tf2::Transform base_T_frame;
  if (!frames.lookup(msg.header.frame_id, r.stamp, &base_T_frame, &r.error)) return r;
  // A force is a free vector: only the rotation applies.
  const tf2::Vector3 b = base_T_frame.getBasis() * tf2::Vector3(f.x, f.y, f.z) * static_cast<double>(sign);
  r.base_force_n = {{b.x(), b.y(), b.z()}};
  r.ok = true;  // the bound on each component is the core's (GraspSession counts its refusal)
  return r;
}

geometry_msgs::Point to_point(const double* xyz) {
  geometry_msgs::Point m;
  m.x = xyz[0];
  m.y = xyz[1];
  m.z = xyz[2];
  return m;
}

}  // namespace reactive_grasp_ros
