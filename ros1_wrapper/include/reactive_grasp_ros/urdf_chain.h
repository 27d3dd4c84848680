// The URDF chain walker of reactive_grasp (include/reactive_grasp_urdf.hpp) under this
// package's names, and the entry point that parses the robot description with ROS's urdf::Model.
//
//   urdf::Model urdf;  urdf.initParam("robot_description");
//   auto chain = reactive_grasp_ros::walk_chain(urdf, "panda_link0", "panda_hand_tcp",
//                                               reactive_grasp_ros::franka_extra_limits());
//   auto model = reactive_grasp::Model::from_joints(chain.joints);
//
// Acceleration and jerk limits come from configuration (joint_limits/<joint>/{max_acceleration,
// max_jerk}) and are required for every actuated joint; every fault throws ChainError naming the
// joint or link.
#pragma once

#include <string>

#include "reactive_grasp_urdf.hpp"

namespace reactive_grasp_ros {

using ExtraLimits = reactive_grasp::urdf_chain::ExtraLimits;
using ExtraLimitsMap = reactive_grasp::urdf_chain::ExtraLimitsMap;
using ChainError = reactive_grasp::urdf_chain::Error;
using Chain = reactive_grasp::urdf_chain::Chain;
using reactive_grasp::urdf_chain::franka_extra_limits;
using reactive_grasp::urdf_chain::joint_desc;
using reactive_grasp::urdf_chain::joint_type_name;

/// The joints from `base` down to `tip`.
inline Chain walk_chain(const urdf::ModelInterface& model, const std::string& base, const std::string& tip,
                        const ExtraLimitsMap& extra) {
  return reactive_grasp::urdf_chain::walk(model, base, tip, extra);
}

/// Parses `urdf_xml` with urdf::Model (as robot_description is) and walks it.
Chain walk_chain_string(const std::string& urdf_xml, const std::string& base, const std::string& tip,
                        const ExtraLimitsMap& extra);

}  // namespace reactive_grasp_ros
