/*
 * The header alone in strict C11 (-std=c11 -Wall -Wextra -Werror -pedantic), with
 * compile-time checks of the layout the Rust side assumes.
 */
#include "reactive_grasp.h"

#include <stdio.h>

_Static_assert(sizeof(rg_status) == 4, "rg_status is an int32_t");
_Static_assert(sizeof(rg_phase) == 4 && sizeof(rg_stop_reason) == 4 && sizeof(rg_stream_state) == 4,
               "enums are int32_t");
_Static_assert(RG_MAX_DOF == 7, "RG_MAX_DOF");
_Static_assert(RG_ERROR_CAPACITY == 256, "RG_ERROR_CAPACITY");
_Static_assert(sizeof(((rg_planner_output *)0)->qd_setpoint_rad_s) == RG_MAX_DOF * sizeof(double),
               "planner output arrays hold RG_MAX_DOF entries");
_Static_assert((RG_FLAG_JOINT_VELOCITY_SATURATED | RG_FLAG_STEP_LIMITED | RG_FLAG_POSITION_BRAKING |
                RG_FLAG_OUT_OF_REACH | RG_FLAG_NEAR_SINGULARITY | RG_FLAG_FIT_FALLBACK |
                RG_FLAG_CARTESIAN_SPEED_CAPPED) == 127,
               "flags are distinct bits");

int main(void) {
  rg_config cfg;
  rg_cycle_input input;
  if (rg_abi_version() != RG_ABI_VERSION || rg_config_init(&cfg) != RG_OK || cfg.struct_size != sizeof cfg) {
    fprintf(stderr, "header_c11: ABI version or rg_config size mismatch\n");
    return 1;
  }
  if (rg_cycle_input_init(&input) != RG_OK || input.struct_size != sizeof input) {
    fprintf(stderr, "header_c11: rg_cycle_input size mismatch\n");
    return 1;
  }
  return 0;
}
