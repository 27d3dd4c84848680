#include "reactive_grasp_ros/urdf_chain.h"

#include <algorithm>
#include <cmath>

#include <urdf/model.h>

namespace reactive_grasp_ros {

ExtraLimitsMap franka_extra_limits() {
  // franka_limits.md, "Franka Emika Panda: limits the robot enforces".
  static const double qdd[7] = {15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0};
  static const double qddd[7] = {7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0};
  ExtraLimitsMap m;
  for (int i = 0; i < 7; ++i) m["panda_joint" + std::to_string(i + 1)] = {qdd[i], qddd[i]};
  return m;
}

const char* joint_type_name(int type) {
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

rg_joint_desc joint_desc(const urdf::Joint& j, const ExtraLimitsMap& extra) {
  rg_joint_desc d{};
  const urdf::Pose& o = j.parent_to_joint_origin_transform;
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
      throw ChainError("joint '" + j.name + "' is " + joint_type_name(j.type) +
                       ": only revolute, continuous, prismatic and fixed joints are supported in a serial chain");
  }
  if (j.mimic) {
    throw ChainError("joint '" + j.name + "' mimics '" + j.mimic->joint_name +
                     "': mimic joints are not supported in the chain");
  }
  if (std::sqrt(d.axis[0] * d.axis[0] + d.axis[1] * d.axis[1] + d.axis[2] * d.axis[2]) < 1e-9) {
    throw ChainError("joint '" + j.name + "' has a zero axis");
  }
  if (!j.limits) throw ChainError("joint '" + j.name + "' has no <limit> (the velocity limit is needed)");
  d.q_min = j.limits->lower;
  d.q_max = j.limits->upper;
  d.qd_max = j.limits->velocity;
  if (d.kind != RG_JOINT_CONTINUOUS && !(d.q_min < d.q_max)) {
    throw ChainError("joint '" + j.name + "' has lower >= upper in its <limit>");
  }
  if (!(d.qd_max > 0.0)) throw ChainError("joint '" + j.name + "' has no positive velocity limit");
  const auto e = extra.find(j.name);
  if (e == extra.end()) {
    throw ChainError("no acceleration/jerk limits configured for actuated joint '" + j.name +
                     "' (parameter joint_limits/" + j.name + "/{max_acceleration,max_jerk})");
  }
  if (!(e->second.qdd_max > 0.0) || !(e->second.qddd_max > 0.0) || !std::isfinite(e->second.qdd_max) ||
      !std::isfinite(e->second.qddd_max)) {
    throw ChainError("acceleration/jerk limits of joint '" + j.name + "' must be finite and > 0");
  }
  d.qdd_max = e->second.qdd_max;
  d.qddd_max = e->second.qddd_max;
  return d;
}

Chain walk_chain(const urdf::ModelInterface& model, const std::string& base, const std::string& tip,
                 const ExtraLimitsMap& extra) {
  if (!model.getLink(base)) throw ChainError("base link '" + base + "' is not in robot '" + model.getName() + "'");
  urdf::LinkConstSharedPtr link = model.getLink(tip);
  if (!link) throw ChainError("tip link '" + tip + "' is not in robot '" + model.getName() + "'");
  std::vector<urdf::JointConstSharedPtr> up;  // tip -> base
  while (link->name != base) {
    const urdf::JointConstSharedPtr j = link->parent_joint;
    if (!j) {
      throw ChainError("broken chain: tip link '" + tip + "' is not below base link '" + base +
                       "' (walking up from the tip ended at the root '" + link->name + "')");
    }
    up.push_back(j);
    const urdf::LinkConstSharedPtr parent = model.getLink(j->parent_link_name);
    if (!parent) {
      throw ChainError("broken chain: joint '" + j->name + "' names a missing parent link '" + j->parent_link_name +
                       "'");
    }
    if (up.size() > model.links_.size()) throw ChainError("broken chain: a cycle above link '" + tip + "'");
    link = parent;
  }
  std::reverse(up.begin(), up.end());
  Chain c;
  for (const auto& j : up) {
    c.joint_names.push_back(j->name);
    c.joints.push_back(joint_desc(*j, extra));
    if (c.joints.back().kind != RG_JOINT_FIXED) c.actuated_names.push_back(j->name);
  }
  if (c.actuated_names.empty()) throw ChainError("no actuated joint between '" + base + "' and '" + tip + "'");
  return c;
}

Chain walk_chain_string(const std::string& urdf_xml, const std::string& base, const std::string& tip,
                        const ExtraLimitsMap& extra) {
  urdf::Model model;
  if (urdf_xml.empty()) throw ChainError("the robot description is empty");
  if (!model.initString(urdf_xml)) throw ChainError("cannot parse the robot description (URDF)");
  return walk_chain(model, base, tip, extra);
}

}  // namespace reactive_grasp_ros
