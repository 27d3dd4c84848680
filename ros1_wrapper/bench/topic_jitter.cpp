// What a robot sampling the node's 1 kHz command topic receives: a benchmark tool,
// never a test. It subscribes to ~command (std_msgs/Float64MultiArray, TCP_NODELAY), records
// every arrival, and samples the latest command every 1 ms on absolute deadlines, as a velocity
// controller holding its last command does (zero-order hold). At the end it prints the
// inter-arrival times (median, p99, p99.9, max), the ticks that saw no new message and the ones
// that saw more than one (messages the robot never applies), and the largest velocity,
// acceleration and jerk of the sampled stream as a fraction of the Panda's limits (finite
// differences over 1 ms: what the Franka checks).
//
//   roslaunch reactive_grasp_ros bench_topic_path.launch   (sim.launch + this tool, ~duration s)
//
// Parameters: ~duration (s, default 20), ~warmup (s ignored at the start, default 3),
// ~realtime_priority (> 0: SCHED_FIFO for the sampler, if permitted).
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include <ros/ros.h>
#include <std_msgs/Float64MultiArray.h>

#include "reactive_grasp.h"
#include "reactive_grasp_ros/limit_check.h"

namespace {

std::int64_t now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000 + t.tv_nsec;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "topic_jitter");
  ros::NodeHandle nh, pnh("~");
  double duration_s = 20.0, warmup_s = 3.0;
  int priority = 0;
  pnh.param("duration", duration_s, duration_s);
  pnh.param("warmup", warmup_s, warmup_s);
  pnh.param("realtime_priority", priority, priority);

  rg_model* model = nullptr;
  rg_joint_limits limits{};
  if (rg_model_new_panda(&model) != RG_OK || rg_model_limits(model, &limits) != RG_OK) {
    ROS_FATAL("topic_jitter: %s", rg_last_error());
    return 1;
  }
  rg_model_free(model);

  std::mutex mutex;
  std::array<double, RG_MAX_DOF> latest{};
  std::uint64_t received = 0, bad_size = 0;
  std::vector<std::int64_t> arrivals;
  arrivals.reserve(static_cast<std::size_t>((duration_s + warmup_s + 5.0) * 1500.0));
  std::atomic<bool> measuring{false};
  ros::Subscriber sub = nh.subscribe<std_msgs::Float64MultiArray>(
      "command", 1000,
      [&](const std_msgs::Float64MultiArray::ConstPtr& m) {
        const std::int64_t t = now_ns();
        std::lock_guard<std::mutex> lock(mutex);
        if (m->data.size() != limits.dof) {
          ++bad_size;
          return;
        }
        std::copy(m->data.begin(), m->data.end(), latest.begin());
        ++received;
        if (measuring.load() && arrivals.size() < arrivals.capacity()) arrivals.push_back(t);
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::AsyncSpinner spinner(1);
  spinner.start();

  reactive_grasp_ros::StreamLimitCheck check(limits, 1e-3);
  std::uint64_t ticks = 0, held = 0, skipped = 0;
  std::thread sampler([&] {
    if (priority > 0) {
      sched_param sp{};
      sp.sched_priority = priority;
      if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0)
        ROS_WARN("topic_jitter: no SCHED_FIFO %d for the sampler (running without)", priority);
    }
    const std::int64_t start = now_ns(), measure_from = start + static_cast<std::int64_t>(warmup_s * 1e9),
                       end = measure_from + static_cast<std::int64_t>(duration_s * 1e9);
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    std::uint64_t last_received = 0;
    while (ros::ok()) {
      next.tv_nsec += 1000000;
      if (next.tv_nsec >= 1000000000) {
        next.tv_nsec -= 1000000000;
        ++next.tv_sec;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      const std::int64_t t = now_ns();
      if (t >= end) break;
      std::array<double, RG_MAX_DOF> qd{};
      std::uint64_t n = 0;
      {
        std::lock_guard<std::mutex> lock(mutex);
        qd = latest;
        n = received;
      }
      if (t < measure_from) {
        last_received = n;
        continue;
      }
      measuring = true;
      if (n == last_received) ++held;
      if (n > last_received + 1) skipped += n - last_received - 1;
      last_received = n;
      check.add(ticks++, qd.data(), limits.dof);
    }
  });
  sampler.join();
  measuring = false;
  spinner.stop();

  std::vector<double> gaps_ms;
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (std::size_t k = 1; k < arrivals.size(); ++k)
      gaps_ms.push_back(1e-6 * static_cast<double>(arrivals[k] - arrivals[k - 1]));
  }
  std::printf("topic_jitter: %.0f s at 1 kHz: %llu ticks, %zu messages (%llu of the wrong size)\n", duration_s,
              static_cast<unsigned long long>(ticks), gaps_ms.size() + 1, static_cast<unsigned long long>(bad_size));
  std::printf("  inter-arrival: median %.3f ms, p99 %.3f ms, p99.9 %.3f ms, max %.3f ms\n", percentile(gaps_ms, 0.5),
              percentile(gaps_ms, 0.99), percentile(gaps_ms, 0.999),
              gaps_ms.empty() ? 0.0 : *std::max_element(gaps_ms.begin(), gaps_ms.end()));
  std::printf("  ticks without a new message: %llu (%.2f %%); messages never applied (several in one tick): %llu\n",
              static_cast<unsigned long long>(held),
              ticks ? 100.0 * static_cast<double>(held) / static_cast<double>(ticks) : 0.0,
              static_cast<unsigned long long>(skipped));
  std::printf("  sampled stream / Panda limits: velocity %.2f, acceleration %.2f, jerk %.2f\n",
              check.max_velocity_ratio(), check.max_acceleration_ratio(), check.max_jerk_ratio());
  ros::shutdown();
  return 0;
}
