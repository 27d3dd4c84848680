#include "reactive_grasp_ros/urdf_chain.h"

#include <urdf/model.h>

namespace reactive_grasp_ros {

Chain walk_chain_string(const std::string& urdf_xml, const std::string& base, const std::string& tip,
                        const ExtraLimitsMap& extra) {
  if (urdf_xml.empty()) throw ChainError("the robot description is empty");
  urdf::Model model;
  if (!model.initString(urdf_xml)) throw ChainError("cannot parse the robot description (URDF)");
  return walk_chain(model, base, tip, extra);
}

}  // namespace reactive_grasp_ros
