// sensor_msgs/JointState -> q by joint name: any order, extra joints ignored; missing joints,
// NaN/Inf, mismatched array sizes and duplicates are refused with a message naming the problem.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "reactive_grasp_ros/joint_state_mapper.h"

using reactive_grasp_ros::JointStateMapper;
using Result = JointStateMapper::Result;

namespace {

const std::vector<std::string> kNames = {"panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4",
                                         "panda_joint5", "panda_joint6", "panda_joint7"};

sensor_msgs::JointState in_order() {
  sensor_msgs::JointState js;
  for (int i = 0; i < 7; ++i) {
    js.name.push_back(kNames[i]);
    js.position.push_back(0.1 * (i + 1));
    js.velocity.push_back(-0.01 * (i + 1));
  }
  return js;
}

}  // namespace

TEST(JointStateMapper, InOrder) {
  JointStateMapper m(kNames);
  double q[7], qd[7];
  const auto o = m.map(in_order(), q, qd);
  ASSERT_TRUE(o.ok()) << o.message;
  EXPECT_TRUE(o.has_velocity);
  for (int i = 0; i < 7; ++i) {
    EXPECT_DOUBLE_EQ(q[i], 0.1 * (i + 1));
    EXPECT_DOUBLE_EQ(qd[i], -0.01 * (i + 1));
  }
}

TEST(JointStateMapper, AnyOrderAndExtraJointsIgnored) {
  sensor_msgs::JointState js;
  // Reversed, with gripper fingers and another robot's joint mixed in.
  js.name = {"panda_finger_joint1", "panda_joint7", "panda_joint6", "other_arm_joint1",    "panda_joint5",
             "panda_joint4",        "panda_joint3", "panda_joint2", "panda_finger_joint2", "panda_joint1"};
  js.position = {0.04, 0.7, 0.6, 9.0, 0.5, 0.4, 0.3, 0.2, 0.04, 0.1};
  JointStateMapper m(kNames);
  double q[7], qd[7] = {42, 42, 42, 42, 42, 42, 42};
  const auto o = m.map(js, q, qd);
  ASSERT_TRUE(o.ok()) << o.message;
  EXPECT_FALSE(o.has_velocity);  // no velocity array: positions only, qd untouched
  for (int i = 0; i < 7; ++i) {
    EXPECT_DOUBLE_EQ(q[i], 0.1 * (i + 1));
    EXPECT_EQ(qd[i], 42);
  }
}

TEST(JointStateMapper, MissingJointIsNamedAndNothingIsWritten) {
  sensor_msgs::JointState js = in_order();
  js.name.erase(js.name.begin() + 3);
  js.position.erase(js.position.begin() + 3);
  js.velocity.erase(js.velocity.begin() + 3);
  JointStateMapper m(kNames);
  double q[7] = {7, 7, 7, 7, 7, 7, 7}, qd[7];
  const auto o = m.map(js, q, qd);
  EXPECT_EQ(o.result, Result::kMissingJoint);
  EXPECT_NE(o.message.find("panda_joint4"), std::string::npos) << o.message;
  for (double v : q) EXPECT_EQ(v, 7);
}

TEST(JointStateMapper, NonFinitePositionOrVelocityIsRefused) {
  JointStateMapper m(kNames);
  double q[7], qd[7];
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    sensor_msgs::JointState js = in_order();
    js.position[2] = bad;
    auto o = m.map(js, q, qd);
    EXPECT_EQ(o.result, Result::kNonFinite);
    EXPECT_NE(o.message.find("panda_joint3"), std::string::npos) << o.message;
    js = in_order();
    js.velocity[5] = bad;
    o = m.map(js, q, qd);
    EXPECT_EQ(o.result, Result::kNonFinite);
    EXPECT_NE(o.message.find("velocity of 'panda_joint6'"), std::string::npos) << o.message;
  }
  // A NaN in an ignored joint does not matter.
  sensor_msgs::JointState js = in_order();
  js.name.push_back("panda_finger_joint1");
  js.position.push_back(std::numeric_limits<double>::quiet_NaN());
  js.velocity.push_back(0.0);
  EXPECT_TRUE(m.map(js, q, qd).ok());
}

TEST(JointStateMapper, SizeMismatchesAndDuplicatesAreRefused) {
  JointStateMapper m(kNames);
  double q[7], qd[7];
  sensor_msgs::JointState js = in_order();
  js.position.pop_back();
  EXPECT_EQ(m.map(js, q, qd).result, Result::kSizeMismatch);
  js = in_order();
  js.velocity.pop_back();
  EXPECT_EQ(m.map(js, q, qd).result, Result::kSizeMismatch);
  js = in_order();
  js.name.push_back("panda_joint1");
  js.position.push_back(0.0);
  js.velocity.push_back(0.0);
  const auto o = m.map(js, q, qd);
  EXPECT_EQ(o.result, Result::kDuplicateJoint);
  EXPECT_NE(o.message.find("panda_joint1"), std::string::npos);
  EXPECT_EQ(m.map(sensor_msgs::JointState(), q, qd).result, Result::kMissingJoint);
}

TEST(JointStateMapper, ConstructorRefusesDuplicateOrNoNames) {
  EXPECT_THROW(JointStateMapper({"a", "b", "a"}), std::invalid_argument);
  EXPECT_THROW(JointStateMapper(std::vector<std::string>{}), std::invalid_argument);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
