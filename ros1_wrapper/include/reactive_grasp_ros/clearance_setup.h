// The obstacle map as the parameters describe it (map/resolution, map/file, map/backend and its
// box), the same for the node and the plugin.
#pragma once

#include <memory>
#include <string>

#include "reactive_grasp_ros/octomap_clearance.h"
#include "reactive_grasp_ros/parameters.h"

namespace reactive_grasp_ros {

/// The map of `p` (with the start-up d_max_m, the EDT's distance cap is d_max_m +
/// map/clearance_margin). Throws ParamError naming the parameter (unreadable map/file, map/backend
/// edt without DynamicEDT3D). `*log` says what was loaded or chosen.
std::unique_ptr<ClearanceMap> make_clearance_map(const WrapperParams& p, double d_max_m, const std::string& prefix,
                                                 std::string* log);

}  // namespace reactive_grasp_ros
