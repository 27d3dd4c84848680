/* The C ABI from C, built through pkg-config: forward kinematics of the built-in Panda and one
 * planner cycle toward a target 5 cm away. Exits 0 on success. */
#include <reactive_grasp.h>

#include <stdio.h>

#define CHECK(call)                                                   \
  do {                                                                \
    rg_status s_ = (call);                                            \
    if (s_ != RG_OK) {                                                \
      fprintf(stderr, "%s: %s\n", #call, rg_status_str((int32_t)s_)); \
      return 1;                                                       \
    }                                                                 \
  } while (0)

int main(void) {
  const double q_rad[7] = {0.0, -0.7853981634, 0.0, -2.3561944902, 0.0, 1.5707963268, 0.7853981634};
  double p_m[3], quat_xyzw[4];
  rg_model *model = NULL;
  rg_controller *controller = NULL;
  rg_planner_output out;
  if (rg_abi_version() != RG_ABI_VERSION) return 1;
  CHECK(rg_model_new_panda(&model));
  CHECK(rg_model_forward_kinematics(model, q_rad, 7, p_m, quat_xyzw, NULL, NULL, 0));
  CHECK(rg_controller_new(model, NULL, &controller));
  p_m[0] += 0.05;
  CHECK(rg_controller_set_target(controller, 0.0, 0, p_m, quat_xyzw));
  CHECK(rg_controller_update(controller, 0.0, q_rad, 7, NULL, 0, &out));
  printf("phase %d, distance %.4f m, qd[0] %.4f rad/s\n", (int)out.phase, out.distance_to_target_m,
         out.qd_setpoint_rad_s[0]);
  rg_controller_free(controller);
  rg_model_free(model);
  return (out.phase == RG_PHASE_APPROACHING && out.distance_to_target_m > 0.04) ? 0 : 1;
}
