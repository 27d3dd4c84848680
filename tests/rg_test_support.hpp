// Small helpers shared by the gtest suites: owning handles for the raw C ABI, the Panda's
// ready pose and the limits of reference/franka_limits.md, rotation helpers.
#pragma once

#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "reactive_grasp.h"

namespace rgt {

struct ModelFree {
  void operator()(rg_model *m) const { rg_model_free(m); }
};
struct ControllerFree {
  void operator()(rg_controller *c) const { rg_controller_free(c); }
};
struct InterpolatorFree {
  void operator()(rg_interpolator *i) const { rg_interpolator_free(i); }
};
using ModelPtr = std::unique_ptr<rg_model, ModelFree>;
using ControllerPtr = std::unique_ptr<rg_controller, ControllerFree>;
using InterpolatorPtr = std::unique_ptr<rg_interpolator, InterpolatorFree>;

using Q = std::array<double, 7>;

/// The Panda "ready" configuration (franka_ros home), as the Rust simulator starts from.
inline const Q kQReady = {0.0, -M_PI_4, 0.0, -3.0 * M_PI_4, 0.0, M_PI_2, M_PI_4};

/// The limits the robot enforces (franka_limits.md, Franka Control Interface specification).
struct FrankaLimits {
  static constexpr Q q_min = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
  static constexpr Q q_max = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
  static constexpr Q qd_max = {2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100};
  static constexpr Q qdd_max = {15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0};
  static constexpr Q qddd_max = {7500, 3750, 5000, 6250, 7500, 10000, 10000};
};

inline ModelPtr make_panda() {
  rg_model *m = nullptr;
  if (rg_model_new_panda(&m) != RG_OK) return nullptr;
  return ModelPtr(m);
}

inline rg_config default_config() {
  rg_config c;
  std::memset(&c, 0, sizeof c);
  rg_config_init(&c);
  return c;
}

inline ControllerPtr make_controller(const rg_model *m, const rg_config *cfg = nullptr) {
  rg_controller *c = nullptr;
  if (rg_controller_new(m, cfg, &c) != RG_OK) return nullptr;
  return ControllerPtr(c);
}

inline InterpolatorPtr make_interpolator(const rg_model *m, const Q &q, const rg_config *cfg = nullptr) {
  rg_interpolator *i = nullptr;
  if (rg_interpolator_new(m, cfg, q.data(), q.size(), &i) != RG_OK) return nullptr;
  return InterpolatorPtr(i);
}

using Mat3 = std::array<double, 9>;  // row-major
using Quat = std::array<double, 4>;  // x, y, z, w
using Vec3 = std::array<double, 3>;

inline Quat quat_mul(const Quat &a, const Quat &b) {
  return {a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1], a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
          a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3], a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
}

inline Mat3 quat_to_matrix(const Quat &q) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
          2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
          2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
}

/// Angle of the rotation `aᵀ b` (|log(aᵀ b)|), robust over [0, π].
inline double rotation_angle_between(const Mat3 &a, const Mat3 &b) {
  double m[9];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += a[3 * k + r] * b[3 * k + c];
      m[3 * r + c] = s;
    }
  const double sx = m[7] - m[5], sy = m[2] - m[6], sz = m[3] - m[1];
  const double sin_part = 0.5 * std::sqrt(sx * sx + sy * sy + sz * sz);
  const double cos_part = 0.5 * (m[0] + m[4] + m[8] - 1.0);
  return std::atan2(sin_part, cos_part);
}

inline double norm3(const Vec3 &v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
inline Vec3 sub3(const Vec3 &a, const Vec3 &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

/// "" for NULL, else the string.
inline std::string str(const char *s) { return s ? std::string(s) : std::string("<NULL>"); }

}  // namespace rgt
