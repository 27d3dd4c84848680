// reactive_grasp.hpp under strict C++17 (-Wall -Wextra -Werror -pedantic), with the Eigen
// overloads when Eigen is found, and a run-time check of the wrapper's own logic: exceptions
// and Results carrying the C status and message, the clearance trampoline (no exception
// crosses the C boundary), moves, the path helpers. Run by ctest as `hpp_wrapper`.
#include <reactive_grasp.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <stdexcept>

#if defined(RG_EXPECT_EIGEN) && !defined(REACTIVE_GRASP_WITH_EIGEN)
#error "Eigen is on the include path but reactive_grasp.hpp did not enable its overloads"
#endif

namespace rg = reactive_grasp;

namespace {
int failures = 0;

void expect(bool ok, const char* what, int line) {
  if (!ok) {
    std::fprintf(stderr, "check_hpp.cpp:%d: FAILED: %s\n", line, what);
    ++failures;
  }
}
#define EXPECT(cond) expect((cond), #cond, __LINE__)

template <class F>
rg_status thrown_code(F&& f) {
  try {
    f();
  } catch (const rg::Error& e) {
    EXPECT(std::strlen(e.what()) > 0);
    EXPECT(std::strlen(e.message()) > 0);
    return e.code();
  }
  return RG_OK;
}

rg::Pose goal_near_ready(rg::Model& model) {
  rg::Pose base_T_goal = model.forward_kinematics(rg::panda_q_ready_rad).base_T_tool;
  base_T_goal.position_m[0] += 0.1;
  return base_T_goal;
}
}  // namespace

// The real-time methods never throw.
static_assert(noexcept(std::declval<rg::Interpolator&>().sample(std::declval<rg::Span<double>>())), "sample");
static_assert(noexcept(std::declval<rg::Interpolator&>().set_setpoint(std::declval<rg::Span<const double>>())),
              "set_setpoint");
static_assert(!std::is_copy_constructible<rg::Controller>::value && std::is_move_constructible<rg::Controller>::value,
              "move-only handles");
static_assert(std::is_trivially_copyable<rg::Status>::value, "Status never allocates");

int main() {
  EXPECT(rg::abi_compatible());

  // Model, kinematics, errors as exceptions and as Status.
  rg::Model model = rg::Model::panda();
  EXPECT(model.dof() == 7);
  const rg::JointLimits limits = model.limits();
  EXPECT(limits.dof == 7 && limits.qd_max_rad_s[0] > 0.0);
  // The wrapper's compile-time ready pose is the library's (rg_panda_q_ready), bit for bit.
  double q_lib[7] = {};
  EXPECT(rg_panda_q_ready(q_lib, 7) == RG_OK);
  for (int i = 0; i < 7; ++i) EXPECT(q_lib[i] == rg::panda_q_ready_rad[i]);
  const rg::Kinematics kin = model.forward_kinematics(rg::panda_q_ready_rad);
  EXPECT(kin.dof == 7 && std::abs(kin.base_T_tool.position_m[0]) > 0.1);
  const double q6[6] = {0, 0, 0, 0, 0, 0};
  EXPECT(thrown_code([&] { (void)model.forward_kinematics(q6); }) == RG_ERR_WRONG_LENGTH);
  rg::Kinematics untouched;
  const rg::Status s = model.try_forward_kinematics(q6, untouched);
  EXPECT(!s.ok() && s.code() == RG_ERR_WRONG_LENGTH && std::strstr(s.message(), "q_rad") != nullptr);
  EXPECT(untouched.dof == 0);
  EXPECT(model.try_forward_kinematics(rg::panda_q_ready_rad, untouched).ok() && untouched.dof == 7);
  EXPECT(std::strcmp(rg::Status().message(), "") == 0);

  // Constructors: Result, and an invalid configuration.
  rg::Config bad;
  bad.alpha_max_m_s = -1.0;
  auto refused = rg::Controller::create(model, &bad);
  EXPECT(!refused.ok() && refused.code() == RG_ERR_INVALID_CONFIG && std::strlen(refused.message()) > 0);
  EXPECT(thrown_code([&] { (void)refused.value(); }) == RG_ERR_INVALID_CONFIG);
  EXPECT(thrown_code([&] { rg::Controller c(model, bad); }) == RG_ERR_INVALID_CONFIG);

  // Controller: frames, Result<FrameId>, set_config round trip.
  rg::Controller controller(model);
  controller.set_base_frame_name("panda_link0");
  EXPECT(controller.frame_id("panda_link0") == rg::base_frame);
  const rg::FrameId table = controller.add_frame("table", rg::Pose{{{0.5, 0.0, 0.0}}, {{0.0, 0.0, 0.0, 1.0}}});
  EXPECT(table != rg::base_frame && controller.frame_id("table") == table);
  auto missing = controller.try_frame_id("nowhere");
  EXPECT(!missing && missing.code() == RG_ERR_UNKNOWN_FRAME && missing.value_or(99) == 99);
  rg::Config config = controller.config();
  config.alpha_max_m_s = 0.2;
  controller.set_config(config);
  EXPECT(controller.config().alpha_max_m_s == 0.2);
  EXPECT(thrown_code([&] { controller.set_speed_scale(2.0); }) == RG_ERR_OUT_OF_RANGE);
  EXPECT(std::strlen(controller.last_error()) > 0);
  controller.set_speed_scale(1.0);
  EXPECT(std::strcmp(controller.last_error(), "") == 0);

  // Clearance callbacks: a lambda on spans, a std::function on pointers, one that throws.
  const rg::Pose base_T_goal = goal_near_ready(model);
  int calls = 0;
  controller.set_clearance([&calls](rg::Span<const double> points_xyz_m, rg::Span<double> clearance_m) {
    ++calls;
    EXPECT(points_xyz_m.size() == 3 * clearance_m.size() && !clearance_m.empty());
    for (double& c : clearance_m) c = 10.0;
  });
  controller.set_target(0.0, rg::base_frame, base_T_goal);
  rg::PlannerOutput out = controller.update(0.0, rg::panda_q_ready_rad);
  EXPECT(calls == 1 && out.phase == RG_PHASE_APPROACHING && out.stop_reason == RG_STOP_NONE);
  EXPECT(std::abs(out.distance_to_target_m - 0.1) < 1e-6 && out.qd_setpoint().size() == 7);

  rg::Controller moved = std::move(controller);  // the callable's address survives the move
  EXPECT(!controller && controller.try_clear_target().code() == RG_ERR_NULL_POINTER);
  out = moved.update(1.0 / 60.0, rg::panda_q_ready_rad);
  EXPECT(calls == 2);

  std::function<int(const double*, std::size_t, double*)> failing = [](const double*, std::size_t, double*) {
    return 7;
  };
  moved.set_clearance(failing);
  out = moved.update(2.0 / 60.0, rg::panda_q_ready_rad);
  EXPECT(out.stop_reason == RG_STOP_CLEARANCE_QUERY_FAILED && out.blocked);

  moved.set_clearance([](rg::Span<const double>, rg::Span<double>) -> bool { throw std::runtime_error("boom"); });
  out = moved.update(3.0 / 60.0, rg::panda_q_ready_rad);
  EXPECT(out.stop_reason == RG_STOP_CLEARANCE_QUERY_FAILED);
  moved.clear_clearance();
  out = moved.update(4.0 / 60.0, rg::panda_q_ready_rad);
  EXPECT(out.stop_reason != RG_STOP_CLEARANCE_QUERY_FAILED);

  // Paths: EE⁺ toward the goal; an empty EE⁻ does not trip over the NULL-buffer check.
  const auto plus = moved.path_plus();
  EXPECT(!plus.empty() && std::abs(plus.back()[0] - base_T_goal.position_m[0]) < 1e-6);
  rg::Controller fresh(model);
  EXPECT(fresh.path_minus().empty() && fresh.path_plus().empty());

  // Interpolator: noexcept Status on the real-time path.
  rg::Interpolator stream(model, rg::panda_q_ready_rad);
  double qd5[5];
  const rg::Status wrong = stream.sample(qd5);
  EXPECT(wrong.code() == RG_ERR_WRONG_LENGTH && std::strlen(wrong.message()) > 0);
  std::array<double, 7> qd_rad_s{};
  rg::StreamState state = RG_STREAM_TRACKING;
  EXPECT(stream.set_setpoint(out, rg::panda_q_ready_rad).ok());
  EXPECT(stream.sample(qd_rad_s, &state).ok());
  std::array<double, 7> q_est{};
  EXPECT(stream.position_estimate(q_est).ok());
  EXPECT(stream.request_stop().ok());
  EXPECT(thrown_code([&] {
           rg::check(stream.set_setpoint(std::array<double, 2>{{1.0, 2.0}}), "set_setpoint");
         }) == RG_ERR_WRONG_LENGTH);

  // Free helpers.
  const auto q = rg::rotation_to_quaternion({{1, 0, 0, 0, 1, 0, 0, 0, 1}});
  EXPECT(q[3] == 1.0 && q[0] == 0.0);
  EXPECT(!rg::try_rotation_to_quaternion({{2, 0, 0, 0, 1, 0, 0, 0, 1}}).ok());
  const rg::InteractionCylinder person{{1.0, 0.0, 0.0}, 0.3, 2.0};
  EXPECT(rg::interaction_speed_scale(person, {{0.0, 0.0, 0.5}}, 0.5, 0.2) < 1.0 + 1e-12);

#ifdef REACTIVE_GRASP_WITH_EIGEN
  const Eigen::Isometry3d base_T_tool = rg::to_isometry(kin.base_T_tool);
  const rg::Pose back = rg::to_pose(base_T_tool);
  for (std::size_t k = 0; k < 3; ++k) EXPECT(std::abs(back.position_m[k] - kin.base_T_tool.position_m[k]) < 1e-12);
  const Eigen::Quaterniond qa(kin.base_T_tool.quat_xyzw[3], kin.base_T_tool.quat_xyzw[0], kin.base_T_tool.quat_xyzw[1],
                              kin.base_T_tool.quat_xyzw[2]);
  const Eigen::Quaterniond qb(back.quat_xyzw[3], back.quat_xyzw[0], back.quat_xyzw[1], back.quat_xyzw[2]);
  EXPECT(qa.angularDistance(qb) < 1e-9);
  const auto J = rg::jacobian_map(kin);
  EXPECT(J.rows() == 6 && J.cols() == 7 && J(2, 3) == kin.jacobian(2, 3) && J(5, 6) == kin.jacobian(5, 6));
  const Eigen::Matrix<double, 7, 1> q_ready =
      Eigen::Map<const Eigen::Matrix<double, 7, 1>>(rg::panda_q_ready_rad.data());
  rg::Model tooled = rg::Model::panda();
  tooled.set_tool(Eigen::Isometry3d::Identity());
  rg::Controller eigen_controller(model);
  EXPECT(eigen_controller.add_frame("iso", Eigen::Isometry3d::Identity()) != rg::base_frame);
  Eigen::Isometry3d base_T_goal_iso = base_T_tool;
  base_T_goal_iso.translation().x() += 0.05;
  eigen_controller.set_target(0.0, rg::base_frame, base_T_goal_iso);
  const rg::PlannerOutput eo = eigen_controller.update(0.0, q_ready);  // a Vector7d as a Span
  EXPECT(std::abs(eo.distance_to_target_m - 0.05) < 1e-6 && rg::qd_setpoint_map(eo).size() == 7);
  rg::Controller eigen_stepped(model);  // the same cycle as one step: an Isometry3d target, a Vector7d
  const rg::PlannerOutput so =
      eigen_stepped.step(rg::CycleInput(0.0, q_ready).target(0.0, rg::base_frame, base_T_goal_iso));
  EXPECT(so.distance_to_target_m == eo.distance_to_target_m && so.phase == eo.phase);
  const Eigen::VectorXd too_short = Eigen::VectorXd::Zero(3);
  rg::PlannerOutput scratch;
  EXPECT(eigen_controller.try_update(1.0 / 60.0, too_short, scratch).code() == RG_ERR_WRONG_LENGTH);
  std::printf("Eigen overloads: checked\n");
#endif

  if (failures == 0) std::printf("reactive_grasp.hpp: all checks passed\n");
  return failures == 0 ? 0 : 1;
}
