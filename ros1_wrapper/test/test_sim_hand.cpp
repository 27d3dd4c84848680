// The simulated Franka Hand (sim_hand.h): closing and opening at the commanded speed (checked
// against the closed form w(t) = w0 -/+ v t), the stall on an object between the fingers, the
// empty closure, the object's extent test; and the URDF forward kinematics the simulators use to
// place the tool, against the core's own Panda model.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include <urdf/model.h>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/sim_hand.h"
#include "test_files.h"

using reactive_grasp_ros::object_between_fingers;
using reactive_grasp_ros::SimHand;
using reactive_grasp_ros::SimObject;
using Command = SimHand::Command;

namespace {

constexpr double kDt = 1e-3;

/// Steps `hand` for `seconds` with `object_width` between the fingers (or none: -1).
void run(SimHand& hand, double seconds, double object_width = -1.0) {
  const long steps = std::lround(seconds / kDt);
  for (long k = 0; k < steps; ++k) hand.step(kDt, object_width);
}

}  // namespace

TEST(SimHand, ClosesAtTheCommandedSpeedToZeroOnNothing) {
  SimHand hand;
  EXPECT_DOUBLE_EQ(hand.width_m(), 0.08);
  ASSERT_TRUE(hand.command(Command::kClose, 0.05, 0.04));
  EXPECT_TRUE(hand.closing());
  run(hand, 0.5);
  EXPECT_NEAR(hand.width_m(), 0.08 - 0.04 * 0.5, 1e-12);
  EXPECT_NEAR(hand.width_speed_m_s(), -0.04, 1e-9);
  EXPECT_NEAR(hand.finger_position_m(), 0.5 * hand.width_m(), 1e-15);
  run(hand, 1.6);  // 2.1 s > 0.08 / 0.04
  EXPECT_EQ(hand.width_m(), 0.0);
  EXPECT_FALSE(hand.holding());
  EXPECT_FALSE(hand.closing());
  EXPECT_EQ(hand.width_speed_m_s(), 0.0);
}

TEST(SimHand, SpeedIsCappedAtTheHandsAndAMissingSpeedTakesTheDefault) {
  SimHand hand;
  ASSERT_TRUE(hand.command(Command::kClose, 0.0, 5.0));
  run(hand, 0.2);
  EXPECT_NEAR(hand.width_m(), 0.08 - SimHand::kMaxSpeedMS * 0.2, 1e-12);
  SimHand other;
  ASSERT_TRUE(other.command(Command::kClose, 0.0, std::nan("")));
  run(other, 0.2);
  EXPECT_NEAR(other.width_m(), 0.08 - SimHand::kDefaultSpeedMS * 0.2, 1e-12);
}

TEST(SimHand, StallsOnAnObjectBetweenTheFingersAndOpenReleasesIt) {
  SimHand hand;
  ASSERT_TRUE(hand.command(Command::kClose, 0.05, 0.1));
  run(hand, 1.0, 0.05);
  EXPECT_DOUBLE_EQ(hand.width_m(), 0.05);
  EXPECT_TRUE(hand.holding());
  EXPECT_FALSE(hand.closing());
  EXPECT_EQ(hand.width_speed_m_s(), 0.0);
  // Held even if the object "leaves" (slip is not modelled) and under a repeated CLOSE.
  run(hand, 0.5, -1.0);
  ASSERT_TRUE(hand.command(Command::kClose, 0.05, 0.1));
  run(hand, 0.5, -1.0);
  EXPECT_DOUBLE_EQ(hand.width_m(), 0.05);
  EXPECT_TRUE(hand.holding());
  // OPEN: released, the width goes to the commanded opening (clamped to 80 mm).
  ASSERT_TRUE(hand.command(Command::kOpen, 0.2, 0.05));
  EXPECT_FALSE(hand.holding());
  run(hand, 0.2);
  EXPECT_NEAR(hand.width_m(), 0.05 + 0.05 * 0.2, 1e-12);
  run(hand, 1.0);
  EXPECT_DOUBLE_EQ(hand.width_m(), 0.08);
  EXPECT_FALSE(hand.command(Command::kOpen, std::nan(""), 0.05)) << "a non-finite width is refused";
  EXPECT_EQ(hand.last_command(), Command::kOpen);
}

TEST(SimHand, AnObjectThatArrivesAfterTheFingersPassedItsWidthIsNotHeld) {
  SimHand hand;
  ASSERT_TRUE(hand.command(Command::kClose, 0.05, 0.1));
  run(hand, 0.5, -1.0);  // at 0.03 m
  EXPECT_NEAR(hand.width_m(), 0.03, 1e-12);
  run(hand, 0.5, 0.05);  // too wide to fit between the fingers now
  EXPECT_EQ(hand.width_m(), 0.0);
  EXPECT_FALSE(hand.holding());
}

TEST(SimHand, TheObjectIsBetweenTheFingersOnlyWhenTheToolIsWithinItsExtent) {
  SimObject cube;
  cube.size_m = {{0.05, 0.03, 0.07}};
  cube.base_T_object = tf2::Transform(tf2::Quaternion(0, 0, 0, 1), tf2::Vector3(0.5, 0.1, 0.05));
  // Top-down tool (x forward, z down): its y axis is the object's -y.
  const tf2::Quaternion down(1, 0, 0, 0);
  tf2::Transform tool(down, tf2::Vector3(0.5, 0.1, 0.05));
  EXPECT_DOUBLE_EQ(object_between_fingers(tool, cube), 0.03);
  tool.setOrigin(tf2::Vector3(0.5 + 0.024, 0.1 - 0.014, 0.05 + 0.034));  // inside, near a corner
  EXPECT_DOUBLE_EQ(object_between_fingers(tool, cube), 0.03);
  tool.setOrigin(tf2::Vector3(0.5 + 0.026, 0.1, 0.05));  // 1 mm outside along x
  EXPECT_LT(object_between_fingers(tool, cube), 0.0);
  tool.setOrigin(tf2::Vector3(0.5, 0.1, 0.05 + 0.036));  // above the top face
  EXPECT_LT(object_between_fingers(tool, cube), 0.0);
  // The hand turned 90 degrees about its approach axis: the fingers close along the object's x.
  tf2::Quaternion turned;
  turned.setRPY(M_PI, 0.0, M_PI_2);
  tool = tf2::Transform(turned, tf2::Vector3(0.5, 0.1, 0.05));
  EXPECT_DOUBLE_EQ(object_between_fingers(tool, cube), 0.05);
}

TEST(SimHand, UrdfForwardKinematicsIsTheCoresPanda) {
  urdf::Model urdf;
  ASSERT_TRUE(urdf.initString(reactive_grasp_ros::test::read_file(RG_PANDA_URDF)));
  reactive_grasp::Model panda = reactive_grasp::Model::panda();
  const rg_joint_limits limits = panda.limits();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::array<double, 7> q{};
    std::map<std::string, double> named;
    for (std::size_t i = 0; i < 7; ++i) {
      std::uniform_real_distribution<double> u(limits.q_min_rad[i], limits.q_max_rad[i]);
      q[i] = u(rng);
      named["panda_joint" + std::to_string(i + 1)] = q[i];
    }
    tf2::Transform t;
    ASSERT_TRUE(reactive_grasp_ros::urdf_forward_kinematics(urdf, "panda_link0", "panda_hand_tcp", named, &t));
    const auto k = panda.forward_kinematics(reactive_grasp::Span<const double>(q.data(), 7), false);
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(t.getOrigin()[a], k.base_T_tool.position_m[static_cast<std::size_t>(a)], 1e-9);
    const tf2::Quaternion r = t.getRotation();
    const tf2::Quaternion c(k.base_T_tool.quat_xyzw[0], k.base_T_tool.quat_xyzw[1], k.base_T_tool.quat_xyzw[2],
                            k.base_T_tool.quat_xyzw[3]);
    EXPECT_NEAR(std::fabs(r.dot(c)), 1.0, 1e-9) << "trial " << trial;
  }
  tf2::Transform t;
  EXPECT_FALSE(reactive_grasp_ros::urdf_forward_kinematics(urdf, "panda_hand", "panda_link3", {}, &t))
      << "panda_link3 does not hang below panda_hand";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
