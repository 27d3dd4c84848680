// sim_robot_node: a Panda without a robot. It integrates the commanded joint velocities
// (std_msgs/Float64MultiArray, what velocity_controllers/JointGroupVelocityController takes) at
// 1 kHz through a first-order lag (qd += (cmd - qd)(1 - exp(-dt/lag)), q += qd dt), and publishes
// sensor_msgs/JointState (arm joints and the two finger joints) and the TF of the URDF's links
// (what robot_state_publisher would do; it is not packaged in Debian).
//
// The Franka Hand (sim_hand_driver.h, its parameters there): reactive_grasp_ros/GripperCommand
// drives the two coupled finger joints; closing stalls on the simulated object (the pose on
// ~object_topic, the conveyor's target) when the tool is within its extent. With ~hand false the
// finger joints stay at ~extra_joint_positions.
//
// ~pause_joint_states (std_srvs/SetBool): true stops publishing /joint_states (the simulated
// robot keeps integrating), for tests of a lost joint-state stream.
//
// With /use_sim_time true (the sim launches' use_sim_time argument) this node is the clock: it
// publishes /clock at its integration rate, the simulated time (the wall time it started at plus
// the periods it has integrated), and stamps its own messages with it.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/SetBool.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <urdf/model.h>

#include "reactive_grasp_ros/sim_hand_driver.h"
#include "reactive_grasp_ros/sim_joint_model.h"

namespace {

using reactive_grasp_ros::joint_transform;

geometry_msgs::TransformStamped to_msg(const tf2::Transform& t, const std::string& parent, const std::string& child,
                                       const ros::Time& stamp) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = stamp;
  m.header.frame_id = parent;
  m.child_frame_id = child;
  m.transform = tf2::toMsg(t);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim_robot");
  ros::NodeHandle nh, pnh("~");
  const bool clock_source = ros::Time::isSimTime();
  ros::Publisher clock_pub;
  if (clock_source) clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  ros::Time sim_time(ros::WallTime::now().toSec());
  // The simulated time when this node is the clock (not the /clock messages it gets back, which lag).
  const auto ros_now = [&]() { return clock_source ? sim_time : ros::Time::now(); };

  std::unique_ptr<reactive_grasp_ros::SimJointModel> model;
  try {
    model = std::make_unique<reactive_grasp_ros::SimJointModel>(reactive_grasp_ros::SimJointModel::from_params(pnh));
  } catch (const std::exception& e) {
    ROS_FATAL("sim_robot: %s", e.what());
    return 1;
  }
  reactive_grasp_ros::SimJointModel& robot = *model;
  std::vector<std::string> extra_names;
  std::vector<double> extra_positions;
  pnh.param<std::vector<std::string>>("extra_joint_names", extra_names, {"panda_finger_joint1", "panda_finger_joint2"});
  pnh.param<std::vector<double>>("extra_joint_positions", extra_positions, {0.04, 0.04});
  extra_positions.resize(extra_names.size(), 0.0);
  const std::size_t n = robot.names.size();
  const std::vector<double> zero(n, 0.0);

  double rate = 1000.0, publish_rate = 250.0, lag_s = 0.005, command_timeout = 0.1, tf_rate = 30.0;
  pnh.param("rate", rate, rate);
  pnh.param("publish_rate", publish_rate, publish_rate);
  pnh.param("lag", lag_s, lag_s);
  pnh.param("command_timeout", command_timeout, command_timeout);
  pnh.param("tf_rate", tf_rate, tf_rate);
  std::string command_topic;
  pnh.param<std::string>("command_topic", command_topic, "/joint_group_velocity_controller/command");
  const double dt = 1.0 / rate;
  const double lag = reactive_grasp_ros::SimJointModel::lag_factor(dt, lag_s);

  // URDF: position limits (the sim clamps q like the robot's own limits would stop it) and TF.
  urdf::Model urdf;
  const bool have_urdf = urdf.initParam("robot_description");
  if (!have_urdf) ROS_WARN("sim_robot: no usable robot_description: no TF, no position limits");
  std::vector<urdf::JointConstSharedPtr> moving_joints;
  if (have_urdf) {
    std::string missing;
    if (!robot.set_limits(urdf, &missing)) {
      ROS_FATAL("sim_robot: joint '%s' is not in robot_description", missing.c_str());
      return 1;
    }
    for (const auto& kv : urdf.joints_) {
      if (kv.second->type != urdf::Joint::FIXED) moving_joints.push_back(kv.second);
    }
  }

  tf2_ros::TransformBroadcaster tf_broadcaster;
  tf2_ros::StaticTransformBroadcaster static_broadcaster;
  if (have_urdf) {
    std::vector<geometry_msgs::TransformStamped> fixed;
    for (const auto& kv : urdf.joints_) {
      if (kv.second->type == urdf::Joint::FIXED) {
        fixed.push_back(to_msg(joint_transform(*kv.second, 0.0), kv.second->parent_link_name,
                               kv.second->child_link_name, ros_now()));
      }
    }
    static_broadcaster.sendTransform(fixed);
  }

  ros::Time last_command = ros::Time(0);
  auto on_command = [&](const std_msgs::Float64MultiArray::ConstPtr& msg) {
    if (msg->data.size() != n) {
      ROS_WARN_THROTTLE(1.0, "sim_robot: command with %zu values ignored (%zu joints)", msg->data.size(), n);
      return;
    }
    for (double v : msg->data) {
      if (!std::isfinite(v)) {
        ROS_WARN_THROTTLE(1.0, "sim_robot: non-finite command ignored");
        return;
      }
    }
    robot.cmd = msg->data;
    last_command = ros_now();
  };
  ros::Subscriber sub = nh.subscribe<std_msgs::Float64MultiArray>(command_topic, 100, on_command, ros::VoidConstPtr(),
                                                                  ros::TransportHints().tcpNoDelay());
  bool paused = false;
  ros::ServiceServer pause_srv = pnh.advertiseService<std_srvs::SetBool::Request, std_srvs::SetBool::Response>(
      "pause_joint_states", [&](std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
        paused = req.data;
        res.success = true;
        res.message = paused ? "joint states paused" : "joint states resumed";
        ROS_INFO("sim_robot: %s", res.message.c_str());
        return true;
      });
  std::unique_ptr<reactive_grasp_ros::SimHandDriver> hand;
  try {
    hand = std::make_unique<reactive_grasp_ros::SimHandDriver>(nh, pnh, have_urdf ? &urdf : nullptr, robot.names);
  } catch (const std::exception& e) {
    ROS_FATAL("sim_robot: %s", e.what());
    return 1;
  }
  std::vector<std::size_t> finger_slots;  // the hand's joints among the extra joints
  if (hand->enabled()) {
    for (const std::string& f : hand->finger_names()) {
      auto it = std::find(extra_names.begin(), extra_names.end(), f);
      if (it == extra_names.end()) {
        extra_names.push_back(f);
        extra_positions.push_back(0.0);
        it = extra_names.end() - 1;
      }
      finger_slots.push_back(static_cast<std::size_t>(it - extra_names.begin()));
    }
  }
  ros::Publisher js_pub = nh.advertise<sensor_msgs::JointState>("joint_states", 10);

  sensor_msgs::JointState js;
  js.name = robot.names;
  js.name.insert(js.name.end(), extra_names.begin(), extra_names.end());
  js.position.assign(js.name.size(), 0.0);
  js.velocity.assign(js.name.size(), 0.0);
  js.effort.clear();

  const long period_ns = std::lround(dt * 1e9);
  const int publish_every = std::max(1, static_cast<int>(std::lround(rate / publish_rate)));
  const int tf_every = tf_rate > 0.0 ? std::max(1, static_cast<int>(std::lround(rate / tf_rate))) : 0;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  long tick = 0;
  ROS_INFO("sim_robot: %zu joints, %.0f Hz, lag %.4f s, joint_states at %.0f Hz, commands on %s", n, rate, lag_s,
           rate / publish_every, sub.getTopic().c_str());
  while (ros::ok()) {
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    // Integrate every period that has elapsed (real time), at most 50 at once.
    long long behind = (static_cast<long long>(now.tv_sec) - next.tv_sec) * 1000000000LL + (now.tv_nsec - next.tv_nsec);
    int steps = 1 + static_cast<int>(std::min<long long>(behind / period_ns, 49));
    if (behind / period_ns > 49) next = now;
    ros::getGlobalCallbackQueue()->callAvailable();
    const ros::Time now_ros = ros_now();
    const bool command_fresh =
        command_timeout <= 0.0 || (!last_command.isZero() && (now_ros - last_command).toSec() < command_timeout);
    for (int s = 0; s < steps; ++s) {
      if (s > 0) {
        next.tv_nsec += period_ns;
        while (next.tv_nsec >= 1000000000L) {
          next.tv_nsec -= 1000000000L;
          ++next.tv_sec;
        }
      }
      ++tick;
      sim_time += ros::Duration(dt);
      const int hit = robot.step(dt, lag, command_fresh ? nullptr : zero.data());
      if (hit >= 0) ROS_ERROR_THROTTLE(1.0, "sim_robot: joint %s hit its position limit", robot.names[hit].c_str());
      hand->step(dt, robot.q.data(), now_ros);
    }
    for (std::size_t slot : finger_slots) extra_positions[slot] = hand->finger_position_m();
    if (clock_source) {
      rosgraph_msgs::Clock clock;
      clock.clock = sim_time;
      clock_pub.publish(clock);
    }
    if (tick % publish_every < steps && !paused) {
      js.header.stamp = ros_now();
      for (std::size_t i = 0; i < n; ++i) {
        js.position[i] = robot.q[i];
        js.velocity[i] = robot.qd[i];
      }
      for (std::size_t k = 0; k < extra_names.size(); ++k) js.position[n + k] = extra_positions[k];
      for (std::size_t slot : finger_slots) js.velocity[n + slot] = hand->finger_velocity_m_s();
      js_pub.publish(js);
    }
    if (tf_every > 0 && tick % tf_every < steps && have_urdf) {
      std::map<std::string, double> positions;
      for (std::size_t i = 0; i < n; ++i) positions[robot.names[i]] = robot.q[i];
      for (std::size_t k = 0; k < extra_names.size(); ++k) positions[extra_names[k]] = extra_positions[k];
      std::vector<geometry_msgs::TransformStamped> tfs;
      const ros::Time stamp = ros_now();
      for (const auto& j : moving_joints) {
        const double q = positions.count(j->name) ? positions[j->name] : 0.0;
        tfs.push_back(to_msg(joint_transform(*j, q), j->parent_link_name, j->child_link_name, stamp));
      }
      tf_broadcaster.sendTransform(tfs);
    }
  }
  return 0;
}
