// The gripper's pure parts (gripper.h): the holding rule on a stream of finger widths (the
// Franka Hand's closing, sampled as /joint_states carries it, from the closed form
// w(t) = w0 - v t, and at franka_gripper_node's cadence), the finger joints of a JointState,
// GripperState and the planner output's gripper fields as messages, the check of the gripper
// parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "reactive_grasp_ros/gripper.h"

using namespace reactive_grasp_ros;

namespace {

constexpr double kJointStatePeriod = 1.0 / 250.0;
const HoldingRule kRule = holding_rule(default_parameters().wrapper);  // the table's defaults

GripperCommand command(std::uint8_t c, double width_m = 0.08) {
  GripperCommand m;
  m.command = c;
  m.width_m = width_m;
  m.speed_m_s = 0.05;
  m.force_n = 20.0;
  return m;
}

/// Feeds `tracker` the widths of a hand closing from `from_m` at `speed` onto an object of
/// `object_m` (0: nothing) for `seconds` from `*t_s`; returns the last state.
rg_gripper_state close_on(FingerStateTracker& tracker, double* t_s, double from_m, double speed, double object_m,
                          double seconds, bool* moving_while_closing) {
  rg_gripper_state s{};
  const double t0 = *t_s;
  for (; *t_s < t0 + seconds; *t_s += kJointStatePeriod) {
    const double w = std::max(object_m, from_m - speed * (*t_s - t0));
    s = tracker.update(*t_s, w);
    if (w < from_m - 0.001 && w > object_m + 0.002 && !s.moving) *moving_while_closing = false;
    EXPECT_FALSE(s.holding && w > object_m + 1e-12) << "holding while still closing at " << w;
  }
  return s;
}

}  // namespace

TEST(FingerStateTracker, HoldingAfterTheFingersStallOnAnObjectUnderClose) {
  const HoldingRule rule = kRule;
  FingerStateTracker tracker(rule);
  double t = 10.0;
  // Open and still: not moving once the stall time passed, and not holding (no CLOSE yet).
  rg_gripper_state s = tracker.update(t, 0.08);
  EXPECT_TRUE(s.moving) << "no history yet";
  t += 0.2;
  s = tracker.update(t, 0.08);
  EXPECT_FALSE(s.moving);
  EXPECT_FALSE(s.holding);
  EXPECT_EQ(s.stamp_s, t);
  EXPECT_EQ(s.width_m, 0.08);
  tracker.on_command(command(GripperCommand::CLOSE, 0.05));
  s = tracker.update(t + kJointStatePeriod, 0.08);
  EXPECT_TRUE(s.moving) << "CLOSE sent, the fingers have not moved yet: not a settled state";
  EXPECT_FALSE(s.holding);
  bool moving_ok = true;
  // 0.6 s to the object, then 0.05 s there: less than the stall time since the last 0.5 mm step.
  s = close_on(tracker, &t, 0.08, 0.05, 0.05, 0.6 + 0.05, &moving_ok);
  EXPECT_TRUE(moving_ok) << "a closing hand reads as moving";
  EXPECT_TRUE(s.moving);
  EXPECT_FALSE(s.holding);
  // The stall time elapsed at the object's width: holding.
  for (int k = 0; k < 30; ++k, t += kJointStatePeriod)
    s = tracker.update(t, 0.05 + 0.0002 * (k % 2));  // within tolerance
  EXPECT_FALSE(s.moving);
  EXPECT_TRUE(s.holding);
  EXPECT_NEAR(s.width_m, 0.05, 0.0002 + 1e-12);
  // OPEN: not holding any more, whatever the width; NONE changes nothing.
  tracker.on_command(command(GripperCommand::OPEN, 0.08));
  EXPECT_FALSE(tracker.update(t, 0.05).holding);
  tracker.on_command(command(GripperCommand::NONE));
  s = tracker.update(t + 0.5, 0.05);
  EXPECT_FALSE(s.holding);
  EXPECT_TRUE(s.moving) << "the OPEN has not moved the fingers yet";
}

TEST(FingerStateTracker, AnEmptyClosureIsNotHolding) {
  FingerStateTracker tracker{kRule};
  tracker.on_command(command(GripperCommand::CLOSE));
  double t = 0.0;
  bool moving_ok = true;
  const rg_gripper_state s = close_on(tracker, &t, 0.08, 0.1, 0.0, 1.5, &moving_ok);
  EXPECT_TRUE(moving_ok);
  EXPECT_EQ(s.width_m, 0.0);
  EXPECT_FALSE(s.moving);
  EXPECT_FALSE(s.holding) << "fingers met: width <= min_width";
}

/// After OPEN to `open_m` then CLOSE, the fingers moving from the opening to `w_m` and staying
/// there for `settle_s`: the state reported.
rg_gripper_state after_closing_to(double open_m, double w_m, double settle_s = 1.0) {
  const HoldingRule rule = kRule;
  FingerStateTracker tracker(rule);
  tracker.on_command(command(GripperCommand::OPEN, open_m));
  tracker.on_command(command(GripperCommand::CLOSE));
  tracker.update(0.0, std::min(open_m, rule.max_width_m));
  tracker.update(0.5, w_m);
  return tracker.update(0.5 + settle_s, w_m);
}

TEST(FingerStateTracker, TheWidthBoundsOfHolding) {
  const HoldingRule rule = kRule;
  // Just above min_width: an object (a thin one); at min_width: the fingers met.
  EXPECT_TRUE(after_closing_to(0.08, rule.min_width_m + 1e-4).holding);
  EXPECT_FALSE(after_closing_to(0.08, rule.min_width_m).holding);
  // The stall time after the last motion: stalled; just before it: moving.
  EXPECT_TRUE(after_closing_to(0.08, 0.03, 1.01 * rule.stall_time_s).holding);
  EXPECT_TRUE(after_closing_to(0.08, 0.03, 0.99 * rule.stall_time_s).moving);
  // Stalled at 0.058: within open_margin (3 mm) of the 0.06 opening, the fingers never closed;
  // 0.056 is below 0.06 - 0.003: holding.
  EXPECT_FALSE(after_closing_to(0.06, 0.058).holding);
  EXPECT_TRUE(after_closing_to(0.06, 0.056).holding);
  // An OPEN wider than the hand counts as the hand's maximum (80 mm).
  EXPECT_FALSE(after_closing_to(0.2, 0.078).holding);
  EXPECT_TRUE(after_closing_to(0.2, 0.07).holding);
}

TEST(FingerStateTracker, ACommandNotYetUnderWayReadsAsMoving) {
  const HoldingRule rule = kRule;
  FingerStateTracker tracker(rule);
  tracker.update(0.0, 0.08);
  EXPECT_FALSE(tracker.update(1.0, 0.08).moving);
  // OPEN when already open: nothing to wait for.
  tracker.on_command(command(GripperCommand::OPEN, 0.08));
  EXPECT_FALSE(tracker.update(1.1, 0.08).moving);
  // CLOSE: moving until the fingers have moved and stalled; a gripper that never moves stays
  // "moving" (the core's gripper_timeout_s then counts the closure as empty).
  tracker.on_command(command(GripperCommand::CLOSE));
  for (double t = 1.1; t < 4.0; t += 0.1) EXPECT_TRUE(tracker.update(t, 0.08).moving) << t;
  tracker.update(4.0, 0.07);
  EXPECT_TRUE(tracker.update(4.05, 0.05).moving);
  EXPECT_TRUE(tracker.update(4.5, 0.05).holding);
  // OPEN from the grasp: moving (not holding) until open.
  tracker.on_command(command(GripperCommand::OPEN, 0.08));
  rg_gripper_state s = tracker.update(4.6, 0.05);
  EXPECT_TRUE(s.moving);
  EXPECT_FALSE(s.holding);
  tracker.update(4.7, 0.08);
  s = tracker.update(5.0, 0.08);
  EXPECT_FALSE(s.moving);
  EXPECT_FALSE(s.holding);
  // CLOSE when already closed on nothing: no motion comes, settled at once, empty.
  FingerStateTracker closed(rule);
  closed.update(0.0, 0.0);
  closed.on_command(command(GripperCommand::CLOSE));
  s = closed.update(0.5, 0.0);
  EXPECT_FALSE(s.moving);
  EXPECT_FALSE(s.holding);
}

TEST(FingerStateTracker, AClockGoingBackRestartsTheStallTime) {
  FingerStateTracker tracker{kRule};
  tracker.on_command(command(GripperCommand::CLOSE));
  tracker.update(4.0, 0.08);
  tracker.update(5.0, 0.05);
  EXPECT_TRUE(tracker.update(5.5, 0.05).holding);
  EXPECT_TRUE(tracker.update(1.0, 0.05).moving);
  EXPECT_FALSE(tracker.update(1.05, 0.05).holding);
  EXPECT_TRUE(tracker.update(1.1, 0.05).holding);
}

TEST(FingerWidth, IsTheSumOfTheFingerJoints) {
  sensor_msgs::JointState js;
  js.name = {"panda_joint1", "panda_finger_joint2", "panda_finger_joint1"};
  js.position = {0.3, 0.0249, 0.0251};
  double w = -1.0;
  std::string error;
  ASSERT_TRUE(finger_width(js, "panda_finger_joint1", "panda_finger_joint2", &w, &error)) << error;
  EXPECT_DOUBLE_EQ(w, 0.0249 + 0.0251);
  EXPECT_TRUE(error.empty());
  // An arm-only joint state: no gripper state, not an error.
  sensor_msgs::JointState arm;
  arm.name = {"panda_joint1"};
  arm.position = {0.1};
  EXPECT_FALSE(finger_width(arm, "panda_finger_joint1", "panda_finger_joint2", &w, &error));
  EXPECT_TRUE(error.empty());
  // Broken ones: one finger, a NaN, a missing position, a negative width.
  sensor_msgs::JointState one = js;
  one.name[1] = "other";
  EXPECT_FALSE(finger_width(one, "panda_finger_joint1", "panda_finger_joint2", &w, &error));
  EXPECT_NE(error.find("one finger joint"), std::string::npos) << error;
  sensor_msgs::JointState twice = js;
  twice.name[1] = "panda_finger_joint1";
  EXPECT_FALSE(finger_width(twice, "panda_finger_joint1", "panda_finger_joint2", &w, &error));
  EXPECT_NE(error.find("appears twice"), std::string::npos) << error;
  sensor_msgs::JointState nan = js;
  nan.position[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(finger_width(nan, "panda_finger_joint1", "panda_finger_joint2", &w, &error));
  EXPECT_NE(error.find("'panda_finger_joint1' is not finite"), std::string::npos) << error;
  sensor_msgs::JointState short_positions = js;
  short_positions.position.resize(2);
  EXPECT_FALSE(finger_width(short_positions, "panda_finger_joint1", "panda_finger_joint2", &w, &error));
  EXPECT_NE(error.find("has no position"), std::string::npos) << error;
  sensor_msgs::JointState negative = js;
  negative.position = {0.3, -0.01, 0.002};
  EXPECT_FALSE(finger_width(negative, "panda_finger_joint1", "panda_finger_joint2", &w, &error));
  EXPECT_NE(error.find("negative width"), std::string::npos) << error;
  // A calibration offset below 0.1 mm is clamped to zero.
  negative.position = {0.3, -0.00005, 0.0};
  ASSERT_TRUE(finger_width(negative, "panda_finger_joint1", "panda_finger_joint2", &w, &error)) << error;
  EXPECT_EQ(w, 0.0);
}

TEST(GripperStateMessage, IsCheckedAndCopied) {
  GripperState m;
  m.width_m = 0.043;
  m.moving = false;
  m.holding = true;
  rg_gripper_state s{};
  std::string error;
  ASSERT_TRUE(gripper_state_from_msg(m, 12.5, &s, &error)) << error;
  EXPECT_EQ(s.stamp_s, 12.5);
  EXPECT_EQ(s.width_m, 0.043);
  EXPECT_FALSE(s.moving);
  EXPECT_TRUE(s.holding);
  m.width_m = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(gripper_state_from_msg(m, 12.5, &s, &error));
  EXPECT_NE(error.find("width"), std::string::npos) << error;
  EXPECT_EQ(s.width_m, 0.043) << "unchanged on error";
  m.width_m = -0.001;
  EXPECT_FALSE(gripper_state_from_msg(m, 12.5, &s, &error));
  m.width_m = 0.01;
  EXPECT_FALSE(gripper_state_from_msg(m, std::nan(""), &s, &error));
}

TEST(GripperCommandMessage, CarriesThePlannerOutputsGripperFields) {
  rg_planner_output out{};
  out.gripper_command = RG_GRIPPER_CLOSE;
  out.gripper_width_m = 0.05;
  out.gripper_speed_m_s = 0.04;
  out.gripper_force_n = 30.0;
  out.attempt = 2;
  const GripperCommand c = gripper_command_from_output(out);
  EXPECT_EQ(c.command, GripperCommand::CLOSE);
  EXPECT_EQ(c.width_m, 0.05);
  EXPECT_EQ(c.speed_m_s, 0.04);
  EXPECT_EQ(c.force_n, 30.0);
  EXPECT_EQ(c.attempt, 2u);
  EXPECT_STREQ(gripper_command_name(c.command), "close");
  EXPECT_TRUE(same_gripper_command(c, gripper_command_from_output(out)));
  rg_planner_output other = out;
  other.attempt = 3;
  EXPECT_FALSE(same_gripper_command(c, gripper_command_from_output(other)));
  other = out;
  other.gripper_force_n = 31.0;
  EXPECT_FALSE(same_gripper_command(c, gripper_command_from_output(other)));
  other.gripper_command = 77;  // a value from a newer core: no request
  EXPECT_EQ(gripper_command_from_output(other).command, GripperCommand::NONE);
  EXPECT_STREQ(gripper_command_name(77), "unknown");
}

TEST(FingerStateTracker, FrankaGrippersCadenceNeedsALongerStallTime) {
  // franka_gripper_node reads the hand at 10 Hz and publishes the last reading at 30 Hz (its
  // publish loop skips a cycle while a reading holds the lock), stamped when published: one
  // width comes in up to four messages, 0.1 s apart plus the loops' lateness (here up to 0.106 s),
  // while the fingers close at 50 mm/s. The default stall_time (0.1 s) has no margin for that (it
  // reads such a pause as a stall, and the stall at an intermediate width as holding); with
  // franka_control.yaml's (0.3 s) a closure onto the 5 cm cube never reads as holding before the
  // fingers reach it, and does once they stalled there.
  HoldingRule rule = kRule;
  rule.stall_time_s = 0.3;
  const double speed = 0.05, from = 0.08, object = 0.05, t_reach = (from - object) / speed;
  FingerStateTracker tracker(rule);
  tracker.on_command(command(GripperCommand::CLOSE, object));
  // The reading thread: reading k at 0.1 k s, every other one 9 ms late (readOnce's latency).
  auto read_time = [](int k) { return 0.1 * k + 0.009 * (k % 2); };
  int k = 0;
  double read_w = from;
  bool holding_seen = false;
  int published = 0;
  for (int n = 0; n < static_cast<int>((t_reach + 1.0) * 30.0); ++n) {
    const double t = n / 30.0 + 0.002 * (n % 4);  // ros::Rate(30) with up to 6 ms of lateness
    while (read_time(k + 1) <= t) read_w = std::max(object, from - speed * read_time(++k));
    if (++published % 5 == 0) continue;  // a skipped publication (the reading held the lock)
    const rg_gripper_state st = tracker.update(t, read_w);
    if (read_w > object + 1e-12) {
      EXPECT_FALSE(st.holding) << "holding at " << read_w << " m, t " << t << " s, before the fingers reached the cube";
    }
    holding_seen = holding_seen || st.holding;
  }
  EXPECT_TRUE(holding_seen) << "never holding after stalling on the cube";
}

TEST(GripperConfig, RefusesWhatCannotPick) {
  const Parameters defaults = default_parameters();
  const std::string pre = "/c/";
  WrapperParams p = defaults.wrapper;
  rg_config core = defaults.core;
  EXPECT_EQ(gripper_config_problem(p, core, pre), "") << "the defaults pick";
  EXPECT_EQ(finger_joint_state_topic(p), p.joint_state_topic) << "\"\": the arm's topic";
  p.gripper_joint_state_topic = "/franka_gripper/joint_states";
  EXPECT_EQ(finger_joint_state_topic(p), "/franka_gripper/joint_states");

  auto problem = [&](auto change) {
    WrapperParams q = defaults.wrapper;
    rg_config c = defaults.core;
    change(q, c);
    return gripper_config_problem(q, c, pre);
  };
  auto names = [](const std::string& problem, const std::string& what) {
    return problem.find(what) != std::string::npos;
  };
  // The pick with no gripper; without the pick no gripper is fine.
  EXPECT_PRED2(names, problem([](WrapperParams& q, rg_config&) { q.gripper_enabled = false; }), "/c/gripper/enabled");
  EXPECT_EQ(problem([](WrapperParams& q, rg_config& c) {
              q.gripper_enabled = false;
              c.pick_enabled = false;
            }),
            "");
  // Finger joints: empty, or the same one twice.
  EXPECT_PRED2(names, problem([](WrapperParams& q, rg_config&) { q.gripper_finger_joint2 = q.gripper_finger_joint1; }),
               "/c/gripper/finger_joint1");
  EXPECT_PRED2(names, problem([](WrapperParams& q, rg_config&) { q.gripper_finger_joint1.clear(); }),
               "/c/gripper/finger_joint1");
  // No topic at all.
  EXPECT_PRED2(names, problem([](WrapperParams& q, rg_config&) { q.joint_state_topic.clear(); }),
               "/c/gripper/joint_state_topic");
  // No width could read as holding: min_width >= max_width - open_margin.
  EXPECT_PRED2(names, problem([](WrapperParams& q, rg_config&) { q.gripper_min_width_m = 0.077; }),
               "/c/gripper/min_width");
  EXPECT_EQ(problem([](WrapperParams& q, rg_config&) { q.gripper_min_width_m = 0.076; }), "");
  // A closure that cannot settle before the core's timeout; fine without the pick.
  EXPECT_PRED2(names, problem([](WrapperParams& q, rg_config& c) { q.gripper_stall_time_s = c.gripper_timeout_s; }),
               "/c/gripper_timeout_s");
  EXPECT_EQ(problem([](WrapperParams& q, rg_config& c) {
              q.gripper_stall_time_s = c.gripper_timeout_s;
              c.pick_enabled = false;
            }),
            "");
  // A driver's GripperState (state_source topic) judges holding itself: the finger-joint rules
  // do not apply.
  EXPECT_EQ(problem([](WrapperParams& q, rg_config&) {
              q.gripper_state_source = "topic";
              q.gripper_finger_joint1.clear();
              q.gripper_min_width_m = 0.5;
            }),
            "");
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
