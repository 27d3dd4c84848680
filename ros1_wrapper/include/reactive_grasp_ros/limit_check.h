// Checks a joint-velocity stream sampled every `dt` against velocity, acceleration and jerk
// limits the way the Franka robot does: the velocity itself, and the first and second finite
// differences of consecutive commands over dt. Used by the tests (unit and rostest).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "reactive_grasp.h"

namespace reactive_grasp_ros {

class StreamLimitCheck {
 public:
  StreamLimitCheck(const rg_joint_limits& limits, double dt_s) : limits_(limits), dt_(dt_s) {}

  /// Feeds the sample with stream index `index`. Differences are taken only across consecutive
  /// indices (a gap restarts the differences, it is not a violation).
  void add(std::uint64_t index, const double* qd, std::size_t n) {
    if (n != limits_.dof) {
      fail("sample with " + std::to_string(n) + " joints");
      return;
    }
    if (have_ && index != last_index_ + 1) {
      ++gaps_;
      have_ = have2_ = false;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const double v = qd[i];
      if (!std::isfinite(v)) fail("non-finite velocity at sample " + std::to_string(index));
      ratio(std::fabs(v) / limits_.qd_max_rad_s[i], max_v_, index, i, "velocity");
      if (have_) {
        const double a = (v - prev_[i]) / dt_;
        ratio(std::fabs(a) / limits_.qdd_max_rad_s2[i], max_a_, index, i, "acceleration");
        if (have2_) {
          const double j = (v - 2.0 * prev_[i] + prev2_[i]) / (dt_ * dt_);
          ratio(std::fabs(j) / limits_.qddd_max_rad_s3[i], max_j_, index, i, "jerk");
        }
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      prev2_[i] = prev_[i];
      prev_[i] = qd[i];
    }
    have2_ = have_;
    have_ = true;
    last_index_ = index;
    ++samples_;
  }

  bool ok() const { return failures_.empty(); }
  const std::vector<std::string>& failures() const { return failures_; }
  /// Largest |value| / limit seen (1 = at the limit).
  double max_velocity_ratio() const { return max_v_; }
  double max_acceleration_ratio() const { return max_a_; }
  double max_jerk_ratio() const { return max_j_; }
  std::uint64_t samples() const { return samples_; }
  std::uint64_t gaps() const { return gaps_; }

 private:
  void ratio(double r, double& max, std::uint64_t index, std::size_t joint, const char* what) {
    max = std::max(max, r);
    if (r > 1.0 + 1e-9) {
      fail(std::string(what) + " of joint " + std::to_string(joint + 1) + " at " + std::to_string(r) +
           " x its limit at sample " + std::to_string(index));
    }
  }
  void fail(const std::string& what) {
    if (failures_.size() < 20) failures_.push_back(what);
  }

  rg_joint_limits limits_;
  double dt_;
  bool have_ = false, have2_ = false;
  std::uint64_t last_index_ = 0, samples_ = 0, gaps_ = 0;
  double prev_[RG_MAX_DOF] = {}, prev2_[RG_MAX_DOF] = {};
  double max_v_ = 0.0, max_a_ = 0.0, max_j_ = 0.0;
  std::vector<std::string> failures_;
};

}  // namespace reactive_grasp_ros
