// The planner cycle, the state machine and ~status that the node and the plugin share
// (grasp_session.h, status.h, reconfigure.h), run against the real core: the built-in Panda,
// a real controller and the real 1 kHz stream, closed by integrating the commanded velocities.
// Every sample of every scenario is checked against the Franka limits by finite differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/ReactiveGraspConfig.h"
#include "reactive_grasp_ros/grasp_session.h"
#include "reactive_grasp_ros/gripper.h"
#include "reactive_grasp_ros/limit_check.h"
#include "reactive_grasp_ros/parameters.h"
#include "reactive_grasp_ros/reconfigure.h"
#include "reactive_grasp_ros/sim_hand.h"
#include "reactive_grasp_ros/status.h"

namespace rg = reactive_grasp;
using namespace reactive_grasp_ros;

namespace {

rg::Config config_with_pick(bool pick) {
  rg::Config c;
  c.pick_enabled = pick;
  return c;
}

/// A Panda driven by the session: 1 kHz stream ticks integrated into q, a planner cycle every
/// 1/60 s (16 or 17 ticks). The paper's behaviour unless `pick`; with `hand`, the simulated
/// Franka Hand (sim_hand.h) executes the output's gripper command, closing on `object` when the
/// tool is within it, and its width goes to the session through the holding rule (gripper.h), as
/// the node does with the finger joints.
struct Loop {
  rg::Model model = rg::Model::panda();
  rg::Config config;
  std::array<double, 7> q = rg::panda_q_ready_rad;
  std::array<double, 7> qd{};
  RealtimeStream stream{model, config, q};
  GraspSession session;
  StreamLimitCheck check{model.limits(), config.sample_period_s};
  double t_s = 0.0;
  double cycle_t_s = 0.0;  // t_s of the last cycle
  int cycles = 0, grasp_events = 0;
  Status status;
  rg::PlannerOutput out;
  GraspSession::Cycle last;
  bool feeding = false;  // re-send `target` every cycle at the current time (a 60 Hz perception)
  TargetInBase target;

  bool hand_on = false;
  SimHand hand;
  SimObject object;
  bool object_present = false;
  FingerStateTracker tracker{holding_rule(default_parameters().wrapper)};
  GripperCommand sent;
  std::vector<std::uint8_t> phases;  // each run of equal phases once
  std::vector<std::uint32_t> attempts;

  explicit Loop(bool autostart = true, bool pick = false)
      : config(config_with_pick(pick)), session(make_controller(), ros::Time(100.0), autostart) {}

  rg::Controller make_controller() {
    rg::Controller c(model, config);
    c.set_base_frame_name("panda_link0");
    return c;
  }

  /// The tool pose at the start, moved by (dx, dy, dz): a reachable target.
  TargetInBase target_near_tool(double dx, double dy, double dz, double stamp_s) {
    const rg::Kinematics k = model.forward_kinematics(q);
    TargetInBase t;
    t.ok = true;
    t.stamp = ros::Time(100.0 + stamp_s);
    t.base_T_goal = k.base_T_tool;
    t.base_T_goal.position_m[0] += dx;
    t.base_T_goal.position_m[1] += dy;
    t.base_T_goal.position_m[2] += dz;
    return t;
  }

  /// Feeds a target near the tool (see target_near_tool) from now on.
  void feed(double dx, double dy, double dz) {
    target = target_near_tool(dx, dy, dz, t_s);
    feeding = true;
  }

  void run(double seconds, const std::string& joint_problem = "") {
    const int n = static_cast<int>(std::lround(seconds * 60.0));
    for (int k = 0; k < n; ++k) {
      if (feeding) {
        target.stamp = ros::Time(100.0 + t_s);
        EXPECT_EQ(session.set_target(target), "");
      }
      JointInput joint;
      joint.q_rad = q.data();
      joint.qd_rad_s = qd.data();
      joint.problem = joint_problem;
      status = Status();
      cycle_t_s = t_s;
      last = session.cycle(t_s, joint, 1.0, stream, 0, status, out);
      if (last.grasp_event) ++grasp_events;
      if (phases.empty() || phases.back() != status.phase) phases.push_back(status.phase);
      if (attempts.empty() || attempts.back() != status.attempt) attempts.push_back(status.attempt);
      if (hand_on) command_hand();
      const int ticks = cycles % 3 == 0 ? 16 : 17;
      for (int i = 0; i < ticks; ++i) {
        const RealtimeStream::Sample s = stream.tick(qd.data());
        ASSERT_TRUE(s.ok);
        check.add(s.index, qd.data(), 7);
        for (int j = 0; j < 7; ++j) q[j] += qd[j] * config.sample_period_s;
        t_s += config.sample_period_s;
        if (hand_on) step_hand(i % 4 == 0);  // joint states at 250 Hz
      }
      ++cycles;
    }
  }

  void command_hand() {
    const GripperCommand c = gripper_command_from_output(out);
    if (c.command == GripperCommand::NONE || same_gripper_command(c, sent)) return;
    sent = c;
    tracker.on_command(c);
    ASSERT_TRUE(hand.command(static_cast<SimHand::Command>(c.command), c.width_m, c.speed_m_s));
  }

  void step_hand(bool report) {
    double width = -1.0;
    if (hand.closing() && object_present) {
      const rg::Kinematics k = model.forward_kinematics(q, false);
      const tf2::Transform base_T_tool(
          tf2::Quaternion(k.base_T_tool.quat_xyzw[0], k.base_T_tool.quat_xyzw[1], k.base_T_tool.quat_xyzw[2],
                          k.base_T_tool.quat_xyzw[3]),
          tf2::Vector3(k.base_T_tool.position_m[0], k.base_T_tool.position_m[1], k.base_T_tool.position_m[2]));
      width = object_between_fingers(base_T_tool, object);
    }
    hand.step(config.sample_period_s, width);
    if (report) EXPECT_EQ(session.set_gripper_state(tracker.update(t_s, hand.width_m())), "");
  }

  /// The hand, and the object as a 5 cm cube at the target (present or not).
  void with_hand(bool present) {
    hand_on = true;
    object_present = present;
    const rg::Pose& g = target.base_T_goal;
    object.base_T_object =
        tf2::Transform(tf2::Quaternion(g.quat_xyzw[0], g.quat_xyzw[1], g.quat_xyzw[2], g.quat_xyzw[3]),
                       tf2::Vector3(g.position_m[0], g.position_m[1], g.position_m[2]));
  }

  /// Runs until `phase` (true) or `seconds` of simulated time pass (false).
  bool run_until(std::uint8_t phase, double seconds) {
    for (int k = 0; k < std::lround(seconds * 60.0); ++k) {
      run(1.0 / 60.0);
      if (status.phase == phase) return true;
    }
    return false;
  }

  double speed() const {
    double m = 0.0;
    for (double v : qd) m = std::max(m, std::fabs(v));
    return m;
  }
};

}  // namespace

TEST(GraspSession, ReachesATargetGraspsOnceAndFillsTheWholeStatus) {
  Loop l;
  l.feed(0.08, -0.06, -0.05);
  for (int k = 0; k < 600 && l.grasp_events == 0; ++k) l.run(1.0 / 60.0);
  ASSERT_EQ(l.grasp_events, 1) << "no grasp event; last status: " << l.status.phase_name << " "
                               << l.status.stop_reason_text;
  EXPECT_TRUE(l.last.planned);
  // Every field the core's output carries is in the status.
  const rg::PlannerOutput& o = l.out;
  const Status& s = l.status;
  EXPECT_EQ(s.phase, Status::PHASE_GRASP_READY);
  EXPECT_EQ(s.phase_name, "grasp_ready");
  EXPECT_EQ(s.stop_reason, o.stop_reason);
  EXPECT_EQ(s.alpha, o.alpha_m_s);
  EXPECT_EQ(s.velocity_scale, o.velocity_scale);
  EXPECT_EQ(s.distance_to_target, o.distance_to_target_m);
  EXPECT_EQ(s.orientation_error, o.orientation_error_rad);
  EXPECT_EQ(s.manipulability, o.manipulability);
  EXPECT_EQ(s.damping, o.damping);
  EXPECT_EQ(s.flags, o.flags);
  EXPECT_EQ(s.tool_position.z, o.base_T_tool_position_m[2]);
  EXPECT_EQ(s.tool_orientation.w, o.base_T_tool_quat_xyzw[3]);
  EXPECT_EQ(s.target_velocity.x, o.target_velocity_m_s[0]);
  EXPECT_LT(s.distance_to_target, l.config.grasp_position_tolerance_m);
  EXPECT_TRUE(s.grasped && s.target_ok && s.joint_state_ok && s.planner_ok && s.started && !s.aborted);
  EXPECT_EQ(s.targets_accepted, static_cast<std::uint64_t>(l.cycles));
  EXPECT_EQ(s.speed_scale, 1.0);
  EXPECT_EQ(s.stream_samples + (l.cycles % 3 == 1 ? 16 : 17), l.stream.samples()) << "before this cycle's ticks";
  // Latched: holding at the target gives no second event; ~clear_target forgets it.
  l.run(1.0);
  EXPECT_EQ(l.grasp_events, 1);
  EXPECT_TRUE(l.status.grasped);
  l.feeding = false;
  EXPECT_EQ(l.session.clear_target(), "target, path and grasp latch cleared");
  l.run(0.1);
  EXPECT_FALSE(l.status.grasped);
  EXPECT_EQ(l.status.stop_reason, Status::STOP_NO_TARGET);
  EXPECT_EQ(l.status.stop_reason_text, "no target received yet");
  EXPECT_TRUE(l.check.ok()) << l.check.failures().front();
}

TEST(GraspSession, ThePickClosesOnTheObjectLiftsAndIsDone) {
  Loop l(/*autostart=*/true, /*pick=*/true);
  l.feed(0.08, -0.06, -0.05);
  l.with_hand(/*present=*/true);
  double z_closing = NAN;
  for (int k = 0; k < 60 * 30 && l.status.phase != Status::PHASE_DONE; ++k) {
    l.run(1.0 / 60.0);
    if (l.status.phase == Status::PHASE_CLOSING) z_closing = l.status.tool_position.z;
  }
  ASSERT_EQ(l.status.phase, Status::PHASE_DONE) << l.status.phase_name << " " << l.status.stop_reason_text;
  EXPECT_EQ(l.phases, (std::vector<std::uint8_t>{Status::PHASE_APPROACHING, Status::PHASE_DESCENDING,
                                                 Status::PHASE_CLOSING, Status::PHASE_LIFTING, Status::PHASE_DONE}));
  EXPECT_EQ(l.grasp_events, 1);
  EXPECT_EQ(l.status.phase_name, "done");
  EXPECT_EQ(l.status.stop_reason, Status::STOP_PICK_DONE);
  EXPECT_EQ(l.status.stop_reason_text, "pick done: the object is in the hand");
  EXPECT_EQ(l.status.attempt, 1u);
  EXPECT_EQ(l.attempts, (std::vector<std::uint32_t>{1}));
  // The hand closed on the cube and the session reported it (the status shows what the core got).
  EXPECT_EQ(l.status.gripper_command, GripperCommand::CLOSE);
  EXPECT_TRUE(l.hand.holding());
  EXPECT_DOUBLE_EQ(l.hand.width_m(), 0.05);
  EXPECT_DOUBLE_EQ(l.status.gripper_width, 0.05);
  EXPECT_TRUE(l.status.gripper_holding);
  EXPECT_FALSE(l.status.gripper_moving);
  EXPECT_EQ(l.status.gripper_states_rejected, 0u);
  // Lifted by the lift height, straight up (the default direction), within the position tolerance.
  l.run(0.5);
  std::printf("pick: done after %.2f s (%d cycles), lifted %.4f m\n", l.t_s, l.cycles,
              l.status.tool_position.z - z_closing);
  EXPECT_NEAR(l.status.tool_position.z - z_closing, l.config.pick_lift_height_m, l.config.grasp_position_tolerance_m);
  EXPECT_LT(l.speed(), 1e-3) << "DONE commands zero";
  EXPECT_TRUE(l.check.ok()) << l.check.failures().front();
  // A gripper state the core refuses is counted and changes nothing.
  rg_gripper_state bad{};
  bad.stamp_s = l.t_s;
  bad.width_m = -0.01;
  EXPECT_NE(l.session.set_gripper_state(bad).find("refused"), std::string::npos);
  l.run(1.0 / 60.0);
  EXPECT_EQ(l.status.gripper_states_rejected, 1u);
  EXPECT_DOUBLE_EQ(l.status.gripper_width, 0.05);
}

TEST(GraspSession, EmptyClosuresRetryThenThePickFails) {
  Loop l(/*autostart=*/true, /*pick=*/true);
  l.feed(0.08, -0.06, -0.05);
  l.with_hand(/*present=*/false);  // nothing between the fingers: each closure meets at 0
  ASSERT_TRUE(l.run_until(Status::PHASE_FAILED, 90.0)) << l.status.phase_name << " " << l.status.stop_reason_text;
  const std::uint32_t max_attempts = static_cast<std::uint32_t>(l.config.pick_max_attempts);
  EXPECT_EQ(l.status.attempt, max_attempts);
  std::vector<std::uint32_t> expected_attempts;
  for (std::uint32_t a = 1; a <= max_attempts; ++a) expected_attempts.push_back(a);
  EXPECT_EQ(l.attempts, expected_attempts);
  EXPECT_EQ(std::count(l.phases.begin(), l.phases.end(), Status::PHASE_CLOSING), static_cast<long>(max_attempts));
  EXPECT_EQ(std::count(l.phases.begin(), l.phases.end(), Status::PHASE_RETREATING),
            static_cast<long>(max_attempts - 1));
  EXPECT_EQ(std::count(l.phases.begin(), l.phases.end(), Status::PHASE_LIFTING), 0);
  std::printf("empty closures: failed after %.2f s (%d cycles), %zu phase runs\n", l.t_s, l.cycles, l.phases.size());
  EXPECT_EQ(l.status.stop_reason, Status::STOP_PICK_FAILED);
  EXPECT_EQ(l.status.phase_name, "failed");
  EXPECT_EQ(l.status.gripper_command, GripperCommand::OPEN) << "failed: the gripper is opened";
  EXPECT_FALSE(l.status.gripper_holding);
  l.run(0.5);
  EXPECT_LT(l.speed(), 1e-3);
  EXPECT_TRUE(l.check.ok()) << l.check.failures().front();
}

TEST(GraspSession, AnUnusableJointStateHoldsTheOutputAtZeroUntilItIsBack) {
  Loop l;
  l.feed(0.3, 0.0, -0.1);
  l.run(0.5);
  ASSERT_GT(l.speed(), 0.01) << "moving toward the target";
  l.run(0.5, "joint 'panda_joint3' is not finite");
  EXPECT_EQ(l.speed(), 0.0) << "ramped to exactly zero";
  EXPECT_EQ(l.status.stream_state, Status::STREAM_STOPPED);
  EXPECT_FALSE(l.status.joint_state_ok);
  EXPECT_EQ(l.status.phase, Status::PHASE_STOPPING);
  EXPECT_EQ(l.status.stop_reason, Status::STOP_REQUESTED);
  EXPECT_EQ(l.status.stop_reason_text, "joint 'panda_joint3' is not finite");
  EXPECT_FALSE(l.last.planned);
  l.run(0.5);
  EXPECT_TRUE(l.status.joint_state_ok);
  EXPECT_GT(l.speed(), 0.01) << "resumed";
  EXPECT_TRUE(l.check.ok()) << l.check.failures().front();
  EXPECT_EQ(joint_state_age_problem(0.05, 0.1), "");
  EXPECT_EQ(joint_state_age_problem(0.25, 0.1), "joint state stale: last one 0.250 s ago (timeout 0.100 s)");
}

TEST(GraspSession, StopStartAndAbort) {
  Loop l;
  l.feed(0.3, 0.0, -0.1);
  l.run(0.5);
  ASSERT_GT(l.speed(), 0.01);
  // ~stop: the core ramps down smoothly; the status says who stopped it.
  l.session.stop();
  l.run(1.0);
  EXPECT_LT(l.speed(), 1e-9);
  EXPECT_FALSE(l.status.started);
  EXPECT_EQ(l.status.stop_reason, Status::STOP_REQUESTED);
  EXPECT_EQ(l.status.stop_reason_text, "stopped by ~stop: call ~start");
  l.session.start();
  l.run(0.5);
  EXPECT_GT(l.speed(), 0.01) << "~start resumed";
  // ~abort: the stream ramps down at the next cycle, no setpoint restarts it, the target is gone.
  l.session.abort();
  l.feeding = false;  // the perception pauses: the target the abort forgot does not come back
  l.run(1.0);
  EXPECT_EQ(l.speed(), 0.0);
  EXPECT_EQ(l.status.stream_state, Status::STREAM_STOPPED);
  EXPECT_TRUE(l.status.aborted);
  EXPECT_EQ(l.status.stop_reason_text, "aborted by ~abort: call ~start");
  l.session.start();
  l.run(0.5);
  EXPECT_EQ(l.speed(), 0.0) << "the target was forgotten: nothing to move to";
  EXPECT_EQ(l.status.stop_reason, Status::STOP_NO_TARGET);
  l.feed(0.3, 0.0, -0.1);
  l.run(0.5);
  EXPECT_GT(l.speed(), 0.01);
  EXPECT_TRUE(l.check.ok()) << l.check.failures().front();
}

TEST(GraspSession, WithoutAutostartItHoldsStillUntilStart) {
  Loop l(/*autostart=*/false);
  l.feed(0.3, 0.0, -0.1);
  l.run(0.5);
  EXPECT_EQ(l.speed(), 0.0);
  EXPECT_FALSE(l.status.started);
  l.session.start();
  l.run(0.5);
  EXPECT_GT(l.speed(), 0.01);
}

TEST(GraspSession, RefusedTargetsAreCountedWithTheirReasonAndTheLastGoodOneIsKept) {
  Loop l;
  TargetInBase bad;
  bad.error = "position is not finite";
  EXPECT_EQ(l.session.set_target(bad), "position is not finite");
  TargetInBase refused = l.target_near_tool(0.3, 0.0, -0.1, 0.0);
  refused.base_T_goal.quat_xyzw = {{0.0, 0.0, 0.0, 3.0}};  // the core's own check
  EXPECT_NE(l.session.set_target(refused).find("the core refused it: "), std::string::npos);
  EXPECT_EQ(l.session.set_target(l.target_near_tool(0.3, 0.0, -0.1, 0.0)), "");
  EXPECT_EQ(l.session.set_target(bad), "position is not finite");
  l.run(0.2);
  EXPECT_FALSE(l.status.target_ok);
  EXPECT_EQ(l.status.last_target_error, "position is not finite");
  EXPECT_EQ(l.status.targets_accepted, 1u);
  EXPECT_EQ(l.status.targets_rejected, 3u);
  EXPECT_EQ(l.status.phase, Status::PHASE_APPROACHING) << "still tracking the good target";
}

TEST(GraspSession, ForceReportsReachTheCoreAtTheNextCycleAndTheStatusShowsTheirAge) {
  Loop l;
  l.feed(0.3, 0.0, -0.1);
  l.run(0.1);
  EXPECT_EQ(l.status.external_force_age, -1.0) << "none yet";
  EXPECT_FALSE(l.status.external_force_fresh);
  ForceInBase f;
  f.ok = true;
  f.stamp = ros::Time(100.0 + l.t_s - 0.02);  // ROS time; the session's clock origin is 100 s
  f.base_force_n = {{1.0, -2.0, 0.5}};
  EXPECT_EQ(l.session.set_external_force(f), "");
  // Not handed to the core outside a planner cycle.
  Status waiting;
  l.session.waiting_status(l.t_s, "", waiting);
  EXPECT_EQ(waiting.external_forces_accepted, 0u);
  EXPECT_EQ(waiting.external_force_age, -1.0);
  const double stamp_s = l.t_s - 0.02;
  l.run(1.0 / 60.0);  // one cycle, at l.t_s (then its ticks)
  EXPECT_EQ(l.status.external_forces_accepted, 1u);
  EXPECT_EQ(l.status.external_force.x, 1.0);
  EXPECT_EQ(l.status.external_force.y, -2.0);
  EXPECT_EQ(l.status.external_force.z, 0.5);
  EXPECT_NEAR(l.status.external_force_age, 0.02, 1e-9);
  EXPECT_TRUE(l.status.external_force_fresh);
  // No newer report: it ages past the core's external_force_timeout_s (0.1 s).
  l.run(0.2);
  EXPECT_NEAR(l.status.external_force_age, l.cycle_t_s - stamp_s, 1e-9);
  EXPECT_GT(l.status.external_force_age, 0.2);
  EXPECT_FALSE(l.status.external_force_fresh);
  EXPECT_EQ(l.status.external_forces_accepted, 1u);
  // Two reports between cycles: the newer replaces the older (the core keeps one anyway).
  f.stamp = ros::Time(100.0 + l.t_s);
  EXPECT_EQ(l.session.set_external_force(f), "");
  f.base_force_n = {{0.0, 0.0, -4.0}};
  EXPECT_EQ(l.session.set_external_force(f), "");
  l.run(1.0 / 60.0);
  EXPECT_EQ(l.status.external_forces_accepted, 2u);
  EXPECT_EQ(l.status.external_force.z, -4.0);
  EXPECT_TRUE(l.status.external_force_fresh);
  // Dropped reports: a failed conversion and one the core refuses; the last good one stays.
  ForceInBase bad;
  bad.error = "no transform panda_link0 <- nowhere";
  EXPECT_EQ(l.session.set_external_force(bad), bad.error);
  ForceInBase huge = f;
  huge.base_force_n = {{2e4, 0.0, 0.0}};
  EXPECT_EQ(l.session.set_external_force(huge), "");
  l.run(1.0 / 60.0);
  EXPECT_EQ(l.status.external_forces_rejected, 2u);
  EXPECT_NE(l.status.last_external_force_error.find("the core refused it: "), std::string::npos)
      << l.status.last_external_force_error;
  EXPECT_EQ(l.status.external_forces_accepted, 2u);
  EXPECT_EQ(l.status.external_force.z, -4.0);
  EXPECT_EQ(l.status.phase, Status::PHASE_APPROACHING) << "the paper's behaviour: forces change nothing";
}

TEST(Reconfigure, AppliesTheGeneratedConfigByNameAndRefusesAllOrNothing) {
  Loop l;
  ReactiveGraspConfig c = ReactiveGraspConfig::__getDefault__();
  EXPECT_EQ(c.alpha_max_m_s, l.config.alpha_max_m_s) << "the .cfg defaults are the core's";
  c.alpha_max_m_s = 0.05;
  EXPECT_EQ(apply_reconfigure(l.session, c), "");
  EXPECT_EQ(l.session.config().alpha_max_m_s, 0.05);
  c.d_min_m = 0.3;
  c.d_max_m = 0.2;
  c.trace_gain_per_s = 7.0;
  const std::string refused = apply_reconfigure(l.session, c);
  EXPECT_NE(refused.find("d_min_m"), std::string::npos) << refused;
  const rg_config kept = l.session.config();
  EXPECT_EQ(kept.d_min_m, l.config.d_min_m);
  EXPECT_EQ(kept.trace_gain_per_s, l.config.trace_gain_per_s) << "all or nothing";
  EXPECT_EQ(kept.alpha_max_m_s, 0.05);
  EXPECT_EQ(c.d_min_m, l.config.d_min_m) << "the config reported back is the one in force";
  EXPECT_EQ(c.trace_gain_per_s, l.config.trace_gain_per_s);
  EXPECT_EQ(c.alpha_max_m_s, 0.05);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
