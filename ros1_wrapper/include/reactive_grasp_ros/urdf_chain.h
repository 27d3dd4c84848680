// Walks a URDF from a base link to a tip link into the rg_joint_desc array that
// rg_model_new_from_joints takes (the idea of the repository's tests/urdf_chain.hpp, as a
// library of this package).
//
//   urdf::Model urdf;  urdf.initParam("robot_description");
//   auto chain = reactive_grasp_ros::walk_chain(urdf, "panda_link0", "panda_hand_tcp",
//                                               reactive_grasp_ros::franka_extra_limits());
//   auto model = reactive_grasp::Model::from_joints(chain.joints);
//
// A URDF carries position and velocity limits, not acceleration or jerk limits: those come from
// configuration (by joint name) and are required for every actuated joint. Floating, planar and
// mimic joints, a joint without <limit>, unknown links and a tip that is not below the base throw
// ChainError with a message naming the joint or link.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <urdf_model/model.h>

#include "reactive_grasp.h"

namespace reactive_grasp_ros {

/// The limits a URDF does not carry, for one actuated joint.
struct ExtraLimits {
  double qdd_max = 0.0;   ///< rad/s^2 (m/s^2 for a prismatic joint)
  double qddd_max = 0.0;  ///< rad/s^3 (m/s^3)
};
using ExtraLimitsMap = std::map<std::string, ExtraLimits>;

class ChainError : public std::runtime_error {
 public:
  explicit ChainError(const std::string& what) : std::runtime_error("URDF chain: " + what) {}
};

/// The chain base -> tip: one entry per URDF joint on the way (fixed ones included; the core
/// folds them in).
struct Chain {
  std::vector<std::string> joint_names;     ///< all joints, base -> tip
  std::vector<std::string> actuated_names;  ///< the actuated ones in order: the q vector
  std::vector<rg_joint_desc> joints;        ///< parallel to joint_names
};

/// Acceleration and jerk limits of the Franka Panda (franka_limits.md: Franka Control Interface
/// specification) for panda_joint1..7.
ExtraLimitsMap franka_extra_limits();

/// The URDF type name of a joint type ("revolute", "floating", ...).
const char* joint_type_name(int urdf_joint_type);

/// One URDF joint as an rg_joint_desc; `extra` must hold it when it is actuated.
rg_joint_desc joint_desc(const urdf::Joint& joint, const ExtraLimitsMap& extra);

/// The joints from `base` down to `tip`.
Chain walk_chain(const urdf::ModelInterface& model, const std::string& base, const std::string& tip,
                 const ExtraLimitsMap& extra);

/// Parses `urdf_xml` (urdf::Model) and walks it; throws ChainError if it does not parse.
Chain walk_chain_string(const std::string& urdf_xml, const std::string& base, const std::string& tip,
                        const ExtraLimitsMap& extra);

}  // namespace reactive_grasp_ros
