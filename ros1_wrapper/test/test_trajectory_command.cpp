// The trajectory command (trajectory_command.h) without ROS communication: each message starts
// `overlap` samples before the sample just emitted, holds the stream's future to rest at 1 ms,
// positions that are the trapezoidal integral of the velocities; and what a trajectory controller
// executes from it (the cubic Hermite interpolation of each interval, evaluated here in closed
// form, sampled at 1 kHz at any phase between the points) stays inside the Franka limits, also
// when the controller drops messages (joint_trajectory_controller's queue of one).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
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

/// The Panda with the default configuration, at rest in its ready pose.
class TrajectoryMessages : public ::testing::Test {
 protected:
  rg::Model model = rg::Model::panda();
  rg::Config config;
  const std::array<double, 7> q0 = rg::panda_q_ready_rad;
  const double dt = config.sample_period_s;
};

}  // namespace

TEST_F(TrajectoryMessages, EachMessageIsTheStreamsFutureToRestWithTrapezoidalPositions) {
  RealtimeStream stream(model, config, q0);
  TrajectoryCommand traj(kJoints, dt, 3000, 1, q0.data());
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

TEST_F(TrajectoryMessages, ATrajectoryControllerSamplingAtAnyPhaseStaysInsideTheFrankaLimits) {
  for (double phase : {0.0, 0.25, 0.5, 0.9}) {
    RealtimeStream stream(model, config, q0);
    TrajectoryCommand traj(kJoints, dt, 3000, 1, q0.data());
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

TEST_F(TrajectoryMessages, AMessageStartsOverlapSamplesBackWithTheSamplesSince) {
  RealtimeStream stream(model, config, q0);
  const std::size_t overlap = 25;
  TrajectoryCommand one(kJoints, dt, 3000, 1, q0.data());
  TrajectoryCommand traj(kJoints, dt, 3000, overlap, q0.data());
  EXPECT_THROW(TrajectoryCommand(kJoints, dt, 3000, 0, q0.data()), std::invalid_argument);
  const double target[7] = {0.5, -0.5, 0.5, 0.5, -0.8, 0.8, 1.0};
  std::vector<std::array<double, 7>> emitted;
  double qd[7];
  // Fewer samples than the overlap first: the history before them is the rest at q0.
  stream.send_setpoint(target, nullptr);
  for (int k = 0; k < 10; ++k) {
    stream.tick(qd);
    traj.advance(qd);
    one.advance(qd);
    emitted.push_back({qd[0], qd[1], qd[2], qd[3], qd[4], qd[5], qd[6]});
  }
  ASSERT_TRUE(traj.build(stream, ros::Time(100.0)));
  ASSERT_TRUE(one.build(stream, ros::Time(100.0)));
  {
    const trajectory_msgs::JointTrajectory& m = traj.message();
    EXPECT_NEAR(m.header.stamp.toSec(), 100.0 - overlap * dt, 1e-9);
    ASSERT_EQ(m.points.size(), one.message().points.size() + overlap - 1);
    for (std::size_t k = 0; k + 10 < overlap + 1; ++k) {
      for (int i = 0; i < 7; ++i) {
        EXPECT_EQ(m.points[k].velocities[i], 0.0) << k;
        EXPECT_EQ(m.points[k].positions[i], q0[i]) << k;
      }
    }
    // From the last sample on, the same points as a message without overlap, shifted.
    for (std::size_t k = 1; k < one.message().points.size(); ++k) {
      EXPECT_EQ(m.points[k + overlap - 1].velocities, one.message().points[k].velocities) << k;
      EXPECT_EQ(m.points[k + overlap - 1].positions, one.message().points[k].positions) << k;
    }
  }
  // More samples than the overlap: exactly the last overlap + 1 emitted, positions the trapezoid.
  for (int k = 0; k < 60; ++k) {
    stream.tick(qd);
    traj.advance(qd);
    emitted.push_back({qd[0], qd[1], qd[2], qd[3], qd[4], qd[5], qd[6]});
  }
  ASSERT_TRUE(traj.build(stream, ros::Time(200.0)));
  const trajectory_msgs::JointTrajectory& m = traj.message();
  for (std::size_t k = 0; k <= overlap; ++k) {
    const std::array<double, 7>& e = emitted[emitted.size() - 1 - overlap + k];
    for (int i = 0; i < 7; ++i) EXPECT_EQ(m.points[k].velocities[i], e[i]) << k;
    EXPECT_NEAR(m.points[k].time_from_start.toSec(), k * dt, 1e-9);
    if (k == 0) continue;
    for (int i = 0; i < 7; ++i) {
      const double trapezoid = 0.5 * (m.points[k - 1].velocities[i] + m.points[k].velocities[i]) * dt;
      EXPECT_NEAR(m.points[k].positions[i] - m.points[k - 1].positions[i], trapezoid, 1e-12) << k;
    }
  }
}

// joint_trajectory_controller subscribes with a queue of one: a message that the next one
// overtakes before its callback runs is dropped. Here the controller takes only some of the
// messages (one per command, commands every 17 samples), each before its first point is due, and
// switches to it at that point, as its splice does for a message that starts in the future;
// between switches it samples the message it holds. Dropping up to two messages in a row (34
// samples of commands) stays inside the limits with an overlap of 50 samples, at every phase.
TEST_F(TrajectoryMessages, AControllerThatDropsMessagesStaysInsideTheFrankaLimits) {
  const std::size_t overlap = 50;
  const int period = 17;
  struct Held {
    trajectory_msgs::JointTrajectory msg;
    long long first = 0;  // the sample index of its first point
  };
  // The drop patterns: which messages (by their number) the controller takes.
  const std::vector<std::pair<std::string, std::function<bool(int)>>> patterns = {
      {"every third", [](int n) { return n % 3 == 0; }},
      {"two of three", [](int n) { return n % 3 != 1; }},
      {"pairs", [](int n) { return n % 4 < 2; }},
  };
  for (const auto& pattern : patterns) {
    for (double phase : {0.0, 0.5, 0.9}) {
      RealtimeStream stream(model, config, q0);
      TrajectoryCommand traj(kJoints, dt, 3000, overlap, q0.data());
      StreamLimitCheck check(model.limits(), dt);
      std::vector<Held> taken;
      std::vector<Held> all;
      double qd[7];
      long long index = -1;  // the last emitted sample
      for (int cycle = 0; cycle < 36; ++cycle) {
        double target[7];
        for (int i = 0; i < 7; ++i) target[i] = (cycle / 5 % 2 == 0 ? 1.0 : -1.0) * (0.2 + 0.05 * i) * (1 + cycle % 3);
        if (cycle < 30) stream.send_setpoint(target, nullptr);
        for (int k = 0; k < period; ++k) {
          stream.tick(qd);
          traj.advance(qd);
          ++index;
          if (k == 0) {
            ASSERT_TRUE(traj.build(stream, ros::Time(100.0)));
            Held h{traj.message(), index - static_cast<long long>(overlap)};
            all.push_back(h);
            if (cycle == 0 || pattern.second(cycle)) taken.push_back(h);
          }
        }
      }
      // The controller's samples: from the first message's start until well after the last
      // one's rest, each from the latest taken message whose first point is due.
      std::size_t held = 0;
      double diverged = 0.0;  // how far a dropped message's future was from the one held
      for (long long j = taken.front().first; j < index + 400; ++j) {
        const double t = static_cast<double>(j) + phase;
        while (held + 1 < taken.size() && static_cast<double>(taken[held + 1].first) <= t) {
          const Held& a = taken[held];
          const Held& b = taken[held + 1];
          // Where it switches, both messages are the same stream, positions included.
          const double ta = (static_cast<double>(b.first) - static_cast<double>(a.first)) * dt;
          for (std::size_t i = 0; i < 7; ++i) {
            EXPECT_NEAR(hermite_velocity(a.msg, i, ta), hermite_velocity(b.msg, i, 0.0), 1e-12);
            const std::size_t ka = static_cast<std::size_t>(b.first - a.first);
            ASSERT_LT(ka, a.msg.points.size());
            EXPECT_NEAR(a.msg.points[ka].positions[i], b.msg.points[0].positions[i], 1e-12);
          }
          ++held;
        }
        const Held& h = taken[held];
        double v[7];
        for (std::size_t i = 0; i < 7; ++i) v[i] = hermite_velocity(h.msg, i, (t - static_cast<double>(h.first)) * dt);
        check.add(static_cast<std::uint64_t>(j - taken.front().first), v, 7);
      }
      // The scenario is not vacuous: a dropped message's future differs from the one the
      // controller holds at the dropped message's last shared sample + a few samples.
      for (std::size_t n = 1; n + 1 < all.size(); ++n) {
        const Held& older = all[n - 1];
        const Held& newer = all[n];
        const double tn = (static_cast<double>(newer.first + overlap + 5) - static_cast<double>(older.first)) * dt;
        for (std::size_t i = 0; i < 7; ++i)
          diverged = std::max(diverged, std::abs(hermite_velocity(older.msg, i, tn) -
                                                 hermite_velocity(newer.msg, i, (overlap + 5) * dt)));
      }
      EXPECT_GT(diverged, 0.01) << "consecutive messages should differ after their commands";
      EXPECT_LT(taken.size(), all.size()) << pattern.first;
      EXPECT_TRUE(check.ok()) << pattern.first << ", phase " << phase << ": " << check.failures().front();
      EXPECT_GT(check.max_acceleration_ratio(), 0.5) << "the test should drive the stream near its limits";
    }
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
