// The checks of a successful first-attempt pick, shared by the rostests that run one: the node's
// (sim_pick: test_sim_loop) and the ros_control plugin's (sim_ros_control_pick: test_ros_control).
// Everything is judged from what they publish (~status, ~gripper_command) and from the simulated
// hand's finger joints, independently of the controller's own bookkeeping.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <sensor_msgs/JointState.h>

#include "reactive_grasp_ros/GripperCommand.h"
#include "reactive_grasp_ros/Status.h"

namespace reactive_grasp_ros {
namespace test {

/// Statuses with the wall time they came at.
using StatusLog = std::vector<std::pair<double, Status>>;

/// The width between the simulated hand's fingers in a joint state (-1: no finger joints).
inline double finger_width_of(const sensor_msgs::JointState& js) {
  double w = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < js.name.size() && i < js.position.size(); ++i) {
    if (js.name[i] == "panda_finger_joint1" || js.name[i] == "panda_finger_joint2") {
      w += js.position[i];
      ++n;
    }
  }
  return n == 2 ? w : -1.0;
}

/// The status transitions (phase / stop reason), for failure messages.
inline std::string timeline(const StatusLog& statuses) {
  std::string out, last;
  const double t0 = statuses.empty() ? 0.0 : statuses.front().first;
  for (const auto& ts : statuses) {
    const Status& s = ts.second;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s | %s | tool (%.3f, %.3f, %.3f) d %.3f", s.phase_name.c_str(),
                  s.stop_reason_text.c_str(), s.tool_position.x, s.tool_position.y, s.tool_position.z,
                  s.distance_to_target);
    const std::string key = s.phase_name + s.stop_reason_text.substr(0, 20);
    if (key != last) {
      char t[32];
      std::snprintf(t, sizeof t, "\n  %7.3f s: ", ts.first - t0);
      out += t;
      out += buf;
      last = key;
    }
  }
  return out;
}

/// What a pick run must show, given what the test measured.
struct PickExpectation {
  double object_width_m = 0.05;     ///< the simulated object (a 5 cm cube)
  double lift_height_m = 0.0;       ///< the core's pick_lift_height_m
  double position_tolerance_m = 0;  ///< the core's grasp_position_tolerance_m (DONE fires within it)
};

/// A pick that succeeded in the first attempt: the status goes APPROACHING -> DESCENDING ->
/// CLOSING -> LIFTING -> DONE (PICK_DONE) with no retreat or failure, the last gripper command is
/// CLOSE (speed, force > 0) and the hand's fingers (`finger_width_m`, from its joint state)
/// stalled on the object, as the last status reports; the tool held its height within 3 mm while
/// closing and the lift raised it by pick_lift_height_m. Returns the lift measured (for the
/// result file).
inline double expect_first_attempt_pick(const StatusLog& statuses, const std::vector<GripperCommand>& commands,
                                        double finger_width_m, const PickExpectation& e) {
  EXPECT_FALSE(statuses.empty()) << "no status";
  if (statuses.empty()) return NAN;
  const Status& last = statuses.back().second;
  // The phases, each run of equal ones once.
  std::vector<std::uint8_t> phases;
  double z_closing_first = NAN, z_closing_last = NAN, z_closing_max_dev = 0.0, z_done_first = NAN;
  for (const auto& ts : statuses) {
    const Status& st = ts.second;
    if (phases.empty() || phases.back() != st.phase) phases.push_back(st.phase);
    if (st.phase == Status::PHASE_CLOSING) {
      if (std::isnan(z_closing_first)) z_closing_first = st.tool_position.z;
      z_closing_last = st.tool_position.z;
      z_closing_max_dev = std::max(z_closing_max_dev, std::fabs(st.tool_position.z - z_closing_first));
    }
    if (st.phase == Status::PHASE_DONE && std::isnan(z_done_first)) z_done_first = st.tool_position.z;
    EXPECT_NE(st.phase, Status::PHASE_RETREATING) << "a retry: the first attempt failed";
    EXPECT_NE(st.phase, Status::PHASE_FAILED);
  }
  const std::vector<std::uint8_t> expected = {Status::PHASE_APPROACHING, Status::PHASE_DESCENDING,
                                              Status::PHASE_CLOSING, Status::PHASE_LIFTING, Status::PHASE_DONE};
  std::size_t next = 0;
  for (std::uint8_t ph : phases) {
    if (next < expected.size() && ph == expected[next]) ++next;
  }
  EXPECT_EQ(next, expected.size()) << "phases out of order; timeline:" << timeline(statuses);
  EXPECT_EQ(phases.back(), Status::PHASE_DONE);
  EXPECT_EQ(last.stop_reason, Status::STOP_PICK_DONE) << last.stop_reason_text;
  EXPECT_EQ(last.attempt, 1u);
  EXPECT_TRUE(last.gripper_holding);
  EXPECT_EQ(last.gripper_command, GripperCommand::CLOSE);
  // The hand: commanded closed (after an opening), the fingers stalled on the cube.
  EXPECT_FALSE(commands.empty()) << "no gripper command";
  if (!commands.empty()) {
    EXPECT_EQ(commands.back().command, GripperCommand::CLOSE);
    EXPECT_GT(commands.back().force_n, 0.0);
    EXPECT_GT(commands.back().speed_m_s, 0.0);
  }
  EXPECT_NEAR(finger_width_m, e.object_width_m, 1e-9) << "the fingers did not stall on the object";
  EXPECT_NEAR(last.gripper_width, e.object_width_m, 1e-9);
  // Closure holds the height (no pushing into the belt); the lift raises the tool.
  EXPECT_FALSE(std::isnan(z_closing_first)) << "no CLOSING status";
  EXPECT_LT(z_closing_max_dev, 0.003) << "the tool moved along the approach axis while closing";
  const double lifted = last.tool_position.z - z_closing_last;
  std::printf(
      "pick: phases %zu runs, closure height change %.4f m, lifted %.4f m (%.4f m at DONE; pick_lift_height_m %.3f), "
      "width %.4f m\n",
      phases.size(), z_closing_max_dev, lifted, z_done_first - z_closing_last, e.lift_height_m, finger_width_m);
  // DONE fires within the position tolerance of the lift's goal (then the command ramps to zero);
  // the goal is the tool's height when holding was reported, measured here from the last CLOSING
  // status (the tool holds still while closing: 2 mm of slack for that and the ramp).
  EXPECT_NEAR(lifted, e.lift_height_m, e.position_tolerance_m + 0.002);
  return lifted;
}

}  // namespace test
}  // namespace reactive_grasp_ros
