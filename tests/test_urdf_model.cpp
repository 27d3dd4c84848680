// The Panda of ros1_wrapper/urdf/panda.urdf (vendored, see reference/README.md), walked with urdfdom
// (include/reactive_grasp_urdf.hpp) into rg_joint_desc and built with rg_model_new_from_joints, equals the built-in
// Panda (rg_model_new_panda): FK and Jacobian at 100 random configurations within the limits (1e-12), and the same
// limits. Unsupported joints and broken chains give clear errors.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "reactive_grasp_urdf.hpp"
#include "rg_test_support.hpp"

using namespace rgt;

namespace urdf_chain = reactive_grasp::urdf_chain;

namespace {

const std::string kUrdf = RG_PANDA_URDF;

/// Acceleration and jerk limits from franka_limits.md (the URDF does not carry them).
std::map<std::string, urdf_chain::ExtraLimits> franka_extra_limits() {
  std::map<std::string, urdf_chain::ExtraLimits> m;
  for (int i = 0; i < 7; ++i)
    m["panda_joint" + std::to_string(i + 1)] = {FrankaLimits::qdd_max[i], FrankaLimits::qddd_max[i]};
  return m;
}

ModelPtr model_from(const urdf_chain::Chain &c) {
  rg_model *m = nullptr;
  const int32_t s = rg_model_new_from_joints(c.joints.data(), c.joints.size(), &m);
  EXPECT_EQ(s, RG_OK) << rg_status_str(s);
  return ModelPtr(m);
}

/// A two-link arm with one joint of the given type between `base` and `tip`, and a revolute
/// one after it, as a URDF string.
std::string tiny_urdf(const std::string &middle_type, const std::string &extra_joint_xml = "") {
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
  <joint name="j3" type="fixed">
    <parent link="base"/><child link="elsewhere"/>
  </joint>)" +
         extra_joint_xml + R"(
</robot>)";
}

const std::map<std::string, urdf_chain::ExtraLimits> kTinyExtra = {{"j1", {1, 10}}, {"j2", {1, 10}}};

template <class F>
std::string error_of(F &&f) {
  try {
    f();
  } catch (const urdf_chain::Error &e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(UrdfChain, PandaChainHasTheExpectedJoints) {
  const auto c = urdf_chain::walk_file(kUrdf, "panda_link0", "panda_hand_tcp", franka_extra_limits());
  const std::vector<std::string> names = {"panda_joint1",     "panda_joint2",        "panda_joint3", "panda_joint4",
                                          "panda_joint5",     "panda_joint6",        "panda_joint7", "panda_joint8",
                                          "panda_hand_joint", "panda_hand_tcp_joint"};
  EXPECT_EQ(c.joint_names, names);
  EXPECT_EQ(c.actuated_names, std::vector<std::string>(names.begin(), names.begin() + 7));
  ASSERT_EQ(c.joints.size(), 10u);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(c.joints[i].kind, RG_JOINT_REVOLUTE);
  for (int i = 7; i < 10; ++i) EXPECT_EQ(c.joints[i].kind, RG_JOINT_FIXED);
  EXPECT_DOUBLE_EQ(c.joints[8].origin_rpy_rad[2], -M_PI_4);
  EXPECT_DOUBLE_EQ(c.joints[9].origin_xyz_m[2], 0.1034);
}

TEST(UrdfModel, LimitsEqualTheBuiltInPandas) {
  const auto c = urdf_chain::walk_file(kUrdf, "panda_link0", "panda_hand_tcp", franka_extra_limits());
  auto from_urdf = model_from(c);
  auto builtin = make_panda();
  ASSERT_NE(from_urdf, nullptr);
  rg_joint_limits a{}, b{};
  ASSERT_EQ(rg_model_limits(from_urdf.get(), &a), RG_OK);
  ASSERT_EQ(rg_model_limits(builtin.get(), &b), RG_OK);
  EXPECT_EQ(a.dof, 7u);
  EXPECT_EQ(a.dof, b.dof);
  for (int i = 0; i < RG_MAX_DOF; ++i) {
    EXPECT_EQ(a.q_min_rad[i], b.q_min_rad[i]) << i;
    EXPECT_EQ(a.q_max_rad[i], b.q_max_rad[i]) << i;
    EXPECT_EQ(a.qd_max_rad_s[i], b.qd_max_rad_s[i]) << i;
    EXPECT_EQ(a.qdd_max_rad_s2[i], b.qdd_max_rad_s2[i]) << i;
    EXPECT_EQ(a.qddd_max_rad_s3[i], b.qddd_max_rad_s3[i]) << i;
    // And both are franka_limits.md's.
    EXPECT_EQ(a.q_min_rad[i], FrankaLimits::q_min[i]) << i;
    EXPECT_EQ(a.q_max_rad[i], FrankaLimits::q_max[i]) << i;
    EXPECT_EQ(a.qd_max_rad_s[i], FrankaLimits::qd_max[i]) << i;
  }
}

TEST(UrdfModel, ForwardKinematicsAndJacobianEqualTheBuiltInPandaAt100RandomConfigurations) {
  const auto c = urdf_chain::walk_file(kUrdf, "panda_link0", "panda_hand_tcp", franka_extra_limits());
  auto from_urdf = model_from(c);
  auto builtin = make_panda();
  ASSERT_NE(from_urdf, nullptr);
  std::mt19937_64 rng(20260101);
  double worst = 0.0;
  for (int n = 0; n < 100; ++n) {
    Q q{};
    for (int i = 0; i < 7; ++i)
      q[i] = std::uniform_real_distribution<double>(FrankaLimits::q_min[i], FrankaLimits::q_max[i])(rng);
    Vec3 pa{}, pb{};
    Quat qa{}, qb{};
    Mat3 ra{}, rb{};
    std::array<double, 42> ja{}, jb{};
    ASSERT_EQ(rg_model_forward_kinematics(from_urdf.get(), q.data(), 7, pa.data(), qa.data(), ra.data(), ja.data(), 42),
              RG_OK);
    ASSERT_EQ(rg_model_forward_kinematics(builtin.get(), q.data(), 7, pb.data(), qb.data(), rb.data(), jb.data(), 42),
              RG_OK);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(pa[i], pb[i], 1e-12) << "config " << n;
      worst = std::max(worst, std::fabs(pa[i] - pb[i]));
    }
    for (int k = 0; k < 9; ++k) {
      EXPECT_NEAR(ra[k], rb[k], 1e-12) << "config " << n;
      worst = std::max(worst, std::fabs(ra[k] - rb[k]));
    }
    for (int k = 0; k < 42; ++k) {
      EXPECT_NEAR(ja[k], jb[k], 1e-12) << "config " << n << " J[" << k / 7 << "][" << k % 7 << "]";
      worst = std::max(worst, std::fabs(ja[k] - jb[k]));
    }
    // Same rotation (quaternion sign may differ only if the library changed convention).
    const double dot = qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3];
    EXPECT_NEAR(std::fabs(dot), 1.0, 1e-12);
  }
  RecordProperty("worst_abs_difference", std::to_string(worst));
}

TEST(UrdfModel, ControllerFromTheUrdfModelRunsLikeTheBuiltInOne) {
  const auto c = urdf_chain::walk_file(kUrdf, "panda_link0", "panda_hand_tcp", franka_extra_limits());
  auto a = model_from(c);
  auto b = make_panda();
  auto ca = make_controller(a.get());
  auto cb = make_controller(b.get());
  ASSERT_NE(ca, nullptr);
  ASSERT_NE(cb, nullptr);
  const Vec3 goal{0.5, 0.1, 0.3};
  const Quat down{1, 0, 0, 0};
  ASSERT_EQ(rg_controller_set_target(ca.get(), 0.0, 0, goal.data(), down.data()), RG_OK);
  ASSERT_EQ(rg_controller_set_target(cb.get(), 0.0, 0, goal.data(), down.data()), RG_OK);
  rg_planner_output oa{}, ob{};
  ASSERT_EQ(rg_controller_update(ca.get(), 0.0, kQReady.data(), 7, nullptr, 0, &oa), RG_OK);
  ASSERT_EQ(rg_controller_update(cb.get(), 0.0, kQReady.data(), 7, nullptr, 0, &ob), RG_OK);
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(oa.qd_setpoint_rad_s[i], ob.qd_setpoint_rad_s[i], 1e-9);
}

TEST(UrdfChain, FloatingAndPlanarJointsAreRefusedByName) {
  for (const std::string type : {"floating", "planar"}) {
    const std::string e = error_of([&] { urdf_chain::walk_string(tiny_urdf(type), "base", "tip", kTinyExtra); });
    EXPECT_NE(e.find("'j1'"), std::string::npos) << e;
    EXPECT_NE(e.find(type), std::string::npos) << e;
  }
  // A floating joint elsewhere in the tree (not on the chain) does not matter.
  const auto c = urdf_chain::walk_string(tiny_urdf("revolute"), "base", "tip", kTinyExtra);
  EXPECT_EQ(c.joints.size(), 2u);
}

TEST(UrdfChain, BrokenChainsAndUnknownLinksAreReported) {
  const std::string xml = tiny_urdf("revolute");
  std::string e = error_of([&] { urdf_chain::walk_string(xml, "base", "no_such_link", kTinyExtra); });
  EXPECT_NE(e.find("tip link 'no_such_link'"), std::string::npos) << e;
  e = error_of([&] { urdf_chain::walk_string(xml, "nope", "tip", kTinyExtra); });
  EXPECT_NE(e.find("base link 'nope'"), std::string::npos) << e;
  // "elsewhere" hangs off base, not below "a": no chain a → elsewhere.
  e = error_of([&] { urdf_chain::walk_string(xml, "a", "elsewhere", kTinyExtra); });
  EXPECT_NE(e.find("broken chain"), std::string::npos) << e;
  // Reversed base and tip.
  e = error_of([&] { urdf_chain::walk_string(xml, "tip", "base", kTinyExtra); });
  EXPECT_NE(e.find("broken chain"), std::string::npos) << e;
  e = error_of([&] { urdf_chain::walk_file("/nonexistent/robot.urdf", "base", "tip", kTinyExtra); });
  EXPECT_NE(e.find("cannot parse"), std::string::npos) << e;
}

TEST(UrdfChain, EmptyDocumentsFixedOnlyChainsAndInvalidExtraLimitsAreReported) {
  std::string e = error_of([&] { urdf_chain::walk_string("", "base", "tip", kTinyExtra); });
  EXPECT_NE(e.find("empty"), std::string::npos) << e;
  e = error_of([&] { urdf_chain::walk_string(tiny_urdf("revolute"), "base", "elsewhere", kTinyExtra); });
  EXPECT_NE(e.find("no actuated joint"), std::string::npos) << e;
  for (const double bad : {0.0, -1.0, std::nan(""), static_cast<double>(INFINITY)}) {
    const std::map<std::string, urdf_chain::ExtraLimits> extra = {{"j1", {bad, 10}}, {"j2", {1, bad}}};
    e = error_of([&] { urdf_chain::walk_string(tiny_urdf("revolute"), "base", "tip", extra); });
    EXPECT_NE(e.find("'j1'"), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find("finite and > 0"), std::string::npos) << bad << ": " << e;
  }
}

/// The header's Panda acceleration/jerk limits are those of franka_limits.md (the test's own
/// table, rg_test_support.hpp).
TEST(UrdfChain, FrankaExtraLimitsAreTheReferenceOnes) {
  const auto m = urdf_chain::franka_extra_limits();
  ASSERT_EQ(m.size(), 7u);
  for (int i = 0; i < 7; ++i) {
    const auto &x = m.at("panda_joint" + std::to_string(i + 1));
    EXPECT_EQ(x.qdd_max, FrankaLimits::qdd_max[i]) << i;
    EXPECT_EQ(x.qddd_max, FrankaLimits::qddd_max[i]) << i;
  }
}

TEST(UrdfChain, MissingAccelerationLimitsAndMimicJointsAreReported) {
  std::string e = error_of([&] { urdf_chain::walk_string(tiny_urdf("revolute"), "base", "tip", {{"j1", {1, 10}}}); });
  EXPECT_NE(e.find("'j2'"), std::string::npos) << e;
  EXPECT_NE(e.find("joint_limits/j2/{max_acceleration,max_jerk}"), std::string::npos) << e;
  const std::string mimic = R"(<?xml version="1.0"?>
<robot name="m">
  <link name="base"/><link name="a"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="tip"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/><mimic joint="j1"/></joint>
</robot>)";
  e = error_of([&] { urdf_chain::walk_string(mimic, "base", "tip", kTinyExtra); });
  EXPECT_NE(e.find("mimic"), std::string::npos) << e;
}

TEST(UrdfChain, ContinuousAndPrismaticJointsMapToTheirKinds) {
  auto c = urdf_chain::walk_string(tiny_urdf("continuous"), "base", "tip", kTinyExtra);
  EXPECT_EQ(c.joints[0].kind, RG_JOINT_CONTINUOUS);
  EXPECT_EQ(c.joints[0].qdd_max, 1.0);
  EXPECT_EQ(c.joints[0].qddd_max, 10.0);
  c = urdf_chain::walk_string(tiny_urdf("prismatic"), "base", "tip", kTinyExtra);
  EXPECT_EQ(c.joints[0].kind, RG_JOINT_PRISMATIC);
  EXPECT_EQ(c.joints[1].kind, RG_JOINT_REVOLUTE);
  EXPECT_EQ(c.joints[1].axis[1], 1.0);
  EXPECT_EQ(c.joints[0].origin_xyz_m[2], 0.1);
}

TEST(UrdfModel, SixJointArmWithPrismaticAndContinuousJointsBuildsAndMoves) {
  // Six actuated joints (prismatic, continuous, revolute …) walked from a URDF string.
  std::string xml = R"(<?xml version="1.0"?><robot name="six"><link name="l0"/>)";
  const char *types[6] = {"prismatic", "continuous", "revolute", "revolute", "revolute", "revolute"};
  const char *axes[6] = {"0 0 1", "0 0 1", "0 1 0", "0 1 0", "1 0 0", "0 0 1"};
  std::map<std::string, urdf_chain::ExtraLimits> extra;
  for (int i = 0; i < 6; ++i) {
    const std::string j = "j" + std::to_string(i + 1);
    xml += "<link name=\"l" + std::to_string(i + 1) + "\"/>";
    xml += "<joint name=\"" + j + "\" type=\"" + types[i] + "\"><parent link=\"l" + std::to_string(i) +
           "\"/><child link=\"l" + std::to_string(i + 1) + "\"/><origin xyz=\"0 0 0.2\" rpy=\"0 0.1 0\"/>" +
           "<axis xyz=\"" + axes[i] + "\"/><limit lower=\"-1\" upper=\"1\" velocity=\"2\" effort=\"1\"/></joint>";
    extra[j] = {10.0, 5000.0};
  }
  xml += "</robot>";
  const auto c = urdf_chain::walk_string(xml, "l0", "l6", extra);
  auto m = model_from(c);
  ASSERT_NE(m, nullptr);
  size_t dof = 0;
  ASSERT_EQ(rg_model_dof(m.get(), &dof), RG_OK);
  EXPECT_EQ(dof, 6u);
  const std::array<double, 6> q0{0.1, 0.2, 0.3, -0.4, 0.5, 0.6};
  std::array<double, 6> q1 = q0;
  q1[0] += 0.05;  // the prismatic joint moves the tool 5 cm along its (rotated) axis
  Vec3 p0{}, p1{};
  Quat r0{}, r1{};
  ASSERT_EQ(rg_model_forward_kinematics(m.get(), q0.data(), 6, p0.data(), r0.data(), nullptr, nullptr, 0), RG_OK);
  ASSERT_EQ(rg_model_forward_kinematics(m.get(), q1.data(), 6, p1.data(), r1.data(), nullptr, nullptr, 0), RG_OK);
  EXPECT_NEAR(norm3(sub3(p1, p0)), 0.05, 1e-12);
  EXPECT_EQ(r0, r1);
  auto ctl = make_controller(m.get());
  EXPECT_NE(ctl, nullptr) << "a 6-DoF model must make a controller";
}
