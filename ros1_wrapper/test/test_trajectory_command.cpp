// The trajectory command (trajectory_command.h) without ROS communication: each message starts at
// the sample just emitted, holds the stream's future to rest at 1 ms, positions that are the
// trapezoidal integral of the velocities; and what a trajectory controller executes from it (the
// cubic Hermite interpolation of each interval, evaluated here in closed form, sampled at 1 kHz at
// any phase between the points) stays inside the Franka limits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/limit_check.h"
#include "reactive_grasp_ros/realtime_stream.h"
#include "reactive_grasp_ros/trajectory_command.h"

namespace rg = reactive_grasp;
using namespace reactive_grasp_ros;

namespace {

const std::vector<std::string> kJoints = {"j1", "j2", "j3", "j4", "j5", "j6", "j7"};

/// The velocity at `t` (from the message start) of the cubic Hermite through the points, as a
/// trajectory controller interpolates points with positions and velocities.
double hermite_velocity(const trajectory_msgs::JointTrajectory& m, std::size_t joint, double t) {
  std::size_t k = 0;
  while (k + 2 < m.points.size() && m.points[k + 1].time_from_start.toSec() <= t) ++k;
  const auto& a = m.points[k];
  const auto& b = m.points[k + 1];
  const double T = (b.time_from_start - a.time_from_start).toSec();
  const double s = std::min(std::max((t - a.time_from_start.toSec()) / T, 0.0), 1.0);
  const double p0 = a.positions[joint], p1 = b.positions[joint];
  const double v0 = a.velocities[joint] * T, v1 = b.velocities[joint] * T;
  // d/ds of h00 p0 + h10 v0 + h01 p1 + h11 v1, divided by T.
  const double d =
      (6 * s * s - 6 * s) * p0 + (3 * s * s - 4 * s + 1) * v0 + (-6 * s * s + 6 * s) * p1 + (3 * s * s - 2 * s) * v1;
  return d / T;
}

}  // namespace

TEST(TrajectoryCommand, EachMessageIsTheStreamsFutureToRestWithTrapezoidalPositions) {
  rg::Model model = rg::Model::panda();
  rg::Config config;
  const std::array<double, 7> q0 = rg::panda_q_ready_rad;
  RealtimeStream stream(model, config, q0);
  const double dt = config.sample_period_s;
  TrajectoryCommand traj(kJoints, dt, 3000, q0.data());
  const double target[7] = {0.5, -0.5, 0.5, 0.5, -0.8, 0.8, 1.0};
  double qd[7], qd_before[7] = {};
  stream.send_setpoint(target, nullptr);
  for (int k = 0; k < 40; ++k) {
    std::copy(qd, qd + 7, qd_before);
    stream.tick(qd);
    traj.advance(qd);
  }
  ASSERT_TRUE(traj.build(stream, ros::Time(100.0)));
  const trajectory_msgs::JointTrajectory& m = traj.message();
  EXPECT_TRUE(traj.ends_at_rest());
  EXPECT_NEAR(m.header.stamp.toSec(), 100.0 - dt, 1e-9) << "stamped at the sample before the last";
  EXPECT_EQ(m.joint_names, kJoints);
  ASSERT_GT(m.points.size(), 20u);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(m.points[0].velocities[i], qd_before[i]) << "the first point: the sample before the last";
    EXPECT_EQ(m.points[1].velocities[i], qd[i]) << "then the last sample";
  }
  for (double v : m.points.back().velocities) EXPECT_EQ(v, 0.0) << "the future ends at rest";
  for (std::size_t k = 0; k < m.points.size(); ++k) {
    EXPECT_NEAR(m.points[k].time_from_start.toSec(), k * dt, 1e-9);
    EXPECT_TRUE(m.points[k].accelerations.empty());
    if (k == 0) continue;
    for (int i = 0; i < 7; ++i) {
      const double trapezoid = 0.5 * (m.points[k - 1].velocities[i] + m.points[k].velocities[i]) * dt;
      EXPECT_NEAR(m.points[k].positions[i] - m.points[k - 1].positions[i], trapezoid, 1e-12) << k;
    }
  }
  // The future is what the stream then emits.
  for (std::size_t k = 2; k < m.points.size(); ++k) {
    stream.tick(qd);
    ASSERT_EQ(qd[6], m.points[k].velocities[6]) << k;
  }
}

TEST(TrajectoryCommand, ATrajectoryControllerSamplingAtAnyPhaseStaysInsideTheFrankaLimits) {
  rg::Model model = rg::Model::panda();
  rg::Config config;
  const std::array<double, 7> q0 = rg::panda_q_ready_rad;
  const double dt = config.sample_period_s;
  for (double phase : {0.0, 0.25, 0.5, 0.9}) {
    RealtimeStream stream(model, config, q0);
    TrajectoryCommand traj(kJoints, dt, 3000, q0.data());
    StreamLimitCheck check(model.limits(), dt);
    double qd[7];
    std::uint64_t index = 0;
    // Large setpoint steps every 17 samples, then silence: each message is sampled from its first
    // point (the sample before its command's) until the next one takes over, as the controller does.
    for (int cycle = 0; cycle < 24; ++cycle) {
      double target[7];
      for (int i = 0; i < 7; ++i) target[i] = (cycle / 6 % 2 == 0 ? 1.0 : -1.0) * (0.3 + 0.1 * i);
      if (cycle < 18) stream.send_setpoint(target, nullptr);
      stream.tick(qd);
      traj.advance(qd);
      ASSERT_TRUE(traj.build(stream, ros::Time(100.0)));
      const trajectory_msgs::JointTrajectory m = traj.message();
      const int span = cycle + 1 < 24 ? 17 : static_cast<int>(m.points.size()) + 10;
      for (int k = 0; k < span; ++k) {
        double v[7];
        for (std::size_t i = 0; i < 7; ++i) v[i] = hermite_velocity(m, i, (k + phase) * dt);
        check.add(index++, v, 7);
        if (k + 1 < span) {
          stream.tick(qd);
          traj.advance(qd);
        }
      }
    }
    EXPECT_TRUE(check.ok()) << "phase " << phase << ": " << check.failures().front();
    EXPECT_GT(check.max_acceleration_ratio(), 0.5) << "the test should drive the stream near its limits";
    RecordProperty("max_acc_ratio_phase_" + std::to_string(phase), std::to_string(check.max_acceleration_ratio()));
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
