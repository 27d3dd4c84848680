// static_frame_publisher: publishes one static transform (tf2_ros' static_transform_publisher is
// not packaged in Debian). Parameters: ~parent, ~child, ~xyz [m], ~rpy [rad].
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_ros/static_transform_broadcaster.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "static_frame_publisher");
  ros::NodeHandle pnh("~");
  std::string parent, child;
  std::vector<double> xyz{0.0, 0.0, 0.0}, rpy{0.0, 0.0, 0.0};
  pnh.param<std::string>("parent", parent, "panda_link0");
  pnh.param<std::string>("child", child, "camera_link");
  pnh.param("xyz", xyz, xyz);
  pnh.param("rpy", rpy, rpy);
  if (xyz.size() != 3 || rpy.size() != 3 || parent.empty() || child.empty()) {
    ROS_FATAL("static_frame_publisher: need ~parent, ~child, ~xyz [3], ~rpy [3]");
    return 1;
  }
  tf2::Quaternion q;
  q.setRPY(rpy[0], rpy[1], rpy[2]);
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time::now();
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = xyz[0];
  t.transform.translation.y = xyz[1];
  t.transform.translation.z = xyz[2];
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  tf2_ros::StaticTransformBroadcaster broadcaster;
  broadcaster.sendTransform(t);
  ros::spin();
  return 0;
}
