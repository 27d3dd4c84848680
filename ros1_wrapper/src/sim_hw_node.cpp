// sim_hw_node: the simulated Panda as a ros_control hardware_interface::RobotHW, so the plugin
// path (reactive_grasp_ros/JointVelocityController in a real controller_manager) runs without a
// robot. JointStateInterface + VelocityJointInterface for ~joint_names; the joints are the same
// first-order model as sim_robot_node (sim_joint_model.h). A controller_manager runs in a loop at
// ~rate (1 kHz) on absolute deadlines (clock_nanosleep): read, controller_manager::update, write.
// Like a velocity interface on a robot, a command is held when no controller writes it.
//
// Every command the joints get, one per cycle, goes through StreamLimitCheck against the Franka
// limits (finite differences over the cycle period, across controller switches and held commands):
// ~command_check (std_srvs/Trigger) answers whether it held so far, with the peak ratios; ~reset
// with std_srvs/Trigger ~reset_command_check. /joint_states is published at ~publish_rate.
// With ~schedule_clock the controllers' time is the loop's schedule (a robot's clock), not
// ros::Time::now() at each cycle, and their period the schedule's step (longer after a stall that
// resynchronised the loop: joint_trajectory_controller counts its time in periods). With /use_sim_time true
// (sim_ros_control.launch's use_sim_time) this node is the clock: it publishes /clock every cycle, the simulated time
// (the wall time it started at plus one period per cycle, the time the controllers get), and stamps its own messages
// with it. ~update_cost (std_srvs/Trigger) reports the wall time of controller_manager::update() (the running
// controllers' update() included) over the last 2048 cycles: median and p99, measured, never asserted.
//
// The Franka Hand as in sim_robot_node (sim_hand_driver.h): the gripper commands on a topic drive
// the finger joints, which /joint_states carries after the arm's. With ~hand_joint_states_topic
// (e.g. /franka_gripper/joint_states) the fingers also come alone, the way franka_gripper_node
// publishes them: at ~hand_publish_rate (30 Hz, its publish_rate), each the width / 2 it read
// last, its read thread running at ~hand_read_rate (10 Hz), stamped when published, velocities 0.
// So the same width comes for up to 0.1 s while the fingers move (what gripper/stall_time must
// allow for on a real cell).
#include <time.h>

#include <algorithm>
#include <array>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <controller_manager/controller_manager.h>
#include <hardware_interface/joint_command_interface.h>
#include <hardware_interface/joint_state_interface.h>
#include <hardware_interface/robot_hw.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_srvs/Trigger.h>
#include <urdf/model.h>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/limit_check.h"
#include "reactive_grasp_ros/sim_hand_driver.h"
#include "reactive_grasp_ros/sim_joint_model.h"

namespace {

using reactive_grasp_ros::SimJointModel;

class SimHW : public hardware_interface::RobotHW {
 public:
  explicit SimHW(SimJointModel& model) : model_(model) {
    for (std::size_t i = 0; i < model_.names.size(); ++i) {
      hardware_interface::JointStateHandle state(model_.names[i], &model_.q[i], &model_.qd[i], &effort_);
      state_interface_.registerHandle(state);
      velocity_interface_.registerHandle(hardware_interface::JointHandle(state, &model_.cmd[i]));
    }
    registerInterface(&state_interface_);
    registerInterface(&velocity_interface_);
  }

 private:
  SimJointModel& model_;
  double effort_ = 0.0;
  hardware_interface::JointStateInterface state_interface_;
  hardware_interface::VelocityJointInterface velocity_interface_;
};

void add_ns(timespec& t, long ns) {
  t.tv_nsec += ns;
  while (t.tv_nsec >= 1000000000L) {
    t.tv_nsec -= 1000000000L;
    ++t.tv_sec;
  }
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim_hw");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<SimJointModel> owned;
  try {
    owned = std::make_unique<SimJointModel>(SimJointModel::from_params(pnh));
  } catch (const std::exception& e) {
    ROS_FATAL("sim_hw: %s", e.what());
    return 1;
  }
  SimJointModel& model = *owned;
  const std::vector<std::string>& names = model.names;
  double rate = 1000.0, lag_s = 0.005, publish_rate = 100.0;
  pnh.param("rate", rate, rate);
  pnh.param("lag", lag_s, lag_s);
  pnh.param("publish_rate", publish_rate, publish_rate);
  // ~schedule_clock: the controllers' clock (the time cm.update gets) is the loop's schedule, as
  // a robot's real-time loop keeps it, rather than when this process got the CPU (the default).
  bool schedule_clock = false;
  pnh.param("schedule_clock", schedule_clock, schedule_clock);
  urdf::Model urdf;
  std::string missing;
  if (!urdf.initParam("robot_description") || !model.set_limits(urdf, &missing)) {
    ROS_FATAL("sim_hw: no usable robot_description%s%s", missing.empty() ? "" : ": no joint ", missing.c_str());
    return 1;
  }
  const double dt = 1.0 / rate;
  const double lag = SimJointModel::lag_factor(dt, lag_s);
  // The Franka limits (the library's Panda) for the command check.
  const rg_joint_limits limits = reactive_grasp::Model::panda().limits();
  std::mutex check_mutex;
  reactive_grasp_ros::StreamLimitCheck check(limits, dt);

  SimHW hw(model);
  controller_manager::ControllerManager cm(&hw, nh);
  ros::ServiceServer check_srv = pnh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "command_check", [&](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        std::lock_guard<std::mutex> lock(check_mutex);
        res.success = check.ok() && check.samples() > 0;
        res.message = std::to_string(check.samples()) + " commands, gaps " + std::to_string(check.gaps()) +
                      ", peak ratios v " + std::to_string(check.max_velocity_ratio()) + " a " +
                      std::to_string(check.max_acceleration_ratio()) + " j " + std::to_string(check.max_jerk_ratio()) +
                      (check.ok() ? "" : "; first failure: " + check.failures().front());
        return true;
      });
  ros::ServiceServer reset_srv = pnh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "reset_command_check", [&](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        std::lock_guard<std::mutex> lock(check_mutex);
        check = reactive_grasp_ros::StreamLimitCheck(limits, dt);
        res.success = true;
        return true;
      });
  std::array<double, 2048> update_cost_us{};
  std::uint64_t cost_samples = 0;
  ros::ServiceServer cost_srv = pnh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "update_cost", [&](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        std::vector<double> c;
        {
          std::lock_guard<std::mutex> lock(check_mutex);
          c.assign(update_cost_us.begin(),
                   update_cost_us.begin() + std::min<std::uint64_t>(cost_samples, update_cost_us.size()));
        }
        res.success = !c.empty();
        if (c.empty()) return true;
        std::sort(c.begin(), c.end());
        res.message = "controller_manager::update() over the last " + std::to_string(c.size()) + " cycles: median " +
                      std::to_string(c[c.size() / 2]) + " us, p99 " + std::to_string(c[(c.size() * 99) / 100]) +
                      " us, max " + std::to_string(c.back()) + " us";
        return true;
      });
  std::unique_ptr<reactive_grasp_ros::SimHandDriver> hand;
  try {
    hand = std::make_unique<reactive_grasp_ros::SimHandDriver>(nh, pnh, &urdf, names);
  } catch (const std::exception& e) {
    ROS_FATAL("sim_hw: %s", e.what());
    return 1;
  }
  ros::Publisher js_pub = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
  std::string hand_topic;
  double hand_publish_rate = 30.0, hand_read_rate = 10.0;
  pnh.param<std::string>("hand_joint_states_topic", hand_topic, "");
  pnh.param("hand_publish_rate", hand_publish_rate, hand_publish_rate);
  pnh.param("hand_read_rate", hand_read_rate, hand_read_rate);
  if (!hand_topic.empty() && !(hand->enabled() && hand_publish_rate > 0.0 && hand_publish_rate <= rate &&
                               hand_read_rate > 0.0 && hand_read_rate <= rate)) {
    ROS_FATAL(
        "sim_hw: ~hand_joint_states_topic needs ~hand true and ~hand_publish_rate, ~hand_read_rate in (0, ~rate]");
    return 1;
  }
  ros::Publisher hand_pub;
  sensor_msgs::JointState hand_js;
  if (!hand_topic.empty()) {
    hand_pub = nh.advertise<sensor_msgs::JointState>(hand_topic, 10);
    hand_js.name = hand->finger_names();
    hand_js.position.assign(hand_js.name.size(), hand->finger_position_m());
    hand_js.velocity.assign(hand_js.name.size(), 0.0);
    hand_js.effort.assign(hand_js.name.size(), 0.0);
  }
  const long hand_publish_every = std::max(1L, std::lround(rate / hand_publish_rate));
  const long hand_read_every = std::max(1L, std::lround(rate / hand_read_rate));
  double hand_read_m = hand->finger_position_m();
  sensor_msgs::JointState js;
  js.name = names;
  const std::size_t fingers = hand->enabled() ? hand->finger_names().size() : 0;
  if (fingers > 0) js.name.insert(js.name.end(), hand->finger_names().begin(), hand->finger_names().end());
  ros::AsyncSpinner spinner(2);  // controller_manager's services (load, switch) block on the loop below
  spinner.start();

  // With /use_sim_time this node is the clock (not the /clock it gets back, which lags).
  const bool clock_source = ros::Time::isSimTime();
  ros::Publisher clock_pub;
  if (clock_source) clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  ros::Time sim_time(ros::WallTime::now().toSec());
  const auto ros_now = [&]() { return clock_source ? sim_time : ros::Time::now(); };

  const long period_ns = std::lround(dt * 1e9);
  const long publish_every = std::max(1L, std::lround(rate / publish_rate));
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const timespec mono0 = next;
  const ros::Time ros0 = ros_now();
  std::uint64_t tick = 0, overruns = 0;
  ros::Time last_cycle_time;  // of the previous cycle (zero before the first)
  ROS_INFO("sim_hw: %zu joints, controller_manager at %.0f Hz, lag %.4f s", names.size(), rate, lag_s);
  while (ros::ok()) {
    add_ns(next, period_ns);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    const long long behind =
        (static_cast<long long>(now.tv_sec) - next.tv_sec) * 1000000000LL + (now.tv_nsec - next.tv_nsec);
    if (behind > 50LL * period_ns) {  // far behind (a stalled machine): resynchronise, count it
      next = now;
      ++overruns;
      ROS_WARN_THROTTLE(1.0, "sim_hw: %llu overruns", static_cast<unsigned long long>(overruns));
    }
    // Simulated time advances by one period per cycle, as on a robot's fixed-rate loop.
    timespec t0{}, t1{};
    clock_gettime(CLOCK_MONOTONIC, &t0);
    ros::Time cycle_time = ros::Time::now();
    if (clock_source) {
      sim_time += ros::Duration(dt);
      cycle_time = sim_time;
      rosgraph_msgs::Clock clock;
      clock.clock = sim_time;
      clock_pub.publish(clock);
    } else if (schedule_clock) {
      ros::Duration since;
      since.fromNSec((static_cast<long long>(next.tv_sec) - mono0.tv_sec) * 1000000000LL +
                     (next.tv_nsec - mono0.tv_nsec));
      cycle_time = ros0 + since;
    }
    // On the schedule clock a resynchronisation after a stall skips schedule: the period says so,
    // so that a controller's time counted in periods stays the schedule's.
    ros::Duration period(dt);
    if (schedule_clock && !clock_source && !last_cycle_time.isZero()) period = cycle_time - last_cycle_time;
    last_cycle_time = cycle_time;
    cm.update(cycle_time, period);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    {
      std::lock_guard<std::mutex> lock(check_mutex);
      check.add(tick, model.cmd.data(), model.cmd.size());
      update_cost_us[cost_samples++ % update_cost_us.size()] =
          (static_cast<double>(t1.tv_sec - t0.tv_sec) * 1e9 + static_cast<double>(t1.tv_nsec - t0.tv_nsec)) * 1e-3;
    }
    const int hit = model.step(dt, lag);
    if (hit >= 0) ROS_ERROR_THROTTLE(1.0, "sim_hw: joint %s hit its position limit", names[hit].c_str());
    hand->step(dt, model.q.data(), ros_now());
    if (tick % publish_every == 0) {
      js.header.stamp = ros_now();
      js.position = model.q;
      js.velocity = model.qd;
      js.position.resize(names.size() + fingers, hand->finger_position_m());
      js.velocity.resize(names.size() + fingers, hand->finger_velocity_m_s());
      js_pub.publish(js);
    }
    if (hand_pub) {
      if (tick % hand_read_every == 0) hand_read_m = hand->finger_position_m();
      if (tick % hand_publish_every == 0) {
        hand_js.header.stamp = ros_now();
        std::fill(hand_js.position.begin(), hand_js.position.end(), hand_read_m);
        hand_pub.publish(hand_js);
      }
    }
    ++tick;
  }
  spinner.stop();
  return 0;
}
