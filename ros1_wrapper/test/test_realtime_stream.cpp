// The 1 kHz side without ROS: the lock-free triple buffer (no torn or stale-after-newer values
// under two threads) and RealtimeStream (setpoints, stop requests and missing setpoints all give
// a stream inside the Franka limits; a bad setpoint stops the stream instead of passing NaN).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <thread>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/limit_check.h"
#include "reactive_grasp_ros/realtime_stream.h"
#include "reactive_grasp_ros/triple_buffer.h"

namespace rg = reactive_grasp;
using namespace reactive_grasp_ros;

namespace {

struct Block {
  std::uint64_t seq;
  std::uint64_t copies[15];
};

struct Fixture {
  rg::Model model = rg::Model::panda();
  rg::Config config;
  rg_joint_limits limits = model.limits();
  std::array<double, 7> q0 = rg::panda_q_ready_rad;
};

}  // namespace

TEST(TripleBuffer, ReaderSeesTheNewestValueOnce) {
  TripleBuffer<int> b(0);
  EXPECT_FALSE(b.update());
  b.write(1);
  b.write(2);
  EXPECT_TRUE(b.update());
  EXPECT_EQ(b.read_buffer(), 2);  // 1 was skipped: latest wins
  EXPECT_FALSE(b.update());
  EXPECT_EQ(b.read_buffer(), 2);
  b.write_buffer() = 3;
  EXPECT_FALSE(b.update()) << "not published yet";
  b.publish();
  EXPECT_TRUE(b.update());
  EXPECT_EQ(b.read_buffer(), 3);
}

// The writer publishes n values as fast as it can; the reader checks every value it gets. The
// two are synchronised only at round boundaries: after each round of kRound values the writer
// waits until the reader has seen a value of that round, then goes straight on with the next
// round while the reader keeps reading. So the reader reads while the writer writes in every
// round (never only after the writer is done, which made the old version fail when the writer
// finished before the reader first looked), it observes at least one value per round, and it
// reads until it has the last value: every check below runs on every execution.
TEST(TripleBuffer, TwoThreadsNeverSeeATornOrOlderValue) {
  TripleBuffer<Block> b(Block{});
  constexpr std::uint64_t n = 200000, kRound = 1000;
  std::atomic<std::uint64_t> seen{0};     // the newest seq the reader has observed
  std::atomic<std::uint64_t> written{0};  // the newest seq the writer has published
  std::thread writer([&] {
    for (std::uint64_t s = 1; s <= n; ++s) {
      Block& w = b.write_buffer();
      w.seq = s;
      for (auto& c : w.copies) c = s;
      b.publish();
      written.store(s, std::memory_order_release);
      if (s % kRound == 0) {
        while (seen.load(std::memory_order_acquire) <= s - kRound) std::this_thread::yield();
      }
    }
  });
  std::uint64_t last = 0, reads = 0, reads_behind_writer = 0, rounds_seen = 0;
  bool torn = false, backwards = false;
  while (last < n) {
    if (!b.update()) {
      std::this_thread::yield();
      continue;
    }
    const Block& r = b.read_buffer();
    for (auto c : r.copies) torn |= (c != r.seq);
    backwards |= (r.seq <= last);
    if ((r.seq - 1) / kRound != (last == 0 ? ~std::uint64_t{0} : (last - 1) / kRound)) ++rounds_seen;
    last = r.seq;
    ++reads;
    // The writer has already published past this value: read while it was writing.
    if (written.load(std::memory_order_acquire) > r.seq) ++reads_behind_writer;
    seen.store(last, std::memory_order_release);
  }
  writer.join();
  EXPECT_FALSE(torn);
  EXPECT_FALSE(backwards);
  EXPECT_EQ(last, n);
  EXPECT_FALSE(b.update()) << "nothing newer than the last value";
  EXPECT_EQ(b.read_buffer().seq, n);
  EXPECT_EQ(rounds_seen, n / kRound) << "a value of every round was read";
  EXPECT_GE(reads, n / kRound);
  RecordProperty("reads", std::to_string(reads));
  RecordProperty("reads_while_the_writer_wrote", std::to_string(reads_behind_writer));
}

TEST(RealtimeStream, AtRestTheOutputIsZero) {
  Fixture f;
  RealtimeStream s(f.model, f.config, f.q0);
  double qd[7];
  for (int k = 0; k < 10; ++k) {
    const auto r = s.tick(qd);
    EXPECT_TRUE(r.ok);
    EXPECT_EQ(r.index, static_cast<std::uint64_t>(k));
    for (double v : qd) EXPECT_EQ(v, 0.0);
  }
  EXPECT_EQ(s.samples(), 10u);
}

TEST(RealtimeStream, SetpointsStopsAndSilenceStayInsideTheFrankaLimits) {
  Fixture f;
  RealtimeStream s(f.model, f.config, f.q0);
  StreamLimitCheck check(f.limits, f.config.sample_period_s);
  double qd[7];
  std::uint64_t index = 0;
  auto run = [&](int ticks) {
    for (int k = 0; k < ticks; ++k) {
      const auto r = s.tick(qd);
      ASSERT_TRUE(r.ok);
      check.add(r.index, qd, 7);
      index = r.index;
    }
  };
  // A large setpoint step, held by a planner at 60 Hz (every 16-17 samples).
  const double target[7] = {0.5, -0.5, 0.5, 0.5, -0.8, 0.8, 1.0};
  for (int cycle = 0; cycle < 30; ++cycle) {
    s.send_setpoint(target, nullptr);
    run(cycle % 3 == 0 ? 16 : 17);
  }
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(qd[i], target[i], 1e-6) << i;
  EXPECT_EQ(s.state(), RG_STREAM_TRACKING);
  // A stop request: smooth ramp to exactly zero.
  s.send_stop();
  run(400);
  for (double v : qd) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(s.state(), RG_STREAM_STOPPED);
  // Tracking again, then the planner goes silent: the stream ramps down by itself.
  for (int cycle = 0; cycle < 10; ++cycle) {
    s.send_setpoint(target, f.q0.data());
    run(17);
  }
  EXPECT_GT(std::fabs(qd[6]), 0.5);
  run(1000);
  for (double v : qd) EXPECT_EQ(v, 0.0);
  EXPECT_TRUE(check.ok()) << check.failures().front();
  EXPECT_EQ(check.gaps(), 0u);
  EXPECT_GT(check.max_acceleration_ratio(), 0.5) << "the test should drive the stream near its limits";
  RecordProperty("max_acc_ratio", std::to_string(check.max_acceleration_ratio()));
  RecordProperty("max_jerk_ratio", std::to_string(check.max_jerk_ratio()));
  (void)index;
}

TEST(RealtimeStream, ANonFiniteSetpointStopsTheStream) {
  Fixture f;
  RealtimeStream s(f.model, f.config, f.q0);
  double qd[7];
  const double go[7] = {0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3};
  s.send_setpoint(go, nullptr);
  for (int k = 0; k < 30; ++k) s.tick(qd);
  double bad[7] = {0.3, 0.3, 0.3, std::numeric_limits<double>::quiet_NaN(), 0.3, 0.3, 0.3};
  s.send_setpoint(bad, nullptr);
  StreamLimitCheck check(f.limits, f.config.sample_period_s);
  for (int k = 0; k < 500; ++k) {
    const auto r = s.tick(qd);
    check.add(r.index, qd, 7);
  }
  EXPECT_EQ(s.errors(), 1u);
  for (double v : qd) EXPECT_EQ(v, 0.0);
  EXPECT_TRUE(check.ok()) << check.failures().front();
}

// A controller switch as ros_control does it: stream A tracks, the controller is stopped and the
// hardware holds A's last command (a velocity interface does), then a new stream B takes over at
// the measured state. The command the joints get, held samples included, is checked as one
// stream: restarted at the measured velocity it stays inside the Franka limits; a stream started
// at rest instead (what starting() did before) jumps to zero in one sample and fails the check.
TEST(RealtimeStream, RestartAtTheMeasuredVelocityKeepsASwitchInsideTheFrankaLimits) {
  Fixture f;
  for (const bool restart : {true, false}) {
    SCOPED_TRACE(restart ? "restarted at the measured state" : "started at rest");
    RealtimeStream a(f.model, f.config, f.q0), b(f.model, f.config, f.q0);
    StreamLimitCheck check(f.limits, f.config.sample_period_s);
    std::uint64_t index = 0;
    double qd[7];
    const double target[7] = {0.3, -0.3, 0.3, 0.4, -0.5, 0.5, 0.55};
    for (int cycle = 0; cycle < 20; ++cycle) {
      a.send_setpoint(target, nullptr);
      for (int k = 0; k < 17; ++k) {
        a.tick(qd);
        check.add(index++, qd, 7);
      }
    }
    for (int k = 0; k < 50; ++k) check.add(index++, qd, 7);  // stopped: the hardware holds the command
    const double zero[7] = {0, 0, 0, 0, 0, 0, 0};
    b.send_setpoint(zero, nullptr);  // sent before the switch: must not take effect
    if (restart) ASSERT_TRUE(b.restart(f.q0.data(), qd));
    for (int cycle = 0; cycle < 20; ++cycle) {
      for (int k = 0; k < 17; ++k) {
        b.tick(qd);
        check.add(index++, qd, 7);
      }
      b.send_setpoint(target, nullptr);
    }
    b.send_stop();
    for (int k = 0; k < 1000; ++k) {
      b.tick(qd);
      check.add(index++, qd, 7);
    }
    for (double v : qd) EXPECT_EQ(v, 0.0);
    EXPECT_EQ(check.ok(), restart) << (check.ok() ? "" : check.failures().front());
  }
  // Refused restarts leave the stream as it was.
  RealtimeStream s(f.model, f.config, f.q0);
  const double too_fast[7] = {0, 0, 0, 0, 0, 0, 10.0};
  const double nan[7] = {0, 0, 0, std::numeric_limits<double>::quiet_NaN(), 0, 0, 0};
  EXPECT_FALSE(s.restart(f.q0.data(), too_fast));
  EXPECT_FALSE(s.restart(nan, too_fast));
  double qd[7];
  s.tick(qd);
  for (double v : qd) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(s.state(), RG_STREAM_STOPPED);
}

TEST(RealtimeStream, APlannerThreadAndAStreamThreadTogether) {
  Fixture f;
  RealtimeStream s(f.model, f.config, f.q0);
  std::atomic<bool> stop{false};
  std::thread planner([&] {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int cycle = 0;
    while (!stop.load()) {
      double sp[7];
      for (double& v : sp) v = u(rng);
      if (++cycle % 25 == 0) {
        s.send_stop();
      } else {
        s.send_setpoint(sp, nullptr);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(700));  // faster than 60 Hz: a stress
    }
  });
  StreamLimitCheck check(f.limits, f.config.sample_period_s);
  double qd[7];
  for (int k = 0; k < 20000; ++k) {
    const auto r = s.tick(qd);
    check.add(r.index, qd, 7);
    if (k % 8 == 0) std::this_thread::yield();
  }
  stop = true;
  planner.join();
  EXPECT_TRUE(check.ok()) << check.failures().front();
  EXPECT_EQ(s.errors(), 0u);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
