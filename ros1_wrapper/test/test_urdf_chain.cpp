// The URDF walker of the package: panda.urdf (shared/reference) walked base_link -> tip_link into
// rg_joint_desc and built with rg_model_new_from_joints equals the built-in Panda
// (rg_model_new_panda): FK and Jacobian at random configurations, and the same limits.
// Unsupported joints and broken chains give errors that name the joint or link.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/urdf_chain.h"

namespace rg = reactive_grasp;
using namespace reactive_grasp_ros;

namespace {

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

const std::string& panda_xml() {
  static const std::string xml = read_file(RG_PANDA_URDF);
  return xml;
}

// franka_limits.md.
const std::array<double, 7> kQMin = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
const std::array<double, 7> kQMax = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
const std::array<double, 7> kQdMax = {2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100};
const std::array<double, 7> kQddMax = {15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0};
const std::array<double, 7> kQdddMax = {7500, 3750, 5000, 6250, 7500, 10000, 10000};

std::string tiny_urdf(const std::string& middle_type) {
  return R"(<?xml version="1.0"?>
<robot name="tiny">
  <link name="base"/><link name="a"/><link name="tip"/><link name="elsewhere"/>
  <joint name="j1" type=")" +
         middle_type + R"(">
    <parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="a"/><child link="tip"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <joint name="j3" type="fixed"><parent link="base"/><child link="elsewhere"/></joint>
</robot>)";
}
const ExtraLimitsMap kTinyExtra = {{"j1", {1, 10}}, {"j2", {1, 10}}};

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

TEST(UrdfChain, PandaChainHasTheExpectedJoints) {
  ASSERT_FALSE(panda_xml().empty()) << "cannot read " << RG_PANDA_URDF;
  const Chain c = walk_chain_string(panda_xml(), "panda_link0", "panda_hand_tcp", franka_extra_limits());
  const std::vector<std::string> actuated = {"panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4",
                                             "panda_joint5", "panda_joint6", "panda_joint7"};
  EXPECT_EQ(c.actuated_names, actuated);
  ASSERT_EQ(c.joints.size(), 10u);  // 7 revolute + panda_joint8, panda_hand_joint, panda_hand_tcp_joint
  for (int i = 0; i < 7; ++i) EXPECT_EQ(c.joints[i].kind, RG_JOINT_REVOLUTE);
  for (int i = 7; i < 10; ++i) EXPECT_EQ(c.joints[i].kind, RG_JOINT_FIXED);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(c.joints[i].qdd_max, kQddMax[i]);
    EXPECT_EQ(c.joints[i].qddd_max, kQdddMax[i]);
  }
}

TEST(UrdfChain, PandaFromTheUrdfEqualsTheBuiltInPanda) {
  const Chain c = walk_chain_string(panda_xml(), "panda_link0", "panda_hand_tcp", franka_extra_limits());
  rg::Model from_urdf = rg::Model::from_joints(c.joints);
  rg::Model builtin = rg::Model::panda();
  ASSERT_EQ(from_urdf.dof(), 7u);

  const rg_joint_limits a = from_urdf.limits(), b = builtin.limits();
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(a.q_min_rad[i], b.q_min_rad[i]) << i;
    EXPECT_EQ(a.q_max_rad[i], b.q_max_rad[i]) << i;
    EXPECT_EQ(a.qd_max_rad_s[i], b.qd_max_rad_s[i]) << i;
    EXPECT_EQ(a.qdd_max_rad_s2[i], b.qdd_max_rad_s2[i]) << i;
    EXPECT_EQ(a.qddd_max_rad_s3[i], b.qddd_max_rad_s3[i]) << i;
    EXPECT_EQ(a.q_min_rad[i], kQMin[i]) << i;
    EXPECT_EQ(a.q_max_rad[i], kQMax[i]) << i;
    EXPECT_EQ(a.qd_max_rad_s[i], kQdMax[i]) << i;
  }

  std::mt19937_64 rng(20261212);
  double worst = 0.0;
  for (int n = 0; n < 200; ++n) {
    std::array<double, 7> q{};
    for (int i = 0; i < 7; ++i) q[i] = std::uniform_real_distribution<double>(kQMin[i], kQMax[i])(rng);
    const rg::Kinematics ka = from_urdf.forward_kinematics(q);
    const rg::Kinematics kb = builtin.forward_kinematics(q);
    for (int i = 0; i < 3; ++i) worst = std::max(worst, std::fabs(ka.base_T_tool.position_m[i] - kb.base_T_tool.position_m[i]));
    for (int k = 0; k < 9; ++k) worst = std::max(worst, std::fabs(ka.base_R_tool_row_major[k] - kb.base_R_tool_row_major[k]));
    for (int k = 0; k < 42; ++k) worst = std::max(worst, std::fabs(ka.jacobian_row_major[k] - kb.jacobian_row_major[k]));
  }
  EXPECT_LT(worst, 1e-12);
  RecordProperty("worst_abs_difference", std::to_string(worst));
}

TEST(UrdfChain, ConfiguredLimitsOverrideTheFrankaDefaults) {
  ExtraLimitsMap extra = franka_extra_limits();
  extra["panda_joint2"] = {5.0, 2500.0};
  const Chain c = walk_chain_string(panda_xml(), "panda_link0", "panda_hand_tcp", extra);
  EXPECT_EQ(c.joints[1].qdd_max, 5.0);
  EXPECT_EQ(c.joints[1].qddd_max, 2500.0);
  extra["panda_joint3"] = {0.0, 100.0};
  const std::string e = error_of([&] { walk_chain_string(panda_xml(), "panda_link0", "panda_hand_tcp", extra); });
  EXPECT_NE(e.find("panda_joint3"), std::string::npos) << e;
}

TEST(UrdfChain, AShorterChainEndsAtTheFlange) {
  const Chain c = walk_chain_string(panda_xml(), "panda_link0", "panda_link8", franka_extra_limits());
  EXPECT_EQ(c.joints.size(), 8u);
  EXPECT_EQ(c.actuated_names.size(), 7u);
}

TEST(UrdfChain, FloatingAndPlanarJointsAreRefusedByName) {
  for (const std::string type : {"floating", "planar"}) {
    const std::string e = error_of([&] { walk_chain_string(tiny_urdf(type), "base", "tip", kTinyExtra); });
    EXPECT_NE(e.find("'j1'"), std::string::npos) << e;
    EXPECT_NE(e.find(type), std::string::npos) << e;
  }
}

TEST(UrdfChain, BrokenChainsUnknownLinksAndBadDescriptionsAreReported) {
  const std::string xml = tiny_urdf("revolute");
  std::string e = error_of([&] { walk_chain_string(xml, "base", "no_such_link", kTinyExtra); });
  EXPECT_NE(e.find("tip link 'no_such_link'"), std::string::npos) << e;
  e = error_of([&] { walk_chain_string(xml, "nope", "tip", kTinyExtra); });
  EXPECT_NE(e.find("base link 'nope'"), std::string::npos) << e;
  e = error_of([&] { walk_chain_string(xml, "a", "elsewhere", kTinyExtra); });
  EXPECT_NE(e.find("broken chain"), std::string::npos) << e;
  e = error_of([&] { walk_chain_string(xml, "tip", "base", kTinyExtra); });
  EXPECT_NE(e.find("broken chain"), std::string::npos) << e;
  e = error_of([&] { walk_chain_string("<robot name='x'><link name='a'/>", "a", "a", kTinyExtra); });
  EXPECT_NE(e.find("cannot parse"), std::string::npos) << e;
  e = error_of([&] { walk_chain_string("", "a", "a", kTinyExtra); });
  EXPECT_NE(e.find("empty"), std::string::npos) << e;
  e = error_of([&] { walk_chain_string(xml, "base", "elsewhere", kTinyExtra); });
  EXPECT_NE(e.find("no actuated joint"), std::string::npos) << e;
}

TEST(UrdfChain, MissingAccelerationLimitsAreReported) {
  const std::string e =
      error_of([&] { walk_chain_string(tiny_urdf("revolute"), "base", "tip", ExtraLimitsMap{{"j1", {1, 10}}}); });
  EXPECT_NE(e.find("'j2'"), std::string::npos) << e;
  EXPECT_NE(e.find("joint_limits/j2"), std::string::npos) << e;
}

TEST(UrdfChain, ContinuousAndPrismaticJointsMapToTheirKinds) {
  Chain c = walk_chain_string(tiny_urdf("continuous"), "base", "tip", kTinyExtra);
  EXPECT_EQ(c.joints[0].kind, RG_JOINT_CONTINUOUS);
  c = walk_chain_string(tiny_urdf("prismatic"), "base", "tip", kTinyExtra);
  EXPECT_EQ(c.joints[0].kind, RG_JOINT_PRISMATIC);
  EXPECT_EQ(c.joints[1].axis[1], 1.0);
  EXPECT_EQ(c.joints[0].origin_xyz_m[2], 0.1);
  // Two actuated joints: the core refuses it (6 or 7 are supported), with its own status.
  auto m = rg::Model::try_from_joints(c.joints);
  EXPECT_FALSE(m.ok());
  EXPECT_EQ(m.code(), RG_ERR_UNSUPPORTED_DOF);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
