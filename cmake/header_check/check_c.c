/* Compile check: reactive_grasp.h as strict C (-std=c99 / -std=c11 -Wall -Wextra -Werror -pedantic). */
#include <reactive_grasp.h>

int rg_header_check_c(void);
int rg_header_check_c(void) {
  rg_config config;
  rg_planner_output out;
  rg_clearance_fn fn = NULL;
  rg_status s = rg_config_init(&config);
  (void)fn;
  out.phase = RG_PHASE_IDLE;
  return (int)s + (int)out.phase + RG_MAX_DOF + (int)sizeof(rg_joint_desc);
}
