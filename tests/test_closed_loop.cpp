// The conveyor trial driven from C++ through the C ABI (tests/closed_loop.hpp), compared with
// the Rust simulator (`rgc run conveyor --perfect-sensing --json`); the obstacle variant with a
// C++ clearance callback; a failing clearance callback stopping the robot within the Franka
// limits; the 1 kHz stream ramping down to exactly zero on its own.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "closed_loop.hpp"

using namespace rgt;
using nlohmann::json;

namespace {

constexpr double kPlannerPeriod = 1.0 / 60.0;
constexpr double kDt = 1e-3;

/// Runs the Rust simulator and parses its JSON report.
json run_rgc(const std::string &args) {
  const std::string cmd = std::string("\"") + RG_RGC_EXECUTABLE + "\" run " + args + " --json";
  FILE *p = popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("cannot start: " + cmd);
  std::string text;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) text.append(buf, n);
  const int status = pclose(p);
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("`" + cmd + "` failed (build the rg_rgc target); output:\n" + text);
  return json::parse(text);
}

struct StreamCheck {
  long velocity = 0, acceleration = 0, jerk = 0;                   // (sample, joint) pairs over the limit
  double peak_velocity = 0, peak_acceleration = 0, peak_jerk = 0;  // fraction of the limit
  std::string first;
};

/// The robot's rule (franka_limits.md): finite differences of consecutive commands over
/// 1 ms, starting from rest (two zero samples before the first), with the unmargined limits.
StreamCheck check_stream(const std::vector<Q> &cmd) {
  StreamCheck c;
  Q y1{}, y2{};  // y[n-1], y[n-2]
  for (size_t k = 0; k < cmd.size(); ++k) {
    for (int i = 0; i < 7; ++i) {
      const double v = cmd[k][i];
      const double a = (v - y1[i]) / kDt;
      const double j = (v - 2.0 * y1[i] + y2[i]) / (kDt * kDt);
      const double fv = std::fabs(v) / FrankaLimits::qd_max[i];
      const double fa = std::fabs(a) / FrankaLimits::qdd_max[i];
      const double fj = std::fabs(j) / FrankaLimits::qddd_max[i];
      c.peak_velocity = std::max(c.peak_velocity, fv);
      c.peak_acceleration = std::max(c.peak_acceleration, fa);
      c.peak_jerk = std::max(c.peak_jerk, fj);
      if ((fv > 1.0 || fa > 1.0 || fj > 1.0) && c.first.empty()) {
        std::ostringstream s;
        s << "sample " << k << " joint " << i + 1 << ": v " << v << " a " << a << " j " << j;
        c.first = s.str();
      }
      c.velocity += fv > 1.0;
      c.acceleration += fa > 1.0;
      c.jerk += fj > 1.0;
    }
    y2 = y1;
    y1 = cmd[k];
  }
  return c;
}

void expect_within_limits(const StreamCheck &c) {
  EXPECT_EQ(c.velocity, 0) << c.first;
  EXPECT_EQ(c.acceleration, 0) << c.first;
  EXPECT_EQ(c.jerk, 0) << c.first;
  EXPECT_LE(c.peak_velocity, 1.0);
  EXPECT_LE(c.peak_acceleration, 1.0);
  EXPECT_LE(c.peak_jerk, 1.0);
}

double max_abs(const Q &v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}

bool all_zero(const Q &v) {
  for (double x : v)
    if (x != 0.0) return false;
  return true;
}

const TrialResult &nominal_trial() {
  static const TrialResult r = run_conveyor(ConveyorParams{});
  return r;
}

}  // namespace

TEST(ClosedLoopConveyor, GraspsTheObjectThroughTheAbi) {
  const TrialResult &r = nominal_trial();
  ASSERT_EQ(r.first_error, RG_OK) << r.first_error_message;
  EXPECT_TRUE(r.success) << r.failure;
  ASSERT_TRUE(r.grasp_event_s.has_value());
  EXPECT_LT(*r.grasp_event_s, 10.8);
  EXPECT_LT(r.final_position_error_m, 0.025);
  EXPECT_LT(r.final_orientation_error_rad, 0.3);
  std::cout << "[ C++ loop ] success " << r.success << ", time_s " << r.time_s << ", grasp_event_s " << *r.grasp_event_s
            << ", path_length_m " << r.path_length_m << ", effort_rad " << r.effort_rad << "\n";
}

TEST(ClosedLoopConveyor, StreamStaysWithinTheFrankaLimits) {
  const TrialResult &r = nominal_trial();
  ASSERT_EQ(r.first_error, RG_OK) << r.first_error_message;
  ASSERT_FALSE(r.cmd.empty());
  expect_within_limits(check_stream(r.cmd));
  // The joint positions stay inside their limits too.
  for (size_t k = 0; k < r.q.size(); ++k)
    for (int i = 0; i < 7; ++i) {
      ASSERT_GE(r.q[k][i], FrankaLimits::q_min[i]) << "t " << r.t_s[k] << " joint " << i + 1;
      ASSERT_LE(r.q[k][i], FrankaLimits::q_max[i]) << "t " << r.t_s[k] << " joint " << i + 1;
    }
}

TEST(ClosedLoopConveyor, MatchesTheRustSimulator) {
  const TrialResult &r = nominal_trial();
  ASSERT_EQ(r.first_error, RG_OK) << r.first_error_message;
  const json rust = run_rgc("conveyor --perfect-sensing");
  ASSERT_EQ(rust["params"]["latency_ms"].get<double>(), 0.0);
  ASSERT_EQ(rust["params"]["position_noise_m"].get<double>(), 0.0);
  ASSERT_EQ(rust["params"]["robot_lag_s"].get<double>(), 0.005);
  const bool success = rust["success"].get<bool>();
  const double time_s = rust["time_s"].get<double>();
  const double path = rust["path_length_m"].get<double>();
  const double effort = rust["effort_rad"].get<double>();
  std::cout << std::setprecision(12) << "[ rgc      ] success " << success << ", time_s " << time_s
            << ", grasp_event_s " << rust["grasp_event_s"] << ", path_length_m " << path << ", effort_rad " << effort
            << "\n"
            << "[ C++ loop ] success " << r.success << ", time_s " << r.time_s << ", grasp_event_s "
            << r.grasp_event_s.value_or(-1) << ", path_length_m " << r.path_length_m << ", effort_rad " << r.effort_rad
            << "\n";
  RecordProperty("rgc_time_s", std::to_string(time_s));
  RecordProperty("cpp_time_s", std::to_string(r.time_s));
  RecordProperty("rgc_path_length_m", std::to_string(path));
  RecordProperty("cpp_path_length_m", std::to_string(r.path_length_m));
  RecordProperty("rgc_effort_rad", std::to_string(effort));
  RecordProperty("cpp_effort_rad", std::to_string(r.effort_rad));
  EXPECT_EQ(r.success, success);
  EXPECT_NEAR(r.time_s, time_s, kPlannerPeriod);
  ASSERT_FALSE(rust["grasp_event_s"].is_null());
  ASSERT_TRUE(r.grasp_event_s.has_value());
  EXPECT_NEAR(*r.grasp_event_s, rust["grasp_event_s"].get<double>(), kPlannerPeriod);
  EXPECT_NEAR(r.path_length_m, path, 0.01 * path);
  EXPECT_NEAR(r.effort_rad, effort, 0.01 * effort);
}

TEST(ClosedLoopObstacle, CxxClearanceCallbackStopsBeforeDminThenResumesAndGrasps) {
  ConveyorParams p;
  p.obstacle = true;
  const TrialResult r = run_conveyor(p);
  ASSERT_EQ(r.first_error, RG_OK) << r.first_error_message;
  ASSERT_TRUE(r.obstacle.has_value());
  const Sphere &o = *r.obstacle;
  const double d_min = default_config().d_min_m;

  // Never closer than d_min to the sphere's surface while it is there.
  EXPECT_GE(r.min_clearance_m, d_min) << "the tool came within d_min of the obstacle";
  double min_clear = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < r.t_s.size(); ++k)
    if (o.present(r.t_s[k])) min_clear = std::min(min_clear, o.clearance_m(r.tool_m[k]));
  EXPECT_GE(min_clear, d_min);
  EXPECT_LT(min_clear, d_min + 0.05) << "the obstacle was not on the path (the test lost its teeth)";

  // It stopped for it: ObstacleOnPath reported and the tool at rest while blocked.
  EXPECT_TRUE(r.stopped_for_obstacle);
  bool reported = false;
  for (const auto &out : r.planner) reported |= out.stop_reason == RG_STOP_OBSTACLE_ON_PATH && out.blocked;
  EXPECT_TRUE(reported);

  // Resumed after the obstacle left, and grasped.
  EXPECT_TRUE(r.success) << r.failure;
  ASSERT_TRUE(r.grasp_event_s.has_value());
  EXPECT_GT(*r.grasp_event_s, o.leave_s) << "grasped while the obstacle was still there";
  size_t leave_k = 0;
  while (leave_k < r.t_s.size() && r.t_s[leave_k] < o.leave_s) ++leave_k;
  ASSERT_LT(leave_k, r.t_s.size());
  EXPECT_GT(norm3(sub3(r.tool_m.back(), r.tool_m[leave_k])), 0.02) << "the arm did not resume";
  expect_within_limits(check_stream(r.cmd));

  // The same trial in the Rust simulator (its own obstacle query) agrees.
  const json rust = run_rgc("conveyor --perfect-sensing --obstacle");
  std::cout << std::setprecision(12) << "[ rgc      ] obstacle: success " << rust["success"] << ", time_s "
            << rust["time_s"] << ", min_clearance_m " << rust["min_clearance_m"] << ", path_length_m "
            << rust["path_length_m"] << ", effort_rad " << rust["effort_rad"] << "\n"
            << "[ C++ loop ] obstacle: success " << r.success << ", time_s " << r.time_s << ", min_clearance_m "
            << r.min_clearance_m << ", path_length_m " << r.path_length_m << ", effort_rad " << r.effort_rad << "\n";
  EXPECT_EQ(r.success, rust["success"].get<bool>());
  EXPECT_EQ(r.stopped_for_obstacle, rust["stopped_for_obstacle"].get<bool>());
  EXPECT_NEAR(r.time_s, rust["time_s"].get<double>(), kPlannerPeriod);
  EXPECT_NEAR(r.min_clearance_m, rust["min_clearance_m"].get<double>(), 1e-3);
  EXPECT_NEAR(r.path_length_m, rust["path_length_m"].get<double>(), 0.01 * rust["path_length_m"].get<double>());
  EXPECT_NEAR(r.effort_rad, rust["effort_rad"].get<double>(), 0.01 * rust["effort_rad"].get<double>());
}

TEST(ClosedLoopClearanceFailure, FailingQueryStopsTheRobotExactlyAtZeroWithinTheFrankaLimits) {
  ConveyorParams p;
  p.query_fails_from_s = 1.0;
  p.stop_at_s = 2.5;
  const TrialResult r = run_conveyor(p);
  ASSERT_EQ(r.first_error, RG_OK) << r.first_error_message;
  EXPECT_FALSE(r.grasp_event_s.has_value());

  // Every planner cycle from the failure on reports it.
  size_t first_fail = r.planner.size();
  for (size_t c = 0; c < r.planner.size(); ++c) {
    if (r.planner_t_s[c] < 1.0) {
      EXPECT_NE(r.planner[c].stop_reason, RG_STOP_CLEARANCE_QUERY_FAILED) << r.planner_t_s[c];
      continue;
    }
    if (first_fail == r.planner.size()) first_fail = c;
    EXPECT_EQ(r.planner[c].stop_reason, RG_STOP_CLEARANCE_QUERY_FAILED) << "t " << r.planner_t_s[c];
    EXPECT_EQ(r.planner[c].phase, RG_PHASE_STOPPING);
    EXPECT_TRUE(r.planner[c].blocked);
    EXPECT_EQ(r.planner[c].min_clearance_m, 0.0);
  }
  ASSERT_LT(first_fail, r.planner.size());

  // The arm was moving when the query failed (otherwise this test proves nothing).
  size_t k_fail = 0;
  while (r.t_s[k_fail] < 1.0) ++k_fail;
  EXPECT_GT(max_abs(r.cmd[k_fail]), 0.1) << "the arm was not moving at the failure";

  // The stream ramps to exactly zero and stays there, inside the robot's limits.
  size_t k_zero = r.cmd.size();
  for (size_t k = k_fail; k < r.cmd.size(); ++k) {
    if (all_zero(r.cmd[k])) {
      k_zero = k;
      break;
    }
  }
  ASSERT_LT(k_zero, r.cmd.size()) << "the command never reached exactly zero";
  for (size_t k = k_zero; k < r.cmd.size(); ++k) ASSERT_TRUE(all_zero(r.cmd[k])) << "not zero again at " << r.t_s[k];
  const double ramp_s = r.t_s[k_zero] - 1.0;
  EXPECT_GT(ramp_s, 0.02) << "a stop that fast is a velocity step";
  EXPECT_LT(ramp_s, 1.0) << "the stop took too long";
  std::cout << "[ C++ loop ] clearance query failed at 1.000 s with |qd|max " << max_abs(r.cmd[k_fail])
            << " rad/s; exactly zero from " << r.t_s[k_zero] << " s\n";
  // Stream state: the planner keeps sending (zero) setpoints, so the interpolator tracks them.
  EXPECT_NE(r.stream_state.back(), RG_STREAM_RAMPING_DOWN);
  expect_within_limits(check_stream(r.cmd));
}

TEST(ClosedLoopClearanceFailure, RecoveredQueryResumesAndGrasps) {
  ConveyorParams p;
  p.query_fails_from_s = 1.0;
  p.query_recovers_s = 2.0;
  const TrialResult r = run_conveyor(p);
  ASSERT_EQ(r.first_error, RG_OK) << r.first_error_message;
  EXPECT_TRUE(r.success) << r.failure;
  ASSERT_TRUE(r.grasp_event_s.has_value());
  EXPECT_GT(*r.grasp_event_s, 2.0);
  expect_within_limits(check_stream(r.cmd));
}

// ---------------------------------------------------------------------------------------
// The 1 kHz stream on its own: when setpoints stop, or on request, it ramps to exactly zero.

namespace {

/// Drives the interpolator with a constant setpoint for `moving_s`, then `stop` is applied
/// (no more setpoints, or rg_interpolator_request_stop); returns the emitted stream.
std::vector<Q> stream_then_stop(bool request_stop, std::vector<rg_stream_state> &states) {
  auto model = make_panda();
  auto it = make_interpolator(model.get(), kQReady);
  EXPECT_NE(it, nullptr);
  const Q setpoint{0.5, -0.4, 0.3, 0.6, -0.8, 0.7, 1.2};
  std::vector<Q> out;
  Q cmd{};
  for (int k = 0; k < 1500; ++k) {
    const bool planner_alive = k < 500;
    if (planner_alive && k % 17 == 0) {
      EXPECT_EQ(rg_interpolator_set_setpoint(it.get(), setpoint.data(), 7, nullptr, 0), RG_OK);
    }
    if (request_stop && k == 500) {
      EXPECT_EQ(rg_interpolator_request_stop(it.get()), RG_OK);
    }
    rg_stream_state s = RG_STREAM_TRACKING;
    EXPECT_EQ(rg_interpolator_sample(it.get(), cmd.data(), 7, &s), RG_OK);
    out.push_back(cmd);
    states.push_back(s);
  }
  return out;
}

}  // namespace

TEST(StreamRampDown, SilentPlannerRampsTheStreamToExactlyZeroWithinTheLimits) {
  std::vector<rg_stream_state> states;
  const auto s = stream_then_stop(false, states);
  EXPECT_NEAR(s[499][6], 1.2, 1e-12) << "the stream did not reach the setpoint";
  EXPECT_EQ(states[499], RG_STREAM_TRACKING);
  EXPECT_TRUE(all_zero(s.back()));
  EXPECT_EQ(states.back(), RG_STREAM_STOPPED);
  bool seen_ramp = false;
  for (auto st : states) seen_ramp |= st == RG_STREAM_RAMPING_DOWN;
  EXPECT_TRUE(seen_ramp);
  expect_within_limits(check_stream(s));
}

TEST(StreamRampDown, RequestStopRampsTheStreamToExactlyZeroWithinTheLimits) {
  std::vector<rg_stream_state> states;
  const auto s = stream_then_stop(true, states);
  EXPECT_EQ(states[500], RG_STREAM_RAMPING_DOWN);
  size_t k_zero = s.size();
  for (size_t k = 500; k < s.size(); ++k)
    if (all_zero(s[k])) {
      k_zero = k;
      break;
    }
  ASSERT_LT(k_zero, s.size());
  for (size_t k = k_zero; k < s.size(); ++k) ASSERT_TRUE(all_zero(s[k]));
  EXPECT_EQ(states.back(), RG_STREAM_STOPPED);
  expect_within_limits(check_stream(s));
}

TEST(StreamRampDown, AbsurdSetpointsStillGiveAStreamWithinTheLimits) {
  // The interpolator shapes whatever it is asked (±100 rad/s, alternating every planner
  // period) into a stream the robot accepts.
  auto model = make_panda();
  auto it = make_interpolator(model.get(), kQReady);
  ASSERT_NE(it, nullptr);
  std::vector<Q> out;
  Q cmd{};
  for (int k = 0; k < 3000; ++k) {
    if (k % 17 == 0) {
      const double v = ((k / 17) % 2 == 0 ? 100.0 : -100.0);
      const Q sp{v, -v, v, -v, v, -v, v};
      ASSERT_EQ(rg_interpolator_set_setpoint(it.get(), sp.data(), 7, nullptr, 0), RG_OK);
    }
    ASSERT_EQ(rg_interpolator_sample(it.get(), cmd.data(), 7, nullptr), RG_OK);
    out.push_back(cmd);
  }
  const StreamCheck c = check_stream(out);
  expect_within_limits(c);
  EXPECT_GT(c.peak_acceleration, 0.5) << "the stream hardly moved";
}
