// Drives the Panda toward a static target 10 cm away through reactive_grasp.hpp: a 1 kHz loop
// that samples the interpolator and integrates the joints (a perfect robot), with a planner
// cycle every setpoint period. Exits 0 if the tool approached the target.
#include <reactive_grasp.hpp>

#include <array>
#include <cstdio>

int main() {
  namespace rg = reactive_grasp;
  try {
    rg::Model model = rg::Model::panda();
    const rg::Config config;  // defaults: 60 Hz planner, 1 kHz stream
    std::array<double, 7> q_rad = rg::panda_q_ready_rad;
    rg::Controller controller(model, config);
    rg::Interpolator stream(model, q_rad, config);

    rg::Pose base_T_goal = model.forward_kinematics(q_rad).base_T_tool;
    base_T_goal.position_m[0] += 0.08;
    base_T_goal.position_m[1] += 0.06;
    double first_m = -1.0, distance_m = 0.0, next_plan_s = 0.0;
    std::array<double, 7> qd_rad_s{};
    for (int ms = 0; ms < 5000; ++ms) {
      const double t_s = ms * config.sample_period_s;
      if (t_s >= next_plan_s) {
        controller.set_target(t_s, rg::base_frame, base_T_goal);  // as perception would
        const rg::PlannerOutput out = controller.update(t_s, q_rad);
        distance_m = out.distance_to_target_m;
        if (first_m < 0.0) first_m = distance_m;
        if (out.grasp_event) break;
        rg::check(stream.set_setpoint(out, q_rad), "set_setpoint");
        next_plan_s += config.setpoint_period_s;
      }
      rg::check(stream.sample(qd_rad_s), "sample");
      for (std::size_t j = 0; j < q_rad.size(); ++j) q_rad[j] += qd_rad_s[j] * config.sample_period_s;
    }
    std::printf("distance to target: %.4f m -> %.4f m\n", first_m, distance_m);
    return distance_m < 0.25 * first_m ? 0 : 1;
  } catch (const rg::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
