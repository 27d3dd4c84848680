// reactive_grasp_urdf.hpp: a URDF (parsed with urdfdom) walked from a base link to a tip link
// into the rg_joint_desc array that rg_model_new_from_joints / reactive_grasp::Model::from_joints
// take. Header-only; needs urdfdom's headers (Debian: liburdfdom-dev) and, for walk_file and
// walk_string, its urdfdom_model library. The ROS 1 wrapper walks its urdf::Model with the same
// code (ros1_wrapper/include/reactive_grasp_ros/urdf_chain.h).
//
//   urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile("panda.urdf");
//   auto chain = reactive_grasp::urdf_chain::walk(*urdf, "panda_link0", "panda_hand_tcp",
//                                                 reactive_grasp::urdf_chain::franka_extra_limits());
//   rg_model *model = nullptr;
//   rg_model_new_from_joints(chain.joints.data(), chain.joints.size(), &model);
//
// A URDF carries position and velocity limits but no acceleration or jerk limits: those come
// from configuration (by joint name) and are required, finite and > 0, for every actuated joint.
// Floating, planar, mimic and unknown joints, a joint without <limit>, unknown links, a tip that
// is not below the base and a chain without an actuated joint throw urdf_chain::Error with a
// message that names the joint or link.
#pragma once

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "reactive_grasp.h"

namespace reactive_grasp {
namespace urdf_chain {

/// The limits a URDF does not carry, per actuated joint.
struct ExtraLimits {
  double qdd_max = 0.0;   ///< rad/s² (m/s² for a prismatic joint)
  double qddd_max = 0.0;  ///< rad/s³ (m/s³)
};
using ExtraLimitsMap = std::map<std::string, ExtraLimits>;

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string &what) : std::runtime_error("urdf_chain: " + what) {}
};

/// A chain base → tip: one entry per URDF joint on the way (fixed ones included, which
/// rg_model_new_from_joints folds in).
struct Chain {
  std::vector<std::string> joint_names;     ///< all joints, base → tip
  std::vector<std::string> actuated_names;  ///< the actuated ones, in order (the q vector)
  std::vector<rg_joint_desc> joints;        ///< parallel to joint_names
};

/// Acceleration and jerk limits of the Franka Panda's panda_joint1..7, as the robot enforces
/// them (Franka Control Interface specification; reference/franka_limits.md in the repository).
inline ExtraLimitsMap franka_extra_limits() {
  static const double qdd[7] = {15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0};
  static const double qddd[7] = {7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0};
  ExtraLimitsMap m;
  for (int i = 0; i < 7; ++i) m["panda_joint" + std::to_string(i + 1)] = {qdd[i], qddd[i]};
  return m;
}

/// The URDF type name of a joint type ("revolute", "floating", ...).
inline const char *joint_type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

/// One URDF joint as an rg_joint_desc; `extra` must hold the joint when it is actuated.
inline rg_joint_desc joint_desc(const urdf::Joint &j, const ExtraLimitsMap &extra) {
  rg_joint_desc d{};
  const urdf::Pose &o = j.parent_to_joint_origin_transform;
  d.origin_xyz_m[0] = o.position.x;
  d.origin_xyz_m[1] = o.position.y;
  d.origin_xyz_m[2] = o.position.z;
  o.rotation.getRPY(d.origin_rpy_rad[0], d.origin_rpy_rad[1], d.origin_rpy_rad[2]);
  d.axis[0] = j.axis.x;
  d.axis[1] = j.axis.y;
  d.axis[2] = j.axis.z;
  switch (j.type) {
    case urdf::Joint::REVOLUTE: d.kind = RG_JOINT_REVOLUTE; break;
    case urdf::Joint::CONTINUOUS: d.kind = RG_JOINT_CONTINUOUS; break;
    case urdf::Joint::PRISMATIC: d.kind = RG_JOINT_PRISMATIC; break;
    case urdf::Joint::FIXED:
      d.kind = RG_JOINT_FIXED;
      d.axis[0] = d.axis[1] = 0.0;
      d.axis[2] = 1.0;
      return d;
    default:
      throw Error("joint '" + j.name + "' is " + joint_type_name(j.type) +
                  ": only revolute, continuous, prismatic and fixed joints are supported in a serial chain");
  }
  if (j.mimic) {
    throw Error("joint '" + j.name + "' mimics '" + j.mimic->joint_name +
                "': mimic joints are not supported in the chain");
  }
  if (std::sqrt(d.axis[0] * d.axis[0] + d.axis[1] * d.axis[1] + d.axis[2] * d.axis[2]) < 1e-9) {
    throw Error("joint '" + j.name + "' has a zero axis");
  }
  if (!j.limits) throw Error("joint '" + j.name + "' has no <limit> (the velocity limit is needed)");
  d.q_min = j.limits->lower;
  d.q_max = j.limits->upper;
  d.qd_max = j.limits->velocity;
  if (d.kind != RG_JOINT_CONTINUOUS && !(d.q_min < d.q_max)) {
    throw Error("joint '" + j.name + "' has lower >= upper in its <limit>");
  }
  if (!(d.qd_max > 0.0)) throw Error("joint '" + j.name + "' has no positive velocity limit");
  const auto e = extra.find(j.name);
  if (e == extra.end()) {
    // The name is the convention of MoveIt's joint_limits.yaml, which the ROS wrapper reads.
    throw Error("no acceleration/jerk limits configured for actuated joint '" + j.name + "' (joint_limits/" + j.name +
                "/{max_acceleration,max_jerk})");
  }
  const ExtraLimits &x = e->second;
  if (!(x.qdd_max > 0.0) || !(x.qddd_max > 0.0) || !std::isfinite(x.qdd_max) || !std::isfinite(x.qddd_max)) {
    throw Error("acceleration/jerk limits of joint '" + j.name + "' must be finite and > 0");
  }
  d.qdd_max = x.qdd_max;
  d.qddd_max = x.qddd_max;
  return d;
}

/// The joints from `base` down to `tip`.
inline Chain walk(const urdf::ModelInterface &model, const std::string &base, const std::string &tip,
                  const ExtraLimitsMap &extra) {
  if (!model.getLink(base)) throw Error("base link '" + base + "' is not in robot '" + model.getName() + "'");
  urdf::LinkConstSharedPtr link = model.getLink(tip);
  if (!link) throw Error("tip link '" + tip + "' is not in robot '" + model.getName() + "'");
  std::vector<urdf::JointConstSharedPtr> up;  // tip → base
  while (link->name != base) {
    const urdf::JointConstSharedPtr j = link->parent_joint;
    if (!j) {
      throw Error("broken chain: tip link '" + tip + "' is not below base link '" + base +
                  "' (walking up from the tip ended at the root '" + link->name + "')");
    }
    up.push_back(j);
    const urdf::LinkConstSharedPtr parent = model.getLink(j->parent_link_name);
    if (!parent) {
      throw Error("broken chain: joint '" + j->name + "' names a missing parent link '" + j->parent_link_name + "'");
    }
    if (up.size() > model.links_.size()) throw Error("broken chain: a cycle above link '" + tip + "'");
    link = parent;
  }
  std::reverse(up.begin(), up.end());
  Chain c;
  for (const auto &j : up) {
    c.joint_names.push_back(j->name);
    c.joints.push_back(joint_desc(*j, extra));
    if (c.joints.back().kind != RG_JOINT_FIXED) c.actuated_names.push_back(j->name);
  }
  if (c.actuated_names.empty()) throw Error("no actuated joint between '" + base + "' and '" + tip + "'");
  return c;
}

/// Parses the URDF file `urdf_path` (urdfdom) and walks it.
inline Chain walk_file(const std::string &urdf_path, const std::string &base, const std::string &tip,
                       const ExtraLimitsMap &extra) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf_path);
  if (!model) throw Error("cannot parse URDF file '" + urdf_path + "'");
  return walk(*model, base, tip, extra);
}

/// Parses the URDF document `urdf_xml` (urdfdom) and walks it.
inline Chain walk_string(const std::string &urdf_xml, const std::string &base, const std::string &tip,
                         const ExtraLimitsMap &extra) {
  if (urdf_xml.empty()) throw Error("the URDF document is empty");
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_xml);
  if (!model) throw Error("cannot parse the URDF document");
  return walk(*model, base, tip, extra);
}

}  // namespace urdf_chain
}  // namespace reactive_grasp
