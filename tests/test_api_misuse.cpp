// Misuse of the C ABI: NULL handles and pointers, wrong lengths, NaN/Inf, bad enums,
// out-of-range values, wrong struct_size, small buffers, non-unit quaternions, unknown
// frames. Every call must return the documented rg_status (never crash), leave its
// out-parameters untouched, and set the handle's last error (cleared by the next success).
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "rg_test_support.hpp"

using namespace rgt;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();
constexpr unsigned char kSentinelByte = 0xA5;

/// A value filled with a byte pattern, to check that a failed call did not write it.
template <class T>
T sentinel() {
  T v;
  std::memset(static_cast<void *>(&v), kSentinelByte, sizeof v);
  return v;
}

template <class T>
bool is_sentinel(const T &v) {
  const T s = sentinel<T>();
  return std::memcmp(static_cast<const void *>(&v), static_cast<const void *>(&s), sizeof v) == 0;
}

/// Runs `f` with file descriptor 2 redirected to a temporary file and returns what was
/// written to it (the library must never write to stderr: no panic message, no backtrace).
template <class F>
std::string stderr_during(F &&f) {
  std::fflush(stderr);
  FILE *tmp = std::tmpfile();
  if (tmp == nullptr) return "tmpfile() failed";
  const int saved = ::dup(2);
  ::dup2(::fileno(tmp), 2);
  f();
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  std::string text;
  std::rewind(tmp);
  for (int ch; (ch = std::fgetc(tmp)) != EOF;) text.push_back(static_cast<char>(ch));
  std::fclose(tmp);
  return text;
}

/// A pointer value no call may write into an out-handle on failure.
template <class H>
H *handle_sentinel() {
  static unsigned char storage;
  return reinterpret_cast<H *>(&storage);
}

const Quat kDown = {1.0, 0.0, 0.0, 0.0};  // tool z down (Rx(π))
const Quat kIdentity = {0.0, 0.0, 0.0, 1.0};

class ModelMisuse : public ::testing::Test {
 protected:
  void SetUp() override {
    model = make_panda();
    ASSERT_NE(model, nullptr);
  }
  std::string last_error() const { return str(rg_model_last_error(model.get())); }
  /// A failure sets the last error; a success after it clears it.
  void expect_error_then_cleared() {
    EXPECT_FALSE(last_error().empty()) << "a failed call left rg_model_last_error empty";
    size_t dof = 0;
    ASSERT_EQ(rg_model_dof(model.get(), &dof), RG_OK);
    EXPECT_EQ(last_error(), "") << "a successful call did not clear rg_model_last_error";
  }
  ModelPtr model;
};

class ControllerMisuse : public ::testing::Test {
 protected:
  void SetUp() override {
    model = make_panda();
    ASSERT_NE(model, nullptr);
    // The paper's goal (EE⁺ ends at the target); the pick phases: test_pick_phases.cpp.
    rg_config paper = default_config();
    paper.pick_enabled = false;
    ctl = make_controller(model.get(), &paper);
    ASSERT_NE(ctl, nullptr);
  }
  std::string last_error() const { return str(rg_controller_last_error(ctl.get())); }
  void expect_error_then_cleared() {
    EXPECT_FALSE(last_error().empty()) << "a failed call left rg_controller_last_error empty";
    rg_config c = default_config();
    ASSERT_EQ(rg_controller_get_config(ctl.get(), &c), RG_OK);
    EXPECT_EQ(last_error(), "") << "a successful call did not clear rg_controller_last_error";
  }
  rg_planner_output update(double t, const Q &q = kQReady) {
    rg_planner_output out = sentinel<rg_planner_output>();
    EXPECT_EQ(rg_controller_update(ctl.get(), t, q.data(), 7, nullptr, 0, &out), RG_OK) << last_error();
    return out;
  }
  /// The last point of EE⁺ (the goal the controller tracks).
  Vec3 path_goal() {
    std::vector<double> buf(3 * 1024);
    size_t n = 0;
    EXPECT_EQ(rg_controller_path_plus(ctl.get(), buf.data(), 1024, &n), RG_OK) << last_error();
    if (n == 0) return {kNaN, kNaN, kNaN};
    return {buf[3 * (n - 1)], buf[3 * (n - 1) + 1], buf[3 * (n - 1) + 2]};
  }
  /// 30 planner cycles toward a target 0.5 m away, integrating `q`: EE⁺ and EE⁻ hold points.
  void move_toward_a_far_target(Q &q) {
    const Vec3 far{0.5, 0.3, 0.3};
    ASSERT_EQ(rg_controller_set_target(ctl.get(), 0.0, 0, far.data(), kDown.data()), RG_OK);
    for (int k = 0; k < 30; ++k) {
      const auto out = update(k / 60.0, q);
      for (int i = 0; i < 7; ++i) q[i] += out.qd_setpoint_rad_s[i] / 60.0;
    }
  }
  ModelPtr model;
  ControllerPtr ctl;
};

class InterpolatorMisuse : public ::testing::Test {
 protected:
  void SetUp() override {
    model = make_panda();
    ASSERT_NE(model, nullptr);
    it = make_interpolator(model.get(), kQReady);
    ASSERT_NE(it, nullptr);
  }
  std::string last_error() const { return str(rg_interpolator_last_error(it.get())); }
  void expect_error_then_cleared() {
    EXPECT_FALSE(last_error().empty()) << "a failed call left rg_interpolator_last_error empty";
    Q q{};
    ASSERT_EQ(rg_interpolator_position_estimate(it.get(), q.data(), 7), RG_OK);
    EXPECT_EQ(last_error(), "") << "a successful call did not clear rg_interpolator_last_error";
  }
  ModelPtr model;
  InterpolatorPtr it;
};

// The Panda as joint descriptions (7 revolute, 3 trailing fixed).
std::vector<rg_joint_desc> panda_desc() {
  const double xyz[7][3] = {{0, 0, 0.333},       {0, 0, 0}, {0, -0.316, 0}, {0.0825, 0, 0},
                            {-0.0825, 0.384, 0}, {0, 0, 0}, {0.088, 0, 0}};
  const double roll[7] = {0, -M_PI_2, M_PI_2, M_PI_2, -M_PI_2, M_PI_2, M_PI_2};
  std::vector<rg_joint_desc> j(10);
  for (int i = 0; i < 10; ++i) {
    std::memset(&j[i], 0, sizeof j[i]);
    j[i].axis[2] = 1.0;
    if (i < 7) {
      j[i].kind = RG_JOINT_REVOLUTE;
      std::memcpy(j[i].origin_xyz_m, xyz[i], sizeof xyz[i]);
      j[i].origin_rpy_rad[0] = roll[i];
      j[i].q_min = FrankaLimits::q_min[i];
      j[i].q_max = FrankaLimits::q_max[i];
      j[i].qd_max = FrankaLimits::qd_max[i];
      j[i].qdd_max = FrankaLimits::qdd_max[i];
      j[i].qddd_max = FrankaLimits::qddd_max[i];
    } else {
      j[i].kind = RG_JOINT_FIXED;
    }
  }
  j[7].origin_xyz_m[2] = 0.107;
  j[8].origin_rpy_rad[2] = -M_PI_4;
  j[9].origin_xyz_m[2] = 0.1034;
  return j;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Header coverage of the C99 program and status strings.

TEST(HeaderCoverage, C99ProgramCallsEveryDeclaredFunction) {
  auto slurp = [](const char *path) {
    std::ifstream f(path);
    EXPECT_TRUE(f.good()) << path;
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  const std::string header = slurp(RG_HEADER_PATH);
  const std::string source = slurp(RG_C99_SOURCE);
  // Declarations: a line starting (unindented) with the return type, then `rg_name(`;
  // typedefs, comments and preprocessor lines are skipped.
  std::set<std::string> declared;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || !(std::isalpha(static_cast<unsigned char>(line[0]))) || line.rfind("typedef", 0) == 0 ||
        line.rfind("enum", 0) == 0 || line.rfind("struct", 0) == 0)
      continue;
    const size_t paren = line.find('(');
    if (paren == std::string::npos) continue;
    size_t begin = paren;
    while (begin > 0 && (std::isalnum(static_cast<unsigned char>(line[begin - 1])) || line[begin - 1] == '_')) --begin;
    const std::string name = line.substr(begin, paren - begin);
    if (name.rfind("rg_", 0) == 0) declared.insert(name);
  }
  EXPECT_GE(declared.size(), 37u) << "fewer declarations found than the ABI has: is the parser stale?";
  for (const auto &name : declared) {
    EXPECT_NE(source.find(name + "("), std::string::npos) << "c99_header.c never calls " << name;
  }
}

TEST(StatusStr, EveryStatusHasItsOwnDescriptionAndUnknownValuesAreNamedSo) {
  std::set<std::string> seen;
  for (int32_t s = RG_OK; s <= RG_ERR_UNKNOWN_PARAMETER; ++s) {
    const char *d = rg_status_str(s);
    ASSERT_NE(d, nullptr) << s;
    EXPECT_GT(std::strlen(d), 0u) << s;
    EXPECT_STRNE(d, "unknown status") << s;
    EXPECT_TRUE(seen.insert(d).second) << "duplicate description for " << s << ": " << d;
  }
  EXPECT_STREQ(rg_status_str(RG_OK), "ok");
  for (int32_t s : {-1, 17, 42, 1000, std::numeric_limits<int32_t>::min(), std::numeric_limits<int32_t>::max()}) {
    ASSERT_NE(rg_status_str(s), nullptr);
    EXPECT_STREQ(rg_status_str(s), "unknown status") << s;
  }
}

TEST(AbiVersion, MatchesTheHeader) { EXPECT_EQ(rg_abi_version(), static_cast<uint32_t>(RG_ABI_VERSION)); }

// ---------------------------------------------------------------------------------------
// Configuration and constructors (no handle yet: status only, out untouched).

TEST(ConfigMisuse, InitWithNullIsRefused) { EXPECT_EQ(rg_config_init(nullptr), RG_ERR_NULL_POINTER); }

TEST(FreeFunctions, FreeNullIsANoOp) {
  rg_model_free(nullptr);
  rg_controller_free(nullptr);
  rg_interpolator_free(nullptr);
  SUCCEED();
}

TEST(LastError, NullHandlesGiveANonNullMessage) {
  EXPECT_GT(std::strlen(rg_model_last_error(nullptr)), 0u);
  EXPECT_GT(std::strlen(rg_controller_last_error(nullptr)), 0u);
  EXPECT_GT(std::strlen(rg_interpolator_last_error(nullptr)), 0u);
}

TEST(ModelConstruction, NullOutIsRefused) {
  EXPECT_EQ(rg_model_new_panda(nullptr), RG_ERR_NULL_POINTER);
  auto j = panda_desc();
  EXPECT_EQ(rg_model_new_from_joints(j.data(), j.size(), nullptr), RG_ERR_NULL_POINTER);
}

TEST(ModelConstruction, NullJointsAreRefusedAndOutIsUntouched) {
  rg_model *out = handle_sentinel<rg_model>();
  EXPECT_EQ(rg_model_new_from_joints(nullptr, 10, &out), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_model_new_from_joints(nullptr, 0, &out), RG_ERR_NULL_POINTER);
  EXPECT_EQ(out, handle_sentinel<rg_model>());
}

TEST(ModelConstruction, BadJointKindIsAnInvalidEnum) {
  for (int32_t kind : {42, -1, 4, std::numeric_limits<int32_t>::max()}) {
    auto j = panda_desc();
    j[3].kind = kind;
    rg_model *out = handle_sentinel<rg_model>();
    EXPECT_EQ(rg_model_new_from_joints(j.data(), j.size(), &out), RG_ERR_INVALID_ENUM) << kind;
    EXPECT_EQ(out, handle_sentinel<rg_model>());
  }
  // On a fixed joint too (it would be folded away otherwise).
  auto j = panda_desc();
  j[8].kind = 42;
  rg_model *out = handle_sentinel<rg_model>();
  EXPECT_EQ(rg_model_new_from_joints(j.data(), j.size(), &out), RG_ERR_INVALID_ENUM);
  EXPECT_EQ(out, handle_sentinel<rg_model>());
}

TEST(ModelConstruction, OnlySixOrSevenActuatedJointsAreSupported) {
  auto j = panda_desc();
  rg_model *out = handle_sentinel<rg_model>();
  EXPECT_EQ(rg_model_new_from_joints(j.data(), 0, &out), RG_ERR_UNSUPPORTED_DOF);
  EXPECT_EQ(rg_model_new_from_joints(j.data(), 5, &out), RG_ERR_UNSUPPORTED_DOF);  // 5 revolute
  auto eight = j;
  eight.insert(eight.begin() + 7, j[6]);  // an eighth revolute joint
  EXPECT_EQ(rg_model_new_from_joints(eight.data(), eight.size(), &out), RG_ERR_UNSUPPORTED_DOF);
  auto fixed_only = j;
  for (auto &d : fixed_only) d.kind = RG_JOINT_FIXED;
  EXPECT_EQ(rg_model_new_from_joints(fixed_only.data(), fixed_only.size(), &out), RG_ERR_UNSUPPORTED_DOF);
  EXPECT_EQ(out, handle_sentinel<rg_model>());

  // Six: joint 7 made fixed; that is a valid model.
  auto six = j;
  six[6].kind = RG_JOINT_FIXED;
  rg_model *m = nullptr;
  ASSERT_EQ(rg_model_new_from_joints(six.data(), six.size(), &m), RG_OK);
  size_t dof = 0;
  EXPECT_EQ(rg_model_dof(m, &dof), RG_OK);
  EXPECT_EQ(dof, 6u);
  rg_model_free(m);
}

TEST(ModelConstruction, InvalidDescriptionsAreRefused) {
  struct Case {
    const char *what;
    void (*edit)(rg_joint_desc &);
    int32_t expected;
  };
  // NaN/Inf anywhere is RG_ERR_NON_FINITE; finite but inconsistent values are RG_ERR_INVALID_MODEL.
  const Case cases[] = {
      {"zero axis", [](rg_joint_desc &d) { d.axis[0] = d.axis[1] = d.axis[2] = 0.0; }, RG_ERR_INVALID_MODEL},
      {"NaN axis", [](rg_joint_desc &d) { d.axis[1] = kNaN; }, RG_ERR_NON_FINITE},
      {"NaN origin", [](rg_joint_desc &d) { d.origin_xyz_m[0] = kNaN; }, RG_ERR_NON_FINITE},
      {"Inf rpy", [](rg_joint_desc &d) { d.origin_rpy_rad[2] = kInf; }, RG_ERR_NON_FINITE},
      {"q_min > q_max", [](rg_joint_desc &d) { std::swap(d.q_min, d.q_max); }, RG_ERR_INVALID_MODEL},
      {"q_min == q_max", [](rg_joint_desc &d) { d.q_max = d.q_min; }, RG_ERR_INVALID_MODEL},
      {"NaN q_max", [](rg_joint_desc &d) { d.q_max = kNaN; }, RG_ERR_NON_FINITE},
      {"zero qd_max", [](rg_joint_desc &d) { d.qd_max = 0.0; }, RG_ERR_INVALID_MODEL},
      {"negative qdd_max", [](rg_joint_desc &d) { d.qdd_max = -1.0; }, RG_ERR_INVALID_MODEL},
      {"Inf qddd_max", [](rg_joint_desc &d) { d.qddd_max = kInf; }, RG_ERR_NON_FINITE},
      {"NaN qd_max", [](rg_joint_desc &d) { d.qd_max = kNaN; }, RG_ERR_NON_FINITE},
  };
  for (const auto &c : cases) {
    auto j = panda_desc();
    c.edit(j[2]);
    rg_model *out = handle_sentinel<rg_model>();
    EXPECT_EQ(rg_model_new_from_joints(j.data(), j.size(), &out), c.expected) << c.what;
    EXPECT_EQ(out, handle_sentinel<rg_model>()) << c.what;
  }
  // A NaN origin on a fixed joint is caught too.
  auto j = panda_desc();
  j[9].origin_xyz_m[2] = kNaN;
  rg_model *out = handle_sentinel<rg_model>();
  EXPECT_EQ(rg_model_new_from_joints(j.data(), j.size(), &out), RG_ERR_NON_FINITE);
  EXPECT_EQ(out, handle_sentinel<rg_model>());
}

TEST(ModelConstruction, ContinuousJointsIgnoreTheirPositionLimits) {
  auto j = panda_desc();
  j[6].kind = RG_JOINT_CONTINUOUS;
  j[6].q_min = kNaN;
  j[6].q_max = kNaN;
  rg_model *m = nullptr;
  ASSERT_EQ(rg_model_new_from_joints(j.data(), j.size(), &m), RG_OK);
  ModelPtr owner(m);
  rg_joint_limits l = sentinel<rg_joint_limits>();
  ASSERT_EQ(rg_model_limits(m, &l), RG_OK);
  EXPECT_EQ(l.q_min_rad[6], -kInf);
  EXPECT_EQ(l.q_max_rad[6], kInf);
  EXPECT_EQ(l.qd_max_rad_s[6], 2.61);
}

// ---------------------------------------------------------------------------------------
// Model calls.

TEST_F(ModelMisuse, DofAndLimitsWithNullPointers) {
  size_t dof = 12345;
  EXPECT_EQ(rg_model_dof(nullptr, &dof), RG_ERR_NULL_POINTER);
  EXPECT_EQ(dof, 12345u);
  EXPECT_EQ(rg_model_dof(model.get(), nullptr), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();

  rg_joint_limits l = sentinel<rg_joint_limits>();
  EXPECT_EQ(rg_model_limits(nullptr, &l), RG_ERR_NULL_POINTER);
  EXPECT_TRUE(is_sentinel(l));
  EXPECT_EQ(rg_model_limits(model.get(), nullptr), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
}

TEST_F(ModelMisuse, LimitsPastDofAreZero) {
  rg_joint_limits l = sentinel<rg_joint_limits>();
  ASSERT_EQ(rg_model_limits(model.get(), &l), RG_OK);
  EXPECT_EQ(l.dof, 7u);
  for (size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(l.q_min_rad[i], FrankaLimits::q_min[i]);
    EXPECT_EQ(l.q_max_rad[i], FrankaLimits::q_max[i]);
    EXPECT_EQ(l.qd_max_rad_s[i], FrankaLimits::qd_max[i]);
    EXPECT_EQ(l.qdd_max_rad_s2[i], FrankaLimits::qdd_max[i]);
    EXPECT_EQ(l.qddd_max_rad_s3[i], FrankaLimits::qddd_max[i]);
  }

  auto j = panda_desc();
  j[6].kind = RG_JOINT_FIXED;
  rg_model *six = nullptr;
  ASSERT_EQ(rg_model_new_from_joints(j.data(), j.size(), &six), RG_OK);
  ModelPtr owner(six);
  l = sentinel<rg_joint_limits>();
  ASSERT_EQ(rg_model_limits(six, &l), RG_OK);
  EXPECT_EQ(l.dof, 6u);
  EXPECT_EQ(l.q_min_rad[6], 0.0);
  EXPECT_EQ(l.q_max_rad[6], 0.0);
  EXPECT_EQ(l.qd_max_rad_s[6], 0.0);
  EXPECT_EQ(l.qdd_max_rad_s2[6], 0.0);
  EXPECT_EQ(l.qddd_max_rad_s3[6], 0.0);
}

TEST_F(ModelMisuse, SetToolRefusesNullNonFiniteAndNonUnitAndKeepsTheOldTool) {
  Vec3 p0{};
  Quat q0{};
  ASSERT_EQ(rg_model_forward_kinematics(model.get(), kQReady.data(), 7, p0.data(), q0.data(), nullptr, nullptr, 0),
            RG_OK);
  const Vec3 p{0.0, 0.0, 0.05};
  const Vec3 p_nan{0.0, kNaN, 0.0};
  const Quat q_inf{0.0, 0.0, kInf, 1.0};
  EXPECT_EQ(rg_model_set_tool(nullptr, p.data(), kIdentity.data()), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_model_set_tool(model.get(), nullptr, kIdentity.data()), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_model_set_tool(model.get(), p.data(), nullptr), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_model_set_tool(model.get(), p_nan.data(), kIdentity.data()), RG_ERR_NON_FINITE);
  expect_error_then_cleared();
  EXPECT_EQ(rg_model_set_tool(model.get(), p.data(), q_inf.data()), RG_ERR_NON_FINITE);
  expect_error_then_cleared();
  for (const Quat &bad : {Quat{0, 0, 0, 0}, Quat{0, 0, 0, 2}, Quat{1, 1, 0, 0}, Quat{0, 0, 0, 1.002}}) {
    EXPECT_EQ(rg_model_set_tool(model.get(), p.data(), bad.data()), RG_ERR_NON_UNIT_QUATERNION);
    expect_error_then_cleared();
  }
  // None of the refused tools took effect.
  Vec3 p1{};
  Quat q1{};
  ASSERT_EQ(rg_model_forward_kinematics(model.get(), kQReady.data(), 7, p1.data(), q1.data(), nullptr, nullptr, 0),
            RG_OK);
  EXPECT_EQ(p1, p0);
  EXPECT_EQ(q1, q0);
  // Within the 1e-3 tolerance the quaternion is normalised and accepted.
  const Quat almost{0.0, 0.0, 0.0, 1.0005};
  EXPECT_EQ(rg_model_set_tool(model.get(), p.data(), almost.data()), RG_OK);
  EXPECT_EQ(std::string(rg_model_last_error(model.get())), "");
}

TEST_F(ModelMisuse, ForwardKinematicsRefusesBadArgumentsAndLeavesOutputsUntouched) {
  std::array<double, 8> q8{};  // room for the n = 8 case
  std::copy(kQReady.begin(), kQReady.end(), q8.begin());
  auto pos = sentinel<std::array<double, 3>>();
  auto quat = sentinel<std::array<double, 4>>();
  auto rot = sentinel<std::array<double, 9>>();
  auto jac = sentinel<std::array<double, 6 * 8>>();
  auto untouched = [&] { return is_sentinel(pos) && is_sentinel(quat) && is_sentinel(rot) && is_sentinel(jac); };
  auto fk = [&](rg_model *m, const double *q, size_t n, double *pp, double *qq, size_t jlen) {
    return rg_model_forward_kinematics(m, q, n, pp, qq, rot.data(), jac.data(), jlen);
  };

  EXPECT_EQ(fk(nullptr, q8.data(), 7, pos.data(), quat.data(), 42), RG_ERR_NULL_POINTER);
  EXPECT_EQ(fk(model.get(), nullptr, 7, pos.data(), quat.data(), 42), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(fk(model.get(), q8.data(), 7, nullptr, quat.data(), 42), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(fk(model.get(), q8.data(), 7, pos.data(), nullptr, 42), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_TRUE(untouched());

  for (size_t n : {0u, 6u, 8u}) {
    EXPECT_EQ(fk(model.get(), q8.data(), n, pos.data(), quat.data(), 42), RG_ERR_WRONG_LENGTH) << n;
    expect_error_then_cleared();
  }
  for (size_t jlen : {0u, 36u, 41u, 43u, 48u}) {
    EXPECT_EQ(fk(model.get(), q8.data(), 7, pos.data(), quat.data(), jlen), RG_ERR_WRONG_LENGTH) << jlen;
    expect_error_then_cleared();
  }
  for (double bad : {kNaN, kInf, -kInf}) {
    auto q = q8;
    q[4] = bad;
    EXPECT_EQ(fk(model.get(), q.data(), 7, pos.data(), quat.data(), 42), RG_ERR_NON_FINITE) << bad;
    expect_error_then_cleared();
  }
  EXPECT_TRUE(untouched()) << "a failed rg_model_forward_kinematics wrote an output";

  // The optional outputs may be NULL; then jacobian_len is ignored.
  EXPECT_EQ(rg_model_forward_kinematics(model.get(), q8.data(), 7, pos.data(), quat.data(), nullptr, nullptr, 99),
            RG_OK);
  EXPECT_FALSE(is_sentinel(pos));
  EXPECT_TRUE(is_sentinel(rot) && is_sentinel(jac));
}

TEST_F(ModelMisuse, SixDofForwardKinematicsNeedsSixJointsAndA36Jacobian) {
  auto j = panda_desc();
  j[6].kind = RG_JOINT_FIXED;
  rg_model *m = nullptr;
  ASSERT_EQ(rg_model_new_from_joints(j.data(), j.size(), &m), RG_OK);
  ModelPtr six(m);
  Vec3 p{};
  Quat q{};
  std::array<double, 42> jac{};
  EXPECT_EQ(rg_model_forward_kinematics(m, kQReady.data(), 7, p.data(), q.data(), nullptr, nullptr, 0),
            RG_ERR_WRONG_LENGTH);
  EXPECT_EQ(rg_model_forward_kinematics(m, kQReady.data(), 6, p.data(), q.data(), nullptr, jac.data(), 42),
            RG_ERR_WRONG_LENGTH);
  EXPECT_EQ(rg_model_forward_kinematics(m, kQReady.data(), 6, p.data(), q.data(), nullptr, jac.data(), 36), RG_OK);
}

// ---------------------------------------------------------------------------------------
// Controller construction and configuration.

TEST(ControllerConstruction, NullModelOrOutIsRefused) {
  auto model = make_panda();
  rg_controller *out = handle_sentinel<rg_controller>();
  EXPECT_EQ(rg_controller_new(nullptr, nullptr, &out), RG_ERR_NULL_POINTER);
  EXPECT_EQ(out, handle_sentinel<rg_controller>());
  EXPECT_EQ(rg_controller_new(model.get(), nullptr, nullptr), RG_ERR_NULL_POINTER);
}

TEST(ControllerConstruction, WrongStructSizeIsIncompatible) {
  auto model = make_panda();
  for (size_t size : {size_t{0}, sizeof(rg_config) - 8, sizeof(rg_config) + 8, size_t{1} << 40}) {
    rg_config c = default_config();
    c.struct_size = size;
    rg_controller *out = handle_sentinel<rg_controller>();
    EXPECT_EQ(rg_controller_new(model.get(), &c, &out), RG_ERR_INCOMPATIBLE_STRUCT) << size;
    EXPECT_EQ(out, handle_sentinel<rg_controller>());
    rg_interpolator *it = handle_sentinel<rg_interpolator>();
    EXPECT_EQ(rg_interpolator_new(model.get(), &c, kQReady.data(), 7, &it), RG_ERR_INCOMPATIBLE_STRUCT) << size;
    EXPECT_EQ(it, handle_sentinel<rg_interpolator>());
  }
}

TEST(ControllerConstruction, OutOfRangeParametersAreInvalidConfigs) {
  auto model = make_panda();
  struct Case {
    const char *what;
    void (*edit)(rg_config &);
  };
  // NaN/Inf fields are RG_ERR_NON_FINITE, checked before ranges.
  for (auto edit : {+[](rg_config &c) { c.alpha_max_m_s = kNaN; }, +[](rg_config &c) { c.trace_gain_per_s = kInf; },
                    +[](rg_config &c) { c.sample_period_s = kNaN; }}) {
    rg_config c = default_config();
    edit(c);
    rg_controller *out = handle_sentinel<rg_controller>();
    EXPECT_EQ(rg_controller_new(model.get(), &c, &out), RG_ERR_NON_FINITE);
    EXPECT_EQ(out, handle_sentinel<rg_controller>());
  }
  const Case cases[] = {
      {"d_min > d_max",
       [](rg_config &c) {
         c.d_min_m = 0.3;
         c.d_max_m = 0.2;
       }},
      {"negative alpha_max", [](rg_config &c) { c.alpha_max_m_s = -0.1; }},
      {"window 0", [](rg_config &c) { c.window_half_size = 0; }},
      {"window 17", [](rg_config &c) { c.window_half_size = 17; }},
      {"degree 5", [](rg_config &c) { c.polynomial_degree = 5; }},
      {"rise fraction 1.5", [](rg_config &c) { c.rise_fraction = 1.5; }},
      {"limit margin 0", [](rg_config &c) { c.limit_margin = 0.0; }},
      {"setpoint period < sample period", [](rg_config &c) { c.setpoint_period_s = 1e-4; }},
      {"stale_after < setpoint period", [](rg_config &c) { c.stale_after_s = 1e-3; }},
      {"zero target timeout", [](rg_config &c) { c.target_timeout_s = 0.0; }},
  };
  for (const auto &cs : cases) {
    rg_config c = default_config();
    cs.edit(c);
    rg_controller *out = handle_sentinel<rg_controller>();
    EXPECT_EQ(rg_controller_new(model.get(), &c, &out), RG_ERR_INVALID_CONFIG) << cs.what;
    EXPECT_EQ(out, handle_sentinel<rg_controller>()) << cs.what;
  }
  // The stream parameters are checked by the interpolator constructor as well.
  rg_config c = default_config();
  c.rise_fraction = 1.5;
  rg_interpolator *it = handle_sentinel<rg_interpolator>();
  EXPECT_EQ(rg_interpolator_new(model.get(), &c, kQReady.data(), 7, &it), RG_ERR_INVALID_CONFIG);
  EXPECT_EQ(it, handle_sentinel<rg_interpolator>());
}

TEST_F(ControllerMisuse, SetConfigRefusesBadStructsAndStreamChangesAndKeepsTheOldOne) {
  rg_config good = default_config();
  good.alpha_max_m_s = 0.2;
  ASSERT_EQ(rg_controller_set_config(ctl.get(), &good), RG_OK);

  EXPECT_EQ(rg_controller_set_config(nullptr, &good), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_controller_set_config(ctl.get(), nullptr), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  rg_config c = good;
  c.struct_size = sizeof(rg_config) + 1;
  c.alpha_max_m_s = 0.1;
  EXPECT_EQ(rg_controller_set_config(ctl.get(), &c), RG_ERR_INCOMPATIBLE_STRUCT);
  expect_error_then_cleared();
  c = good;
  c.alpha_max_m_s = 0.1;
  c.sample_period_s = 2e-3;  // stream parameters cannot change at run time
  EXPECT_EQ(rg_controller_set_config(ctl.get(), &c), RG_ERR_INVALID_CONFIG);
  expect_error_then_cleared();
  c = good;
  c.alpha_max_m_s = 0.1;
  c.waypoint_spacing_m = 0.02;  // nor the waypoint spacing
  EXPECT_EQ(rg_controller_set_config(ctl.get(), &c), RG_ERR_INVALID_CONFIG);
  expect_error_then_cleared();
  c = good;
  c.alpha_max_m_s = kNaN;
  EXPECT_EQ(rg_controller_set_config(ctl.get(), &c), RG_ERR_NON_FINITE);
  expect_error_then_cleared();

  rg_config now = sentinel<rg_config>();
  ASSERT_EQ(rg_controller_get_config(ctl.get(), &now), RG_OK);
  EXPECT_EQ(now.alpha_max_m_s, 0.2) << "a refused configuration took effect";
  EXPECT_EQ(now.struct_size, sizeof(rg_config));
}

// The booleans of rg_config and rg_gripper_state are C-safe uint8_t: a byte other than 0 or 1
// (memset, an uninitialised byte, another language's true) is refused naming the field, never
// read as true or false.
TEST_F(ControllerMisuse, ABooleanByteOtherThan0Or1IsRefusedNamingTheField) {
  for (const uint8_t byte : {uint8_t{2}, uint8_t{0x80}, uint8_t{0xff}}) {
    rg_config c = default_config();
    c.pick_enabled = byte;
    EXPECT_EQ(rg_config_validate(&c), RG_ERR_INVALID_CONFIG);
    EXPECT_EQ(str(rg_last_error()), "pick_enabled = " + std::to_string(byte) + " is not a bool (0 or 1)");
    EXPECT_EQ(rg_controller_set_config(ctl.get(), &c), RG_ERR_INVALID_CONFIG);
    EXPECT_EQ(last_error(), "pick_enabled = " + std::to_string(byte) + " is not a bool (0 or 1)");
    rg_config got = sentinel<rg_config>();
    ASSERT_EQ(rg_controller_get_config(ctl.get(), &got), RG_OK);
    EXPECT_EQ(got.pick_enabled, 0) << "a refused configuration took effect (the fixture runs without the pick)";

    rg_gripper_state g{};
    g.stamp_s = 0.0;
    g.width_m = 0.05;
    g.moving = 0;
    g.holding = byte;
    EXPECT_EQ(rg_controller_set_gripper_state(ctl.get(), &g), RG_ERR_OUT_OF_RANGE);
    EXPECT_EQ(last_error(), "rg_gripper_state.holding (0 or 1) = " + std::to_string(byte) + " is out of range");
    g.holding = 1;
    g.moving = byte;
    EXPECT_EQ(rg_controller_set_gripper_state(ctl.get(), &g), RG_ERR_OUT_OF_RANGE);
    EXPECT_EQ(last_error(), "rg_gripper_state.moving (0 or 1) = " + std::to_string(byte) + " is out of range");
  }
  static_assert(sizeof(rg_gripper_state::holding) == 1 && sizeof(rg_config::pick_enabled) == 1,
                "C-safe booleans are one byte");
}

TEST_F(ControllerMisuse, GetConfigWithNullPointers) {
  rg_config c = sentinel<rg_config>();
  EXPECT_EQ(rg_controller_get_config(nullptr, &c), RG_ERR_NULL_POINTER);
  EXPECT_TRUE(is_sentinel(c));
  EXPECT_EQ(rg_controller_get_config(ctl.get(), nullptr), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
}

// ---------------------------------------------------------------------------------------
// Frames and targets.

TEST_F(ControllerMisuse, BaseFrameNameRefusesNullAndInvalidUtf8) {
  EXPECT_EQ(rg_controller_set_base_frame_name(nullptr, "panda_link0"), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_controller_set_base_frame_name(ctl.get(), nullptr), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_set_base_frame_name(ctl.get(), "\xff\xfe"), RG_ERR_INVALID_UTF8);
  expect_error_then_cleared();
  ASSERT_EQ(rg_controller_set_base_frame_name(ctl.get(), "panda_link0"), RG_OK);
  size_t id = 99;
  EXPECT_EQ(rg_controller_frame_id(ctl.get(), "panda_link0", &id), RG_OK);
  EXPECT_EQ(id, 0u);
}

TEST_F(ControllerMisuse, AddFrameRefusesBadArgumentsAndLeavesTheIdUntouched) {
  const Vec3 p{0.5, 0.0, 0.5};
  const Vec3 p_nan{0.5, kNaN, 0.5};
  const Quat q_two{0, 0, 0, 2};
  const Quat q_nan{kNaN, 0, 0, 1};
  size_t id = 777;
  EXPECT_EQ(rg_controller_add_frame(nullptr, "cam", p.data(), kIdentity.data(), &id), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_controller_add_frame(ctl.get(), nullptr, p.data(), kIdentity.data(), &id), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_add_frame(ctl.get(), "cam", nullptr, kIdentity.data(), &id), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_add_frame(ctl.get(), "cam", p.data(), nullptr, &id), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_add_frame(ctl.get(), "cam", p.data(), kIdentity.data(), nullptr), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_add_frame(ctl.get(), "cam", p_nan.data(), kIdentity.data(), &id), RG_ERR_NON_FINITE);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_add_frame(ctl.get(), "cam", p.data(), q_nan.data(), &id), RG_ERR_NON_FINITE);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_add_frame(ctl.get(), "cam", p.data(), q_two.data(), &id), RG_ERR_NON_UNIT_QUATERNION);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_add_frame(ctl.get(), "\xc3\x28", p.data(), kIdentity.data(), &id), RG_ERR_INVALID_UTF8);
  expect_error_then_cleared();
  EXPECT_EQ(id, 777u);

  ASSERT_EQ(rg_controller_add_frame(ctl.get(), "cam", p.data(), kIdentity.data(), &id), RG_OK);
  EXPECT_EQ(id, 1u);
  size_t again = 555;
  EXPECT_EQ(rg_controller_add_frame(ctl.get(), "cam", p.data(), kIdentity.data(), &again), RG_ERR_INVALID_CONFIG)
      << "a duplicate frame name must be refused";
  expect_error_then_cleared();
  EXPECT_EQ(again, 555u);
}

TEST_F(ControllerMisuse, UnknownFrameNameOrIdIsUnknownFrame) {
  size_t id = 4242;
  EXPECT_EQ(rg_controller_frame_id(ctl.get(), "no_such_frame", &id), RG_ERR_UNKNOWN_FRAME);
  EXPECT_EQ(id, 4242u);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_frame_id(nullptr, "base", &id), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_controller_frame_id(ctl.get(), nullptr, &id), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_frame_id(ctl.get(), "base", nullptr), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_frame_id(ctl.get(), "base", &id), RG_OK);
  EXPECT_EQ(id, 0u);

  const Vec3 goal{0.5, 0.0, 0.3};
  for (size_t bad : {size_t{1}, size_t{99}, std::numeric_limits<size_t>::max()}) {
    EXPECT_EQ(rg_controller_set_target(ctl.get(), 0.0, bad, goal.data(), kDown.data()), RG_ERR_UNKNOWN_FRAME) << bad;
    expect_error_then_cleared();
  }
}

TEST_F(ControllerMisuse, RejectedTargetsKeepTheLastGoodOne) {
  const Vec3 good{0.45, 0.05, 0.35};
  ASSERT_EQ(rg_controller_set_target(ctl.get(), 1.0, 0, good.data(), kDown.data()), RG_OK);
  update(1.0);
  const Vec3 goal0 = path_goal();
  EXPECT_NEAR(goal0[0], good[0], 1e-12);
  EXPECT_NEAR(goal0[1], good[1], 1e-12);
  EXPECT_NEAR(goal0[2], good[2], 1e-12);

  const Vec3 other{0.3, -0.2, 0.5};
  const Vec3 nan_p{kNaN, 0.0, 0.3};
  const Vec3 inf_p{0.3, -kInf, 0.3};
  const Quat two{0, 0, 0, 2};
  const Quat nan_q{1, 0, kNaN, 0};
  EXPECT_EQ(rg_controller_set_target(nullptr, 1.1, 0, other.data(), kDown.data()), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_controller_set_target(ctl.get(), 1.1, 0, nullptr, kDown.data()), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_set_target(ctl.get(), 1.1, 0, other.data(), nullptr), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_set_target(ctl.get(), 1.1, 0, nan_p.data(), kDown.data()), RG_ERR_NON_FINITE);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_set_target(ctl.get(), 1.1, 0, inf_p.data(), kDown.data()), RG_ERR_NON_FINITE);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_set_target(ctl.get(), 1.1, 0, other.data(), nan_q.data()), RG_ERR_NON_FINITE);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_set_target(ctl.get(), kNaN, 0, other.data(), kDown.data()), RG_ERR_NON_FINITE);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_set_target(ctl.get(), kInf, 0, other.data(), kDown.data()), RG_ERR_NON_FINITE);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_set_target(ctl.get(), 1.1, 0, other.data(), two.data()), RG_ERR_NON_UNIT_QUATERNION);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_set_target(ctl.get(), 0.5, 0, other.data(), kDown.data()), RG_ERR_OUT_OF_RANGE)
      << "a stamp older than the current target's must be refused";
  expect_error_then_cleared();

  update(1.0 + 1.0 / 60.0);
  const Vec3 goal1 = path_goal();
  EXPECT_NEAR(goal1[0], good[0], 1e-9) << "a rejected target replaced the last good one";
  EXPECT_NEAR(goal1[1], good[1], 1e-9);
  EXPECT_NEAR(goal1[2], good[2], 1e-9);
}

TEST_F(ControllerMisuse, ClearTargetReturnsToIdle) {
  const Vec3 good{0.45, 0.05, 0.35};
  ASSERT_EQ(rg_controller_set_target(ctl.get(), 0.0, 0, good.data(), kDown.data()), RG_OK);
  EXPECT_EQ(update(0.0).phase, RG_PHASE_APPROACHING);
  EXPECT_EQ(rg_controller_clear_target(nullptr), RG_ERR_NULL_POINTER);
  ASSERT_EQ(rg_controller_clear_target(ctl.get()), RG_OK);
  const auto out = update(1.0 / 60.0);
  EXPECT_EQ(out.phase, RG_PHASE_IDLE);
  EXPECT_EQ(out.stop_reason, RG_STOP_NO_TARGET);
  size_t n = 99;
  std::array<double, 3> one{};
  EXPECT_EQ(rg_controller_path_plus(ctl.get(), one.data(), 1, &n), RG_OK);
  EXPECT_EQ(n, 0u);
}

TEST_F(ControllerMisuse, TargetInARegisteredFrameIsExpressedInTheBase) {
  // base_T_cam: 1 m ahead, 0.5 m up, turned 90° about z.
  const Vec3 cam_p{1.0, 0.0, 0.5};
  const Quat cam_q{0.0, 0.0, std::sin(M_PI_4), std::cos(M_PI_4)};
  size_t cam = 0;
  ASSERT_EQ(rg_controller_add_frame(ctl.get(), "camera", cam_p.data(), cam_q.data(), &cam), RG_OK);
  const Vec3 in_cam{0.2, 0.4, -0.1};  // Rz(90°)·(0.2, 0.4, -0.1) = (-0.4, 0.2, -0.1)
  ASSERT_EQ(rg_controller_set_target(ctl.get(), 0.0, cam, in_cam.data(), kDown.data()), RG_OK);
  update(0.0);
  const Vec3 g = path_goal();
  EXPECT_NEAR(g[0], 0.6, 1e-12);
  EXPECT_NEAR(g[1], 0.2, 1e-12);
  EXPECT_NEAR(g[2], 0.4, 1e-12);
}

TEST(SixDof, ControllerAndInterpolatorTakeSixJointArrays) {
  auto j = panda_desc();
  j[6].kind = RG_JOINT_FIXED;
  rg_model *raw = nullptr;
  ASSERT_EQ(rg_model_new_from_joints(j.data(), j.size(), &raw), RG_OK);
  ModelPtr m(raw);
  auto ctl = make_controller(m.get());
  ASSERT_NE(ctl, nullptr);
  const std::array<double, 7> q7{0.0, -M_PI_4, 0.0, -3 * M_PI_4, 0.0, M_PI_2, 0.0};
  rg_interpolator *it_raw = nullptr;
  EXPECT_EQ(rg_interpolator_new(m.get(), nullptr, q7.data(), 7, &it_raw), RG_ERR_WRONG_LENGTH);
  ASSERT_EQ(rg_interpolator_new(m.get(), nullptr, q7.data(), 6, &it_raw), RG_OK);
  InterpolatorPtr it(it_raw);
  const Vec3 goal{0.45, 0.05, 0.35};
  ASSERT_EQ(rg_controller_set_target(ctl.get(), 0.0, 0, goal.data(), kDown.data()), RG_OK);
  rg_planner_output out = sentinel<rg_planner_output>();
  EXPECT_EQ(rg_controller_update(ctl.get(), 0.0, q7.data(), 7, nullptr, 0, &out), RG_ERR_WRONG_LENGTH);
  EXPECT_TRUE(is_sentinel(out));
  ASSERT_EQ(rg_controller_update(ctl.get(), 0.0, q7.data(), 6, nullptr, 0, &out), RG_OK)
      << rg_controller_last_error(ctl.get());
  EXPECT_EQ(out.dof, 6u);
  EXPECT_EQ(out.qd_setpoint_rad_s[6], 0.0) << "entries past dof must be 0";
  EXPECT_EQ(rg_interpolator_set_setpoint(it.get(), out.qd_setpoint_rad_s, 7, nullptr, 0), RG_ERR_WRONG_LENGTH);
  ASSERT_EQ(rg_interpolator_set_setpoint(it.get(), out.qd_setpoint_rad_s, 6, q7.data(), 6), RG_OK);
  std::array<double, 7> qd{};
  qd[6] = 42.0;
  EXPECT_EQ(rg_interpolator_sample(it.get(), qd.data(), 7, nullptr), RG_ERR_WRONG_LENGTH);
  ASSERT_EQ(rg_interpolator_sample(it.get(), qd.data(), 6, nullptr), RG_OK);
  EXPECT_EQ(qd[6], 42.0) << "sample wrote past n";
  std::array<double, 7> est{};
  EXPECT_EQ(rg_interpolator_position_estimate(it.get(), est.data(), 7), RG_ERR_WRONG_LENGTH);
  EXPECT_EQ(rg_interpolator_position_estimate(it.get(), est.data(), 6), RG_OK);
}

// ---------------------------------------------------------------------------------------
// Speed scale, stop/resume, callback.

TEST_F(ControllerMisuse, SpeedScaleOutsideZeroOneIsOutOfRange) {
  EXPECT_EQ(rg_controller_set_speed_scale(nullptr, 0.5), RG_ERR_NULL_POINTER);
  for (double bad : {1.5, -0.1, 1.0000001}) {
    EXPECT_EQ(rg_controller_set_speed_scale(ctl.get(), bad), RG_ERR_OUT_OF_RANGE) << bad;
    expect_error_then_cleared();
  }
  for (double bad : {-kInf, kInf}) {
    EXPECT_EQ(rg_controller_set_speed_scale(ctl.get(), bad), RG_ERR_NON_FINITE) << bad;
    expect_error_then_cleared();
  }
  EXPECT_EQ(rg_controller_set_speed_scale(ctl.get(), 0.0), RG_OK);
  EXPECT_EQ(rg_controller_set_speed_scale(ctl.get(), 1.0), RG_OK);
  EXPECT_EQ(rg_controller_set_speed_scale(ctl.get(), 0.25), RG_OK);
  // The scale in force is still 0.25: a target straight ahead moves at ≤ 0.25 × α_max.
  const Vec3 far{0.5, 0.3, 0.3};
  ASSERT_EQ(rg_controller_set_target(ctl.get(), 0.0, 0, far.data(), kDown.data()), RG_OK);
  EXPECT_LE(update(0.0).velocity_scale, 0.25);
}

TEST_F(ControllerMisuse, SpeedScaleNaNIsRefused) {
  // NaN is RG_ERR_NON_FINITE, and the scale in force is kept.
  ASSERT_EQ(rg_controller_set_speed_scale(ctl.get(), 0.25), RG_OK);
  EXPECT_EQ(rg_controller_set_speed_scale(ctl.get(), kNaN), RG_ERR_NON_FINITE);
  expect_error_then_cleared();
  const Vec3 far{0.5, 0.3, 0.3};
  ASSERT_EQ(rg_controller_set_target(ctl.get(), 0.0, 0, far.data(), kDown.data()), RG_OK);
  EXPECT_LE(update(0.0).velocity_scale, 0.25);
}

TEST_F(ControllerMisuse, RequestStopAndResume) {
  EXPECT_EQ(rg_controller_request_stop(nullptr), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_controller_resume(nullptr), RG_ERR_NULL_POINTER);
  const Vec3 good{0.45, 0.05, 0.35};
  ASSERT_EQ(rg_controller_set_target(ctl.get(), 0.0, 0, good.data(), kDown.data()), RG_OK);
  ASSERT_EQ(rg_controller_request_stop(ctl.get()), RG_OK);
  auto out = update(0.0);
  EXPECT_EQ(out.stop_reason, RG_STOP_REQUESTED);
  EXPECT_EQ(out.phase, RG_PHASE_STOPPING);
  ASSERT_EQ(rg_controller_resume(ctl.get()), RG_OK);
  out = update(1.0 / 60.0);
  EXPECT_EQ(out.stop_reason, RG_STOP_NONE);
  EXPECT_EQ(out.phase, RG_PHASE_APPROACHING);
}

TEST_F(ControllerMisuse, ClearanceCallbackNullHandleAndNullCallback) {
  int dummy = 0;
  auto cb = [](void *, const double *, size_t n, double *c) -> int32_t {
    for (size_t k = 0; k < n; ++k) c[k] = 0.0;  // blocked everywhere
    return 0;
  };
  EXPECT_EQ(rg_controller_set_clearance_callback(nullptr, cb, &dummy), RG_ERR_NULL_POINTER);
  ASSERT_EQ(rg_controller_set_clearance_callback(ctl.get(), cb, &dummy), RG_OK);
  const Vec3 good{0.45, 0.05, 0.35};
  ASSERT_EQ(rg_controller_set_target(ctl.get(), 0.0, 0, good.data(), kDown.data()), RG_OK);
  auto out = update(0.0);
  EXPECT_TRUE(out.blocked);
  EXPECT_EQ(out.stop_reason, RG_STOP_OBSTACLE_ON_PATH);
  // A NULL callback means "no obstacles".
  ASSERT_EQ(rg_controller_set_clearance_callback(ctl.get(), nullptr, nullptr), RG_OK);
  out = update(1.0 / 60.0);
  EXPECT_FALSE(out.blocked);
  EXPECT_EQ(out.min_clearance_m, kInf);
}

// ---------------------------------------------------------------------------------------
// rg_controller_update.

TEST_F(ControllerMisuse, UpdateRefusesBadArgumentsAndLeavesTheOutputUntouched) {
  const Vec3 good{0.45, 0.05, 0.35};
  ASSERT_EQ(rg_controller_set_target(ctl.get(), 0.0, 0, good.data(), kDown.data()), RG_OK);
  std::array<double, 8> q8{};
  std::copy(kQReady.begin(), kQReady.end(), q8.begin());
  std::array<double, 8> qd8{};
  rg_planner_output out = sentinel<rg_planner_output>();

  EXPECT_EQ(rg_controller_update(nullptr, 0.0, q8.data(), 7, nullptr, 0, &out), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_controller_update(ctl.get(), 0.0, nullptr, 7, nullptr, 0, &out), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_update(ctl.get(), 0.0, q8.data(), 7, nullptr, 0, nullptr), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  for (size_t n : {0u, 6u, 8u}) {
    EXPECT_EQ(rg_controller_update(ctl.get(), 0.0, q8.data(), n, nullptr, 0, &out), RG_ERR_WRONG_LENGTH) << n;
    expect_error_then_cleared();
    EXPECT_EQ(rg_controller_update(ctl.get(), 0.0, q8.data(), 7, qd8.data(), n, &out), RG_ERR_WRONG_LENGTH) << n;
    expect_error_then_cleared();
  }
  for (double bad : {kNaN, kInf, -kInf}) {
    EXPECT_EQ(rg_controller_update(ctl.get(), bad, q8.data(), 7, nullptr, 0, &out), RG_ERR_NON_FINITE);
    expect_error_then_cleared();
    auto q = q8;
    q[2] = bad;
    EXPECT_EQ(rg_controller_update(ctl.get(), 0.0, q.data(), 7, nullptr, 0, &out), RG_ERR_NON_FINITE);
    expect_error_then_cleared();
    auto qd = qd8;
    qd[6] = bad;
    EXPECT_EQ(rg_controller_update(ctl.get(), 0.0, q8.data(), 7, qd.data(), 7, &out), RG_ERR_NON_FINITE);
    expect_error_then_cleared();
  }
  EXPECT_TRUE(is_sentinel(out)) << "a failed rg_controller_update wrote *output";

  // The time may repeat but not go back.
  ASSERT_EQ(rg_controller_update(ctl.get(), 1.0, q8.data(), 7, qd8.data(), 7, &out), RG_OK);
  EXPECT_EQ(last_error(), "");
  ASSERT_EQ(rg_controller_update(ctl.get(), 1.0, q8.data(), 7, nullptr, 7, &out), RG_OK);
  out = sentinel<rg_planner_output>();
  EXPECT_EQ(rg_controller_update(ctl.get(), 1.0 - 1e-6, q8.data(), 7, nullptr, 0, &out), RG_ERR_OUT_OF_RANGE);
  expect_error_then_cleared();
  EXPECT_TRUE(is_sentinel(out));
  // The refused (backward) call changed nothing: the next forward one succeeds.
  EXPECT_EQ(rg_controller_update(ctl.get(), 1.0 + 1.0 / 60.0, q8.data(), 7, nullptr, 0, &out), RG_OK);
  EXPECT_EQ(out.dof, 7u);
}

TEST_F(ControllerMisuse, StepRefusesBadInputsAppliesNoneOfThemAndLeavesTheOutputUntouched) {
  std::array<double, 8> q8{};
  std::copy(kQReady.begin(), kQReady.end(), q8.begin());
  const Vec3 goal{0.45, 0.05, 0.35};
  rg_cycle_input good = sentinel<rg_cycle_input>();
  ASSERT_EQ(rg_cycle_input_init(&good), RG_OK);
  EXPECT_EQ(good.struct_size, sizeof(rg_cycle_input));
  EXPECT_TRUE(good.has_target == 0 && good.has_gripper_state == 0 && good.has_external_force == 0 &&
              good.has_speed_scale == 0 && good.q_rad == nullptr && good.qd_rad_s == nullptr);
  good.t_s = 1.0;
  good.q_rad = q8.data();
  good.n_q = 7;
  good.has_target = 1;
  good.target_stamp_s = 1.0;
  std::copy(goal.begin(), goal.end(), good.target_frame_T_goal_position_m);
  std::copy(kDown.begin(), kDown.end(), good.target_frame_T_goal_quat_xyzw);
  good.has_gripper_state = 1;
  good.gripper_state.stamp_s = 1.0;
  good.gripper_state.width_m = 0.08;
  good.has_external_force = 1;
  good.external_force.stamp_s = 1.0;
  good.has_speed_scale = 1;
  good.speed_scale = 0.5;
  rg_planner_output out = sentinel<rg_planner_output>();

  EXPECT_EQ(rg_controller_step(nullptr, &good, &out), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_controller_step(ctl.get(), nullptr, &out), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_controller_step(ctl.get(), &good, nullptr), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_cycle_input_init(nullptr), RG_ERR_NULL_POINTER);
  struct Case {
    const char *what;  // also a part of the expected message
    rg_status status;
    void (*edit)(rg_cycle_input &);
  };
  const Case cases[] = {
      {"struct_size", RG_ERR_INCOMPATIBLE_STRUCT, [](rg_cycle_input &i) { i.struct_size = 0; }},
      {"struct_size", RG_ERR_INCOMPATIBLE_STRUCT, [](rg_cycle_input &i) { i.struct_size -= 8; }},
      {"struct_size", RG_ERR_INCOMPATIBLE_STRUCT, [](rg_cycle_input &i) { i.struct_size = size_t{1} << 40; }},
      {"rg_cycle_input.has_target", RG_ERR_OUT_OF_RANGE, [](rg_cycle_input &i) { i.has_target = 2; }},
      {"rg_cycle_input.has_gripper_state", RG_ERR_OUT_OF_RANGE, [](rg_cycle_input &i) { i.has_gripper_state = 0x80; }},
      {"rg_cycle_input.has_external_force", RG_ERR_OUT_OF_RANGE, [](rg_cycle_input &i) { i.has_external_force = 2; }},
      {"rg_cycle_input.has_speed_scale", RG_ERR_OUT_OF_RANGE, [](rg_cycle_input &i) { i.has_speed_scale = 0xff; }},
      {"rg_gripper_state.moving", RG_ERR_OUT_OF_RANGE, [](rg_cycle_input &i) { i.gripper_state.moving = 2; }},
      {"q_rad", RG_ERR_NULL_POINTER, [](rg_cycle_input &i) { i.q_rad = nullptr; }},
      {"q_rad", RG_ERR_WRONG_LENGTH, [](rg_cycle_input &i) { i.n_q = 8; }},
      {"qd_rad_s", RG_ERR_WRONG_LENGTH, [](rg_cycle_input &i) { i.qd_rad_s = i.q_rad, i.n_qd = 6; }},
      {"t_s", RG_ERR_NON_FINITE, [](rg_cycle_input &i) { i.t_s = kNaN; }},
      {"stamp_s", RG_ERR_NON_FINITE, [](rg_cycle_input &i) { i.target_stamp_s = kInf; }},
      {"position_m", RG_ERR_NON_FINITE, [](rg_cycle_input &i) { i.target_frame_T_goal_position_m[1] = kNaN; }},
      {"norm", RG_ERR_NON_UNIT_QUATERNION, [](rg_cycle_input &i) { i.target_frame_T_goal_quat_xyzw[3] = 2.0; }},
      {"frame", RG_ERR_UNKNOWN_FRAME, [](rg_cycle_input &i) { i.target_frame_id = 5; }},
      {"gripper width_m", RG_ERR_NON_FINITE, [](rg_cycle_input &i) { i.gripper_state.width_m = kNaN; }},
      {"base_force_n", RG_ERR_NON_FINITE, [](rg_cycle_input &i) { i.external_force.base_force_n[2] = kNaN; }},
      {"base_force_n", RG_ERR_OUT_OF_RANGE, [](rg_cycle_input &i) { i.external_force.base_force_n[0] = 2e4; }},
      {"speed scale", RG_ERR_NON_FINITE, [](rg_cycle_input &i) { i.speed_scale = kNaN; }},
      {"speed scale", RG_ERR_OUT_OF_RANGE, [](rg_cycle_input &i) { i.speed_scale = -0.1; }},
  };
  for (const Case &c : cases) {
    rg_cycle_input bad = good;
    c.edit(bad);
    EXPECT_EQ(rg_controller_step(ctl.get(), &bad, &out), c.status) << c.what;
    EXPECT_NE(last_error().find(c.what), std::string::npos) << c.what << ": " << last_error();
    expect_error_then_cleared();
  }
  EXPECT_TRUE(is_sentinel(out)) << "a failed rg_controller_step wrote *output";
  // None of the refused inputs was applied (no target, the clock not advanced): idle at t = 0.5.
  rg_cycle_input idle{};
  ASSERT_EQ(rg_cycle_input_init(&idle), RG_OK);
  idle.t_s = 0.5;
  idle.q_rad = q8.data();
  idle.n_q = 7;
  ASSERT_EQ(rg_controller_step(ctl.get(), &idle, &out), RG_OK) << last_error();
  EXPECT_EQ(out.phase, RG_PHASE_IDLE);
  EXPECT_EQ(out.stop_reason, RG_STOP_NO_TARGET);
  ASSERT_EQ(rg_controller_step(ctl.get(), &good, &out), RG_OK) << last_error();
  EXPECT_NE(out.phase, RG_PHASE_IDLE);
  EXPECT_LE(out.velocity_scale, 0.5);
}

// ---------------------------------------------------------------------------------------
// Path copies.

TEST_F(ControllerMisuse, PathCopyReportsTheNeededSizeWhenTheBufferIsTooSmall) {
  Q q = kQReady;
  ASSERT_NO_FATAL_FAILURE(move_toward_a_far_target(q));
  for (bool plus : {true, false}) {
    auto copy = plus ? rg_controller_path_plus : rg_controller_path_minus;
    SCOPED_TRACE(plus ? "path_plus" : "path_minus");
    size_t needed = 0;
    std::vector<double> none;
    // Size query: NULL buffer, capacity 0.
    ASSERT_EQ(copy(ctl.get(), nullptr, 0, &needed), RG_ERR_BUFFER_TOO_SMALL);
    ASSERT_GE(needed, 2u);
    expect_error_then_cleared();

    std::vector<double> small(3 * (needed - 1), kNaN);
    size_t n = 0;
    EXPECT_EQ(copy(ctl.get(), small.data(), needed - 1, &n), RG_ERR_BUFFER_TOO_SMALL);
    EXPECT_EQ(n, needed);
    for (double v : small) EXPECT_TRUE(std::isnan(v)) << "nothing may be copied into a too-small buffer";
    expect_error_then_cleared();

    EXPECT_EQ(copy(nullptr, small.data(), needed - 1, &n), RG_ERR_NULL_POINTER);
    EXPECT_EQ(copy(ctl.get(), small.data(), needed - 1, nullptr), RG_ERR_NULL_POINTER);
    expect_error_then_cleared();
    EXPECT_EQ(copy(ctl.get(), nullptr, needed, &n), RG_ERR_NULL_POINTER);
    expect_error_then_cleared();

    // Exact capacity and a larger one give the same points; the tail is untouched.
    std::vector<double> exact(3 * needed, kNaN), large(3 * (needed + 5), kNaN);
    size_t n1 = 0, n2 = 0;
    ASSERT_EQ(copy(ctl.get(), exact.data(), needed, &n1), RG_OK);
    ASSERT_EQ(copy(ctl.get(), large.data(), needed + 5, &n2), RG_OK);
    EXPECT_EQ(n1, needed);
    EXPECT_EQ(n2, needed);
    for (size_t k = 0; k < 3 * needed; ++k) {
      EXPECT_TRUE(std::isfinite(exact[k]));
      EXPECT_EQ(exact[k], large[k]);
    }
    for (size_t k = 3 * needed; k < large.size(); ++k) EXPECT_TRUE(std::isnan(large[k]));
  }
}

// Sizes whose byte count overflows are errors, never a wrapped computation, a
// panic (which would poison the controller) or output on stderr.
TEST_F(ControllerMisuse, OverflowingSizesAreErrorsAndWriteNothingToStderr) {
  Q q = kQReady;
  ASSERT_NO_FATAL_FAILURE(move_toward_a_far_target(q));
  const size_t kMax = std::numeric_limits<size_t>::max();
  std::vector<double> buf(3 * 1024, kNaN);
  const std::string err = stderr_during([&] {
    for (bool plus : {true, false}) {
      auto copy = plus ? rg_controller_path_plus : rg_controller_path_minus;
      SCOPED_TRACE(plus ? "path_plus" : "path_minus");
      for (size_t capacity : {kMax / 3 + 1, kMax, kMax / 24 + 1}) {
        size_t n = 777;
        EXPECT_EQ(copy(ctl.get(), buf.data(), capacity, &n), RG_ERR_OUT_OF_RANGE) << capacity;
        EXPECT_EQ(n, 777u) << "a failed call wrote *n_points";
        EXPECT_TRUE(last_error().find("capacity") != std::string::npos ||
                    last_error().find("points_xyz_m") != std::string::npos)
            << last_error();
      }
      size_t n = 0;
      EXPECT_EQ(copy(ctl.get(), buf.data(), 1024, &n), RG_OK) << "the controller was poisoned";
      EXPECT_GT(n, 0u);
    }
    rg_planner_output out = sentinel<rg_planner_output>();
    EXPECT_EQ(rg_controller_update(ctl.get(), 1.0, q.data(), kMax, q.data(), kMax, &out), RG_ERR_WRONG_LENGTH);
    EXPECT_TRUE(is_sentinel(out));
    std::vector<rg_joint_desc> joints(10);
    for (size_t n : {kMax, kMax / sizeof(rg_joint_desc) + 1, size_t{257}}) {
      rg_model *m = handle_sentinel<rg_model>();
      EXPECT_EQ(rg_model_new_from_joints(joints.data(), n, &m), RG_ERR_OUT_OF_RANGE) << n;
      EXPECT_EQ(m, handle_sentinel<rg_model>());
    }
    double pos[3], quat[4], jac[42];
    EXPECT_EQ(rg_model_forward_kinematics(model.get(), q.data(), 7, pos, quat, nullptr, jac, kMax),
              RG_ERR_WRONG_LENGTH);
  });
  EXPECT_EQ(err, "") << "the library wrote to stderr";
}

TEST_F(ControllerMisuse, PathCopyOfAnEmptyPathWithNoBuffer) {
  // Before any target both paths are empty. A size query (NULL, 0) then answers 0 points:
  // the needed size is 0 and nothing is copied.
  for (bool plus : {true, false}) {
    auto copy = plus ? rg_controller_path_plus : rg_controller_path_minus;
    SCOPED_TRACE(plus ? "path_plus" : "path_minus");
    std::array<double, 3> one{};
    size_t n = 99;
    ASSERT_EQ(copy(ctl.get(), one.data(), 1, &n), RG_OK);
    EXPECT_EQ(n, 0u);
    n = 99;
    EXPECT_EQ(copy(ctl.get(), nullptr, 0, &n), RG_OK);
    EXPECT_EQ(n, 0u);
  }
}

// ---------------------------------------------------------------------------------------
// Interpolator.

TEST(InterpolatorConstruction, BadArgumentsAreRefusedAndOutIsUntouched) {
  auto model = make_panda();
  std::array<double, 8> q8{};
  std::copy(kQReady.begin(), kQReady.end(), q8.begin());
  rg_interpolator *out = handle_sentinel<rg_interpolator>();
  EXPECT_EQ(rg_interpolator_new(nullptr, nullptr, q8.data(), 7, &out), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_interpolator_new(model.get(), nullptr, nullptr, 7, &out), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_interpolator_new(model.get(), nullptr, q8.data(), 7, nullptr), RG_ERR_NULL_POINTER);
  for (size_t n : {0u, 6u, 8u})
    EXPECT_EQ(rg_interpolator_new(model.get(), nullptr, q8.data(), n, &out), RG_ERR_WRONG_LENGTH) << n;
  for (double bad : {kNaN, kInf}) {
    auto q = q8;
    q[0] = bad;
    EXPECT_EQ(rg_interpolator_new(model.get(), nullptr, q.data(), 7, &out), RG_ERR_NON_FINITE);
  }
  EXPECT_EQ(out, handle_sentinel<rg_interpolator>());
}

TEST_F(InterpolatorMisuse, SetSetpointRefusesBadArguments) {
  std::array<double, 8> qd{};
  std::array<double, 8> q{};
  std::copy(kQReady.begin(), kQReady.end(), q.begin());
  EXPECT_EQ(rg_interpolator_set_setpoint(nullptr, qd.data(), 7, nullptr, 0), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_interpolator_set_setpoint(it.get(), nullptr, 7, nullptr, 0), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  for (size_t n : {0u, 6u, 8u}) {
    EXPECT_EQ(rg_interpolator_set_setpoint(it.get(), qd.data(), n, nullptr, 0), RG_ERR_WRONG_LENGTH) << n;
    expect_error_then_cleared();
    EXPECT_EQ(rg_interpolator_set_setpoint(it.get(), qd.data(), 7, q.data(), n), RG_ERR_WRONG_LENGTH) << n;
    expect_error_then_cleared();
  }
  for (double bad : {kNaN, kInf, -kInf}) {
    auto v = qd;
    v[3] = bad;
    EXPECT_EQ(rg_interpolator_set_setpoint(it.get(), v.data(), 7, nullptr, 0), RG_ERR_NON_FINITE);
    expect_error_then_cleared();
    auto qq = q;
    qq[5] = bad;
    EXPECT_EQ(rg_interpolator_set_setpoint(it.get(), qd.data(), 7, qq.data(), 7), RG_ERR_NON_FINITE);
    expect_error_then_cleared();
  }
  // A refused measured position did not resynchronise the estimate.
  Q est{};
  ASSERT_EQ(rg_interpolator_position_estimate(it.get(), est.data(), 7), RG_OK);
  EXPECT_EQ(est, kQReady);
  EXPECT_EQ(rg_interpolator_set_setpoint(it.get(), qd.data(), 7, nullptr, 0), RG_OK);
  EXPECT_EQ(rg_interpolator_set_setpoint(it.get(), qd.data(), 7, q.data(), 7), RG_OK);
}

TEST_F(InterpolatorMisuse, SampleRefusesBadArgumentsAndLeavesOutputsUntouched) {
  auto out = sentinel<std::array<double, 8>>();
  rg_stream_state state = sentinel<rg_stream_state>();
  EXPECT_EQ(rg_interpolator_sample(nullptr, out.data(), 7, &state), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_interpolator_sample(it.get(), nullptr, 7, &state), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  for (size_t n : {0u, 6u, 8u}) {
    EXPECT_EQ(rg_interpolator_sample(it.get(), out.data(), n, &state), RG_ERR_WRONG_LENGTH) << n;
    expect_error_then_cleared();
  }
  EXPECT_TRUE(is_sentinel(out));
  EXPECT_TRUE(is_sentinel(state));
  // The state pointer is optional.
  EXPECT_EQ(rg_interpolator_sample(it.get(), out.data(), 7, nullptr), RG_OK);
  EXPECT_EQ(rg_interpolator_sample(it.get(), out.data(), 7, &state), RG_OK);
  EXPECT_EQ(state, RG_STREAM_STOPPED) << "a new stream is at rest";
  for (int i = 0; i < 7; ++i) EXPECT_EQ(out[i], 0.0);
}

TEST_F(InterpolatorMisuse, PositionEstimateAndStopWithBadArguments) {
  auto q = sentinel<std::array<double, 8>>();
  EXPECT_EQ(rg_interpolator_position_estimate(nullptr, q.data(), 7), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_interpolator_position_estimate(it.get(), nullptr, 7), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  for (size_t n : {0u, 6u, 8u}) {
    EXPECT_EQ(rg_interpolator_position_estimate(it.get(), q.data(), n), RG_ERR_WRONG_LENGTH) << n;
    expect_error_then_cleared();
  }
  EXPECT_TRUE(is_sentinel(q));
  EXPECT_EQ(rg_interpolator_request_stop(nullptr), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_interpolator_request_stop(it.get()), RG_OK);
}

TEST_F(InterpolatorMisuse, RestartWithBadArguments) {
  const std::array<double, 7> q{0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785};
  std::array<double, 7> qd{0.1, -0.1, 0.1, -0.1, 0.1, -0.1, 0.1};
  EXPECT_EQ(rg_interpolator_restart(nullptr, q.data(), 7, qd.data(), 7), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_interpolator_restart(it.get(), nullptr, 7, qd.data(), 7), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  EXPECT_EQ(rg_interpolator_restart(it.get(), q.data(), 7, nullptr, 7), RG_ERR_NULL_POINTER);
  expect_error_then_cleared();
  for (size_t n : {0u, 6u, 8u}) {
    EXPECT_EQ(rg_interpolator_restart(it.get(), q.data(), n, qd.data(), 7), RG_ERR_WRONG_LENGTH) << n;
    expect_error_then_cleared();
    EXPECT_EQ(rg_interpolator_restart(it.get(), q.data(), 7, qd.data(), n), RG_ERR_WRONG_LENGTH) << n;
    expect_error_then_cleared();
  }
  qd[4] = kNaN;
  EXPECT_EQ(rg_interpolator_restart(it.get(), q.data(), 7, qd.data(), 7), RG_ERR_NON_FINITE);
  expect_error_then_cleared();
  qd[4] = 100.0;  // beyond joint 5's velocity limit
  EXPECT_EQ(rg_interpolator_restart(it.get(), q.data(), 7, qd.data(), 7), RG_ERR_OUT_OF_RANGE);
  expect_error_then_cleared();
  // Refusals left the stream at rest; a valid restart continues from the given velocity.
  std::array<double, 7> out{};
  rg_stream_state state = RG_STREAM_TRACKING;
  ASSERT_EQ(rg_interpolator_sample(it.get(), out.data(), 7, &state), RG_OK);
  EXPECT_EQ(state, RG_STREAM_STOPPED);
  qd[4] = 0.1;
  ASSERT_EQ(rg_interpolator_restart(it.get(), q.data(), 7, qd.data(), 7), RG_OK);
  ASSERT_EQ(rg_interpolator_sample(it.get(), out.data(), 7, &state), RG_OK);
  EXPECT_EQ(state, RG_STREAM_RAMPING_DOWN);
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(out[i], qd[i], 0.01) << i;  // one jerk-limited step away, not 0
}

// ---------------------------------------------------------------------------------------
// Free helpers.

TEST(InteractionCylinder, SpeedScaleValuesAndRefusals) {
  const rg_interaction_cylinder cyl{{0.5, 0.0, 0.0}, 0.1, 1.0};
  const Vec3 inside{0.5, 0.0, 0.3}, far{0.5, 1.0, 0.3}, half{0.5, 0.25, 0.3};
  double s = -1;
  ASSERT_EQ(rg_interaction_cylinder_speed_scale(&cyl, inside.data(), 0.3, 0.5, &s), RG_OK);
  EXPECT_DOUBLE_EQ(s, 0.5);
  ASSERT_EQ(rg_interaction_cylinder_speed_scale(&cyl, far.data(), 0.3, 0.5, &s), RG_OK);
  EXPECT_DOUBLE_EQ(s, 1.0);
  ASSERT_EQ(rg_interaction_cylinder_speed_scale(&cyl, half.data(), 0.3, 0.5, &s), RG_OK);
  EXPECT_NEAR(s, 0.75, 1e-12);  // 0.15 m from the surface, half of the slow distance

  s = -7.0;
  EXPECT_EQ(rg_interaction_cylinder_speed_scale(nullptr, far.data(), 0.3, 0.5, &s), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_interaction_cylinder_speed_scale(&cyl, nullptr, 0.3, 0.5, &s), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_interaction_cylinder_speed_scale(&cyl, far.data(), 0.3, 0.5, nullptr), RG_ERR_NULL_POINTER);
  const Vec3 nan_p{kNaN, 0, 0};
  EXPECT_EQ(rg_interaction_cylinder_speed_scale(&cyl, nan_p.data(), 0.3, 0.5, &s), RG_ERR_NON_FINITE);
  EXPECT_EQ(rg_interaction_cylinder_speed_scale(&cyl, far.data(), kInf, 0.5, &s), RG_ERR_NON_FINITE);
  EXPECT_EQ(rg_interaction_cylinder_speed_scale(&cyl, far.data(), 0.3, kNaN, &s), RG_ERR_NON_FINITE);
  rg_interaction_cylinder bad = cyl;
  bad.radius_m = -0.1;
  EXPECT_EQ(rg_interaction_cylinder_speed_scale(&bad, far.data(), 0.3, 0.5, &s), RG_ERR_OUT_OF_RANGE);
  bad = cyl;
  bad.height_m = kNaN;
  EXPECT_EQ(rg_interaction_cylinder_speed_scale(&bad, far.data(), 0.3, 0.5, &s), RG_ERR_NON_FINITE);
  EXPECT_EQ(rg_interaction_cylinder_speed_scale(&cyl, far.data(), -0.3, 0.5, &s), RG_ERR_OUT_OF_RANGE);
  EXPECT_EQ(rg_interaction_cylinder_speed_scale(&cyl, far.data(), 0.3, 1.5, &s), RG_ERR_OUT_OF_RANGE);
  EXPECT_EQ(rg_interaction_cylinder_speed_scale(&cyl, far.data(), 0.3, -0.5, &s), RG_ERR_OUT_OF_RANGE);
  EXPECT_EQ(s, -7.0);
}

TEST(RotationToQuaternion, RoundTripAndRefusals) {
  auto model = make_panda();
  Vec3 p{};
  Quat q{};
  Mat3 r{};
  Q conf = kQReady;
  conf[0] = 0.4;
  conf[6] = -1.1;
  ASSERT_EQ(rg_model_forward_kinematics(model.get(), conf.data(), 7, p.data(), q.data(), r.data(), nullptr, 0), RG_OK);
  Quat q2{};
  ASSERT_EQ(rg_rotation_to_quaternion(r.data(), q2.data()), RG_OK);
  const double dot = q[0] * q2[0] + q[1] * q2[1] + q[2] * q2[2] + q[3] * q2[3];
  EXPECT_NEAR(std::fabs(dot), 1.0, 1e-12);
  const Mat3 back = quat_to_matrix(q2);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(back[k], r[k], 1e-12);

  auto out = sentinel<Quat>();
  EXPECT_EQ(rg_rotation_to_quaternion(nullptr, out.data()), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_rotation_to_quaternion(r.data(), nullptr), RG_ERR_NULL_POINTER);
  Mat3 bad = r;
  bad[4] = kNaN;
  EXPECT_EQ(rg_rotation_to_quaternion(bad.data(), out.data()), RG_ERR_NON_FINITE);
  bad = r;
  bad[0] *= 1.01;  // not orthonormal
  EXPECT_EQ(rg_rotation_to_quaternion(bad.data(), out.data()), RG_ERR_OUT_OF_RANGE);
  const Mat3 reflection{1, 0, 0, 0, 1, 0, 0, 0, -1};
  EXPECT_EQ(rg_rotation_to_quaternion(reflection.data(), out.data()), RG_ERR_OUT_OF_RANGE);
  const Mat3 zero{};
  EXPECT_EQ(rg_rotation_to_quaternion(zero.data(), out.data()), RG_ERR_OUT_OF_RANGE);
  EXPECT_TRUE(is_sentinel(out));
}

// ---------------------------------------------------------------------------------------
// Lifetimes the API allows.

TEST(Lifetimes, ControllerAndInterpolatorOutliveTheirModel) {
  rg_model *m = nullptr;
  ASSERT_EQ(rg_model_new_panda(&m), RG_OK);
  rg_controller *c = nullptr;
  rg_interpolator *it = nullptr;
  rg_config paper = default_config();
  paper.pick_enabled = false;  // one target at t = 0: the paper's approach to it
  ASSERT_EQ(rg_controller_new(m, &paper, &c), RG_OK);
  ASSERT_EQ(rg_interpolator_new(m, nullptr, kQReady.data(), 7, &it), RG_OK);
  // Reference tool position from the model before it goes away.
  Vec3 tool0{};
  Quat quat0{};
  ASSERT_EQ(rg_model_forward_kinematics(m, kQReady.data(), 7, tool0.data(), quat0.data(), nullptr, nullptr, 0), RG_OK);
  rg_model_free(m);  // the controller and the interpolator keep their own copies
  m = nullptr;

  const Vec3 goal{tool0[0] + 0.1, tool0[1] + 0.05, tool0[2] - 0.1};
  ASSERT_EQ(rg_controller_set_target(c, 0.0, 0, goal.data(), kDown.data()), RG_OK);
  Q q = kQReady;
  Q qd{};
  rg_planner_output out{};
  double first_distance = -1;
  for (int k = 0; k < 120; ++k) {
    ASSERT_EQ(rg_controller_update(c, k / 60.0, q.data(), 7, nullptr, 0, &out), RG_OK) << rg_controller_last_error(c);
    if (k == 0) {
      first_distance = out.distance_to_target_m;
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(out.base_T_tool_position_m[i], tool0[i], 1e-12);
    }
    ASSERT_EQ(rg_interpolator_set_setpoint(it, out.qd_setpoint_rad_s, 7, q.data(), 7), RG_OK);
    const int samples = (k % 3 == 2) ? 16 : 17;
    for (int s = 0; s < samples; ++s) {
      ASSERT_EQ(rg_interpolator_sample(it, qd.data(), 7, nullptr), RG_OK);
      for (int i = 0; i < 7; ++i) q[i] += qd[i] * 1e-3;
    }
  }
  EXPECT_LT(out.distance_to_target_m, 0.25 * first_distance) << "the controller did not approach the target";
  rg_interpolator_free(it);
  rg_controller_free(c);
}

TEST(Lifetimes, ManyHandlesCreatedAndFreedInALoop) {
  for (int k = 0; k < 300; ++k) {
    rg_model *m = nullptr;
    ASSERT_EQ(rg_model_new_panda(&m), RG_OK);
    rg_controller *c = nullptr;
    ASSERT_EQ(rg_controller_new(m, nullptr, &c), RG_OK);
    rg_interpolator *it = nullptr;
    ASSERT_EQ(rg_interpolator_new(m, nullptr, kQReady.data(), 7, &it), RG_OK);
    auto j = panda_desc();
    rg_model *m2 = nullptr;
    ASSERT_EQ(rg_model_new_from_joints(j.data(), j.size(), &m2), RG_OK);
    size_t id = 0;
    const Vec3 p{0.01 * k, 0, 0};  // within MAX_POSITION_M (10 m) of the base
    ASSERT_EQ(rg_controller_add_frame(c, ("frame_" + std::to_string(k)).c_str(), p.data(), kIdentity.data(), &id),
              RG_OK);
    // Leave an error in each handle's buffer before freeing it.
    EXPECT_EQ(rg_controller_frame_id(c, "nope", &id), RG_ERR_UNKNOWN_FRAME);
    EXPECT_EQ(rg_model_dof(m2, nullptr), RG_ERR_NULL_POINTER);
    EXPECT_EQ(rg_interpolator_sample(it, nullptr, 7, nullptr), RG_ERR_NULL_POINTER);
    if (k % 2 == 0) {
      rg_model_free(m);  // before its dependants, every other round
      rg_controller_free(c);
    } else {
      rg_controller_free(c);
      rg_model_free(m);
    }
    rg_interpolator_free(it);
    rg_model_free(m2);
  }
}

TEST(Lifetimes, LastErrorIsPerHandle) {
  auto m1 = make_panda();
  auto m2 = make_panda();
  EXPECT_EQ(rg_model_dof(m1.get(), nullptr), RG_ERR_NULL_POINTER);
  EXPECT_STRNE(rg_model_last_error(m1.get()), "");
  EXPECT_STREQ(rg_model_last_error(m2.get()), "");
}
