// Compile check: reactive_grasp.hpp as strict C++17 without the Eigen overloads.
#define REACTIVE_GRASP_NO_EIGEN 1
#include <reactive_grasp.hpp>

#ifdef REACTIVE_GRASP_WITH_EIGEN
#error "REACTIVE_GRASP_NO_EIGEN must turn the Eigen overloads off"
#endif

static_assert(!std::is_copy_constructible<reactive_grasp::Model>::value, "handles are not copyable");
static_assert(std::is_nothrow_move_constructible<reactive_grasp::Controller>::value, "handles are movable");
static_assert(std::is_trivially_copyable<reactive_grasp::Status>::value, "Status never allocates");

int rg_header_check_no_eigen();
int rg_header_check_no_eigen() {
  auto model = reactive_grasp::Model::try_panda();
  return model.ok() ? static_cast<int>(model->dof()) : -1;
}
