// The header alone in strict C++17 (-std=c++17 -Wall -Wextra -Werror -pedantic): the enums
// are scoped to int32_t there, the declarations have C linkage.
#include "reactive_grasp.h"

#include <cstdio>
#include <type_traits>

static_assert(std::is_same_v<std::underlying_type_t<rg_status>, int32_t>);
static_assert(std::is_same_v<std::underlying_type_t<rg_phase>, int32_t>);
static_assert(std::is_same_v<std::underlying_type_t<rg_stop_reason>, int32_t>);
static_assert(std::is_same_v<std::underlying_type_t<rg_stream_state>, int32_t>);
static_assert(std::is_same_v<std::underlying_type_t<rg_joint_kind>, int32_t>);
static_assert(std::is_standard_layout_v<rg_config> && std::is_trivially_copyable_v<rg_config>);
static_assert(std::is_standard_layout_v<rg_planner_output> && std::is_trivially_copyable_v<rg_planner_output>);
static_assert(std::is_standard_layout_v<rg_joint_desc> && std::is_standard_layout_v<rg_joint_limits>);
static_assert(std::is_standard_layout_v<rg_cycle_input> && std::is_trivially_copyable_v<rg_cycle_input>);
static_assert(std::is_same_v<decltype(&rg_controller_step),
                             rg_status (*)(rg_controller *, const rg_cycle_input *, rg_planner_output *)>);
static_assert(std::is_same_v<decltype(&rg_model_new_panda), rg_status (*)(rg_model **)>);

static int32_t no_obstacle(void *, const double *, size_t n, double *c) {
  for (size_t k = 0; k < n; ++k) c[k] = 1.0;
  return 0;
}

int main() {
  rg_clearance_fn fn = no_obstacle;
  rg_config cfg{};
  if (rg_abi_version() != RG_ABI_VERSION || rg_config_init(&cfg) != RG_OK || cfg.struct_size != sizeof cfg ||
      fn == nullptr) {
    std::fprintf(stderr, "header_cxx17: ABI version or rg_config size mismatch\n");
    return 1;
  }
  rg_cycle_input input{};
  if (rg_cycle_input_init(&input) != RG_OK || input.struct_size != sizeof input) {
    std::fprintf(stderr, "header_cxx17: rg_cycle_input size mismatch\n");
    return 1;
  }
  return 0;
}
