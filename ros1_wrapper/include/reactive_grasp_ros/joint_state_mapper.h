// sensor_msgs/JointState -> the controller's q vector, by joint name: any order, extra joints
// ignored; a missing joint, mismatched array sizes or a NaN/Inf value make the message unusable
// (the node then ramps the output to zero and reports the reason).
#pragma once

#include <cstddef>
#include <string>
#include <unordered_map>
#include <vector>

#include <sensor_msgs/JointState.h>

namespace reactive_grasp_ros {

class JointStateMapper {
 public:
  enum class Result { kOk, kMissingJoint, kSizeMismatch, kNonFinite, kDuplicateJoint };

  struct Outcome {
    Result result = Result::kOk;
    bool has_velocity = false;  ///< the message carried a velocity for every wanted joint
    std::string message;        ///< "" when kOk; else names the joint / array
    bool ok() const { return result == Result::kOk; }
  };

  /// `names`: the controller's joints in q order (the URDF chain's actuated joints).
  explicit JointStateMapper(std::vector<std::string> names);

  std::size_t size() const { return names_.size(); }
  const std::vector<std::string>& names() const { return names_; }

  /// Writes q (and qd if the message has velocities) for the wanted joints, in their order,
  /// into `q_rad[0..size()]` / `qd_rad_s[0..size()]`. On failure nothing is written.
  /// `velocity` is optional in a JointState: an empty velocity array means "no velocities";
  /// a velocity array of another length than `name` is a size mismatch.
  Outcome map(const sensor_msgs::JointState& msg, double* q_rad, double* qd_rad_s) const;

 private:
  std::vector<std::string> names_;
  std::unordered_map<std::string, std::size_t> slot_;
};

}  // namespace reactive_grasp_ros
