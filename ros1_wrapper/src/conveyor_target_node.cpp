// conveyor_target_node: a grasp target on a conveyor belt. Publishes geometry_msgs/PoseStamped
// at ~rate (5-60 Hz) on ~target: x = ~x, z = ~z, y = ~start_y + ~speed_m_min/60 * t, with the
// top-down grasp orientation ~orientation (x, y, z, w; default (1, 0, 0, 0)). The object leaves the
// belt (publishing stops) at ~end_y, the photocell. The pose is expressed in ~frame_id; if that is
// not ~base_frame and ~frame_xyz / ~frame_rpy are given, the node also publishes the static
// transform base_frame -> frame_id (a calibrated conveyor frame), so the receiver needs tf2.
// ~restart (std_srvs/Trigger) puts the object back at start_y. The controller's ~status (~status_topic,
// default /reactive_grasp/status; empty: none) says whether the object was picked (or, without the
// pick phases, grasped) before it reached end_y: only an object that was not passed the photocell.
#include <atomic>
#include <cmath>
#include <string>
#include <vector>

#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "reactive_grasp_ros/Status.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "conveyor_target");
  ros::NodeHandle pnh("~");
  ros::Time::waitForValid();  // with /use_sim_time: the first /clock (the belt starts from it)
  double rate = 30.0, speed_m_min = 5.0, x = 0.55, z = 0.05, start_y = -0.45, end_y = 0.45, start_delay = 1.0;
  pnh.param("rate", rate, rate);
  pnh.param("speed_m_min", speed_m_min, speed_m_min);
  pnh.param("x", x, x);
  pnh.param("z", z, z);
  pnh.param("start_y", start_y, start_y);
  pnh.param("end_y", end_y, end_y);
  pnh.param("start_delay", start_delay, start_delay);
  std::vector<double> orientation{1.0, 0.0, 0.0, 0.0};
  pnh.param("orientation", orientation, orientation);
  std::string base_frame, frame_id;
  pnh.param<std::string>("base_frame", base_frame, "panda_link0");
  pnh.param<std::string>("frame_id", frame_id, base_frame);
  std::string status_topic;
  pnh.param<std::string>("status_topic", status_topic, "/reactive_grasp/status");
  std::vector<double> frame_xyz{0.0, 0.0, 0.0}, frame_rpy{0.0, 0.0, 0.0};
  pnh.param("frame_xyz", frame_xyz, frame_xyz);
  pnh.param("frame_rpy", frame_rpy, frame_rpy);
  if (!(rate >= 1.0 && rate <= 1000.0) || orientation.size() != 4 || frame_xyz.size() != 3 || frame_rpy.size() != 3) {
    ROS_FATAL("conveyor_target: ~rate must be in [1, 1000], ~orientation [x, y, z, w], ~frame_xyz/~frame_rpy 3 values");
    return 1;
  }

  // base_T_frame; poses are published as frame_T_object = inverse(base_T_frame) * base_T_object.
  tf2::Quaternion q_frame;
  q_frame.setRPY(frame_rpy[0], frame_rpy[1], frame_rpy[2]);
  const tf2::Transform base_T_frame =
      frame_id == base_frame ? tf2::Transform::getIdentity()
                             : tf2::Transform(q_frame, tf2::Vector3(frame_xyz[0], frame_xyz[1], frame_xyz[2]));
  tf2_ros::StaticTransformBroadcaster static_broadcaster;
  if (frame_id != base_frame) {
    geometry_msgs::TransformStamped t;
    t.header.stamp = ros::Time::now();
    t.header.frame_id = base_frame;
    t.child_frame_id = frame_id;
    t.transform = tf2::toMsg(base_T_frame);
    static_broadcaster.sendTransform(t);
  }

  ros::Publisher pub = pnh.advertise<geometry_msgs::PoseStamped>("target", 10);
  // What happened to the object, from the controller's status: 0 nothing yet, 1 grasped (the grasp
  // event without the pick phases), 2 picked (the pick's DONE).
  std::atomic<int> taken{0};
  ros::Subscriber status_sub;
  if (!status_topic.empty()) {
    ros::NodeHandle nh;
    status_sub = nh.subscribe<reactive_grasp_ros::Status>(status_topic, 10,
                                                          [&taken](const reactive_grasp_ros::Status::ConstPtr& s) {
                                                            if (s->phase == reactive_grasp_ros::Status::PHASE_DONE) {
                                                              taken.store(2);
                                                            } else if (s->grasped && taken.load() == 0) {
                                                              taken.store(1);
                                                            }
                                                          });
  }
  ros::Time t_start = ros::Time::now() + ros::Duration(start_delay);
  ros::ServiceServer restart = pnh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "restart", [&](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        t_start = ros::Time::now();
        taken.store(0);
        res.success = true;
        res.message = "object back at start_y";
        return true;
      });
  const tf2::Quaternion q_object(orientation[0], orientation[1], orientation[2], orientation[3]);
  ROS_INFO("conveyor_target: %.1f m/min along y at x=%.3f z=%.3f from y=%.3f to %.3f, %.0f Hz, frame %s", speed_m_min,
           x, z, start_y, end_y, rate, frame_id.c_str());
  ros::Rate loop(rate);
  bool announced_end = false;
  while (ros::ok()) {
    ros::spinOnce();
    const ros::Time now = ros::Time::now();
    const double t = (now - t_start).toSec();
    if (t >= 0.0) {
      const double y = start_y + speed_m_min / 60.0 * t;
      if (y <= end_y) {
        announced_end = false;
        const tf2::Transform base_T_object(q_object, tf2::Vector3(x, y, z));
        geometry_msgs::PoseStamped msg;
        msg.header.stamp = now;
        msg.header.frame_id = frame_id;
        tf2::toMsg(base_T_frame.inverse() * base_T_object, msg.pose);
        pub.publish(msg);
      } else if (!announced_end) {
        switch (taken.load()) {
          case 2:
            ROS_INFO("conveyor_target: end of the belt (y = %.3f): the object was picked before it", end_y);
            break;
          case 1:
            ROS_INFO("conveyor_target: end of the belt (y = %.3f): the object was grasped before it (no pick phases)",
                     end_y);
            break;
          default: ROS_WARN("conveyor_target: the object passed the photocell (y = %.3f) without being picked", end_y);
        }
        announced_end = true;
      }
    }
    loop.sleep();
  }
  return 0;
}
