// The pick phases through the C ABI: a kinematic loop (the arm follows the setpoint),
// an object on a belt perceived every cycle, and a two-finger hand driven by gripper_command
// that reports itself with rg_controller_set_gripper_state (holding when the object is centred
// within the opening as the fingers close on it, empty otherwise).

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <vector>

#include "reactive_grasp.hpp"
#include "rg_test_support.hpp"

using namespace rgt;

namespace {

constexpr double kDt = 1.0 / 60.0;
const Quat kDown = {1.0, 0.0, 0.0, 0.0};  // tool z down: the approach axis is -z

struct PickLoop {
  ModelPtr model = make_panda();
  ControllerPtr ctl;
  Q q = kQReady;
  Q qd{};
  double t = 0.0;
  Vec3 object{};
  double belt_m_s = 2.0 / 60.0;
  bool present = true;
  bool held = false;
  double width = 0.08;
  rg_planner_output out{};
  std::vector<int32_t> phases;  // repetitions folded
  // Set: every cycle is one Controller::step through the C++ wrapper, the hand's report of the
  // previous cycle in it (else: the C setters, then rg_controller_update).
  std::optional<reactive_grasp::Controller> wrapped;
  std::optional<rg_gripper_state> report;

  explicit PickLoop(const rg_config& cfg) {
    ctl = make_controller(model.get(), &cfg);
    const Vec3 tool = tool_position();
    object = {tool[0] + 0.1, tool[1] - 0.15, tool[2] - 0.2};
  }
  Vec3 tool_position() const {
    Vec3 p{};
    Quat r{};
    rg_model_forward_kinematics(model.get(), q.data(), 7, p.data(), r.data(), nullptr, nullptr, 0);
    return p;
  }
  void step() {
    if (wrapped) {
      reactive_grasp::CycleInput input(t, q);
      input.velocities(qd).target(t, reactive_grasp::base_frame, reactive_grasp::Pose{object, kDown});
      if (report) input.gripper_state(*report);
      reactive_grasp::PlannerOutput o;
      const reactive_grasp::Status s = wrapped->try_step(input, o);
      ASSERT_TRUE(s.ok()) << s.message();
      out = o;
    } else {
      ASSERT_EQ(rg_controller_set_target(ctl.get(), t, 0, object.data(), kDown.data()), RG_OK);
      ASSERT_EQ(rg_controller_update(ctl.get(), t, q.data(), 7, qd.data(), 7, &out), RG_OK);
    }
    const Vec3 before = tool_position();
    for (int i = 0; i < 7; ++i) {
      qd[i] = out.qd_setpoint_rad_s[i];
      q[i] += qd[i] * kDt;
    }
    const Vec3 after = tool_position();
    t += kDt;
    for (int i = 0; i < 3; ++i) object[i] += held ? after[i] - before[i] : (i == 1 ? belt_m_s * kDt : 0.0);
    if (phases.empty() || phases.back() != out.phase) phases.push_back(out.phase);
    hand();
  }
  void hand() {
    const double object_width = 0.05, open = 0.08;
    const bool between = present && norm3(sub3(tool_position(), object)) < 0.5 * (open - object_width) + 1e-3;
    double target = width;
    if (out.gripper_command == RG_GRIPPER_CLOSE) target = (between || held) ? object_width : 0.0;
    if (out.gripper_command == RG_GRIPPER_OPEN) target = open;
    const double step = out.gripper_speed_m_s * kDt;
    width += std::fmax(-step, std::fmin(step, target - width));
    const bool arrived = std::fabs(width - target) < 1e-12;
    if (out.gripper_command == RG_GRIPPER_OPEN) held = false;
    if (out.gripper_command == RG_GRIPPER_CLOSE && arrived && target > 0.0) held = true;
    rg_gripper_state s{};
    s.stamp_s = t;
    s.width_m = width;
    s.moving = out.gripper_command != RG_GRIPPER_NONE && !arrived;
    s.holding = held;
    if (wrapped)
      report = s;
    else
      ASSERT_EQ(rg_controller_set_gripper_state(ctl.get(), &s), RG_OK);
  }
  void run_until(int32_t phase, double t_max) {
    while (t < t_max && out.phase != phase) {
      step();
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
};

TEST(PickPhases, APickGoesThroughEveryPhaseLiftsAndReportsDone) {
  PickLoop l(default_config());
  const double z0 = l.object[2];
  l.run_until(RG_PHASE_DONE, 20.0);
  const std::vector<int32_t> expected = {RG_PHASE_APPROACHING, RG_PHASE_DESCENDING, RG_PHASE_CLOSING, RG_PHASE_LIFTING,
                                         RG_PHASE_DONE};
  EXPECT_EQ(l.phases, expected);
  EXPECT_EQ(l.out.stop_reason, RG_STOP_PICK_DONE);
  EXPECT_EQ(l.out.gripper_command, RG_GRIPPER_CLOSE);
  EXPECT_EQ(l.out.attempt, 1u);
  EXPECT_TRUE(l.held);
  EXPECT_NEAR(l.object[2] - z0, default_config().pick_lift_height_m,
              default_config().grasp_position_tolerance_m + 1e-3);
}

TEST(PickPhases, OneStepPerCycleThroughTheWrapperEqualsTheSettersThenAnUpdate) {
  PickLoop setters(default_config());
  PickLoop stepped(default_config());
  stepped.wrapped = reactive_grasp::Controller(reactive_grasp::Model::panda(), default_config());
  for (int k = 0; k < 20 * 60 && setters.out.phase != RG_PHASE_DONE; ++k) {
    setters.step();
    stepped.step();
    if (::testing::Test::HasFatalFailure()) return;
    ASSERT_EQ(
        std::memcmp(setters.out.qd_setpoint_rad_s, stepped.out.qd_setpoint_rad_s, sizeof setters.out.qd_setpoint_rad_s),
        0)
        << "cycle " << k;
    ASSERT_EQ(setters.out.gripper_command, stepped.out.gripper_command) << "cycle " << k;
  }
  EXPECT_EQ(stepped.out.phase, RG_PHASE_DONE);
  EXPECT_EQ(stepped.phases, setters.phases);
  // A refused step (a presence byte of 2 beside a valid target) names the field, changes nothing.
  reactive_grasp::CycleInput bad(stepped.t, stepped.q);
  bad.target(stepped.t, reactive_grasp::base_frame, reactive_grasp::Pose{stepped.object, kDown});
  bad.c().has_external_force = 2;
  reactive_grasp::PlannerOutput o;
  const reactive_grasp::Status s = stepped.wrapped->try_step(bad, o);
  EXPECT_EQ(s.code(), RG_ERR_OUT_OF_RANGE);
  EXPECT_NE(std::strstr(s.message(), "rg_cycle_input.has_external_force"), nullptr) << s.message();
  EXPECT_THROW(stepped.wrapped->step(bad), reactive_grasp::Error);
  EXPECT_EQ(o.dof, 0u) << "a refused step wrote its output";
}

TEST(PickPhases, AnEmptyClosureRetriesUntilTheAttemptsAreExhausted) {
  PickLoop l(default_config());
  l.present = false;
  l.run_until(RG_PHASE_FAILED, 60.0);
  std::vector<int32_t> attempt = {RG_PHASE_APPROACHING, RG_PHASE_DESCENDING, RG_PHASE_CLOSING, RG_PHASE_RETREATING};
  std::vector<int32_t> expected;
  for (size_t k = 0; k < default_config().pick_max_attempts; ++k)
    expected.insert(expected.end(), attempt.begin(), attempt.end());
  expected.back() = RG_PHASE_FAILED;
  EXPECT_EQ(l.phases, expected);
  EXPECT_EQ(l.out.stop_reason, RG_STOP_PICK_FAILED);
  EXPECT_EQ(l.out.gripper_command, RG_GRIPPER_OPEN);
  EXPECT_EQ(l.out.attempt, static_cast<uint32_t>(default_config().pick_max_attempts));
}

TEST(PickPhases, DisabledGivesOnlyThePaperPhasesAndNoGripperCommand) {
  rg_config cfg = default_config();
  cfg.pick_enabled = false;
  PickLoop l(cfg);
  for (int k = 0; k < 360; ++k) {
    l.step();
    ASSERT_LE(l.out.phase, RG_PHASE_STOPPING);
    ASSERT_EQ(l.out.gripper_command, RG_GRIPPER_NONE);
    ASSERT_EQ(l.out.attempt, 0u);
  }
}

TEST(PickPhases, BadGripperStatesAreRefusedWithAMessage) {
  PickLoop l(default_config());
  rg_gripper_state s{};
  s.width_m = 0.08;
  EXPECT_EQ(rg_controller_set_gripper_state(nullptr, &s), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_controller_set_gripper_state(l.ctl.get(), nullptr), RG_ERR_NULL_POINTER);
  s.width_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(rg_controller_set_gripper_state(l.ctl.get(), &s), RG_ERR_NON_FINITE);
  s.width_m = -0.01;
  EXPECT_EQ(rg_controller_set_gripper_state(l.ctl.get(), &s), RG_ERR_OUT_OF_RANGE);
  EXPECT_STRNE(rg_controller_last_error(l.ctl.get()), "");
  s.width_m = 0.08;
  EXPECT_EQ(rg_controller_set_gripper_state(l.ctl.get(), &s), RG_OK);
}

TEST(PickPhases, BadExternalForcesAreRefusedWithAMessage) {
  PickLoop l(default_config());
  rg_external_force f{};
  EXPECT_EQ(rg_controller_set_external_force(nullptr, &f), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_controller_set_external_force(l.ctl.get(), nullptr), RG_ERR_NULL_POINTER);
  f.base_force_n[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(rg_controller_set_external_force(l.ctl.get(), &f), RG_ERR_NON_FINITE);
  f.base_force_n[1] = 2e4;  // beyond ±1e4 N
  EXPECT_EQ(rg_controller_set_external_force(l.ctl.get(), &f), RG_ERR_OUT_OF_RANGE);
  EXPECT_STRNE(rg_controller_last_error(l.ctl.get()), "");
  f.base_force_n[1] = 5.0;
  f.stamp_s = 1e11;  // beyond the controller clock's range
  EXPECT_EQ(rg_controller_set_external_force(l.ctl.get(), &f), RG_ERR_OUT_OF_RANGE);
  f.stamp_s = 0.0;
  EXPECT_EQ(rg_controller_set_external_force(l.ctl.get(), &f), RG_OK);
  // Through the C++ wrapper: the same checks, an exception naming the C function.
  reactive_grasp::Controller cpp(reactive_grasp::Model::panda());
  reactive_grasp::ExternalForce bad = f;
  bad.base_force_n[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(cpp.try_set_external_force(bad).code(), RG_ERR_NON_FINITE);
  EXPECT_THROW(cpp.set_external_force(bad), reactive_grasp::Error);
  EXPECT_TRUE(cpp.try_set_external_force(f).ok());
}

}  // namespace
