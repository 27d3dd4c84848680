// Walks a URDF (parsed with urdfdom) from a base link to a tip link and turns the joints on
// the way into the rg_joint_desc array that rg_model_new_from_joints takes.
//
// Header-only and independent of the tests, so that a ROS wrapper can reuse it:
//
//   urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile("panda.urdf");
//   urdf_chain::Chain chain = urdf_chain::walk(*urdf, "panda_link0", "panda_hand_tcp", extra_limits);
//   rg_model *model = nullptr;
//   rg_model_new_from_joints(chain.joints.data(), chain.joints.size(), &model);
//
// A URDF carries position and velocity limits but no acceleration or jerk limits; those come
// from configuration (`extra_limits`, by joint name) and are required for every actuated joint.
// Unsupported joints (floating, planar, mimic, unknown) and broken chains throw urdf_chain::Error
// with a message that names the joint or link.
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

namespace urdf_chain {

/// The limits a URDF does not carry, per actuated joint.
struct ExtraLimits {
    double qdd_max;   // rad/s² (m/s² for prismatic joints)
    double qddd_max;  // rad/s³ (m/s³)
};

class Error : public std::runtime_error {
public:
    explicit Error(const std::string &what) : std::runtime_error("urdf_chain: " + what) {}
};

/// A chain base → tip: one entry per URDF joint on the way (fixed ones included, which
/// rg_model_new_from_joints folds in).
struct Chain {
    std::vector<std::string> joint_names;      // all joints, base → tip
    std::vector<std::string> actuated_names;   // the actuated ones, in order (the q vector)
    std::vector<rg_joint_desc> joints;         // parallel to joint_names
};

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

/// One URDF joint as an rg_joint_desc. `extra` must hold the joint when it is actuated.
inline rg_joint_desc joint_desc(const urdf::Joint &j, const std::map<std::string, ExtraLimits> &extra) {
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
    if (!j.limits) {
        throw Error("joint '" + j.name + "' has no <limit> (the velocity limit is needed)");
    }
    d.q_min = j.limits->lower;
    d.q_max = j.limits->upper;
    d.qd_max = j.limits->velocity;
    if (d.kind != RG_JOINT_CONTINUOUS && !(d.q_min < d.q_max)) {
        throw Error("joint '" + j.name + "' has lower >= upper in its <limit>");
    }
    if (!(d.qd_max > 0.0)) {
        throw Error("joint '" + j.name + "' has no positive velocity limit");
    }
    const auto e = extra.find(j.name);
    if (e == extra.end()) {
        throw Error("no acceleration/jerk limits configured for actuated joint '" + j.name + "'");
    }
    d.qdd_max = e->second.qdd_max;
    d.qddd_max = e->second.qddd_max;
    return d;
}

/// The joints from `base` down to `tip`. Throws Error for an unknown link, a tip that is not
/// below the base, or an unsupported joint on the way.
inline Chain walk(const urdf::ModelInterface &model, const std::string &base, const std::string &tip,
                  const std::map<std::string, ExtraLimits> &extra) {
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
        urdf::LinkConstSharedPtr parent = model.getLink(j->parent_link_name);
        if (!parent) {
            throw Error("broken chain: joint '" + j->name + "' names a missing parent link '" + j->parent_link_name +
                        "'");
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
    return c;
}

/// Parses `urdf_path` and walks it; throws Error when the file cannot be parsed.
inline Chain walk_file(const std::string &urdf_path, const std::string &base, const std::string &tip,
                       const std::map<std::string, ExtraLimits> &extra) {
    const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf_path);
    if (!model) throw Error("cannot parse URDF file '" + urdf_path + "'");
    return walk(*model, base, tip, extra);
}

/// The same from a URDF string.
inline Chain walk_string(const std::string &urdf_xml, const std::string &base, const std::string &tip,
                         const std::map<std::string, ExtraLimits> &extra) {
    const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_xml);
    if (!model) throw Error("cannot parse the URDF string");
    return walk(*model, base, tip, extra);
}

}  // namespace urdf_chain
