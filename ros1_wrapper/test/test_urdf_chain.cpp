// What the ROS package adds to the library's URDF walker (include/reactive_grasp_urdf.hpp, tested
// in tests/test_urdf_model.cpp): the robot description is parsed by ROS's urdf::Model (as the
// node and the plugin do with robot_description), not by urdfdom directly. The Panda parsed that
// way gives exactly the chain urdfdom's parser gives, and the package's own errors (empty or
// unparsable description) name the problem.
#include <gtest/gtest.h>

#include <string>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/urdf_chain.h"
#include "test_files.h"

using namespace reactive_grasp_ros;
using reactive_grasp_ros::test::read_file;

namespace {

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ChainError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(UrdfModelParsing, PandaThroughUrdfModelGivesUrdfdomsChain) {
  const std::string xml = read_file(RG_PANDA_URDF);
  ASSERT_FALSE(xml.empty()) << "cannot read " << RG_PANDA_URDF;
  const Chain ros = walk_chain_string(xml, "panda_link0", "panda_hand_tcp", franka_extra_limits());
  const Chain dom =
      reactive_grasp::urdf_chain::walk_string(xml, "panda_link0", "panda_hand_tcp", franka_extra_limits());
  EXPECT_EQ(ros.actuated_names, dom.actuated_names);
  ASSERT_EQ(ros.joints.size(), dom.joints.size());
  ASSERT_EQ(ros.joints.size(), 10u);  // 7 revolute + panda_joint8, panda_hand_joint, panda_hand_tcp_joint
  for (std::size_t i = 0; i < ros.joints.size(); ++i) {
    // Equal to the last bit: the same walker on the same numbers, only the XML parser differs.
    const rg_joint_desc &a = ros.joints[i], &b = dom.joints[i];
    EXPECT_EQ(a.kind, b.kind) << i;
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(a.origin_xyz_m[k], b.origin_xyz_m[k]) << i;
      EXPECT_EQ(a.origin_rpy_rad[k], b.origin_rpy_rad[k]) << i;
      EXPECT_EQ(a.axis[k], b.axis[k]) << i;
    }
    EXPECT_EQ(a.q_min, b.q_min) << i;
    EXPECT_EQ(a.q_max, b.q_max) << i;
    EXPECT_EQ(a.qd_max, b.qd_max) << i;
    EXPECT_EQ(a.qdd_max, b.qdd_max) << i;
    EXPECT_EQ(a.qddd_max, b.qddd_max) << i;
  }
  EXPECT_EQ(reactive_grasp::Model::from_joints(ros.joints).dof(), 7u);
}

TEST(UrdfModelParsing, EmptyAndUnparsableDescriptionsAreReported) {
  EXPECT_NE(error_of([] { walk_chain_string("", "a", "b", {}); }).find("the robot description is empty"),
            std::string::npos);
  const std::string e = error_of([] { walk_chain_string("<robot name='x'><link name='a'/>", "a", "a", {}); });
  EXPECT_NE(e.find("cannot parse the robot description"), std::string::npos) << e;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
