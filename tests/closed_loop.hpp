// A closed-loop conveyor trial driven from C++ through the C ABI, step for step the loop of
// sim/src/simulate.rs (`run_with_model`) with the conveyor of sim/src/scenario.rs:
//
// - 1 kHz: rg_interpolator_sample, then the robot's first-order velocity lag
//   (lag = 1 − exp(−dt / robot_lag_s), qd += (cmd − qd)·lag, q += qd·dt);
// - perception at 60 Hz on an accumulated schedule (next += 1/60), perfect sensing (no noise,
//   no latency): the true pose at the measurement time, delivered the same tick;
// - the planner on the fractional 60 Hz schedule (t + 1e-12 >= next; next += T_p), then
//   rg_interpolator_set_setpoint with the measured q;
// - the target: x = 0.55, z = 0.05, y = −0.45 + v·t at 5 m/min, top-down grasp Rz(yaw)·Rx(π);
// - success: a grasp event, then the tool within 2.5 cm and 0.3 rad of the true target until
//   gripper_close_s = 0.2 s have passed; failure at the photocell (0.9 m of belt).
//
// Optionally an obstacle, placed as simulate.rs places it (a sphere of radius 6 cm on the line
// from the tool to the target, 0.3 m ahead or midway, at 0.8 s or earlier when the tool comes
// within 0.3 m of the target, for 3 s), whose clearance the
// C++ side computes in the rg_clearance_fn; and a clearance query that fails from a given time.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "rg_test_support.hpp"

namespace rgt {

struct ConveyorParams {
  double target_speed_m_min = 5.0;
  double perception_hz = 60.0;
  double robot_lag_s = 0.005;
  double start_offset_m = 0.0;
  double object_yaw_rad = 0.0;
  double gripper_close_s = 0.2;
  double success_position_m = 0.025;
  double success_orientation_rad = 0.3;
  bool obstacle = false;
  /// The clearance callback returns non-zero from this time on (and until `query_recovers_s`).
  double query_fails_from_s = std::numeric_limits<double>::infinity();
  double query_recovers_s = std::numeric_limits<double>::infinity();
  /// Stop the trial early (after the failure test has seen enough), 0: no.
  double stop_at_s = 0.0;
};

struct Sphere {
  Vec3 center_m{};
  double radius_m = 0.06;
  double appear_s = 0.8;
  double leave_s = 3.8;
  bool present(double t) const { return t >= appear_s && t < leave_s; }
  double clearance_m(const Vec3 &p) const { return std::max(norm3(sub3(p, center_m)) - radius_m, 0.0); }
};

struct TrialResult {
  bool success = false;
  double time_s = 0.0;
  std::optional<double> grasp_event_s;
  double path_length_m = 0.0;
  double effort_rad = 0.0;
  double final_position_error_m = 0.0;
  double final_orientation_error_rad = 0.0;
  double min_clearance_m = std::numeric_limits<double>::infinity();
  bool stopped_for_obstacle = false;
  std::string failure;
  std::optional<Sphere> obstacle;
  // Per 1 kHz tick.
  std::vector<double> t_s;
  std::vector<Q> cmd;
  std::vector<Q> q;  // after the tick's integration
  std::vector<Vec3> tool_m;
  std::vector<rg_stream_state> stream_state;
  // Per planner cycle.
  std::vector<double> planner_t_s;
  std::vector<rg_planner_output> planner;
  int32_t first_error = RG_OK;
  std::string first_error_message;
};

/// The grasp pose of the conveyor object at `t_s`.
struct ConveyorMotion {
  explicit ConveyorMotion(const ConveyorParams &p) : params(p) {
    start_m = {0.55, -0.5 * 0.9 + p.start_offset_m, 0.05};
    const double q = M_PI_2;
    const double yaw = p.object_yaw_rad - q * std::round(p.object_yaw_rad / q);  // cube_grasp_yaw
    // Rz(yaw) · Rx(π) as a quaternion.
    quat = quat_mul({0.0, 0.0, std::sin(0.5 * yaw), std::cos(0.5 * yaw)}, {1.0, 0.0, 0.0, std::cos(0.5 * M_PI)});
    rotation = quat_to_matrix(quat);
  }
  double speed_m_s() const { return params.target_speed_m_min / 60.0; }
  Vec3 position(double t_s) const {
    const double travel = speed_m_s() * std::max(t_s, 0.0);
    return {start_m[0], start_m[1] + travel, start_m[2]};
  }
  double deadline_s() const { return std::min((0.9 - params.start_offset_m) / std::max(speed_m_s(), 1e-6), 60.0); }
  ConveyorParams params;
  Vec3 start_m;
  Quat quat;
  Mat3 rotation;
};

/// What the clearance callback sees (owned by the trial, passed as `user`).
struct ClearanceContext {
  const std::optional<Sphere> *obstacle = nullptr;
  double t_s = 0.0;
  bool fail = false;
  long calls = 0;
  long points = 0;
};

inline int32_t sphere_clearance(void *user, const double *points_xyz_m, size_t n, double *clearance_m) {
  auto *ctx = static_cast<ClearanceContext *>(user);
  ++ctx->calls;
  ctx->points += static_cast<long>(n);
  if (ctx->fail) return -1;
  for (size_t k = 0; k < n; ++k) {
    const Vec3 p{points_xyz_m[3 * k], points_xyz_m[3 * k + 1], points_xyz_m[3 * k + 2]};
    const auto &o = *ctx->obstacle;
    clearance_m[k] = (o && o->present(ctx->t_s)) ? o->clearance_m(p) : std::numeric_limits<double>::infinity();
  }
  return 0;
}

/// Runs one conveyor trial from the ready pose; `record` keeps the per-tick streams.
inline TrialResult run_conveyor(const ConveyorParams &params, bool record = true) {
  TrialResult r;
  auto fail_call = [&](int32_t s, const char *what, const char *msg) {
    if (r.first_error == RG_OK) {
      r.first_error = s;
      r.first_error_message = std::string(what) + ": " + rg_status_str(s) + " (" + str(msg) + ")";
    }
  };
  ModelPtr model = make_panda();
  // rgc's kinematic conveyor has no hand: the paper's grasp event ends the trial.
  rg_config cfg = default_config();
  cfg.pick_enabled = false;
  ControllerPtr ctl = make_controller(model.get(), &cfg);
  InterpolatorPtr interp = make_interpolator(model.get(), kQReady, &cfg);
  if (!model || !ctl || !interp) {
    r.first_error = RG_ERR_PANIC;
    r.first_error_message = "could not create the model, controller or interpolator";
    return r;
  }
  const ConveyorMotion motion(params);
  const double deadline = motion.deadline_s();
  const double dt = cfg.sample_period_s;

  ClearanceContext ctx;
  ctx.obstacle = &r.obstacle;
  rg_controller_set_clearance_callback(ctl.get(), sphere_clearance, &ctx);

  Q q = kQReady;
  Q qd{};
  Vec3 tool_prev{};
  Quat tool_quat{};
  Mat3 tool_rot{};
  std::array<double, 42> jac{};
  auto fk = [&](Vec3 &p) {
    const int32_t s = rg_model_forward_kinematics(model.get(), q.data(), 7, p.data(), tool_quat.data(), tool_rot.data(),
                                                  jac.data(), jac.size());
    if (s != RG_OK) fail_call(s, "rg_model_forward_kinematics", rg_model_last_error(model.get()));
  };
  fk(tool_prev);

  struct Measurement {
    double deliver_s, stamp_s;
    Vec3 p;
  };
  std::deque<Measurement> perception;
  double next_measurement_s = 0.0;
  const double latency_s = 0.0;  // perfect sensing
  const double planner_period = cfg.setpoint_period_s;
  double next_planner_s = 0.0;
  rg_planner_output out{};
  Q cmd{};
  const double lag = params.robot_lag_s > 0.0 ? 1.0 - std::exp(-dt / params.robot_lag_s) : 1.0;
  double end_s = deadline;
  bool failed = false;

  const auto total_ticks = static_cast<uint64_t>(std::ceil((deadline + 1.0) / dt));
  for (uint64_t k = 0; k < total_ticks; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (t > deadline + 1e-9 && !r.grasp_event_s) {
      r.failure = "deadline reached before the grasp";
      end_s = deadline;
      failed = true;
      break;
    }
    if (params.stop_at_s > 0.0 && t >= params.stop_at_s) {
      end_s = t;
      break;
    }
    const Vec3 truth = motion.position(t);

    while (next_measurement_s <= t + 1e-12) {
      perception.push_back({next_measurement_s + latency_s, next_measurement_s, motion.position(next_measurement_s)});
      next_measurement_s += 1.0 / params.perception_hz;
    }
    while (!perception.empty() && perception.front().deliver_s <= t + 1e-12) {
      const Measurement m = perception.front();
      perception.pop_front();
      const int32_t s = rg_controller_set_target(ctl.get(), m.stamp_s, 0, m.p.data(), motion.quat.data());
      if (s != RG_OK) fail_call(s, "rg_controller_set_target", rg_controller_last_error(ctl.get()));
    }

    if (params.obstacle && !r.obstacle && (t >= 0.8 || norm3(sub3(truth, tool_prev)) <= 0.3)) {
      Vec3 to_target = sub3(truth, tool_prev);
      if (norm3(to_target) < 1e-6) to_target = {0.0, 0.0, -1e-3};
      const double len = norm3(to_target);
      const double ahead = std::min(0.3, 0.5 * len);
      Sphere s;
      s.appear_s = t;
      s.leave_s = t + 3.0;
      for (int i = 0; i < 3; ++i) s.center_m[i] = tool_prev[i] + to_target[i] / len * (ahead + s.radius_m);
      r.obstacle = s;
    }

    if (t + 1e-12 >= next_planner_s) {
      next_planner_s += planner_period;
      ctx.t_s = t;
      ctx.fail = t >= params.query_fails_from_s && t < params.query_recovers_s;
      int32_t s = rg_controller_update(ctl.get(), t, q.data(), 7, qd.data(), 7, &out);
      if (s != RG_OK) fail_call(s, "rg_controller_update", rg_controller_last_error(ctl.get()));
      s = rg_interpolator_set_setpoint(interp.get(), out.qd_setpoint_rad_s, 7, q.data(), 7);
      if (s != RG_OK) fail_call(s, "rg_interpolator_set_setpoint", rg_interpolator_last_error(interp.get()));
      if (out.grasp_event && !r.grasp_event_s) r.grasp_event_s = t;
      if (r.obstacle && r.obstacle->present(t) && out.stop_reason == RG_STOP_OBSTACLE_ON_PATH) {
        Vec3 v{};
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 7; ++j) v[i] += jac[7 * i + j] * qd[j];
        r.stopped_for_obstacle |= norm3(v) < 0.005;
      }
      if (record) {
        r.planner_t_s.push_back(t);
        r.planner.push_back(out);
      }
    }

    rg_stream_state state = RG_STREAM_STOPPED;
    int32_t s = rg_interpolator_sample(interp.get(), cmd.data(), 7, &state);
    if (s != RG_OK) fail_call(s, "rg_interpolator_sample", rg_interpolator_last_error(interp.get()));
    double step_sq = 0.0;
    for (int i = 0; i < 7; ++i) {
      qd[i] += (cmd[i] - qd[i]) * lag;
      const double dq = qd[i] * dt;
      q[i] += dq;
      step_sq += dq * dq;
    }
    r.effort_rad += std::sqrt(step_sq);  // arc length in joint space, as rgc's effort_rad
    Vec3 tool{};
    fk(tool);
    r.path_length_m += norm3(sub3(tool, tool_prev));
    tool_prev = tool;
    if (r.obstacle && r.obstacle->present(t))
      r.min_clearance_m = std::min(r.min_clearance_m, r.obstacle->clearance_m(tool));
    if (record) {
      r.t_s.push_back(t);
      r.cmd.push_back(cmd);
      r.q.push_back(q);
      r.tool_m.push_back(tool);
      r.stream_state.push_back(state);
    }

    if (r.grasp_event_s) {
      const double pe = norm3(sub3(tool, truth));
      const double oe = rotation_angle_between(motion.rotation, tool_rot);
      if (pe > params.success_position_m || oe > params.success_orientation_rad) {
        r.failure = "object slipped out of tolerance while the gripper closed";
        end_s = t;
        failed = true;
        break;
      }
      if (t >= *r.grasp_event_s + params.gripper_close_s) {
        r.success = true;
        end_s = t;
        break;
      }
    }
  }
  r.time_s = end_s;
  r.final_position_error_m = norm3(sub3(tool_prev, motion.position(end_s)));
  r.final_orientation_error_rad = rotation_angle_between(motion.rotation, tool_rot);
  if (!r.success && r.failure.empty() && (failed || params.stop_at_s == 0.0))
    r.failure = "deadline reached before the grasp";
  return r;
}

}  // namespace rgt
