#include "reactive_grasp_ros/clearance_setup.h"

#include <cstdio>

namespace reactive_grasp_ros {

std::unique_ptr<ClearanceMap> make_clearance_map(const WrapperParams& p, double d_max_m, const std::string& prefix,
                                                 std::string* log) {
  auto map = std::make_unique<ClearanceMap>(p.map_resolution_m);
  map->set_forget_after_clouds(static_cast<std::uint32_t>(p.map_forget_after_clouds));
  log->clear();
  if (!p.map_file.empty()) {
    std::string error;
    if (!map->load(p.map_file, &error)) throw ParamError(prefix + "map/file: " + error);
    *log += "loaded " + std::to_string(map->occupied_leaf_count()) + " occupied leaves from " + p.map_file + "; ";
  }
  if (p.map_backend == "edt") {
    if (!map->use_distance_transform(p.map_edt_min_m.data(), p.map_edt_max_m.data(),
                                     d_max_m + p.map_clearance_margin_m)) {
      throw ParamError(prefix + "map/backend is edt but this build has no DynamicEDT3D (libdynamicedt3d-dev)");
    }
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "clearance from a DynamicEDT3D distance transform of [%.2f %.2f %.2f]..[%.2f %.2f %.2f]",
                  p.map_edt_min_m[0], p.map_edt_min_m[1], p.map_edt_min_m[2], p.map_edt_max_m[0], p.map_edt_max_m[1],
                  p.map_edt_max_m[2]);
    *log += buf;
  } else {
    *log += "clearance from an OcTree neighbourhood search";
  }
  return map;
}

}  // namespace reactive_grasp_ros
