// Kinematics through the C ABI against Pinocchio: every case of
// reference/panda_kinematics_pinocchio.json, for panda_hand_tcp (the built-in Panda's
// tool) and panda_link8 (the flange: by the tool offset, and by a model walked from the URDF
// down to panda_link8), position, rotation and the 6×7 base-frame Jacobian within 1e-9.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reactive_grasp_urdf.hpp"
#include "rg_test_support.hpp"

using namespace rgt;
using nlohmann::json;

namespace urdf_chain = reactive_grasp::urdf_chain;

namespace {

constexpr double kTol = 1e-9;

const json &reference() {
  static const json j = [] {
    const std::string path = std::string(RG_REFERENCE_DIR) + "/panda_kinematics_pinocchio.json";
    std::ifstream f(path);
    if (!f) throw std::runtime_error("cannot open " + path);
    return json::parse(f);
  }();
  return j;
}

struct Fk {
  Vec3 p;
  Quat q;
  Mat3 r;
  std::array<double, 42> jac;
};

Fk fk(rg_model *m, const Q &q) {
  Fk o{};
  const int32_t s =
      rg_model_forward_kinematics(m, q.data(), 7, o.p.data(), o.q.data(), o.r.data(), o.jac.data(), o.jac.size());
  EXPECT_EQ(s, RG_OK) << rg_model_last_error(m);
  return o;
}

/// Compares one frame of one reference case with the model's tool.
void expect_matches(rg_model *m, const json &c, const std::string &frame) {
  Q q{};
  for (int i = 0; i < 7; ++i) q[i] = c["q_rad"][i].get<double>();
  const json &ref = c["frames"][frame];
  const Fk o = fk(m, q);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(o.p[i], ref["position_m"][i].get<double>(), kTol) << frame << " p" << i;
  for (int k = 0; k < 9; ++k)
    EXPECT_NEAR(o.r[k], ref["rotation_row_major"][k].get<double>(), kTol) << frame << " R" << k;
  const json &jr = ref["jacobian_world_aligned_rows_vx_vy_vz_wx_wy_wz"];
  ASSERT_EQ(jr.size(), 6u);
  for (int row = 0; row < 6; ++row) {
    ASSERT_EQ(jr[row].size(), 7u);
    for (int col = 0; col < 7; ++col)
      EXPECT_NEAR(o.jac[7 * row + col], jr[row][col].get<double>(), kTol) << frame << " J" << row << col;
  }
  // The quaternion output is the same rotation as the matrix.
  const Mat3 from_q = quat_to_matrix(o.q);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(from_q[k], o.r[k], 1e-12) << frame << " quaternion vs matrix";
  EXPECT_NEAR(o.q[0] * o.q[0] + o.q[1] * o.q[1] + o.q[2] * o.q[2] + o.q[3] * o.q[3], 1.0, 1e-12);
}

std::map<std::string, urdf_chain::ExtraLimits> franka_extra_limits() {
  std::map<std::string, urdf_chain::ExtraLimits> m;
  for (int i = 0; i < 7; ++i)
    m["panda_joint" + std::to_string(i + 1)] = {FrankaLimits::qdd_max[i], FrankaLimits::qddd_max[i]};
  return m;
}

}  // namespace

TEST(KinematicsReference, FileHasTheExpectedShape) {
  const json &r = reference();
  EXPECT_EQ(r["base_frame"], "panda_link0");
  ASSERT_EQ(r["cases"].size(), 24u);
  for (const auto &c : r["cases"]) {
    ASSERT_EQ(c["q_rad"].size(), 7u);
    ASSERT_TRUE(c["frames"].contains("panda_link8"));
    ASSERT_TRUE(c["frames"].contains("panda_hand_tcp"));
  }
}

TEST(Kinematics, BuiltInPandaHandTcpMatchesPinocchioInEveryCase) {
  auto m = make_panda();
  ASSERT_NE(m, nullptr);
  int n = 0;
  for (const auto &c : reference()["cases"]) {
    SCOPED_TRACE("case " + std::to_string(n++));
    expect_matches(m.get(), c, "panda_hand_tcp");
  }
}

TEST(Kinematics, IdentityToolKeepsTheBuiltInPandaAtItsTcp) {
  // rg_model_set_tool sets flange_T_tool; for rg_model_new_panda the model's "flange" is
  // already panda_hand_tcp (the trailing fixed joints are folded into the chain), so the
  // identity tool is the TCP, not panda_link8.
  auto m = make_panda();
  const Vec3 zero{0, 0, 0};
  const Quat id{0, 0, 0, 1};
  ASSERT_EQ(rg_model_set_tool(m.get(), zero.data(), id.data()), RG_OK);
  int n = 0;
  for (const auto &c : reference()["cases"]) {
    SCOPED_TRACE("case " + std::to_string(n++));
    expect_matches(m.get(), c, "panda_hand_tcp");
  }
}

TEST(Kinematics, PandaLink8ByTheInverseTcpOffsetMatchesPinocchioInEveryCase) {
  // link8_T_tcp = Rz(-π/4) · Trans(0, 0, 0.1034), so tcp_T_link8 = Rz(π/4) with the
  // translation (0, 0, -0.1034) (a translation along z commutes with Rz).
  auto m = make_panda();
  const Vec3 p{0.0, 0.0, -0.1034};
  const Quat q{0.0, 0.0, std::sin(M_PI / 8), std::cos(M_PI / 8)};
  ASSERT_EQ(rg_model_set_tool(m.get(), p.data(), q.data()), RG_OK) << rg_model_last_error(m.get());
  int n = 0;
  for (const auto &c : reference()["cases"]) {
    SCOPED_TRACE("case " + std::to_string(n++));
    expect_matches(m.get(), c, "panda_link8");
  }
}

TEST(Kinematics, ModelWalkedFromTheUrdfToPandaLink8MatchesPinocchioInEveryCase) {
  const auto chain =
      urdf_chain::walk_file(std::string(RG_PANDA_URDF), "panda_link0", "panda_link8", franka_extra_limits());
  ASSERT_EQ(chain.joints.size(), 8u);  // 7 revolute + panda_joint8 (fixed)
  rg_model *raw = nullptr;
  ASSERT_EQ(rg_model_new_from_joints(chain.joints.data(), chain.joints.size(), &raw), RG_OK);
  ModelPtr m(raw);
  int n = 0;
  for (const auto &c : reference()["cases"]) {
    SCOPED_TRACE("case " + std::to_string(n++));
    expect_matches(m.get(), c, "panda_link8");
  }
}

TEST(Kinematics, SetToolReplacesTheOffsetRatherThanComposingIt) {
  auto m = make_panda();
  const Vec3 p{0.0, 0.0, 0.05};
  const Quat id{0, 0, 0, 1};
  const Fk before = fk(m.get(), kQReady);
  ASSERT_EQ(rg_model_set_tool(m.get(), p.data(), id.data()), RG_OK);
  ASSERT_EQ(rg_model_set_tool(m.get(), p.data(), id.data()), RG_OK);  // twice: still 5 cm
  const Fk after = fk(m.get(), kQReady);
  // 5 cm along the tool z axis (third column of R).
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(after.p[i], before.p[i] + 0.05 * before.r[3 * i + 2], 1e-12);
}

TEST(Kinematics, SixDofModelEqualsTheSevenDofOneWithJoint7AtZero) {
  auto chain =
      urdf_chain::walk_file(std::string(RG_PANDA_URDF), "panda_link0", "panda_hand_tcp", franka_extra_limits());
  auto six = chain.joints;
  for (size_t k = 0; k < chain.joint_names.size(); ++k)
    if (chain.joint_names[k] == "panda_joint7") six[k].kind = RG_JOINT_FIXED;
  rg_model *raw = nullptr;
  ASSERT_EQ(rg_model_new_from_joints(six.data(), six.size(), &raw), RG_OK);
  ModelPtr m6(raw);
  auto m7 = make_panda();
  for (const auto &c : reference()["cases"]) {
    Q q{};
    for (int i = 0; i < 7; ++i) q[i] = c["q_rad"][i].get<double>();
    q[6] = 0.0;
    const Fk o7 = fk(m7.get(), q);
    Vec3 p6{};
    Quat q6{};
    Mat3 r6{};
    std::array<double, 36> j6{};
    ASSERT_EQ(rg_model_forward_kinematics(m6.get(), q.data(), 6, p6.data(), q6.data(), r6.data(), j6.data(), 36),
              RG_OK);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p6[i], o7.p[i], 1e-12);
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(r6[k], o7.r[k], 1e-12);
    for (int row = 0; row < 6; ++row)
      for (int col = 0; col < 6; ++col) EXPECT_NEAR(j6[6 * row + col], o7.jac[7 * row + col], 1e-12);
  }
}

TEST(Kinematics, JacobianMatchesFiniteDifferencesOfThePosition) {
  auto m = make_panda();
  const Q q0 = {0.3, -0.5, 0.2, -2.0, 0.4, 1.8, -0.6};
  const Fk o = fk(m.get(), q0);
  const double h = 1e-6;
  for (int col = 0; col < 7; ++col) {
    Q qp = q0, qm = q0;
    qp[col] += h;
    qm[col] -= h;
    const Fk a = fk(m.get(), qp), b = fk(m.get(), qm);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR((a.p[i] - b.p[i]) / (2 * h), o.jac[7 * i + col], 1e-7);
  }
}
