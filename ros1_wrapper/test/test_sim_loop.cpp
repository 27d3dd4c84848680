// rostest scenarios on a real master (rostest's), each in its own .test file with sim.launch:
//
//   SimLoop.ConveyorTargetIsGraspedBeforeThePhotocell   (sim_grasp.test, 30 Hz; sim_grasp_60hz.test;
//                                                         the paper's behaviour: pick_enabled false)
//   SimLoop.ThePickClosesTheHandOnTheObjectAndLiftsIt   (sim_pick.test: the pick phases, the simulated hand)
//   SimLoop.EmptyClosuresRetryThenThePickFails   (sim_pick_empty.test: the hand never meets the object)
//   SimLoop.SlowTargetsWithBadMessagesInBetweenAreStillGrasped   (sim_grasp_5hz_bad_targets.test)
//   SimLoop.ObstacleOnThePathStopsTheArmAndItResumesWhenCleared   (sim_obstacle.test)
//   SimLoop.LosingJointStatesRampsTheOutputToZero   (sim_joint_state_loss.test)
//   SimLoop.SoakMovingObstaclesBadTargetsPausedJointStates   (sim_soak.test)
//   SimLoop.OperatorHandSlowsTheArmAndReconfigureChangesTheCore   (sim_interaction.test; and the services)
//   SimLoop.ExternalForceIsRotatedSignCorrectedAndAnUnknownFrameDropped   (sim_external_force.test)
//   StartupErrors.*   (startup_errors.test)
//
// Every SimLoop scenario also checks the whole published stream against the Franka limits
// (franka_limits.md): velocity, and acceleration / jerk as finite differences of consecutive
// samples over 1 ms. Consecutive means consecutive sample indices of ~stream (the node's own
// sample counter), not arrival times: ROS delivers messages in bursts on a loaded machine, the
// robot would see them 1 ms apart.
#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <dynamic_reconfigure/DoubleParameter.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <std_msgs/Empty.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/SetBool.h>
#include <std_srvs/Trigger.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include "pick_checks.h"
#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/GripperCommand.h"
#include "reactive_grasp_ros/Status.h"
#include "reactive_grasp_ros/StreamSample.h"
#include "reactive_grasp_ros/limit_check.h"

namespace rg = reactive_grasp;
using reactive_grasp_ros::GripperCommand;
using reactive_grasp_ros::Status;
using reactive_grasp_ros::StreamLimitCheck;
using reactive_grasp_ros::StreamSample;
using reactive_grasp_ros::test::finger_width_of;

namespace {

constexpr double kPhotocellDeadline = 0.9 / (5.0 / 60.0);  // 0.9 m of belt at 5 m/min = 10.8 s

double now_s() { return ros::WallTime::now().toSec(); }

/// Everything the scenarios watch, filled by the subscribers' callbacks.
class Observer {
 public:
  Observer() : limits_(rg::Model::panda().limits()), check_(limits_, 1e-3) {
    ros::NodeHandle nh;
    ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    stream_sub_ = nh.subscribe("/reactive_grasp/stream", 20000, &Observer::on_stream, this, hints);
    command_sub_ = nh.subscribe("/joint_group_velocity_controller/command", 20000, &Observer::on_command, this, hints);
    status_sub_ = nh.subscribe("/reactive_grasp/status", 100, &Observer::on_status, this);
    grasp_sub_ = nh.subscribe("/reactive_grasp/grasp", 10, &Observer::on_grasp, this);
    target_sub_ = nh.subscribe("/grasp_target", 100, &Observer::on_target, this);
    marker_sub_ = nh.subscribe("/reactive_grasp/markers", 10, &Observer::on_markers, this);
    joint_state_sub_ = nh.subscribe("/joint_states", 10, &Observer::on_joint_state, this);
    gripper_sub_ = nh.subscribe("/reactive_grasp/gripper_command", 10, &Observer::on_gripper, this);
  }

  /// Waits until `pred()` (called under the lock) holds or `timeout_s` passes.
  bool wait_for(const std::function<bool()>& pred, double timeout_s) {
    const double end = now_s() + timeout_s;
    while (now_s() < end && ros::ok()) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (pred()) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::lock_guard<std::mutex> lock(mutex_);
    return pred();
  }

  std::mutex mutex_;
  rg_joint_limits limits_;
  StreamLimitCheck check_;
  // Stream.
  std::uint64_t samples = 0, first_index = 0, last_index = 0;
  double first_sample_s = 0.0, last_sample_s = 0.0;
  std::array<double, 7> qd{};
  double max_abs_qd = 0.0;     // of the last sample
  double zero_since_s = -1.0;  // wall time since which every sample was exactly zero (-1: not zero)
  std::uint64_t commands = 0;
  std::size_t bad_command_size = 0;
  // Status.
  Status status;
  bool have_status = false;
  std::vector<std::pair<double, Status>> statuses;
  // Events.
  double grasp_s = -1.0;
  double first_target_s = -1.0, first_target_stamp_s = -1.0;
  geometry_msgs::PoseStamped last_target;
  // Markers: the largest point count seen per namespace (ADD only), and the blocked waypoint.
  std::map<std::string, std::size_t> marker_points;
  bool blocked_marker = false;
  // The last occupied-voxel marker (voxel centres; empty after a DELETE) and how many came.
  std::vector<geometry_msgs::Point> obstacle_voxels;
  std::uint64_t obstacle_markers = 0;
  sensor_msgs::JointState last_joint_state;
  std::vector<GripperCommand> gripper_commands;

 private:
  void on_markers(const visualization_msgs::MarkerArray::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& mk : m->markers) {
      if (mk.ns == "obstacles") {
        obstacle_voxels =
            mk.action == visualization_msgs::Marker::ADD ? mk.points : std::vector<geometry_msgs::Point>{};
        ++obstacle_markers;
      }
      if (mk.action != visualization_msgs::Marker::ADD) continue;
      marker_points[mk.ns] = std::max(marker_points[mk.ns], mk.points.size());
      if (mk.ns == "blocked_waypoint") blocked_marker = true;
    }
  }
  void on_joint_state(const sensor_msgs::JointState::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_joint_state = *m;
  }
  void on_stream(const StreamSample::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    const double t = now_s();
    if (samples == 0) {
      first_index = m->index;
      first_sample_s = t;
    }
    ++samples;
    last_index = m->index;
    last_sample_s = t;
    check_.add(m->index, m->velocity.data(), m->velocity.size());
    max_abs_qd = 0.0;
    for (std::size_t i = 0; i < m->velocity.size() && i < 7; ++i) {
      qd[i] = m->velocity[i];
      max_abs_qd = std::max(max_abs_qd, std::fabs(m->velocity[i]));
    }
    if (max_abs_qd == 0.0) {
      if (zero_since_s < 0.0) zero_since_s = t;
    } else {
      zero_since_s = -1.0;
    }
  }
  void on_command(const std_msgs::Float64MultiArray::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++commands;
    if (m->data.size() != 7) ++bad_command_size;
  }
  void on_gripper(const GripperCommand::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    gripper_commands.push_back(*m);
  }
  void on_status(const Status::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    status = *m;
    have_status = true;
    statuses.emplace_back(now_s(), *m);
  }
  void on_grasp(const std_msgs::Empty::ConstPtr&) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (grasp_s < 0.0) grasp_s = now_s();
  }
  void on_target(const geometry_msgs::PoseStamped::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (first_target_s < 0.0) {
      first_target_s = now_s();
      first_target_stamp_s = m->header.stamp.toSec();
    }
    last_target = *m;
  }

  ros::Subscriber stream_sub_, command_sub_, status_sub_, grasp_sub_, target_sub_, marker_sub_, joint_state_sub_,
      gripper_sub_;
};

/// The checks every scenario ends with: the stream respected the Franka limits, ran at 1 kHz
/// (by its own sample count over wall time) and the command topic carried it.
void expect_stream_healthy(Observer& o, std::uint64_t min_samples = 2000) {
  std::lock_guard<std::mutex> lock(o.mutex_);
  EXPECT_TRUE(o.check_.ok()) << (o.check_.failures().empty() ? "" : o.check_.failures().front());
  EXPECT_GT(o.check_.samples(), min_samples);
  const double span = o.last_sample_s - o.first_sample_s;
  const double rate = span > 0.0 ? static_cast<double>(o.last_index - o.first_index) / span : 0.0;
  EXPECT_GT(rate, 900.0) << "stream samples per second of wall time";
  EXPECT_LT(rate, 1100.0);
  // Messages lost between the node and this test (subscriber queue) are allowed, but rare.
  EXPECT_LT(static_cast<double>(o.check_.gaps()), 0.02 * static_cast<double>(o.samples) + 5.0);
  EXPECT_GT(o.commands, o.samples / 2);
  EXPECT_EQ(o.bad_command_size, 0u);
  std::printf(
      "stream: %llu samples (indices %llu..%llu), %.1f Hz, %llu gaps; max |v|/limit %.3f, |a|/limit %.3f, "
      "|j|/limit %.3f; %llu command messages\n",
      static_cast<unsigned long long>(o.samples), static_cast<unsigned long long>(o.first_index),
      static_cast<unsigned long long>(o.last_index), rate, static_cast<unsigned long long>(o.check_.gaps()),
      o.check_.max_velocity_ratio(), o.check_.max_acceleration_ratio(), o.check_.max_jerk_ratio(),
      static_cast<unsigned long long>(o.commands));
  ::testing::Test::RecordProperty("max_acceleration_ratio", std::to_string(o.check_.max_acceleration_ratio()));
  ::testing::Test::RecordProperty("max_jerk_ratio", std::to_string(o.check_.max_jerk_ratio()));
}

/// The status transitions (phase / stop reason), for failure messages.
std::string timeline(Observer& o) {
  std::lock_guard<std::mutex> lock(o.mutex_);
  return reactive_grasp_ros::test::timeline(o.statuses);
}

bool wait_until_running(Observer& o) {
  return o.wait_for([&] { return o.samples > 100 && o.have_status; }, 30.0);
}

// ---------------------------------------------------------------------------------------
// Point clouds for the obstacle scenario (built in the base frame, published in camera_link).

struct Sphere {
  tf2::Vector3 center;
  double radius;
};

/// Points a downward camera at `sensor` sees: the spheres' visible caps and a floor patch at
/// `floor_z` (`half_width` around `patch_center`, 1 cm grid), minus the floor points the spheres
/// hide.
std::vector<tf2::Vector3> scene(const tf2::Vector3& sensor, const std::vector<Sphere>& spheres,
                                const tf2::Vector3& patch_center, double half_width, double floor_z) {
  std::vector<tf2::Vector3> pts;
  auto hidden = [&](const tf2::Vector3& p) {
    for (const Sphere& sphere : spheres) {
      const tf2::Vector3 d = (p - sensor).normalized();
      const tf2::Vector3 oc = sensor - sphere.center;
      const double b = oc.dot(d);
      const double c = oc.length2() - sphere.radius * sphere.radius;
      const double disc = b * b - c;
      if (disc < 0.0) continue;
      const double t = -b - std::sqrt(disc);
      if (t > 0.0 && t < (p - sensor).length() - 1e-6) return true;
    }
    return false;
  };
  for (double dx = -half_width; dx <= half_width + 1e-9; dx += 0.01) {
    for (double dy = -half_width; dy <= half_width + 1e-9; dy += 0.01) {
      const tf2::Vector3 p(patch_center.x() + dx, patch_center.y() + dy, floor_z);
      if (!hidden(p)) pts.push_back(p);
    }
  }
  for (const Sphere& sphere : spheres) {
    const int n = 3000;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / n;
      const double rho = std::sqrt(1.0 - z * z);
      const tf2::Vector3 p =
          sphere.center + sphere.radius * tf2::Vector3(rho * std::cos(golden * i), rho * std::sin(golden * i), z);
      if ((p - sphere.center).dot(sensor - p) > 0.0) pts.push_back(p);  // the cap facing the sensor
    }
  }
  return pts;
}

sensor_msgs::PointCloud2 to_cloud(const std::vector<tf2::Vector3>& base_points, const tf2::Transform& sensor_T_base,
                                  const std::string& frame) {
  sensor_msgs::PointCloud2 cloud;
  cloud.header.frame_id = frame;
  cloud.header.stamp = ros::Time::now();
  sensor_msgs::PointCloud2Modifier mod(cloud);
  mod.setPointCloud2FieldsByString(1, "xyz");
  mod.resize(base_points.size());
  sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
  for (const tf2::Vector3& p : base_points) {
    const tf2::Vector3 s = sensor_T_base * p;
    *x = static_cast<float>(s.x());
    *y = static_cast<float>(s.y());
    *z = static_cast<float>(s.z());
    ++x;
    ++y;
    ++z;
  }
  return cloud;
}

tf2::Vector3 vec(const geometry_msgs::Point& p) { return tf2::Vector3(p.x, p.y, p.z); }

/// What the obstacle scenarios publish clouds with: tf (for the camera frame) and the publisher.
struct CameraRig {
  ros::NodeHandle nh;
  tf2_ros::Buffer tf{ros::Duration(10.0)};
  tf2_ros::TransformListener listener{tf};
  ros::Publisher cloud_pub = nh.advertise<sensor_msgs::PointCloud2>("/camera/depth/points", 2);
};

/// base_T_camera of sim.launch's camera frame; "" or why not.
std::string lookup_camera(tf2_ros::Buffer& tf, tf2::Transform* base_T_camera) {
  try {
    const geometry_msgs::TransformStamped m =
        tf.lookupTransform("panda_link0", "camera_link", ros::Time(0), ros::Duration(10.0));
    tf2::fromMsg(m.transform, *base_T_camera);
    return "";
  } catch (const tf2::TransformException& e) {
    return std::string("no camera_link frame: ") + e.what();
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------

TEST(SimLoop, ConveyorTargetIsGraspedBeforeThePhotocell) {
  Observer o;
  ASSERT_TRUE(wait_until_running(o)) << "no stream / status from reactive_grasp_node";
  ASSERT_TRUE(o.wait_for([&] { return o.first_target_s > 0.0; }, 20.0)) << "no conveyor target";
  // Wait for the grasp event (deadline plus a margin, to report how late a failure is).
  o.wait_for([&] { return o.grasp_s > 0.0; }, kPhotocellDeadline + 3.0);
  double grasp_after_s = 0.0, object_y = 0.0;
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    ASSERT_GT(o.grasp_s, 0.0) << "no grasp event; last status: " << o.status.phase_name << " / "
                              << o.status.stop_reason_text;
    grasp_after_s = o.grasp_s - o.first_target_s;
    object_y = -0.45 + 5.0 / 60.0 * grasp_after_s;
    EXPECT_TRUE(o.status.grasped);
  }
  std::printf("grasp event %.2f s after the first target (deadline %.1f s), object at y = %.3f\n", grasp_after_s,
              kPhotocellDeadline, object_y);
  RecordProperty("grasp_after_s", std::to_string(grasp_after_s));
  EXPECT_LT(grasp_after_s, kPhotocellDeadline);
  // Keep watching while the arm follows the object for a second: still within limits.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    EXPECT_EQ(o.status.phase, Status::PHASE_GRASP_READY) << o.status.phase_name;
    EXPECT_LT(o.status.distance_to_target, 0.03);
    // RViz markers: EE+ (to the goal) and EE- (the executed waypoints) as line strips.
    EXPECT_GE(o.marker_points["ee_plus"], 2u);
    EXPECT_GE(o.marker_points["ee_minus"], 10u);
  }
  expect_stream_healthy(o);
}

TEST(SimLoop, ThePickClosesTheHandOnTheObjectAndLiftsIt) {
  // The core's pick (pick_enabled, its default) on the conveyor at 5 m/min with the simulated
  // Franka Hand (sim_robot_node): the status goes APPROACHING -> DESCENDING -> CLOSING -> LIFTING
  // -> DONE in the first attempt, the hand is commanded closed and its fingers stall on the 5 cm
  // cube (not at 0: the tool was within the object when they reached it), the tool holds its
  // height during the closure, and the lift raises it by pick_lift_height_m (to within the grasp
  // position tolerance, where the core declares DONE).
  Observer o;
  double lift_height_m = 0.0;
  double position_tolerance_m = 0.0;  // DONE: within the grasp position tolerance of the lift's goal
  ASSERT_TRUE(ros::param::get("/reactive_grasp/pick_lift_height_m", lift_height_m)) << "the core's lift height";
  ASSERT_TRUE(ros::param::get("/reactive_grasp/grasp_position_tolerance_m", position_tolerance_m));
  const double object_width_m = 0.05;  // sim_robot_node's default object: a 5 cm cube
  ASSERT_TRUE(wait_until_running(o)) << "no stream / status from reactive_grasp_node";
  ASSERT_TRUE(o.wait_for([&] { return o.first_target_s > 0.0; }, 20.0)) << "no conveyor target";
  const bool done = o.wait_for([&] { return o.status.phase == Status::PHASE_DONE; }, kPhotocellDeadline + 10.0);
  ASSERT_TRUE(done) << "no DONE; status timeline:" << timeline(o);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // DONE ramps the command to zero
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    reactive_grasp_ros::test::PickExpectation e;
    e.object_width_m = object_width_m;
    e.lift_height_m = lift_height_m;
    e.position_tolerance_m = position_tolerance_m;
    const double lifted = reactive_grasp_ros::test::expect_first_attempt_pick(o.statuses, o.gripper_commands,
                                                                              finger_width_of(o.last_joint_state), e);
    RecordProperty("lifted_m", std::to_string(lifted));
  }
  expect_stream_healthy(o);
}

TEST(SimLoop, EmptyClosuresRetryThenThePickFails) {
  // The simulated hand gets no object (sim_pick_empty.test gives it none): every closure meets at
  // 0. The node judges each one empty from the finger joints, the core retreats and tries again,
  // and after pick_max_attempts it fails with the gripper open.
  Observer o;
  int max_attempts = 0;
  ASSERT_TRUE(ros::param::get("/reactive_grasp/pick_max_attempts", max_attempts));
  ASSERT_TRUE(wait_until_running(o)) << "no stream / status from reactive_grasp_node";
  ASSERT_TRUE(o.wait_for([&] { return o.first_target_s > 0.0; }, 20.0)) << "no conveyor target";
  const bool failed = o.wait_for([&] { return o.status.phase == Status::PHASE_FAILED; }, 60.0);
  ASSERT_TRUE(failed) << "no FAILED; status timeline:" << timeline(o);
  // The hand opens (FAILED commands OPEN): wait until it is open.
  EXPECT_TRUE(o.wait_for([&] { return finger_width_of(o.last_joint_state) > 0.079; }, 5.0));
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    std::vector<std::uint8_t> phases;
    std::vector<std::uint32_t> attempts;
    for (const auto& ts : o.statuses) {
      const Status& st = ts.second;
      if (phases.empty() || phases.back() != st.phase) phases.push_back(st.phase);
      if (st.attempt > 0 && (attempts.empty() || attempts.back() != st.attempt)) attempts.push_back(st.attempt);
      EXPECT_FALSE(st.gripper_holding) << "holding reported with nothing between the fingers";
      EXPECT_NE(st.phase, Status::PHASE_LIFTING);
    }
    std::vector<std::uint32_t> expected_attempts;
    for (int a = 1; a <= max_attempts; ++a) expected_attempts.push_back(static_cast<std::uint32_t>(a));
    EXPECT_EQ(attempts, expected_attempts) << "timeline:" << timeline(o);
    EXPECT_EQ(std::count(phases.begin(), phases.end(), Status::PHASE_CLOSING), max_attempts);
    EXPECT_EQ(std::count(phases.begin(), phases.end(), Status::PHASE_RETREATING), max_attempts - 1);
    EXPECT_EQ(phases.back(), Status::PHASE_FAILED);
    EXPECT_EQ(o.status.stop_reason, Status::STOP_PICK_FAILED) << o.status.stop_reason_text;
    // The gripper commands: open, then for each attempt close and open again.
    std::vector<std::uint8_t> commands;
    for (const GripperCommand& c : o.gripper_commands) {
      if (commands.empty() || commands.back() != c.command) commands.push_back(c.command);
    }
    std::vector<std::uint8_t> expected_commands{GripperCommand::OPEN};
    for (int a = 0; a < max_attempts; ++a) {
      expected_commands.push_back(GripperCommand::CLOSE);
      expected_commands.push_back(GripperCommand::OPEN);
    }
    EXPECT_EQ(commands, expected_commands);
    std::printf("empty closures: %zu phase runs, %zu attempts, %zu gripper commands\n", phases.size(), attempts.size(),
                o.gripper_commands.size());
  }
  expect_stream_healthy(o);
}

TEST(SimLoop, SlowTargetsWithBadMessagesInBetweenAreStillGrasped) {
  // The conveyor publishes at 5 Hz (in its own frame); between its messages this test publishes
  // bad ones on the same topic. Each is rejected with its reason on ~status; the last good target
  // is kept, and the object is grasped before the photocell.
  Observer o;
  ros::NodeHandle nh;
  ros::Publisher bad_pub = nh.advertise<geometry_msgs::PoseStamped>("/grasp_target", 10);
  ASSERT_TRUE(wait_until_running(o)) << "no stream / status from reactive_grasp_node";
  ASSERT_TRUE(o.wait_for([&] { return o.first_target_s > 0.0; }, 20.0)) << "no conveyor target";
  std::vector<std::pair<std::string, geometry_msgs::PoseStamped>> bad;
  geometry_msgs::PoseStamped p;
  p.header.frame_id = "panda_link0";
  p.pose.position.x = 0.5;
  p.pose.orientation.x = 1.0;
  auto with = [&](auto f) {
    geometry_msgs::PoseStamped q = p;
    f(q);
    return q;
  };
  bad.emplace_back("position is not finite", with([](auto& q) { q.pose.position.y = std::nan(""); }));
  bad.emplace_back("norm", with([](auto& q) { q.pose.orientation.w = 0.5; }));
  bad.emplace_back("orientation is not finite", with([](auto& q) { q.pose.orientation.z = INFINITY; }));
  bad.emplace_back("no transform", with([](auto& q) { q.header.frame_id = "no_such_frame"; }));
  bad.emplace_back("frame_id is empty", with([](auto& q) { q.header.frame_id = ""; }));
  std::vector<bool> seen(bad.size(), false);
  const double end = now_s() + kPhotocellDeadline;
  std::size_t k = 0;
  while (now_s() < end && ros::ok()) {
    geometry_msgs::PoseStamped m = bad[k % bad.size()].second;
    m.header.stamp = ros::Time::now();
    bad_pub.publish(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(70));
    {
      std::lock_guard<std::mutex> lock(o.mutex_);
      for (const auto& ts : o.statuses) {
        for (std::size_t i = 0; i < bad.size(); ++i) {
          if (!ts.second.target_ok && ts.second.last_target_error.find(bad[i].first) != std::string::npos) {
            seen[i] = true;
          }
        }
      }
      if (o.grasp_s > 0.0 && k >= 2 * bad.size()) break;
    }
    ++k;
  }
  for (std::size_t i = 0; i < bad.size(); ++i) EXPECT_TRUE(seen[i]) << "no status reported '" << bad[i].first << "'";
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    ASSERT_GT(o.grasp_s, 0.0) << "no grasp event; last status: " << o.status.stop_reason_text;
    const double after = o.grasp_s - o.first_target_s;
    std::printf("5 Hz target with bad messages: grasp event %.2f s after the first target\n", after);
    RecordProperty("grasp_after_s", std::to_string(after));
    EXPECT_LT(after, kPhotocellDeadline);
  }
  expect_stream_healthy(o);
}

TEST(SimLoop, ObstacleOnThePathStopsTheArmAndItResumesWhenCleared) {
  Observer o;
  CameraRig rig;
  ros::NodeHandle& nh = rig.nh;
  ASSERT_TRUE(wait_until_running(o)) << "no stream / status from reactive_grasp_node";
  tf2::Transform base_T_camera;
  const std::string camera_error = lookup_camera(rig.tf, &base_T_camera);
  ASSERT_TRUE(camera_error.empty()) << camera_error;
  const tf2::Transform camera_T_base = base_T_camera.inverse();
  const tf2::Vector3 sensor = base_T_camera.getOrigin();

  // The target is static (speed 0): wait until the arm is on its way.
  geometry_msgs::Point start_tool;
  ASSERT_TRUE(o.wait_for([&] { return o.first_target_s > 0.0 && o.status.phase == Status::PHASE_APPROACHING; }, 20.0));
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    start_tool = o.status.tool_position;
  }
  ASSERT_TRUE(o.wait_for([&] { return (vec(o.status.tool_position) - vec(start_tool)).length() > 0.02; }, 10.0))
      << "the arm does not move toward the target";

  // An obstacle (a 5 cm ball) on the line from the tool to the target, 0.22 m ahead.
  Sphere ball{};
  tf2::Vector3 goal;
  double d_min = 0.05;
  ros::param::get("/reactive_grasp/d_min_m", d_min);
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    goal = vec(o.last_target.pose.position);  // published in panda_link0 by the scenario
    const tf2::Vector3 tool = vec(o.status.tool_position);
    const tf2::Vector3 dir = (goal - tool).normalized();
    ball.center = tool + dir * 0.22;
    ball.radius = 0.05;
  }
  const double floor_z = -0.2;
  const tf2::Vector3 shadow =
      sensor + (ball.center - sensor) * ((sensor.z() - floor_z) / (sensor.z() - ball.center.z()));
  const sensor_msgs::PointCloud2 with_ball =
      to_cloud(scene(sensor, {ball}, shadow, 0.25, floor_z), camera_T_base, "camera_link");
  const sensor_msgs::PointCloud2 without_ball =
      to_cloud(scene(sensor, {}, shadow, 0.25, floor_z), camera_T_base, "camera_link");

  // The "camera" streams at 5 Hz.
  std::atomic<bool> ball_present{true}, publishing{true};
  std::thread camera([&] {
    while (publishing.load() && ros::ok()) {
      sensor_msgs::PointCloud2 c = ball_present.load() ? with_ball : without_ball;
      c.header.stamp = ros::Time::now();
      rig.cloud_pub.publish(c);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  });
  const double obstacle_from = now_s();

  // The arm stops: the core reports the obstacle and the stream is exactly zero for 0.5 s.
  const bool stopped = o.wait_for(
      [&] {
        return o.status.stop_reason == Status::STOP_OBSTACLE_ON_PATH && o.zero_since_s > 0.0 &&
               now_s() - o.zero_since_s > 0.5;
      },
      8.0);
  double stopped_clearance = 0.0;
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    EXPECT_TRUE(stopped) << "last status: " << o.status.stop_reason_text << ", max |qd| " << o.max_abs_qd;
    // The tool never came closer to the ball's surface than d_min (minus the map resolution, to
    // which the map knows the ball).
    double closest = 1e9;
    for (const auto& ts : o.statuses) {
      if (ts.first < obstacle_from) continue;
      closest = std::min(closest, (vec(ts.second.tool_position) - ball.center).length() - ball.radius);
    }
    stopped_clearance = (vec(o.status.tool_position) - ball.center).length() - ball.radius;
    std::printf("obstacle: stopped %.3f m from the ball's surface (closest %.3f m, d_min %.3f m); %s\n",
                stopped_clearance, closest, d_min, o.status.stop_reason_text.c_str());
    RecordProperty("stopped_clearance_m", std::to_string(stopped_clearance));
    EXPECT_GT(closest, d_min - 0.02);
    EXPECT_TRUE(o.status.blocked);
  }
  EXPECT_TRUE(o.wait_for([&] { return o.blocked_marker && o.marker_points["obstacles"] > 10; }, 2.0))
      << "no blocked-waypoint / obstacle markers";

  // The ball is taken away: the camera sees the floor through where it was, ray casting clears
  // its voxels within the closed form's 9 clouds (map/forget_after, 10, would too; the gtest
  // OctomapClearance.CellsCrossedByRays... checks the closed form), the motion resumes and the
  // target is grasped. Counted by the node's own ~status map_clouds, up to the marker that shows
  // the ball's cells gone (markers at 2 Hz: up to 3 clouds of latency at 5 Hz).
  const double cell = 0.02;
  auto ball_cells = [&] {
    std::size_t n = 0;
    for (const auto& v : o.obstacle_voxels) n += (vec(v) - ball.center).length() < ball.radius + cell;
    return n;
  };
  std::uint64_t clouds_at_removal = 0, markers_at_removal = 0;
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    EXPECT_GT(ball_cells(), 10u) << "the map shows the ball";
    clouds_at_removal = o.status.map_clouds;
    markers_at_removal = o.obstacle_markers;
  }
  ball_present = false;
  const bool cleared = o.wait_for([&] { return o.obstacle_markers > markers_at_removal && ball_cells() == 0; }, 8.0);
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    EXPECT_TRUE(cleared) << ball_cells() << " cells of the ball left in the map";
    const auto clouds = o.status.map_clouds - clouds_at_removal;
    std::printf("obstacle: the ball's cells were gone from the map %llu clouds after it was removed\n",
                static_cast<unsigned long long>(clouds));
    RecordProperty("clouds_to_clear", std::to_string(clouds));
    EXPECT_LE(clouds, 9u + 3u);
  }
  const bool resumed =
      o.wait_for([&] { return o.max_abs_qd > 0.01 && o.status.stop_reason == Status::STOP_NONE; }, 8.0);
  EXPECT_TRUE(resumed) << "motion did not resume; last status: " << o.status.stop_reason_text;
  const bool grasped = o.wait_for([&] { return o.grasp_s > 0.0; }, 15.0);
  EXPECT_TRUE(grasped) << "no grasp after the obstacle was removed; status timeline:" << timeline(o);
  publishing = false;
  camera.join();
  expect_stream_healthy(o);
}

/// Resident memory of the process whose command line holds `name` (kB; 0 if none), from /proc.
long rss_kb_of(const std::string& name) {
  DIR* proc = opendir("/proc");
  if (proc == nullptr) return 0;
  long rss = 0;
  for (dirent* e; (e = readdir(proc)) != nullptr && rss == 0;) {
    if (!std::isdigit(static_cast<unsigned char>(e->d_name[0]))) continue;
    std::ifstream cmd(std::string("/proc/") + e->d_name + "/cmdline");
    std::string line;
    std::getline(cmd, line, '\0');
    if (line.find(name) == std::string::npos) continue;
    std::ifstream status(std::string("/proc/") + e->d_name + "/status");
    for (std::string l; std::getline(status, l);) {
      if (l.rfind("VmRSS:", 0) == 0) rss = std::atol(l.c_str() + 6);
    }
  }
  closedir(proc);
  return rss;
}

// Soak (sim_soak.test): rounds of a grasp with everything that goes wrong at once: a
// ball moving across the path, a second one where no ray of the camera passes (only
// map/forget_after can clear it), bad targets between the good ones (NaN, a zero quaternion, an
// unknown frame, 1e6 m), and joint states paused for 1 s. After each round's disturbances end,
// the map must come to hold nothing above the floor, the arm must resume and grasp; the node's
// resident memory must stay flat. The waits are generous and the times only recorded: on an idle
// machine the map clears ~2.5 s after the balls leave (forget_after's 10 clouds at 5 Hz, plus
// marker latency) and the grasp follows within ~7 s, but on a loaded one the camera thread, the
// node's 2-cloud queue and the simulated robot all run late, so a wall-clock bound measured the
// machine, not the node. That a cell is freed after exactly forget_after clouds is asserted in
// test_octomap_clearance.
TEST(SimLoop, SoakMovingObstaclesBadTargetsPausedJointStates) {
  Observer o;
  CameraRig rig;
  ros::NodeHandle& nh = rig.nh;
  ros::Publisher target_pub = nh.advertise<geometry_msgs::PoseStamped>("/grasp_target", 20);
  ros::ServiceClient pause = nh.serviceClient<std_srvs::SetBool>("/sim_robot/pause_joint_states");
  ros::ServiceClient clear = nh.serviceClient<std_srvs::Trigger>("/reactive_grasp/clear_target");
  ASSERT_TRUE(pause.waitForExistence(ros::Duration(20.0)));
  ASSERT_TRUE(clear.waitForExistence(ros::Duration(20.0)));
  tf2::Transform base_T_camera;
  const std::string camera_error = lookup_camera(rig.tf, &base_T_camera);
  ASSERT_TRUE(camera_error.empty()) << camera_error;
  const tf2::Transform camera_T_base = base_T_camera.inverse();
  const tf2::Vector3 sensor = base_T_camera.getOrigin();
  const double floor_z = -0.2;
  const tf2::Vector3 patch(0.5, -0.05, floor_z);  // the floor the camera sees: +-0.4 m around this

  std::mutex scene_mutex;
  std::vector<Sphere> balls;  // what the camera sees now
  tf2::Vector3 goal(0.55, -0.1, 0.05);
  std::atomic<bool> running{true};
  std::atomic<std::uint64_t> bad_sent{0};
  // The camera (5 Hz) and the perception (good targets at 10 Hz, a bad one after every other).
  std::thread camera([&] {
    while (running.load() && ros::ok()) {
      std::vector<Sphere> now;
      {
        std::lock_guard<std::mutex> lock(scene_mutex);
        now = balls;
      }
      sensor_msgs::PointCloud2 c = to_cloud(scene(sensor, now, patch, 0.4, floor_z), camera_T_base, "camera_link");
      rig.cloud_pub.publish(c);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  });
  std::thread perception([&] {
    for (std::uint64_t k = 0; running.load() && ros::ok(); ++k) {
      geometry_msgs::PoseStamped m;
      m.header.stamp = ros::Time::now();
      m.header.frame_id = "panda_link0";
      {
        std::lock_guard<std::mutex> lock(scene_mutex);
        m.pose.position.x = goal.x();
        m.pose.position.y = goal.y();
        m.pose.position.z = goal.z();
      }
      m.pose.orientation.x = 1.0;
      if (k % 2 == 1) {
        switch ((k / 2) % 4) {
          case 0: m.pose.position.x = std::nan(""); break;
          case 1: m.pose.orientation.x = 0.0; break;
          case 2: m.header.frame_id = "no_such_frame"; break;
          default: m.pose.position.y = 1e6; break;
        }
        ++bad_sent;
      }
      target_pub.publish(m);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  auto above_floor = [&] {
    std::size_t n = 0;
    for (const auto& v : o.obstacle_voxels) n += v.z > floor_z + 0.05;
    return n;
  };

  const tf2::Vector3 goals[2] = {tf2::Vector3(0.55, -0.1, 0.05), tf2::Vector3(0.45, 0.12, 0.1)};
  const int rounds = 8;
  long rss_after_warmup_kb = 0, rss_end_kb = 0;
  double longest_clear_s = 0.0, longest_grasp_s = 0.0;
  for (int round = 0; round < rounds; ++round) {
    {
      std::lock_guard<std::mutex> lock(scene_mutex);
      goal = goals[round % 2];
    }
    std_srvs::Trigger t;
    ASSERT_TRUE(clear.call(t)) << "round " << round;
    tf2::Vector3 tool;
    {
      std::lock_guard<std::mutex> lock(o.mutex_);
      o.grasp_s = -1.0;
      tool = vec(o.status.tool_position);
    }
    // 4 s of disturbances: a ball circling on the path halfway to the goal, one out of the
    // camera's rays, joint states paused from 1.5 s to 2.5 s.
    const double start = now_s();
    bool paused = false, resumed_js = false;
    while (now_s() - start < 4.0) {
      const double t_s = now_s() - start;
      {
        std::lock_guard<std::mutex> lock(scene_mutex);
        const tf2::Vector3 mid = tool + (goal - tool) * 0.5;
        balls = {Sphere{mid + 0.06 * tf2::Vector3(std::cos(2.0 * t_s), std::sin(2.0 * t_s), 0.0), 0.04},
                 Sphere{tf2::Vector3(0.95, 0.45, 0.5 + 0.05 * std::sin(t_s)), 0.05}};
      }
      if (!paused && t_s > 1.5) {
        std_srvs::SetBool b;
        b.request.data = paused = true;
        EXPECT_TRUE(pause.call(b));
      }
      if (paused && !resumed_js && t_s > 2.5) {
        std_srvs::SetBool b;
        b.request.data = false;
        EXPECT_TRUE(pause.call(b));
        resumed_js = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    {
      std::lock_guard<std::mutex> lock(scene_mutex);
      balls.clear();
    }
    const double removed = now_s();
    std::uint64_t markers_at_removal = 0;
    {
      std::lock_guard<std::mutex> lock(o.mutex_);
      markers_at_removal = o.obstacle_markers;
    }
    const bool map_clear =
        o.wait_for([&] { return o.obstacle_markers > markers_at_removal + 1 && above_floor() == 0; }, 20.0);
    const double cleared_after = now_s() - removed;
    const bool grasped = o.wait_for([&] { return o.grasp_s > 0.0; }, 60.0);
    {
      std::lock_guard<std::mutex> lock(o.mutex_);
      EXPECT_TRUE(map_clear) << "round " << round << ": " << above_floor() << " occupied cells above the floor";
      EXPECT_TRUE(grasped) << "round " << round
                           << ": no grasp after the disturbances; status: " << o.status.stop_reason_text;
      longest_clear_s = std::max(longest_clear_s, cleared_after);
      longest_grasp_s = std::max(longest_grasp_s, o.grasp_s - removed);
      std::printf("soak round %d: map clear %.2f s after the balls left, grasp %.2f s after; %llu cells forgotten\n",
                  round, cleared_after, o.grasp_s - removed,
                  static_cast<unsigned long long>(o.status.map_cells_forgotten));
    }
    if (round == 1) rss_after_warmup_kb = rss_kb_of("reactive_grasp_node");
  }
  rss_end_kb = rss_kb_of("reactive_grasp_node");
  running = false;
  camera.join();
  perception.join();
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    EXPECT_GT(o.status.map_cells_forgotten, 0u) << "the ball no ray crosses was forgotten, not cleared by rays";
    EXPECT_GE(o.status.targets_rejected, bad_sent.load() / 2) << "the bad targets were refused";
    // The node's 1 kHz loop on this machine (recorded, never asserted: it depends on the load).
    RecordProperty("stream_late_wakeups", std::to_string(o.status.stream_late_wakeups));
    RecordProperty("stream_overruns", std::to_string(o.status.stream_overruns));
    RecordProperty("stream_samples_skipped", std::to_string(o.status.stream_samples_skipped));
    RecordProperty("stream_max_wakeup_latency_s", std::to_string(o.status.stream_max_wakeup_latency));
    RecordProperty("map_cells_forgotten", std::to_string(o.status.map_cells_forgotten));
    RecordProperty("longest_map_clear_s", std::to_string(longest_clear_s));
    RecordProperty("longest_grasp_after_s", std::to_string(longest_grasp_s));
  }
  ASSERT_GT(rss_after_warmup_kb, 0) << "no reactive_grasp_node process in /proc";
  std::printf("soak: node RSS %ld kB after round 2, %ld kB after round %d\n", rss_after_warmup_kb, rss_end_kb, rounds);
  RecordProperty("rss_after_warmup_kb", std::to_string(rss_after_warmup_kb));
  RecordProperty("rss_end_kb", std::to_string(rss_end_kb));
  EXPECT_LT(rss_end_kb - rss_after_warmup_kb, 8 * 1024) << "the node's memory grew";
  expect_stream_healthy(o);
}

TEST(SimLoop, LosingJointStatesRampsTheOutputToZero) {
  Observer o;
  ros::NodeHandle nh;
  ros::ServiceClient pause = nh.serviceClient<std_srvs::SetBool>("/sim_robot/pause_joint_states");
  ASSERT_TRUE(wait_until_running(o)) << "no stream / status from reactive_grasp_node";
  ASSERT_TRUE(pause.waitForExistence(ros::Duration(10.0)));
  // Moving fast toward the conveyor.
  ASSERT_TRUE(o.wait_for([&] { return o.max_abs_qd > 0.1; }, 20.0)) << "the arm never moved";
  std_srvs::SetBool srv;
  srv.request.data = true;
  ASSERT_TRUE(pause.call(srv));
  const double paused_at = now_s();
  // Output exactly zero within joint_state_timeout (0.1 s) + the ramp; the status says why.
  const bool zero = o.wait_for([&] { return o.zero_since_s > 0.0; }, 2.0);
  double took = 0.0;
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    took = o.zero_since_s - paused_at;
    ASSERT_TRUE(zero) << "max |qd| still " << o.max_abs_qd;
  }
  std::printf("joint states paused: output at zero after %.3f s\n", took);
  RecordProperty("zero_after_s", std::to_string(took));
  EXPECT_LT(took, 1.0);
  // The wrapper holds the output (the core's STOP_REQUESTED), and says the joint state is why.
  EXPECT_TRUE(
      o.wait_for([&] { return o.status.stop_reason == Status::STOP_REQUESTED && !o.status.joint_state_ok; }, 1.0));
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    EXPECT_FALSE(o.status.joint_state_ok);
    EXPECT_NE(o.status.stop_reason_text.find("stale"), std::string::npos) << o.status.stop_reason_text;
  }
  // It stays at zero while the joint states are missing ...
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  sensor_msgs::JointState good;
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    EXPECT_EQ(o.max_abs_qd, 0.0);
    good = o.last_joint_state;
  }
  ASSERT_EQ(good.name.size(), good.position.size());
  // ... and while they come but are unusable: a NaN position, then a missing arm joint.
  ros::Publisher js_pub = nh.advertise<sensor_msgs::JointState>("/joint_states", 10);
  auto publish_for = [&](const sensor_msgs::JointState& m, double seconds) {
    const double end = now_s() + seconds;
    while (now_s() < end) {
      sensor_msgs::JointState c = m;
      c.header.stamp = ros::Time::now();
      js_pub.publish(c);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  };
  sensor_msgs::JointState nan_state = good;
  for (std::size_t i = 0; i < nan_state.name.size(); ++i) {
    if (nan_state.name[i] == "panda_joint3") nan_state.position[i] = std::nan("");
  }
  publish_for(nan_state, 0.5);
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    EXPECT_EQ(o.max_abs_qd, 0.0);
    EXPECT_EQ(o.status.stop_reason, Status::STOP_REQUESTED);
    EXPECT_FALSE(o.status.joint_state_ok);
    EXPECT_NE(o.status.stop_reason_text.find("'panda_joint3' is not finite"), std::string::npos)
        << o.status.stop_reason_text;
  }
  sensor_msgs::JointState missing = good;
  for (std::size_t i = 0; i < missing.name.size(); ++i) {
    if (missing.name[i] == "panda_joint4") {
      missing.name.erase(missing.name.begin() + static_cast<long>(i));
      missing.position.erase(missing.position.begin() + static_cast<long>(i));
      if (!missing.velocity.empty()) missing.velocity.erase(missing.velocity.begin() + static_cast<long>(i));
      break;
    }
  }
  publish_for(missing, 0.5);
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    EXPECT_EQ(o.max_abs_qd, 0.0);
    EXPECT_NE(o.status.stop_reason_text.find("no joint 'panda_joint4'"), std::string::npos)
        << o.status.stop_reason_text;
  }
  // Joint states back: the motion resumes (and the stream stays smooth).
  srv.request.data = false;
  ASSERT_TRUE(pause.call(srv));
  EXPECT_TRUE(o.wait_for([&] { return o.max_abs_qd > 0.01 && o.status.joint_state_ok; }, 5.0));
  // ... and goes on to the grasp.
  EXPECT_TRUE(o.wait_for([&] { return o.grasp_s > 0.0; }, 10.0)) << "no grasp after the joint states came back";
  expect_stream_healthy(o, 1500);
}

namespace {

/// Sets doubles through the node's dynamic_reconfigure service; returns the values it kept.
std::map<std::string, double> reconfigure(const std::map<std::string, double>& values) {
  dynamic_reconfigure::Reconfigure srv;
  for (const auto& kv : values) {
    dynamic_reconfigure::DoubleParameter p;
    p.name = kv.first;
    p.value = kv.second;
    srv.request.config.doubles.push_back(p);
  }
  std::map<std::string, double> kept;
  if (!ros::service::call("/reactive_grasp/set_parameters", srv)) return kept;
  for (const auto& p : srv.response.config.doubles) kept[p.name] = p.value;
  return kept;
}

}  // namespace

TEST(SimLoop, OperatorHandSlowsTheArmAndReconfigureChangesTheCore) {
  Observer o;
  ros::NodeHandle nh;
  ros::Publisher hand_pub = nh.advertise<geometry_msgs::PointStamped>("/reactive_grasp/operator_hand", 10);
  ASSERT_TRUE(wait_until_running(o)) << "no stream / status from reactive_grasp_node";
  ASSERT_TRUE(ros::service::waitForService("/reactive_grasp/set_parameters", 10000));
  ASSERT_TRUE(o.wait_for([&] { return o.status.phase == Status::PHASE_APPROACHING && o.max_abs_qd > 0.05; }, 20.0));

  // The operator's hand (in the camera frame, so the node needs tf2) 0.55 m beside the tool:
  // 0.25 m from the 0.3 m cylinder around it, inside slow_distance (0.5 m): scale about 0.5.
  std::atomic<bool> hand{true};
  std::thread hand_thread([&] {
    tf2_ros::Buffer tf(ros::Duration(10.0));
    tf2_ros::TransformListener listener(tf);
    while (hand.load() && ros::ok()) {
      geometry_msgs::Point tool;
      {
        std::lock_guard<std::mutex> lock(o.mutex_);
        tool = o.status.tool_position;
      }
      geometry_msgs::PointStamped base_hand, cam_hand;
      base_hand.header.frame_id = "panda_link0";
      base_hand.point.x = tool.x;
      base_hand.point.y = tool.y + 0.55;
      base_hand.point.z = 1.0;
      try {
        const auto t = tf.lookupTransform("camera_link", "panda_link0", ros::Time(0), ros::Duration(1.0));
        tf2::doTransform(base_hand, cam_hand, t);
        cam_hand.header.frame_id = "camera_link";
        cam_hand.header.stamp = ros::Time::now();
        hand_pub.publish(cam_hand);
      } catch (const tf2::TransformException&) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  const bool slowed = o.wait_for([&] { return o.status.speed_scale > 0.2 && o.status.speed_scale < 0.8; }, 5.0);
  double scale = 0.0;
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    scale = o.status.speed_scale;
  }
  hand = false;
  hand_thread.join();
  EXPECT_TRUE(slowed) << "speed scale with the hand near: " << scale;
  std::printf("operator hand 0.25 m from the tool's cylinder: speed scale %.3f\n", scale);
  // Without hand messages for hand_timeout (1 s) the area is gone (interaction/enabled is false).
  EXPECT_TRUE(o.wait_for([&] { return o.status.speed_scale == 1.0; }, 3.0));

  // dynamic_reconfigure: a lower alpha_max caps the advancing speed; d_min >= d_max is refused.
  std::map<std::string, double> kept = reconfigure({{"alpha_max_m_s", 0.05}});
  EXPECT_DOUBLE_EQ(kept["alpha_max_m_s"], 0.05);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    const double since = now_s() - 0.2;
    for (const auto& ts : o.statuses) {
      if (ts.first > since) EXPECT_LE(ts.second.alpha, 0.05 + 1e-9);
    }
  }
  kept = reconfigure({{"d_min_m", 0.3}, {"d_max_m", 0.2}});
  EXPECT_DOUBLE_EQ(kept["d_min_m"], 0.05) << "refused: the previous values are kept";
  EXPECT_DOUBLE_EQ(kept["d_max_m"], 0.25);
  kept = reconfigure({{"alpha_max_m_s", 0.3}});
  EXPECT_DOUBLE_EQ(kept["alpha_max_m_s"], 0.3);

  // Services: ~stop (smooth, by the core), ~start, ~abort (the stream ramps down at once, the target
  // is forgotten), ~start again.
  std_srvs::Trigger trigger;
  ASSERT_TRUE(o.wait_for([&] { return o.max_abs_qd > 0.01; }, 5.0));
  ASSERT_TRUE(ros::service::call("/reactive_grasp/stop", trigger));
  EXPECT_TRUE(o.wait_for([&] { return o.zero_since_s > 0.0; }, 3.0)) << "~stop did not bring the output to zero";
  EXPECT_TRUE(o.wait_for([&] { return o.status.stop_reason == Status::STOP_REQUESTED && !o.status.started; }, 1.0))
      << o.status.stop_reason_text;
  ASSERT_TRUE(ros::service::call("/reactive_grasp/start", trigger));
  EXPECT_TRUE(o.wait_for([&] { return o.max_abs_qd > 0.01; }, 3.0)) << "~start did not resume";
  ASSERT_TRUE(o.wait_for([&] { return o.max_abs_qd > 0.05; }, 3.0));
  ASSERT_TRUE(ros::service::call("/reactive_grasp/abort", trigger));
  const double aborted_at = now_s();
  EXPECT_TRUE(o.wait_for([&] { return o.zero_since_s > 0.0; }, 2.0)) << "~abort did not bring the output to zero";
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    std::printf("~abort: output at zero after %.3f s\n", o.zero_since_s - aborted_at);
    EXPECT_NE(o.status.stop_reason_text.find("abort"), std::string::npos) << o.status.stop_reason_text;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    EXPECT_EQ(o.max_abs_qd, 0.0) << "aborted: no setpoint may restart the stream";
  }
  ASSERT_TRUE(ros::service::call("/reactive_grasp/start", trigger));
  EXPECT_TRUE(o.wait_for([&] { return o.grasp_s > 0.0; }, 15.0)) << "no grasp";
  expect_stream_healthy(o);
}

// The external force on the tool (test/sim_external_force.test): a WrenchStamped on /wrist_force in
// the static frame force_sensor (rpy (90°, 0, 90°) from panda_link0: R = Rz(90°) Rx(90°)), the node
// configured with external_force/sign -1 (franka_ros' convention). ~status shows the report the
// core took: rotated and negated, its age from its stamp; a report in an unknown frame is dropped,
// named in ~status and on /rosout, and the last good one stays.
TEST(SimLoop, ExternalForceIsRotatedSignCorrectedAndAnUnknownFrameDropped) {
  Observer o;
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<geometry_msgs::WrenchStamped>("/wrist_force", 10);
  std::mutex log_mutex;
  std::vector<std::string> warnings;
  ros::Subscriber log_sub =
      nh.subscribe<rosgraph_msgs::Log>("/rosout", 100, [&](const rosgraph_msgs::Log::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(log_mutex);
        if (m->level >= rosgraph_msgs::Log::WARN) warnings.push_back(m->msg);
      });
  int sign = 0;
  ASSERT_TRUE(ros::param::get("/reactive_grasp/external_force/sign", sign));
  ASSERT_EQ(sign, -1) << "sim_external_force.test sets franka_ros' convention";
  ASSERT_TRUE(wait_until_running(o)) << "no stream / status from reactive_grasp_node";
  ASSERT_TRUE(o.wait_for([&] { return pub.getNumSubscribers() > 0; }, 10.0)) << "the node does not subscribe";
  auto wrench = [](const std::string& frame, const ros::Time& stamp) {
    geometry_msgs::WrenchStamped w;
    w.header.frame_id = frame;
    w.header.stamp = stamp;
    w.wrench.force.x = 1.0;
    w.wrench.force.y = 2.0;
    w.wrench.force.z = 3.0;
    w.wrench.torque.z = 5.0;
    return w;
  };
  // 50 Hz in the sensor frame, stamped now. Rx(90°) (1, 2, 3) = (1, -3, 2), then Rz(90°):
  // (3, 1, 2); the sign: (-3, -1, -2).
  std::atomic<bool> publishing{true};
  std::thread publisher([&] {
    while (publishing.load() && ros::ok()) {
      pub.publish(wrench("force_sensor", ros::Time::now()));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const bool fresh =
      o.wait_for([&] { return o.status.external_force_fresh && o.status.external_forces_accepted > 5; }, 10.0);
  Status s;
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    s = o.status;
  }
  publishing.store(false);
  publisher.join();
  ASSERT_TRUE(fresh) << "no fresh force in ~status; last error: " << s.last_external_force_error;
  EXPECT_NEAR(s.external_force.x, -3.0, 1e-9);
  EXPECT_NEAR(s.external_force.y, -1.0, 1e-9);
  EXPECT_NEAR(s.external_force.z, -2.0, 1e-9);
  EXPECT_GE(s.external_force_age, -1e-3) << "the report is not from the future";
  EXPECT_LT(s.external_force_age, 0.1) << "a report 20 ms apart is fresh";
  EXPECT_EQ(s.external_forces_rejected, 0u) << s.last_external_force_error;

  // One stamped 3 s ago: the controller clock sees its age, the core does not use it.
  pub.publish(wrench("force_sensor", ros::Time::now() - ros::Duration(3.0)));
  EXPECT_TRUE(o.wait_for([&] { return o.status.external_force_age > 2.9; }, 5.0));
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    EXPECT_LT(o.status.external_force_age, 3.5);
    EXPECT_FALSE(o.status.external_force_fresh);
    EXPECT_NEAR(o.status.external_force.y, -1.0, 1e-9);
  }

  // An unknown frame: dropped with the reason, the last good report stays.
  std::uint64_t accepted = 0;
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    accepted = o.status.external_forces_accepted;
  }
  pub.publish(wrench("no_such_frame", ros::Time::now()));
  ASSERT_TRUE(o.wait_for([&] { return o.status.external_forces_rejected >= 1; }, 5.0)) << "not dropped";
  {
    std::lock_guard<std::mutex> lock(o.mutex_);
    EXPECT_NE(o.status.last_external_force_error.find("no_such_frame"), std::string::npos)
        << o.status.last_external_force_error;
    EXPECT_EQ(o.status.external_forces_accepted, accepted);
    EXPECT_NEAR(o.status.external_force.x, -3.0, 1e-9);
    EXPECT_GT(o.status.external_force_age, 2.9) << "still the report of 3 s ago";
  }
  const bool logged = o.wait_for(
      [&] {
        std::lock_guard<std::mutex> lock(log_mutex);
        for (const std::string& w : warnings)
          if (w.find("external force dropped") != std::string::npos && w.find("no_such_frame") != std::string::npos)
            return true;
        return false;
      },
      5.0);
  EXPECT_TRUE(logged) << "no warning on /rosout naming the frame";
  expect_stream_healthy(o, 200);  // the test takes about a second
}

// ---------------------------------------------------------------------------------------
// Start-up errors: the node exits non-zero and says why. Each case runs the node binary (next to
// this test's) under a name of its own, against rostest's master.

namespace {

struct RunResult {
  int exit_code = -1;
  std::string output;
};

RunResult run_node(const std::string& args) {
  char self[4096] = {};
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  std::string dir = n > 0 ? std::string(self, static_cast<std::size_t>(n)) : std::string();
  dir = dir.substr(0, dir.rfind('/'));
  const std::string cmd = "timeout 30 " + dir + "/reactive_grasp_node " + args + " 2>&1";
  RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[512];
  while (fgets(buf, sizeof buf, p) != nullptr) r.output += buf;
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace

TEST(StartupErrors, AnUnknownTipLinkExitsNonZeroWithTheReason) {
  const RunResult r = run_node("__name:=rg_bad_tip _tip_link:=no_such_link");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("tip link 'no_such_link'"), std::string::npos) << r.output;
}

TEST(StartupErrors, ABrokenChainExitsNonZeroWithTheReason) {
  // panda_leftfinger hangs off panda_hand, not below panda_hand_tcp.
  const RunResult r = run_node("__name:=rg_broken _base_link:=panda_hand_tcp _tip_link:=panda_leftfinger");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("broken chain"), std::string::npos) << r.output;
}

TEST(StartupErrors, AFloatingJointOnTheChainExitsNonZeroWithTheReason) {
  ros::NodeHandle nh;
  std::string urdf;
  ASSERT_TRUE(nh.getParam("/robot_description", urdf));
  // Replace panda_joint3 by a floating joint.
  const std::string from = "<joint name=\"panda_joint3\" type=\"revolute\">";
  const auto at = urdf.find(from);
  ASSERT_NE(at, std::string::npos);
  urdf.replace(at, from.size(), "<joint name=\"panda_joint3\" type=\"floating\">");
  nh.setParam("/floating_description", urdf);
  const RunResult r = run_node("__name:=rg_floating _robot_description_param:=/floating_description");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("'panda_joint3' is floating"), std::string::npos) << r.output;
}

TEST(StartupErrors, AMissingRobotDescriptionExitsNonZeroWithTheReason) {
  const RunResult r = run_node("__name:=rg_no_urdf _robot_description_param:=/no_such_param");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no_such_param"), std::string::npos) << r.output;
}

TEST(StartupErrors, AnUnreadableMapFileExitsNonZeroWithTheReason) {
  const RunResult r = run_node("__name:=rg_bad_map _map/file:=/nonexistent/cell.bt");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("cannot read the binary OcTree file '/nonexistent/cell.bt'"), std::string::npos) << r.output;
}

TEST(StartupErrors, AnInvalidCoreConfigurationExitsNonZeroWithTheReason) {
  const RunResult r = run_node("__name:=rg_bad_config _d_min_m:=0.5 _d_max_m:=0.2");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("d_min_m"), std::string::npos) << r.output;
}

TEST(StartupErrors, AnInvalidParameterIsReportedByItsName) {
  RunResult r = run_node("__name:=rg_bad_alpha _alpha_max_m_s:=-1.0");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("~alpha_max_m_s = -1"), std::string::npos) << r.output;
  r = run_node("__name:=rg_bad_timeout _joint_state_timeout:=-1.0");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("~joint_state_timeout = -1 is out of range (0, inf) s"), std::string::npos) << r.output;
  r = run_node("__name:=rg_bad_force_sign _external_force/sign:=0");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("~external_force/sign = 0 must be +1"), std::string::npos) << r.output;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_loop");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return rc;
}
