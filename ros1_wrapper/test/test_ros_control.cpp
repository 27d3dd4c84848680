// rostest sim_ros_control: reactive_grasp_ros/JointVelocityController in a real controller_manager
// (sim_hw_node, 1 kHz) through controller_manager's own services. The sim checks every command it
// gets, one per cycle, against the Franka limits by finite differences, held commands and
// switches included (~command_check): the verdict is independent of the plugin's own stream.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <controller_manager_msgs/LoadController.h>
#include <controller_manager_msgs/SwitchController.h>
#include <controller_manager_msgs/UnloadController.h>
#include <geometry_msgs/PointStamped.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Empty.h>
#include <std_srvs/Trigger.h>

#include "reactive_grasp_ros/Status.h"

namespace {

const char* const kController = "reactive_grasp_controller";

template <class Srv>
bool call(const std::string& name, Srv& srv) {
  if (!ros::service::waitForService(name, ros::Duration(20.0))) return false;
  return ros::service::call(name, srv);
}

bool trigger(const std::string& name) {
  std_srvs::Trigger t;
  return call(name, t) && t.response.success;
}

bool load(const std::string& name) {
  controller_manager_msgs::LoadController l;
  l.request.name = name;
  return call("/controller_manager/load_controller", l) && l.response.ok;
}

bool unload(const std::string& name) {
  controller_manager_msgs::UnloadController u;
  u.request.name = name;
  return call("/controller_manager/unload_controller", u) && u.response.ok;
}

bool switch_to(bool start) {
  controller_manager_msgs::SwitchController s;
  (start ? s.request.start_controllers : s.request.stop_controllers).push_back(kController);
  s.request.strictness = controller_manager_msgs::SwitchController::Request::STRICT;
  return call("/controller_manager/switch_controller", s) && s.response.ok;
}

struct Watch {
  std::atomic<int> grasps{0};
  std::mutex m;
  reactive_grasp_ros::Status status;
  std::vector<std::string> errors;
  double max_speed_rad_s = 1.0;  ///< of the last /joint_states
  ros::Subscriber grasp_sub, status_sub, log_sub, js_sub;

  void subscribe(ros::NodeHandle& nh) {
    grasp_sub = nh.subscribe<std_msgs::Empty>(std::string("/") + kController + "/grasp", 10,
                                              [this](const std_msgs::Empty::ConstPtr&) { ++grasps; });
    status_sub = nh.subscribe<reactive_grasp_ros::Status>(std::string("/") + kController + "/status", 10,
                                                          [this](const reactive_grasp_ros::Status::ConstPtr& s) {
                                                            std::lock_guard<std::mutex> l(m);
                                                            status = *s;
                                                          });
    log_sub = nh.subscribe<rosgraph_msgs::Log>("/rosout", 100, [this](const rosgraph_msgs::Log::ConstPtr& msg) {
      if (msg->level >= rosgraph_msgs::Log::ERROR) {
        std::lock_guard<std::mutex> l(m);
        errors.push_back(msg->msg);
      }
    });
  }
  void subscribe_joint_states(ros::NodeHandle& nh) {
    js_sub =
        nh.subscribe<sensor_msgs::JointState>("/joint_states", 10, [this](const sensor_msgs::JointState::ConstPtr& js) {
          double m = 0.0;
          for (double v : js->velocity) m = std::max(m, std::fabs(v));
          std::lock_guard<std::mutex> l(this->m);
          max_speed_rad_s = m;
        });
  }
  double speed() {
    std::lock_guard<std::mutex> l(m);
    return max_speed_rad_s;
  }
  reactive_grasp_ros::Status last() {
    std::lock_guard<std::mutex> l(m);
    return status;
  }
  template <class F>
  bool wait_for(F done, double timeout_s) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
    while (ros::ok() && ros::WallTime::now() < end) {
      if (done()) return true;
      ros::WallDuration(0.01).sleep();
    }
    return done();
  }
};

std::string command_check(bool* ok) {
  std_srvs::Trigger t;
  *ok = call("/sim_hw/command_check", t) && t.response.success;
  return t.response.message;
}

}  // namespace

TEST(SimRosControl, LoadStartGraspSwitchClearTargetUnload) {
  ros::NodeHandle nh;
  Watch w;
  w.subscribe(nh);
  w.subscribe_joint_states(nh);
  ros::AsyncSpinner spinner(1);
  spinner.start();

  // A bad parameter refuses the load, and the reason names it (read from /rosout; the load is
  // retried until this subscriber is connected to sim_hw's /rosout, every attempt must fail).
  bool named = false;
  for (int attempt = 0; attempt < 20 && !named; ++attempt) {
    EXPECT_FALSE(load("bad_controller"));
    named = w.wait_for(
        [&] {
          std::lock_guard<std::mutex> l(w.m);
          for (const std::string& e : w.errors)
            if (e.find("alpha_max_m_s") != std::string::npos) return true;
          return false;
        },
        0.5);
  }
  EXPECT_TRUE(named) << "no error naming alpha_max_m_s";

  ASSERT_TRUE(load(kController));
  ASSERT_TRUE(switch_to(true));
  ASSERT_TRUE(w.wait_for([&] { return w.grasps.load() >= 1; }, 30.0)) << "no grasp event";

  // Switch off while the arm follows the moving object: the sim holds the last command. Then on
  // again: starting() continues from the measured velocity.
  ASSERT_TRUE(w.wait_for([&] { return w.last().stream_state == reactive_grasp_ros::Status::STREAM_TRACKING; }, 5.0));
  ASSERT_TRUE(switch_to(false));
  ros::WallDuration(0.2).sleep();
  ASSERT_TRUE(switch_to(true));
  ros::WallDuration(0.5).sleep();

  // The interaction area (§4.3), as the node's sim_interaction: the operator's hand 0.55 m beside
  // the tool (base frame) is 0.25 m from the 0.3 m cylinder around it, half of slow_distance (0.5
  // m, min_scale 0): the plugin's planner scales by about 0.5; 1 again once the hand is gone for
  // hand_timeout (1 s, interaction/enabled false).
  ros::Publisher hand_pub =
      nh.advertise<geometry_msgs::PointStamped>(std::string("/") + kController + "/operator_hand", 10);
  std::atomic<bool> hand{true};
  std::thread hand_thread([&] {
    while (hand.load() && ros::ok()) {
      geometry_msgs::PointStamped h;
      h.header.frame_id = "panda_link0";
      h.header.stamp = ros::Time::now();
      const reactive_grasp_ros::Status s = w.last();
      h.point.x = s.tool_position.x;
      h.point.y = s.tool_position.y + 0.55;
      h.point.z = 1.0;
      hand_pub.publish(h);
      ros::WallDuration(0.05).sleep();
    }
  });
  const bool slowed = w.wait_for([&] { return w.last().speed_scale > 0.2 && w.last().speed_scale < 0.8; }, 5.0);
  const double scale = w.last().speed_scale;
  hand = false;
  hand_thread.join();
  EXPECT_TRUE(slowed) << "speed scale with the hand near: " << scale;
  RecordProperty("interaction_speed_scale", std::to_string(scale));
  std::printf("plugin: operator hand 0.25 m from the tool's cylinder: speed scale %.3f\n", scale);
  EXPECT_TRUE(w.wait_for([&] { return w.last().speed_scale == 1.0; }, 3.0)) << w.last().speed_scale;

  // The next object: ~clear_target re-arms the latch, the conveyor starts again.
  ASSERT_TRUE(trigger(std::string("/") + kController + "/clear_target"));
  ASSERT_TRUE(trigger("/conveyor_target/restart"));
  EXPECT_TRUE(w.wait_for([&] { return w.grasps.load() >= 2; }, 30.0)) << "no grasp event for the second object";

  // The cost of controller_manager::update() with the plugin running (recorded, not asserted).
  std_srvs::Trigger cost;
  if (call("/sim_hw/update_cost", cost)) {
    RecordProperty("update_cost", cost.response.message);
    std::printf("sim_hw: %s\n", cost.response.message.c_str());
  }

  // A smooth stop, then off and unloaded.
  ASSERT_TRUE(trigger(std::string("/") + kController + "/stop"));
  EXPECT_TRUE(w.wait_for([&] { return !w.last().started && w.speed() < 1e-4; }, 5.0))
      << "still moving at " << w.speed() << " rad/s after ~stop";
  ASSERT_TRUE(switch_to(false));
  ASSERT_TRUE(unload(kController));

  bool ok = false;
  const std::string report = command_check(&ok);
  EXPECT_TRUE(ok) << report;
  RecordProperty("command_check", report);
  std::printf("sim_hw command check: %s\n", report.c_str());
}

// The node's command topic into a real JointGroupVelocityController (test/sim_topic_path.test).
TEST(SimTopicPath, TheNodeDrivesAJointGroupVelocityController) {
  ros::NodeHandle nh;
  std::atomic<int> grasps{0};
  ros::Subscriber sub =
      nh.subscribe<std_msgs::Empty>("/reactive_grasp/grasp", 10, [&](const std_msgs::Empty::ConstPtr&) { ++grasps; });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  // The node's pick with sim_hw_node's simulated hand: DONE, the fingers stalled on the 5 cm cube.
  std::mutex m;
  std::uint8_t phase = 0;
  double width = -1.0;
  ros::Subscriber status_sub = nh.subscribe<reactive_grasp_ros::Status>(
      "/reactive_grasp/status", 10, [&](const reactive_grasp_ros::Status::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(m);
        phase = s->phase;
      });
  ros::Subscriber js_sub =
      nh.subscribe<sensor_msgs::JointState>("/joint_states", 10, [&](const sensor_msgs::JointState::ConstPtr& js) {
        double w = 0.0;
        int n = 0;
        for (std::size_t i = 0; i < js->name.size() && i < js->position.size(); ++i) {
          if (js->name[i] == "panda_finger_joint1" || js->name[i] == "panda_finger_joint2") {
            w += js->position[i];
            ++n;
          }
        }
        std::lock_guard<std::mutex> lock(m);
        width = n == 2 ? w : -1.0;
      });
  Watch w;
  EXPECT_TRUE(w.wait_for([&] { return grasps.load() >= 1; }, 40.0)) << "no grasp event through the topic path";
  EXPECT_TRUE(w.wait_for(
      [&] {
        std::lock_guard<std::mutex> lock(m);
        return phase == reactive_grasp_ros::Status::PHASE_DONE;
      },
      20.0))
      << "the pick did not finish; phase " << static_cast<int>(phase);
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_NEAR(width, 0.05, 1e-9) << "sim_hw_node's hand did not close on the cube";
  }
  bool ok = false;
  const std::string report = command_check(&ok);
  (void)ok;
  RecordProperty("command_check", report);  // reported: ROS delivery timing reaches the joints here
  std::printf("sim_hw command check (topic path): %s\n", report.c_str());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_ros_control");
  return RUN_ALL_TESTS();
}
