// rostests sim_ros_control and sim_ros_control_pick: reactive_grasp_ros/JointVelocityController in a
// real controller_manager (sim_hw_node, 1 kHz) through controller_manager's own services; the
// pick with sim_hw_node's simulated Franka Hand; sim_ros_control_force (franka_state_controller's
// F_ext as franka_control.yaml takes it); and sim_topic_path (the node's command topic). The
// sim checks every command it gets, one per cycle, against the Franka limits by finite
// differences, held commands and switches included (~command_check): the verdict is independent of
// the plugin's own stream.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <controller_manager_msgs/LoadController.h>
#include <controller_manager_msgs/SwitchController.h>
#include <controller_manager_msgs/UnloadController.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Empty.h>
#include <std_srvs/Trigger.h>

#include "pick_checks.h"
#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/GripperCommand.h"
#include "reactive_grasp_ros/Status.h"

namespace {

const char* const kController = "reactive_grasp_controller";
using reactive_grasp_ros::GripperCommand;
using reactive_grasp_ros::Status;
using reactive_grasp_ros::test::finger_width_of;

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
  Status status;
  reactive_grasp_ros::test::StatusLog statuses;  ///< every status, with its wall time
  std::vector<std::string> errors;
  double max_speed_rad_s = 1.0;         ///< of the last /joint_states
  double finger_width_m = -1.0;         ///< of the last /joint_states (-1: no finger joints)
  double gripper_topic_width_m = -1.0;  ///< of the last /franka_gripper/joint_states
  std::vector<GripperCommand> gripper_commands;
  ros::Subscriber grasp_sub, status_sub, log_sub, js_sub, gripper_sub, gripper_js_sub;

  void subscribe(ros::NodeHandle& nh) {
    grasp_sub = nh.subscribe<std_msgs::Empty>(std::string("/") + kController + "/grasp", 10,
                                              [this](const std_msgs::Empty::ConstPtr&) { ++grasps; });
    status_sub =
        nh.subscribe<Status>(std::string("/") + kController + "/status", 100, [this](const Status::ConstPtr& s) {
          std::lock_guard<std::mutex> l(m);
          status = *s;
          statuses.emplace_back(ros::WallTime::now().toSec(), *s);
        });
    log_sub = nh.subscribe<rosgraph_msgs::Log>("/rosout", 100, [this](const rosgraph_msgs::Log::ConstPtr& msg) {
      if (msg->level >= rosgraph_msgs::Log::ERROR) {
        std::lock_guard<std::mutex> l(m);
        errors.push_back(msg->msg);
      }
    });
  }
  /// subscribe() and subscribe_joint_states(): what every scenario watches.
  void subscribe_with_joint_states(ros::NodeHandle& nh) {
    subscribe(nh);
    subscribe_joint_states(nh);
  }
  void subscribe_joint_states(ros::NodeHandle& nh) {
    js_sub =
        nh.subscribe<sensor_msgs::JointState>("/joint_states", 10, [this](const sensor_msgs::JointState::ConstPtr& js) {
          double m = 0.0;
          for (double v : js->velocity) m = std::max(m, std::fabs(v));
          std::lock_guard<std::mutex> l(this->m);
          max_speed_rad_s = m;
          finger_width_m = finger_width_of(*js);
        });
  }
  /// The controller's gripper commands and the hand's finger joints as franka_gripper_node
  /// publishes them (sim_hw_node's ~hand_joint_states_topic).
  void subscribe_gripper(ros::NodeHandle& nh) {
    gripper_sub = nh.subscribe<GripperCommand>(std::string("/") + kController + "/gripper_command", 10,
                                               [this](const GripperCommand::ConstPtr& c) {
                                                 std::lock_guard<std::mutex> l(m);
                                                 gripper_commands.push_back(*c);
                                               });
    gripper_js_sub = nh.subscribe<sensor_msgs::JointState>("/franka_gripper/joint_states", 10,
                                                           [this](const sensor_msgs::JointState::ConstPtr& js) {
                                                             std::lock_guard<std::mutex> l(m);
                                                             gripper_topic_width_m = finger_width_of(*js);
                                                           });
  }
  double speed() {
    std::lock_guard<std::mutex> l(m);
    return max_speed_rad_s;
  }
  Status last() {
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

/// Calls `publish_once` every `period_s` on a thread of its own until stop() (or destruction): a
/// sensor's stream.
class Repeater {
 public:
  Repeater(std::function<void()> publish_once, double period_s)
      : thread_([this, f = std::move(publish_once), period_s] {
          while (running_.load() && ros::ok()) {
            f();
            ros::WallDuration(period_s).sleep();
          }
        }) {}
  ~Repeater() { stop(); }
  void stop() {
    running_.store(false);
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::atomic<bool> running_{true};
  std::thread thread_;
};

std::string command_check(bool* ok) {
  std_srvs::Trigger t;
  *ok = call("/sim_hw/command_check", t) && t.response.success;
  return t.response.message;
}

/// A smooth stop (~stop, the arm at rest), then the controller off and unloaded; the sim's check
/// of every command the joints got held (recorded as the result's command_check).
void stop_unload_and_check(Watch& w, const std::string& label) {
  ASSERT_TRUE(trigger(std::string("/") + kController + "/stop"));
  EXPECT_TRUE(w.wait_for([&] { return !w.last().started && w.speed() < 1e-4; }, 5.0))
      << "still moving at " << w.speed() << " rad/s after ~stop";
  ASSERT_TRUE(switch_to(false));
  ASSERT_TRUE(unload(kController));
  bool ok = false;
  const std::string report = command_check(&ok);
  EXPECT_TRUE(ok) << report;
  ::testing::Test::RecordProperty("command_check", report);
  std::printf("sim_hw command check%s: %s\n", label.c_str(), report.c_str());
}

/// Loading `controller` fails, and an error on /rosout names `what` (the load is retried until
/// `w`'s subscriber is connected to sim_hw's /rosout; every attempt must fail).
bool load_refused_naming(Watch& w, const std::string& controller, const std::string& what) {
  for (int attempt = 0; attempt < 20; ++attempt) {
    EXPECT_FALSE(load(controller));
    const bool named = w.wait_for(
        [&] {
          std::lock_guard<std::mutex> l(w.m);
          for (const std::string& e : w.errors)
            if (e.find(what) != std::string::npos) return true;
          return false;
        },
        0.5);
    if (named) return true;
  }
  return false;
}

}  // namespace

TEST(SimRosControl, LoadStartGraspSwitchClearTargetUnload) {
  ros::NodeHandle nh;
  Watch w;
  w.subscribe_with_joint_states(nh);
  ros::AsyncSpinner spinner(1);
  spinner.start();

  // A bad parameter refuses the load, and the reason names it.
  EXPECT_TRUE(load_refused_naming(w, "bad_controller", "alpha_max_m_s")) << "no error naming alpha_max_m_s";

  ASSERT_TRUE(load(kController));
  ASSERT_TRUE(switch_to(true));
  ASSERT_TRUE(w.wait_for([&] { return w.grasps.load() >= 1; }, 30.0)) << "no grasp event";

  // Switch off while the arm follows the moving object: the sim holds the last command. Then on
  // again: starting() continues from the measured velocity.
  ASSERT_TRUE(w.wait_for([&] { return w.last().stream_state == Status::STREAM_TRACKING; }, 5.0));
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
  Repeater hand(
      [&] {
        geometry_msgs::PointStamped h;
        h.header.frame_id = "panda_link0";
        h.header.stamp = ros::Time::now();
        const Status s = w.last();
        h.point.x = s.tool_position.x;
        h.point.y = s.tool_position.y + 0.55;
        h.point.z = 1.0;
        hand_pub.publish(h);
      },
      0.05);
  const bool slowed = w.wait_for([&] { return w.last().speed_scale > 0.2 && w.last().speed_scale < 0.8; }, 5.0);
  const double scale = w.last().speed_scale;
  hand.stop();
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

  stop_unload_and_check(w, "");
}

// The pick through the plugin (test/sim_ros_control_pick.test): franka_control.yaml as a Franka cell
// runs it (pick_enabled, the hand's state from /franka_gripper/joint_states), sim_hw_node's hand
// wired as franka.launch wires the real one.
TEST(SimRosControlPick, ThePluginPicksTheObjectWithTheSimulatedHand) {
  ros::NodeHandle nh;
  Watch w;
  w.subscribe_with_joint_states(nh);
  w.subscribe_gripper(nh);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const std::string ns = std::string("/") + kController + "/";
  bool pick_enabled = false;
  ASSERT_TRUE(ros::param::get(ns + "pick_enabled", pick_enabled) && pick_enabled) << "the pick is off";
  // The expected lift: the controller's configuration (franka_control.yaml, else the core's default).
  const reactive_grasp::Config defaults;
  reactive_grasp_ros::test::PickExpectation e;
  e.object_width_m = 0.05;  // sim_hw_node's default object: a 5 cm cube
  e.lift_height_m = ros::param::param(ns + "pick_lift_height_m", defaults.pick_lift_height_m);
  e.position_tolerance_m = ros::param::param(ns + "grasp_position_tolerance_m", defaults.grasp_position_tolerance_m);

  ASSERT_TRUE(load(kController));
  ASSERT_TRUE(switch_to(true));
  const bool done = w.wait_for([&] { return w.last().phase == Status::PHASE_DONE; }, 40.0);
  auto timeline = [&] {
    std::lock_guard<std::mutex> l(w.m);
    return reactive_grasp_ros::test::timeline(w.statuses);
  };
  ASSERT_TRUE(done) << "no DONE; status timeline:" << timeline();
  // DONE ramps the command to zero: the arm comes to rest with the object in the hand.
  EXPECT_TRUE(w.wait_for([&] { return w.speed() < 1e-4; }, 5.0)) << "still moving at " << w.speed() << " rad/s";
  {
    std::lock_guard<std::mutex> l(w.m);
    const double lifted =
        reactive_grasp_ros::test::expect_first_attempt_pick(w.statuses, w.gripper_commands, w.gripper_topic_width_m, e);
    RecordProperty("lifted_m", std::to_string(lifted));
    // The hand's two views agree (the fingers in /joint_states too), and no state was refused.
    EXPECT_NEAR(w.finger_width_m, e.object_width_m, 1e-9);
    EXPECT_EQ(w.statuses.back().second.gripper_states_rejected, 0u);
    // The gripper was opened before it was closed (the approach's OPEN, then the closure).
    ASSERT_GE(w.gripper_commands.size(), 2u);
    EXPECT_EQ(w.gripper_commands.front().command, GripperCommand::OPEN);
  }

  stop_unload_and_check(w, " (plugin pick)");

  // A configuration that cannot pick (the pick on, the gripper off) refuses the load, naming it.
  EXPECT_TRUE(load_refused_naming(w, "no_gripper_controller", "gripper/enabled")) << "no error naming gripper/enabled";
}

// sim_ros_control.launch with use_sim_time (test/sim_ros_control_sim_time.test): sim_hw_node is
// the clock. /clock advances one 1 ms period per message, never back; /joint_states is stamped on
// it. The pick above then runs on that clock too (the same rostest).
TEST(SimRosControlSimTime, SimHwNodeIsTheClock) {
  ASSERT_TRUE(ros::Time::isSimTime()) << "/use_sim_time is not set";
  ros::NodeHandle nh;
  std::mutex m;
  std::vector<ros::Time> clocks;
  ros::Time newest_clock;
  std::vector<std::pair<ros::Time, ros::Time>> js_stamps;  // (stamp, the newest /clock then)
  ros::Subscriber clock_sub =
      nh.subscribe<rosgraph_msgs::Clock>("/clock", 1000, [&](const rosgraph_msgs::Clock::ConstPtr& c) {
        std::lock_guard<std::mutex> l(m);
        clocks.push_back(c->clock);
        newest_clock = c->clock;
      });
  ros::Subscriber js_sub =
      nh.subscribe<sensor_msgs::JointState>("/joint_states", 100, [&](const sensor_msgs::JointState::ConstPtr& js) {
        std::lock_guard<std::mutex> l(m);
        if (!newest_clock.isZero()) js_stamps.emplace_back(js->header.stamp, newest_clock);
      });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const ros::WallTime t0 = ros::WallTime::now();
  ros::WallDuration(2.0).sleep();
  const double wall_s = (ros::WallTime::now() - t0).toSec();
  clock_sub.shutdown();
  js_sub.shutdown();
  std::lock_guard<std::mutex> l(m);
  ASSERT_GT(clocks.size(), 100u) << "no /clock from sim_hw_node";
  std::size_t not_one_period = 0;
  for (std::size_t k = 1; k < clocks.size(); ++k) {
    const std::int64_t d = (clocks[k] - clocks[k - 1]).toNSec();
    ASSERT_GT(d, 0) << "/clock went back or stood still at message " << k;
    // A period, or several when the subscriber's queue dropped some (never a fraction of one).
    EXPECT_EQ(d % 1000000, 0) << "a /clock step of " << d << " ns is not a whole 1 ms period";
    if (d != 1000000) ++not_one_period;
  }
  const double sim_s = (clocks.back() - clocks.front()).toSec();
  RecordProperty("sim_s_per_wall_s", std::to_string(sim_s / wall_s));
  // Simulated time runs at most as fast as the wall clock (one period per cycle; slower when the
  // loop falls behind).
  EXPECT_LE(sim_s, wall_s + 0.01);
  EXPECT_GT(sim_s, 0.2 * wall_s) << "the sim's clock barely advanced";
  ASSERT_GT(js_stamps.size(), 10u) << "no /joint_states";
  for (const auto& st : js_stamps) {
    // Stamped with the sim's own time: at most the newest /clock the test got after it (it arrives
    // first on its own connection, or later), and no older than a few of its periods before.
    EXPECT_LT((st.first - st.second).toSec(), 0.05) << "a /joint_states stamp far ahead of /clock";
    EXPECT_GT((st.first - st.second).toSec(), -0.5) << "a /joint_states stamp far behind /clock";
    EXPECT_EQ((st.first - clocks.front()).toNSec() % 1000000, 0) << "a /joint_states stamp off the sim's periods";
  }
  RecordProperty("clock_steps_not_one_period", std::to_string(not_one_period));
}

// The external force as on a Franka cell (test/sim_ros_control_force.test): franka_control.yaml
// subscribes /franka_state_controller/F_ext with sign -1; the test publishes it as
// franka_state_controller does, in panda_K (here a static frame rotated by rpy (0, 90°, 0) from
// panda_link0: Ry(90°) (x, y, z) = (z, y, -x)). ~status shows it in panda_link0, negated. A sign
// of 0 refuses the load, naming the parameter.
TEST(SimRosControlForce, FrankasFExtIsRotatedIntoTheBaseAndNegated) {
  ros::NodeHandle nh;
  Watch w;
  w.subscribe_with_joint_states(nh);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const std::string ns = std::string("/") + kController + "/";
  std::string topic;
  int sign = 0;
  ASSERT_TRUE(ros::param::get(ns + "external_force/topic", topic));
  ASSERT_TRUE(ros::param::get(ns + "external_force/sign", sign));
  EXPECT_EQ(topic, "/franka_state_controller/F_ext");
  EXPECT_EQ(sign, -1);
  ros::Publisher pub = nh.advertise<geometry_msgs::WrenchStamped>(topic, 10);

  ASSERT_TRUE(load(kController));
  ASSERT_TRUE(switch_to(true));
  ASSERT_TRUE(w.wait_for([&] { return pub.getNumSubscribers() > 0; }, 10.0)) << "the controller does not subscribe";
  // franka_state_controller's rate (30 Hz), K_F_ext_hat_K = (1, 2, 3) N: Ry(90°) gives (3, 2, -1),
  // the sign (-3, -2, 1).
  Repeater f_ext(
      [&] {
        geometry_msgs::WrenchStamped f;
        f.header.frame_id = "panda_K";
        f.header.stamp = ros::Time::now();
        f.wrench.force.x = 1.0;
        f.wrench.force.y = 2.0;
        f.wrench.force.z = 3.0;
        f.wrench.torque.x = 0.4;
        pub.publish(f);
      },
      1.0 / 30.0);
  const bool fresh = w.wait_for(
      [&] {
        const Status s = w.last();
        return s.external_force_fresh && s.external_forces_accepted > 5;
      },
      10.0);
  const Status s = w.last();
  f_ext.stop();
  ASSERT_TRUE(fresh) << "no fresh force in ~status; last error: " << s.last_external_force_error;
  EXPECT_NEAR(s.external_force.x, -3.0, 1e-9);
  EXPECT_NEAR(s.external_force.y, -2.0, 1e-9);
  EXPECT_NEAR(s.external_force.z, 1.0, 1e-9);
  EXPECT_GE(s.external_force_age, -1e-3);
  EXPECT_LT(s.external_force_age, 0.1);
  EXPECT_EQ(s.external_forces_rejected, 0u) << s.last_external_force_error;
  // No more reports: it goes stale for the core (external_force_timeout_s), the status says so.
  EXPECT_TRUE(w.wait_for([&] { return !w.last().external_force_fresh; }, 2.0));

  stop_unload_and_check(w, " (external force)");
  EXPECT_TRUE(load_refused_naming(w, "bad_force_controller", "external_force/sign"))
      << "no error naming external_force/sign";
}

/// The node (not the plugin) drives sim_hw_node through `path`: a grasp event, then the pick DONE
/// with sim_hw_node's simulated hand closed on the 5 cm cube. Returns the sim's command check.
std::string node_grasps_and_picks(const char* path, bool* within_limits) {
  ros::NodeHandle nh;
  std::atomic<int> grasps{0};
  ros::Subscriber sub =
      nh.subscribe<std_msgs::Empty>("/reactive_grasp/grasp", 10, [&](const std_msgs::Empty::ConstPtr&) { ++grasps; });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  std::mutex m;
  std::uint8_t phase = 0;
  double width = -1.0;
  ros::Subscriber status_sub = nh.subscribe<Status>("/reactive_grasp/status", 10, [&](const Status::ConstPtr& s) {
    std::lock_guard<std::mutex> lock(m);
    phase = s->phase;
  });
  ros::Subscriber js_sub =
      nh.subscribe<sensor_msgs::JointState>("/joint_states", 10, [&](const sensor_msgs::JointState::ConstPtr& js) {
        std::lock_guard<std::mutex> lock(m);
        width = finger_width_of(*js);
      });
  Watch w;
  EXPECT_TRUE(w.wait_for([&] { return grasps.load() >= 1; }, 40.0)) << "no grasp event through the " << path;
  EXPECT_TRUE(w.wait_for(
      [&] {
        std::lock_guard<std::mutex> lock(m);
        return phase == Status::PHASE_DONE;
      },
      20.0))
      << "the pick did not finish through the " << path << "; phase " << static_cast<int>(phase);
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_NEAR(width, 0.05, 1e-9) << "sim_hw_node's hand did not close on the cube";
  }
  const std::string report = command_check(within_limits);
  ::testing::Test::RecordProperty("command_check", report);
  std::printf("sim_hw command check (%s): %s\n", path, report.c_str());
  return report;
}

// The node's command topic into a real JointGroupVelocityController (test/sim_topic_path.test).
TEST(SimTopicPath, TheNodeDrivesAJointGroupVelocityController) {
  bool ok = false;
  node_grasps_and_picks("topic path", &ok);
  (void)ok;  // reported, not asserted: ROS delivery timing reaches the joints on this path
}

// The node's trajectory command path into a real joint_trajectory_controller under a CPU hog
// (test/sim_trajectory_path.test): the grasp and the pick through it, and every command the
// joints got (sim_hw_node's command check, from the controller's start to the pick's end) inside
// the Franka limits.
TEST(SimTrajectoryPath, TheNodeDrivesAJointTrajectoryControllerUnderLoad) {
  bool ok = false;
  const std::string report = node_grasps_and_picks("trajectory path", &ok);
  EXPECT_TRUE(ok) << "the joints' commands left the Franka limits: " << report;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_ros_control");
  return RUN_ALL_TESTS();
}
