#include "reactive_grasp_ros/joint_state_mapper.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace reactive_grasp_ros {

namespace {
constexpr std::size_t kMaxJoints = 16;
}

JointStateMapper::JointStateMapper(std::vector<std::string> names) : names_(std::move(names)) {
  if (names_.empty() || names_.size() > kMaxJoints) {
    throw std::invalid_argument("JointStateMapper: between 1 and 16 joint names are needed");
  }
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (!slot_.emplace(names_[i], i).second) {
      throw std::invalid_argument("JointStateMapper: joint '" + names_[i] + "' is listed twice");
    }
  }
}

JointStateMapper::Outcome JointStateMapper::map(const sensor_msgs::JointState& msg, double* q_rad,
                                                double* qd_rad_s) const {
  Outcome o;
  const std::size_t n = msg.name.size();
  if (msg.position.size() != n) {
    o.result = Result::kSizeMismatch;
    o.message =
        "joint state has " + std::to_string(n) + " names but " + std::to_string(msg.position.size()) + " positions";
    return o;
  }
  const bool with_velocity = !msg.velocity.empty();
  if (with_velocity && msg.velocity.size() != n) {
    o.result = Result::kSizeMismatch;
    o.message =
        "joint state has " + std::to_string(n) + " names but " + std::to_string(msg.velocity.size()) + " velocities";
    return o;
  }
  std::size_t index[kMaxJoints];
  bool found[kMaxJoints] = {};
  for (std::size_t k = 0; k < n; ++k) {
    const auto it = slot_.find(msg.name[k]);
    if (it == slot_.end()) continue;  // another joint (gripper fingers, a second arm): ignored
    if (found[it->second]) {
      o.result = Result::kDuplicateJoint;
      o.message = "joint state names '" + msg.name[k] + "' twice";
      return o;
    }
    found[it->second] = true;
    index[it->second] = k;
  }
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (!found[i]) {
      o.result = Result::kMissingJoint;
      o.message = "joint state has no joint '" + names_[i] + "'";
      return o;
    }
    const double q = msg.position[index[i]];
    if (!std::isfinite(q)) {
      o.result = Result::kNonFinite;
      o.message = "joint state position of '" + names_[i] + "' is not finite";
      return o;
    }
    if (with_velocity && !std::isfinite(msg.velocity[index[i]])) {
      o.result = Result::kNonFinite;
      o.message = "joint state velocity of '" + names_[i] + "' is not finite";
      return o;
    }
  }
  for (std::size_t i = 0; i < names_.size(); ++i) {
    q_rad[i] = msg.position[index[i]];
    if (with_velocity && qd_rad_s != nullptr) qd_rad_s[i] = msg.velocity[index[i]];
  }
  o.has_velocity = with_velocity;
  return o;
}

}  // namespace reactive_grasp_ros
