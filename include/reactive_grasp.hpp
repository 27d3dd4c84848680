/*
 * reactive_grasp C++17 wrapper: header-only RAII classes over the C ABI of reactive_grasp.h.
 *
 *   #include <reactive_grasp.hpp>
 *   auto model = reactive_grasp::Model::panda();
 *   reactive_grasp::Controller controller(model);                 // default Config
 *   reactive_grasp::Interpolator stream(model, q_rad);             // at rest at q_rad
 *   auto out = controller.step(reactive_grasp::CycleInput(t_s, q_rad)   // one planner cycle
 *                                  .target(stamp_s, reactive_grasp::base_frame, base_T_goal));
 *   stream.set_setpoint(out);                                      // then, at 1 kHz:
 *   if (!stream.sample(qd_rad_s)) { ... }                          // noexcept, no allocation
 *
 * Ownership: `Model`, `Controller` and `Interpolator` own their handle through std::unique_ptr
 * with the matching `rg_*_free`; they are movable, not copyable. A moved-from object holds no
 * handle (every call then reports RG_ERR_NULL_POINTER). Like the C handles, an object must be
 * used from one thread at a time. `Controller` and `Interpolator` copy what they need from the
 * `Model` they are made from, which may be destroyed afterwards.
 *
 * Errors, at the caller's choice:
 *   - `name(...)` throws `reactive_grasp::Error` (code + the handle's last-error message);
 *   - `try_name(...)` is noexcept and returns a `Status` or a `Result<T>` (`ok()`, `code()`,
 *     `message()`, `value()`); `check(status)` turns one into an exception later.
 *   The real-time methods of `Interpolator` (`sample`, `set_setpoint`, `request_stop`,
 *   `position_estimate`) only come as noexcept, allocation-free functions returning a
 *   `[[nodiscard]] Status`. A `Status::message()` points into the handle's fixed error buffer
 *   (or to a static string): valid until the next call on the same handle. Copy it into a
 *   std::string if it must live longer. Constructors have no handle to hold a message: their
 *   failures carry the static `rg_status_str()` text only.
 *
 * Units and frames are in the names, as in the C ABI: `q_rad`, `qd_rad_s`, `t_s`,
 * `base_T_tool` (the pose of the tool in the base frame); a `Pose` is a position [m] and a unit
 * quaternion (x, y, z, w). The API reference is the documented C header reactive_grasp.h.
 *
 * Eigen: joint vectors (Eigen::Matrix<double, 7, 1>, Eigen::VectorXd, anything with data() and
 * size()) pass as `Span`s. When <Eigen/Core> and <Eigen/Geometry> are on the include path (or
 * REACTIVE_GRASP_WITH_EIGEN is defined; REACTIVE_GRASP_NO_EIGEN turns it off), poses may also
 * be Eigen::Isometry3d (`PoseConversion`, `to_pose`, `to_isometry`), and `jacobian_map(k)` /
 * `qd_setpoint_map(out)` give Eigen::Map views. The classes are the same with or without Eigen
 * (the Eigen parts are free functions and a specialisation), so translation units may differ.
 *
 * Builds with exceptions disabled (-fno-exceptions): the throwing functions then print the
 * error to stderr and abort; use the try_ functions.
 */

#ifndef REACTIVE_GRASP_HPP
#define REACTIVE_GRASP_HPP

#include "reactive_grasp.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#if !defined(REACTIVE_GRASP_WITH_EIGEN) && !defined(REACTIVE_GRASP_NO_EIGEN) && defined(__has_include)
#if __has_include(<Eigen/Core>) && __has_include(<Eigen/Geometry>)
#define REACTIVE_GRASP_WITH_EIGEN 1
#endif
#endif
#if defined(REACTIVE_GRASP_WITH_EIGEN) && defined(REACTIVE_GRASP_NO_EIGEN)
#undef REACTIVE_GRASP_WITH_EIGEN
#endif
#ifdef REACTIVE_GRASP_WITH_EIGEN
#include <Eigen/Core>
#include <Eigen/Geometry>
#endif

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS) || defined(_CPPUNWIND)
#define REACTIVE_GRASP_EXCEPTIONS 1
#else
#define REACTIVE_GRASP_EXCEPTIONS 0
#endif

namespace reactive_grasp {

/// Largest number of actuated joints (arrays in `PlannerOutput` and `Kinematics` have this size).
inline constexpr std::size_t max_dof = RG_MAX_DOF;
/// Id of a frame registered with `Controller::add_frame`; 0 is the base frame.
using FrameId = std::size_t;
inline constexpr FrameId base_frame = 0;

using StatusCode = rg_status;
using Phase = rg_phase;
using StopReason = rg_stop_reason;
using StreamState = rg_stream_state;
using JointKind = rg_joint_kind;
using JointDesc = rg_joint_desc;
using JointLimits = rg_joint_limits;
using InteractionCylinder = rg_interaction_cylinder;
/// What the caller reports about the gripper (`Controller::set_gripper_state`).
using GripperState = rg_gripper_state;
/// The external force on the tool (`Controller::set_external_force`): what the environment
/// exerts on the robot, base frame (franka_ros' F_ext is the opposite: negate it).
using ExternalForce = rg_external_force;

/// What the caller should do with the gripper (`rg_gripper_command`, in `PlannerOutput::gripper()`).
enum class GripperCommand : std::int32_t {
  None = RG_GRIPPER_NONE,
  Open = RG_GRIPPER_OPEN,
  Close = RG_GRIPPER_CLOSE,
};

/// The Franka Panda "ready" configuration used by franka_ros as home [rad]; a compile-time copy
/// of rg_panda_q_ready (cmake/header_check/check_hpp.cpp checks that they are equal).
inline constexpr std::array<double, 7> panda_q_ready_rad{
    {0.0, -0.78539816339744831, 0.0, -2.3561944901923448, 0.0, 1.5707963267948966, 0.78539816339744831}};

/// A static description of a status code (never NULL).
inline const char* status_str(rg_status code) noexcept { return rg_status_str(static_cast<std::int32_t>(code)); }
/// The ABI version of the loaded library.
inline std::uint32_t abi_version() noexcept { return rg_abi_version(); }
/// True if the loaded library has the ABI this header was written for.
inline bool abi_compatible() noexcept { return rg_abi_version() == RG_ABI_VERSION; }

// ---------------------------------------------------------------------------------------
// Span: a (pointer, length) view, built from std::array, std::vector, C arrays, Eigen vectors
// (anything with data() and size()). Non-owning: a Span made from a temporary is valid until the
// end of the full expression, which is enough for passing arguments.

namespace detail {
template <class C, class T, class = void>
struct is_container_of : std::false_type {};
template <class C, class T>
struct is_container_of<C, T,
                       std::void_t<decltype(std::data(std::declval<C&>())), decltype(std::size(std::declval<C&>()))>>
    : std::is_convertible<decltype(std::data(std::declval<C&>())), T*> {};
}  // namespace detail

template <class T>
class Span {
 public:
  using element_type = T;
  using value_type = std::remove_cv_t<T>;

  constexpr Span() noexcept = default;
  constexpr Span(T* data, std::size_t size) noexcept : data_(data), size_(size) {}
  template <class C, class = std::enable_if_t<!std::is_same<std::decay_t<C>, Span>::value &&
                                              detail::is_container_of<std::remove_reference_t<C>, T>::value>>
  constexpr Span(C&& c) noexcept  // NOLINT(google-explicit-constructor)
      : data_(std::data(c)), size_(static_cast<std::size_t>(std::size(c))) {}

  constexpr T* data() const noexcept { return data_; }
  constexpr std::size_t size() const noexcept { return size_; }
  constexpr bool empty() const noexcept { return size_ == 0; }
  constexpr T& operator[](std::size_t k) const noexcept { return data_[k]; }
  constexpr T* begin() const noexcept { return data_; }
  constexpr T* end() const noexcept { return data_ + size_; }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

/// A pose: position [m] and unit quaternion (x, y, z, w). Name variables after the frames,
/// e.g. `Pose base_T_goal` (the goal in the base frame).
struct Pose {
  std::array<double, 3> position_m{{0.0, 0.0, 0.0}};
  std::array<double, 4> quat_xyzw{{0.0, 0.0, 0.0, 1.0}};
};

// ---------------------------------------------------------------------------------------
// Status, Error, Result.

/// The outcome of one C call: a code and, on failure, a message that never is NULL. The
/// message points into the handle's error buffer (valid until the next call on that handle) or
/// to a static string. Trivially copyable; never allocates.
class [[nodiscard]] Status {
 public:
  constexpr Status() noexcept = default;
  constexpr Status(rg_status code, const char* message) noexcept : code_(code), message_(message) {}

  constexpr bool ok() const noexcept { return code_ == RG_OK; }
  constexpr explicit operator bool() const noexcept { return ok(); }
  constexpr rg_status code() const noexcept { return code_; }
  /// "" when ok; else the handle's last-error message, or `rg_status_str(code)` if it has none.
  const char* message() const noexcept {
    if (ok()) return "";
    return (message_ != nullptr && message_[0] != '\0') ? message_ : status_str(code_);
  }

 private:
  rg_status code_ = RG_OK;
  const char* message_ = nullptr;
};

/// A failed call: `code()` is the C status, `message()` the handle's last-error message,
/// `function()` the C function; `what()` combines them.
class Error : public std::runtime_error {
 public:
  Error(rg_status code, const char* message, const char* function)
      : std::runtime_error(compose(code, message, function)),
        code_(code),
        message_(message != nullptr ? message : ""),
        function_(function != nullptr ? function : "") {}

  rg_status code() const noexcept { return code_; }
  const char* message() const noexcept { return message_.what(); }
  const char* function() const noexcept { return function_; }

 private:
  static std::string compose(rg_status code, const char* message, const char* function) {
    std::string s = "reactive_grasp: ";
    if (function != nullptr && function[0] != '\0') {
      s += function;
      s += ": ";
    }
    s += (message != nullptr && message[0] != '\0') ? message : status_str(code);
    s += " (";
    s += status_str(code);
    s += ", status ";
    s += std::to_string(static_cast<int>(code));
    s += ")";
    return s;
  }

  rg_status code_;
  std::runtime_error message_;  // a nothrow-copyable string
  const char* function_;        // a string literal
};

namespace detail {
[[noreturn]] inline void raise(const Status& status, const char* function) {
#if REACTIVE_GRASP_EXCEPTIONS
  throw Error(status.code(), status.message(), function);
#else
  std::fprintf(stderr, "reactive_grasp: %s: %s (%s)\n", function, status.message(), status_str(status.code()));
  std::abort();
#endif
}
}  // namespace detail

/// Throws `Error` if `status` is not ok.
inline void check(const Status& status, const char* function = "") {
  if (!status.ok()) detail::raise(status, function);
}

/// A value or the `Status` of the failure that prevented it.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) noexcept(std::is_nothrow_move_constructible<T>::value)  // NOLINT
      : value_(std::move(value)) {}
  /// A failure (`status` must not be ok).
  Result(Status status) noexcept  // NOLINT
      : status_(status.ok() ? Status(RG_ERR_NULL_POINTER, "Result made from an ok Status without a value") : status) {}

  bool ok() const noexcept { return value_.has_value(); }
  explicit operator bool() const noexcept { return ok(); }
  rg_status code() const noexcept { return status_.code(); }
  const char* message() const noexcept { return status_.message(); }
  const Status& status() const noexcept { return status_; }

  /// The value; throws `Error` on failure.
  T& value() & {
    ensure();
    return *value_;
  }
  const T& value() const& {
    ensure();
    return *value_;
  }
  T&& value() && {
    ensure();
    return std::move(*value_);
  }
  template <class U>
  T value_or(U&& fallback) const& {
    return ok() ? *value_ : static_cast<T>(std::forward<U>(fallback));
  }
  T* operator->() noexcept { return &*value_; }
  const T* operator->() const noexcept { return &*value_; }
  T& operator*() & noexcept { return *value_; }
  const T& operator*() const& noexcept { return *value_; }

 private:
  void ensure() const {
    if (!value_) detail::raise(status_, "Result::value");
  }
  Status status_;
  std::optional<T> value_;
};

// ---------------------------------------------------------------------------------------
// Plain data: configuration, planner output, kinematics.

using ParamKind = rg_param_kind;
/// The control law (`Config::law`): RG_LAW_OURS (default), RG_LAW_PIJ (closed-loop servo), RG_LAW_VS,
/// RG_LAW_PIJ_OPEN_LOOP (the paper's open-loop PIJ) (§5.1 baselines).
using ControlLaw = rg_control_law;
/// Eq. (25)'s distance (`Config::obstacle_distance`): RG_OBSTACLE_DISTANCE_WAYPOINT (the paper's, default) or
/// _FREE_ARC.
using ObstacleDistance = rg_obstacle_distance;
/// One row of the configuration table; its strings are static and owned by the library.
using ParamInfo = rg_param_info;

namespace detail {
/// The status of a call without a handle, with the thread's `rg_last_error()` message (valid
/// until the next such call on this thread).
inline Status thread_status(rg_status code) noexcept { return Status(code, code == RG_OK ? "" : rg_last_error()); }
}  // namespace detail

/// `rg_config` initialised to the defaults (the paper's setup) by `rg_config_init`; change
/// fields (directly, or by name with `set`, which checks kind and range), then pass it to
/// `Controller` / `Interpolator` (the same struct for both). The static functions iterate the
/// table of parameters (`rg_config_param_*`): names, units, documentation, defaults, ranges.
/// Failures carry the library's message naming the parameter, e.g.
/// "alpha_max_m_s = -1 is out of range (0, inf) m/s".
struct Config : rg_config {
  Config() noexcept : rg_config{} { (void)rg_config_init(this); }
  explicit Config(const rg_config& c) noexcept : rg_config(c) {}

  /// Number of parameters (every field of rg_config but struct_size).
  static std::size_t param_count() noexcept { return rg_config_param_count(); }
  /// Row `index` (0 <= index < param_count(), in field order) of the table.
  static Result<ParamInfo> try_param_info(std::size_t index) noexcept {
    ParamInfo info{};
    const Status s = detail::thread_status(rg_config_param_info(index, &info));
    if (!s.ok()) return s;
    return info;
  }
  static ParamInfo param_info(std::size_t index) { return try_param_info(index).value(); }
  /// Every row of the table, in field order.
  static std::vector<ParamInfo> params() {
    std::vector<ParamInfo> rows;
    rows.reserve(param_count());
    for (std::size_t k = 0; k < param_count(); ++k) rows.push_back(param_info(k));
    return rows;
  }
  /// The row of parameter `name` (RG_ERR_UNKNOWN_PARAMETER if there is none).
  static Result<ParamInfo> try_param_info(const char* name) noexcept {
    std::size_t index = 0;
    const Status s = detail::thread_status(rg_config_param_index(name, &index));
    if (!s.ok()) return s;
    return try_param_info(index);
  }

  /// The value of parameter `name` (an integer or a bool as a double).
  Result<double> try_get(const char* name) const noexcept {
    double v = 0.0;
    const Status s = detail::thread_status(rg_config_get_param(this, name, &v));
    if (!s.ok()) return s;
    return v;
  }
  double get(const char* name) const { return try_get(name).value(); }
  /// Sets parameter `name` after checking its kind and range; on failure nothing changes.
  Status try_set(const char* name, double value) noexcept {
    return detail::thread_status(rg_config_set_param(this, name, value));
  }
  void set(const char* name, double value) { check(try_set(name, value), "rg_config_set_param"); }
  /// What `Controller` checks: every range and the checks between fields.
  Status try_validate() const noexcept { return detail::thread_status(rg_config_validate(this)); }
  void validate() const { check(try_validate(), "rg_config_validate"); }
};

/// One planner cycle's result (`rg_planner_output`) with accessors.
struct PlannerOutput : rg_planner_output {
  PlannerOutput() noexcept : rg_planner_output{} {}

  /// The `dof` entries of `qd_setpoint_rad_s`, for `Interpolator::set_setpoint`.
  Span<const double> qd_setpoint() const noexcept { return {qd_setpoint_rad_s, dof}; }
  /// True if bit `flag` (an `RG_FLAG_*`) is set.
  bool has_flag(std::uint32_t flag) const noexcept { return (flags & flag) != 0; }
  /// The gripper's desired state (`gripper_command`; a level, repeated every cycle).
  GripperCommand gripper() const noexcept { return static_cast<GripperCommand>(gripper_command); }
  /// `base_T_tool` at the input joint state.
  Pose base_T_tool() const noexcept {
    Pose p;
    for (std::size_t k = 0; k < 3; ++k) p.position_m[k] = base_T_tool_position_m[k];
    for (std::size_t k = 0; k < 4; ++k) p.quat_xyzw[k] = base_T_tool_quat_xyzw[k];
    return p;
  }
};

/// Forward kinematics at one joint state (`Model::forward_kinematics`).
struct Kinematics {
  std::size_t dof = 0;
  Pose base_T_tool;
  std::array<double, 9> base_R_tool_row_major{};
  /// The 6×dof geometric Jacobian in the base frame, row-major, linear rows first (entries
  /// past 6·dof are 0; all 0 if it was not asked for).
  std::array<double, 6 * RG_MAX_DOF> jacobian_row_major{};

  double jacobian(std::size_t row, std::size_t col) const noexcept { return jacobian_row_major[row * dof + col]; }
};

/// Customisation point: specialise with `value = true` and a
/// `static Pose to_pose(const T& a_T_b)` to pass poses of type `T` (e.g. tf2::Transform,
/// geometry_msgs::Pose) wherever a `Pose` is taken. Provided for Eigen::Isometry3d.
template <class T, class = void>
struct PoseConversion : std::false_type {};

#ifdef REACTIVE_GRASP_WITH_EIGEN
/// A `Pose` as an isometry (`base_T_tool` stays `base_T_tool`).
inline Eigen::Isometry3d to_isometry(const Pose& a_T_b) {
  const auto& q = a_T_b.quat_xyzw;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(a_T_b.position_m[0], a_T_b.position_m[1], a_T_b.position_m[2]);
  return t;
}
/// An isometry as a `Pose` (quaternion x, y, z, w).
inline Pose to_pose(const Eigen::Isometry3d& a_T_b) noexcept {
  Pose p;
  Eigen::Quaterniond q(a_T_b.linear());
  q.normalize();
  p.quat_xyzw = {{q.x(), q.y(), q.z(), q.w()}};
  p.position_m = {{a_T_b.translation().x(), a_T_b.translation().y(), a_T_b.translation().z()}};
  return p;
}
template <>
struct PoseConversion<Eigen::Isometry3d> : std::true_type {
  static Pose to_pose(const Eigen::Isometry3d& a_T_b) noexcept { return reactive_grasp::to_pose(a_T_b); }
};

using JacobianMap = Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>>;
/// The Jacobian of `k` as a 6×dof Eigen view (valid while `k` lives).
inline JacobianMap jacobian_map(const Kinematics& k) noexcept {
  return JacobianMap(k.jacobian_row_major.data(), 6, static_cast<Eigen::Index>(k.dof));
}
/// The `dof` setpoint entries of `out` as an Eigen vector view (valid while `out` lives).
inline Eigen::Map<const Eigen::VectorXd> qd_setpoint_map(const PlannerOutput& out) noexcept {
  return Eigen::Map<const Eigen::VectorXd>(out.qd_setpoint_rad_s, static_cast<Eigen::Index>(out.dof));
}
#endif

// ---------------------------------------------------------------------------------------
// Handles.

namespace detail {
struct ModelDeleter {
  void operator()(rg_model* m) const noexcept { rg_model_free(m); }
};
struct ControllerDeleter {
  void operator()(rg_controller* c) const noexcept { rg_controller_free(c); }
};
struct InterpolatorDeleter {
  void operator()(rg_interpolator* i) const noexcept { rg_interpolator_free(i); }
};
inline Status constructor_status(rg_status code) noexcept { return code == RG_OK ? Status{} : Status{code, nullptr}; }

/// Type-erased clearance callable; lives on the heap so its address (the C `user` pointer)
/// survives moves of the `Controller`.
struct ClearanceBase {
  virtual ~ClearanceBase() = default;
  virtual std::int32_t query(const double* points_xyz_m, std::size_t n, double* clearance_m) noexcept = 0;
};

template <class F>
struct Clearance final : ClearanceBase {
  template <class G>
  explicit Clearance(G&& g) : f(std::forward<G>(g)) {}

  template <class R>
  static std::int32_t code_of(R&& r) {
    if constexpr (std::is_same<std::decay_t<R>, bool>::value) {
      return r ? 0 : 1;
    } else {
      return static_cast<std::int32_t>(r);
    }
  }
  std::int32_t call(const double* points_xyz_m, std::size_t n, double* clearance_m) {
    if constexpr (std::is_invocable<F&, Span<const double>, Span<double>>::value) {
      using R = std::invoke_result_t<F&, Span<const double>, Span<double>>;
      if constexpr (std::is_void<R>::value) {
        f(Span<const double>(points_xyz_m, 3 * n), Span<double>(clearance_m, n));
        return 0;
      } else {
        return code_of(f(Span<const double>(points_xyz_m, 3 * n), Span<double>(clearance_m, n)));
      }
    } else {
      static_assert(std::is_invocable<F&, const double*, std::size_t, double*>::value,
                    "a clearance callable takes (Span<const double> points_xyz_m, Span<double> clearance_m) "
                    "or (const double* points_xyz_m, std::size_t n, double* clearance_m)");
      using R = std::invoke_result_t<F&, const double*, std::size_t, double*>;
      if constexpr (std::is_void<R>::value) {
        f(points_xyz_m, n, clearance_m);
        return 0;
      } else {
        return code_of(f(points_xyz_m, n, clearance_m));
      }
    }
  }
  std::int32_t query(const double* points_xyz_m, std::size_t n, double* clearance_m) noexcept override {
#if REACTIVE_GRASP_EXCEPTIONS
    try {
      return call(points_xyz_m, n, clearance_m);
    } catch (...) {
      return -1;  // nothing crosses the C boundary: the controller stops the arm smoothly
    }
#else
    return call(points_xyz_m, n, clearance_m);
#endif
  }
  F f;
};

/// The `rg_clearance_fn` given to the C side; `user` is the controller's `ClearanceBase`.
inline std::int32_t clearance_trampoline(void* user, const double* points_xyz_m, std::size_t n,
                                         double* clearance_m) noexcept {
  return static_cast<ClearanceBase*>(user)->query(points_xyz_m, n, clearance_m);
}
}  // namespace detail

/// A robot model (serial chain, 6 or 7 actuated joints) with its kinematics workspace.
class Model {
 public:
  /// The built-in Franka Panda (base `panda_link0`, tool `panda_hand_tcp`, FCI limits).
  static Result<Model> try_panda() noexcept {
    rg_model* m = nullptr;
    const rg_status s = rg_model_new_panda(&m);
    if (s != RG_OK) return detail::constructor_status(s);
    return Model(m);
  }
  static Model panda() { return try_panda().value(); }

  /// A model from joint descriptions ordered base → tip (fixed joints are folded in).
  static Result<Model> try_from_joints(Span<const JointDesc> joints) noexcept {
    rg_model* m = nullptr;
    const rg_status s = rg_model_new_from_joints(joints.data(), joints.size(), &m);
    if (s != RG_OK) return detail::constructor_status(s);
    return Model(m);
  }
  static Model from_joints(Span<const JointDesc> joints) { return try_from_joints(joints).value(); }

  /// Takes ownership of a handle from the C API.
  explicit Model(rg_model* adopt) noexcept : handle_(adopt) {
    if (adopt != nullptr && rg_model_dof(adopt, &dof_) != RG_OK) dof_ = 0;
  }

  /// Number of actuated joints (6 or 7; 0 for a moved-from model).
  std::size_t dof() const noexcept { return dof_; }

  Result<JointLimits> try_limits() noexcept {
    JointLimits l{};
    const Status s = status(rg_model_limits(get(), &l));
    if (!s.ok()) return s;
    return l;
  }
  JointLimits limits() { return try_limits().value(); }

  /// Sets `flange_T_tool`. Controllers and interpolators made afterwards see the new tool.
  Status try_set_tool(const Pose& flange_T_tool) noexcept {
    return status(rg_model_set_tool(get(), flange_T_tool.position_m.data(), flange_T_tool.quat_xyzw.data()));
  }
  Model& set_tool(const Pose& flange_T_tool) {
    check(try_set_tool(flange_T_tool), "rg_model_set_tool");
    return *this;
  }

  /// `base_T_tool`, its rotation matrix and (if `with_jacobian`) the base-frame Jacobian at
  /// `q_rad` (dof entries). Allocation-free.
  Status try_forward_kinematics(Span<const double> q_rad, Kinematics& out, bool with_jacobian = true) noexcept {
    Kinematics k;
    k.dof = dof_;
    const Status s = status(rg_model_forward_kinematics(
        get(), q_rad.data(), q_rad.size(), k.base_T_tool.position_m.data(), k.base_T_tool.quat_xyzw.data(),
        k.base_R_tool_row_major.data(), with_jacobian ? k.jacobian_row_major.data() : nullptr,
        with_jacobian ? 6 * dof_ : 0));
    if (s.ok()) out = k;
    return s;
  }
  Kinematics forward_kinematics(Span<const double> q_rad, bool with_jacobian = true) {
    Kinematics k;
    check(try_forward_kinematics(q_rad, k, with_jacobian), "rg_model_forward_kinematics");
    return k;
  }

  /// `set_tool` with any pose type that has a `PoseConversion` (Eigen::Isometry3d, ...).
  template <class T, class = std::enable_if_t<PoseConversion<T>::value>>
  Model& set_tool(const T& flange_T_tool) {
    return set_tool(PoseConversion<T>::to_pose(flange_T_tool));
  }

  /// The message of the last failed call ("" after a success).
  const char* last_error() const noexcept { return rg_model_last_error(handle_.get()); }
  rg_model* get() const noexcept { return handle_.get(); }
  rg_model* release() noexcept {
    dof_ = 0;
    return handle_.release();
  }
  explicit operator bool() const noexcept { return handle_ != nullptr; }

 private:
  Status status(rg_status code) const noexcept {
    return code == RG_OK ? Status{} : Status{code, rg_model_last_error(handle_.get())};
  }

  std::unique_ptr<rg_model, detail::ModelDeleter> handle_;
  std::size_t dof_ = 0;
};

/// One planner cycle's input (`rg_cycle_input`, `struct_size` set by `rg_cycle_input_init`): the
/// measured joints and time, and each part that arrived since the previous cycle (absent parts
/// keep the controller's last value). The joint spans are referenced, not copied: they must
/// outlive the `Controller::step` call the input is passed to.
class CycleInput {
 public:
  CycleInput(double t_s, Span<const double> q_rad) noexcept : input_{} {
    (void)rg_cycle_input_init(&input_);
    input_.t_s = t_s;
    input_.q_rad = q_rad.data();
    input_.n_q = q_rad.size();
  }
  /// The measured joint velocities (dof entries).
  CycleInput& velocities(Span<const double> qd_rad_s) noexcept {
    input_.qd_rad_s = qd_rad_s.data();
    input_.n_qd = qd_rad_s.size();
    return *this;
  }
  /// A new target perception: the desired tool pose `frame_T_goal` perceived at `stamp_s` in `frame`.
  CycleInput& target(double stamp_s, FrameId frame, const Pose& frame_T_goal) noexcept {
    input_.has_target = 1;
    input_.target_stamp_s = stamp_s;
    input_.target_frame_id = frame;
    for (std::size_t k = 0; k < 3; ++k) input_.target_frame_T_goal_position_m[k] = frame_T_goal.position_m[k];
    for (std::size_t k = 0; k < 4; ++k) input_.target_frame_T_goal_quat_xyzw[k] = frame_T_goal.quat_xyzw[k];
    return *this;
  }
  template <class T, class = std::enable_if_t<PoseConversion<T>::value>>
  CycleInput& target(double stamp_s, FrameId frame, const T& frame_T_goal) noexcept {
    return target(stamp_s, frame, PoseConversion<T>::to_pose(frame_T_goal));
  }
  /// A new gripper report.
  CycleInput& gripper_state(const GripperState& state) noexcept {
    input_.has_gripper_state = 1;
    input_.gripper_state = state;
    return *this;
  }
  /// A new external force report (base frame, the force on the robot).
  CycleInput& external_force(const ExternalForce& force) noexcept {
    input_.has_external_force = 1;
    input_.external_force = force;
    return *this;
  }
  /// A new external speed scale in [0, 1].
  CycleInput& speed_scale(double scale) noexcept {
    input_.has_speed_scale = 1;
    input_.speed_scale = scale;
    return *this;
  }
  const rg_cycle_input& c() const noexcept { return input_; }
  rg_cycle_input& c() noexcept { return input_; }

 private:
  rg_cycle_input input_;
};

/// The planner: call `step` once per planner period (60 Hz by default).
class Controller {
 public:
  /// A controller for `model` (copied) with `config` (NULL: the defaults).
  static Result<Controller> create(const Model& model, const rg_config* config = nullptr) noexcept {
    rg_controller* c = nullptr;
    const rg_status s = rg_controller_new(model.get(), config, &c);
    if (s != RG_OK) return detail::constructor_status(s);
    return Controller(c, model.dof());
  }
  explicit Controller(const Model& model) : Controller(create(model, nullptr).value()) {}
  Controller(const Model& model, const rg_config& config) : Controller(create(model, &config).value()) {}

  /// Takes ownership of a handle from the C API, made for a model with `dof` joints.
  Controller(rg_controller* adopt, std::size_t dof) noexcept : handle_(adopt), dof_(dof) {}

  std::size_t dof() const noexcept { return dof_; }

  // Parameters.
  /// Replaces the tunable parameters (the stream parameters and the waypoint spacing must
  /// stay those the controller was made with).
  Status try_set_config(const rg_config& config) noexcept { return status(rg_controller_set_config(get(), &config)); }
  void set_config(const rg_config& config) { check(try_set_config(config), "rg_controller_set_config"); }
  Status try_get_config(rg_config& config) noexcept { return status(rg_controller_get_config(get(), &config)); }
  Config config() {
    Config c;
    check(try_get_config(c), "rg_controller_get_config");
    return c;
  }

  // Frames (initialisation: these allocate).
  Status try_set_base_frame_name(const char* name) noexcept {
    return status(rg_controller_set_base_frame_name(get(), name));
  }
  void set_base_frame_name(const std::string& name) {
    check(try_set_base_frame_name(name.c_str()), "rg_controller_set_base_frame_name");
  }
  /// Registers a frame by its pose in the base frame; returns its id.
  Result<FrameId> try_add_frame(const char* name, const Pose& base_T_frame) noexcept {
    FrameId id = 0;
    const Status s = status(
        rg_controller_add_frame(get(), name, base_T_frame.position_m.data(), base_T_frame.quat_xyzw.data(), &id));
    if (!s.ok()) return s;
    return id;
  }
  FrameId add_frame(const std::string& name, const Pose& base_T_frame) {
    return value_or_throw(try_add_frame(name.c_str(), base_T_frame), "rg_controller_add_frame");
  }
  Result<FrameId> try_frame_id(const char* name) noexcept {
    FrameId id = 0;
    const Status s = status(rg_controller_frame_id(get(), name, &id));
    if (!s.ok()) return s;
    return id;
  }
  FrameId frame_id(const std::string& name) {
    return value_or_throw(try_frame_id(name.c_str()), "rg_controller_frame_id");
  }

  // Target and commands. The setters apply one part of a cycle's input at once, by the same
  // rules as `step` (conveniences: `CycleInput` carries them all in one call).
  /// The desired tool pose `frame_T_goal` perceived at `stamp_s` (controller clock) in frame
  /// `frame`. A rejected target leaves the last good one in place.
  Status try_set_target(double stamp_s, FrameId frame, const Pose& frame_T_goal) noexcept {
    return status(
        rg_controller_set_target(get(), stamp_s, frame, frame_T_goal.position_m.data(), frame_T_goal.quat_xyzw.data()));
  }
  void set_target(double stamp_s, FrameId frame, const Pose& frame_T_goal) {
    check(try_set_target(stamp_s, frame, frame_T_goal), "rg_controller_set_target");
  }
  Status try_clear_target() noexcept { return status(rg_controller_clear_target(get())); }
  void clear_target() { check(try_clear_target(), "rg_controller_clear_target"); }
  /// The gripper's state as measured (the pick phases' feedback: holding or empty).
  Status try_set_gripper_state(const GripperState& state) noexcept {
    return status(rg_controller_set_gripper_state(get(), &state));
  }
  void set_gripper_state(const GripperState& state) {
    check(try_set_gripper_state(state), "rg_controller_set_gripper_state");
  }
  /// The external force on the tool (the pick's compliant closure yields to it in contact).
  Status try_set_external_force(const ExternalForce& force) noexcept {
    return status(rg_controller_set_external_force(get(), &force));
  }
  void set_external_force(const ExternalForce& force) {
    check(try_set_external_force(force), "rg_controller_set_external_force");
  }
  /// External speed scale in [0, 1].
  Status try_set_speed_scale(double scale) noexcept { return status(rg_controller_set_speed_scale(get(), scale)); }
  void set_speed_scale(double scale) { check(try_set_speed_scale(scale), "rg_controller_set_speed_scale"); }
  Status try_request_stop() noexcept { return status(rg_controller_request_stop(get())); }
  void request_stop() { check(try_request_stop(), "rg_controller_request_stop"); }
  Status try_resume() noexcept { return status(rg_controller_resume(get())); }
  void resume() { check(try_resume(), "rg_controller_resume"); }

  /// Sets the clearance query asked about EE⁺'s waypoints at every `update`. `f` is any
  /// callable (lambda, std::function, functor), taking either
  ///   (Span<const double> points_xyz_m /* 3n */, Span<double> clearance_m /* n */) or
  ///   (const double* points_xyz_m, std::size_t n, double* clearance_m),
  /// and returning void (success), bool (true: success) or an integer (0: success). It writes
  /// the distance [m] from each point to the nearest obstacle. An exception thrown by `f` is
  /// caught inside the trampoline and reported as a failed query (code -1): the arm stops
  /// smoothly. It is called from `update`, on the thread calling `update`. Allocates.
  template <class F>
  Status try_set_clearance(F&& f) {
    auto holder = std::make_unique<detail::Clearance<std::decay_t<F>>>(std::forward<F>(f));
    const Status s = status(rg_controller_set_clearance_callback(get(), &detail::clearance_trampoline, holder.get()));
    if (s.ok()) clearance_ = std::move(holder);  // the previous callable is released here
    return s;
  }
  template <class F>
  void set_clearance(F&& f) {
    check(try_set_clearance(std::forward<F>(f)), "rg_controller_set_clearance_callback");
  }
  /// No clearance query (no obstacles).
  Status try_clear_clearance() noexcept {
    const Status s = status(rg_controller_set_clearance_callback(get(), nullptr, nullptr));
    if (s.ok()) clearance_.reset();
    return s;
  }
  void clear_clearance() { check(try_clear_clearance(), "rg_controller_set_clearance_callback"); }

  // The planner cycle.
  /// One planner cycle with everything that arrived since the previous one: every part of
  /// `input` is validated before any is applied (a refused input changes nothing). Writes `out`
  /// only on success.
  Status try_step(const CycleInput& input, PlannerOutput& out) noexcept {
    return status(rg_controller_step(get(), &input.c(), &out));
  }
  PlannerOutput step(const CycleInput& input) {
    PlannerOutput out;
    check(try_step(input, out), "rg_controller_step");
    return out;
  }
  /// A `step` with the measured joints only (the setters above are the same with their part
  /// only): at controller time `t_s` with the measured joint positions `q_rad` and,
  /// optionally, velocities `qd_rad_s` (dof entries each). Writes `out` only on success.
  Status try_update(double t_s, Span<const double> q_rad, PlannerOutput& out) noexcept {
    return status(rg_controller_update(get(), t_s, q_rad.data(), q_rad.size(), nullptr, 0, &out));
  }
  Status try_update(double t_s, Span<const double> q_rad, Span<const double> qd_rad_s, PlannerOutput& out) noexcept {
    return status(rg_controller_update(get(), t_s, q_rad.data(), q_rad.size(), qd_rad_s.data(), qd_rad_s.size(), &out));
  }
  PlannerOutput update(double t_s, Span<const double> q_rad) {
    PlannerOutput out;
    check(try_update(t_s, q_rad, out), "rg_controller_update");
    return out;
  }
  PlannerOutput update(double t_s, Span<const double> q_rad, Span<const double> qd_rad_s) {
    PlannerOutput out;
    check(try_update(t_s, q_rad, qd_rad_s, out), "rg_controller_update");
    return out;
  }

  // Paths (for visualisation).
  /// Copies EE⁺ as xyz triples into `points_xyz_m` (capacity = size / 3 points); `n_points`
  /// is the number copied or, with RG_ERR_BUFFER_TOO_SMALL, the number needed.
  Status try_path_plus(Span<double> points_xyz_m, std::size_t& n_points) noexcept {
    return copy_path(&rg_controller_path_plus, points_xyz_m, n_points);
  }
  Status try_path_minus(Span<double> points_xyz_m, std::size_t& n_points) noexcept {
    return copy_path(&rg_controller_path_minus, points_xyz_m, n_points);
  }
  /// EE⁺, from the current waypoint to the goal, in the base frame [m]. Allocates.
  std::vector<std::array<double, 3>> path_plus() { return path(&rg_controller_path_plus, "rg_controller_path_plus"); }
  /// EE⁻, the executed waypoints, oldest first. Allocates.
  std::vector<std::array<double, 3>> path_minus() {
    return path(&rg_controller_path_minus, "rg_controller_path_minus");
  }

  // The same with any pose type that has a `PoseConversion` (Eigen::Isometry3d, ...).
  template <class T, class = std::enable_if_t<PoseConversion<T>::value>>
  FrameId add_frame(const std::string& name, const T& base_T_frame) {
    return add_frame(name, PoseConversion<T>::to_pose(base_T_frame));
  }
  template <class T, class = std::enable_if_t<PoseConversion<T>::value>>
  Status try_set_target(double stamp_s, FrameId frame, const T& frame_T_goal) noexcept {
    return try_set_target(stamp_s, frame, PoseConversion<T>::to_pose(frame_T_goal));
  }
  template <class T, class = std::enable_if_t<PoseConversion<T>::value>>
  void set_target(double stamp_s, FrameId frame, const T& frame_T_goal) {
    set_target(stamp_s, frame, PoseConversion<T>::to_pose(frame_T_goal));
  }

  /// The message of the last failed call ("" after a success).
  const char* last_error() const noexcept { return rg_controller_last_error(handle_.get()); }
  rg_controller* get() const noexcept { return handle_.get(); }
  explicit operator bool() const noexcept { return handle_ != nullptr; }

 private:
  using PathFn = rg_status (*)(rg_controller*, double*, std::size_t, std::size_t*);

  Status status(rg_status code) const noexcept {
    return code == RG_OK ? Status{} : Status{code, rg_controller_last_error(handle_.get())};
  }
  template <class T>
  static T value_or_throw(Result<T> r, const char* function) {
    check(r.status(), function);
    return *r;
  }
  Status copy_path(PathFn fn, Span<double> points_xyz_m, std::size_t& n_points) noexcept {
    double dummy = 0.0;  // the C call refuses a NULL buffer even for capacity 0
    double* buf = points_xyz_m.data() != nullptr ? points_xyz_m.data() : &dummy;
    return status(fn(get(), buf, points_xyz_m.size() / 3, &n_points));
  }
  std::vector<std::array<double, 3>> path(PathFn fn, const char* function) {
    std::vector<double> xyz(3 * 64);
    std::size_t n = 0;
    Status s = copy_path(fn, xyz, n);
    if (s.code() == RG_ERR_BUFFER_TOO_SMALL) {
      xyz.resize(3 * n);
      s = copy_path(fn, xyz, n);
    }
    check(s, function);
    std::vector<std::array<double, 3>> points(n);
    for (std::size_t k = 0; k < n; ++k) points[k] = {{xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]}};
    return points;
  }

  // Declared before the handle so that the handle (which may call it) is freed first.
  std::unique_ptr<detail::ClearanceBase> clearance_;
  std::unique_ptr<rg_controller, detail::ControllerDeleter> handle_;
  std::size_t dof_ = 0;
};

/// The 1 kHz micro-interpolator, owned by the real-time loop. Its real-time methods are
/// noexcept, allocation-free and lock-free, and return a `[[nodiscard]] Status`.
class Interpolator {
 public:
  /// A stream at rest at `q_rad` (dof entries) for `model`'s limits, with the stream
  /// parameters of `config` (NULL: the defaults).
  static Result<Interpolator> create(const Model& model, Span<const double> q_rad,
                                     const rg_config* config = nullptr) noexcept {
    rg_interpolator* i = nullptr;
    const rg_status s = rg_interpolator_new(model.get(), config, q_rad.data(), q_rad.size(), &i);
    if (s != RG_OK) return detail::constructor_status(s);
    return Interpolator(i, model.dof());
  }
  Interpolator(const Model& model, Span<const double> q_rad) : Interpolator(create(model, q_rad).value()) {}
  Interpolator(const Model& model, Span<const double> q_rad, const rg_config& config)
      : Interpolator(create(model, q_rad, &config).value()) {}

  /// Takes ownership of a handle from the C API, made for a model with `dof` joints.
  Interpolator(rg_interpolator* adopt, std::size_t dof) noexcept : handle_(adopt), dof_(dof) {}

  std::size_t dof() const noexcept { return dof_; }

  /// A new setpoint `qd_rad_s` (dof entries), effective from the next sample.
  Status set_setpoint(Span<const double> qd_rad_s) noexcept {
    return status(rg_interpolator_set_setpoint(get(), qd_rad_s.data(), qd_rad_s.size(), nullptr, 0));
  }
  /// Same, resynchronising the position estimate (used to brake before position limits) to
  /// the measured `q_measured_rad`.
  Status set_setpoint(Span<const double> qd_rad_s, Span<const double> q_measured_rad) noexcept {
    return status(rg_interpolator_set_setpoint(get(), qd_rad_s.data(), qd_rad_s.size(), q_measured_rad.data(),
                                               q_measured_rad.size()));
  }
  Status set_setpoint(const PlannerOutput& out) noexcept { return set_setpoint(out.qd_setpoint()); }
  Status set_setpoint(const PlannerOutput& out, Span<const double> q_measured_rad) noexcept {
    return set_setpoint(out.qd_setpoint(), q_measured_rad);
  }
  /// Emits the next 1 kHz sample into `qd_rad_s` (dof entries) and, if non-NULL, the state.
  Status sample(Span<double> qd_rad_s, StreamState* state = nullptr) noexcept {
    return status(rg_interpolator_sample(get(), qd_rad_s.data(), qd_rad_s.size(), state));
  }
  /// Ramp down to zero now (smoothly, inside the limits), until the next setpoint.
  Status request_stop() noexcept { return status(rg_interpolator_request_stop(get())); }
  /// Restarts at `q_rad` with the joints moving at `qd_rad_s` (a controller taking over a moving
  /// robot): continues from that velocity, ramping down until the next setpoint. Allocation-free.
  Status restart(Span<const double> q_rad, Span<const double> qd_rad_s) noexcept {
    return status(rg_interpolator_restart(get(), q_rad.data(), q_rad.size(), qd_rad_s.data(), qd_rad_s.size()));
  }
  /// The stream's future if no command comes (it is unchanged): the samples `sample` would emit,
  /// dof values each, into `qd_rad_s` (whole samples: size() / dof of them) until stopped (the
  /// last, all zeros, included) or full; `*n_samples` how many, `*state` (if non-NULL) the state
  /// after the last. Allocation-free.
  Status preview(Span<double> qd_rad_s, std::size_t* n_samples, StreamState* state = nullptr) noexcept {
    return status(
        rg_interpolator_preview(get(), qd_rad_s.data(), dof_ == 0 ? 0 : qd_rad_s.size() / dof_, n_samples, state));
  }
  /// The joint position implied by the emitted stream, into `q_rad` (dof entries).
  Status position_estimate(Span<double> q_rad) noexcept {
    return status(rg_interpolator_position_estimate(get(), q_rad.data(), q_rad.size()));
  }

  /// The message of the last failed call ("" after a success).
  const char* last_error() const noexcept { return rg_interpolator_last_error(handle_.get()); }
  rg_interpolator* get() const noexcept { return handle_.get(); }
  explicit operator bool() const noexcept { return handle_ != nullptr; }

 private:
  Status status(rg_status code) const noexcept {
    return code == RG_OK ? Status{} : Status{code, rg_interpolator_last_error(handle_.get())};
  }

  std::unique_ptr<rg_interpolator, detail::InterpolatorDeleter> handle_;
  std::size_t dof_ = 0;
};

// ---------------------------------------------------------------------------------------
// Free helpers.

/// Speed scale in [min_scale, 1] for a tool at `p_m` near the operator's interaction cylinder.
inline Result<double> try_interaction_speed_scale(const InteractionCylinder& cylinder, const std::array<double, 3>& p_m,
                                                  double slow_distance_m, double min_scale) noexcept {
  double scale = 0.0;
  const rg_status s = rg_interaction_cylinder_speed_scale(&cylinder, p_m.data(), slow_distance_m, min_scale, &scale);
  if (s != RG_OK) return detail::constructor_status(s);
  return scale;
}
inline double interaction_speed_scale(const InteractionCylinder& cylinder, const std::array<double, 3>& p_m,
                                      double slow_distance_m, double min_scale) {
  return try_interaction_speed_scale(cylinder, p_m, slow_distance_m, min_scale).value();
}

/// A row-major rotation matrix (orthonormal within 1e-6) as a quaternion (x, y, z, w).
inline Result<std::array<double, 4>> try_rotation_to_quaternion(
    const std::array<double, 9>& rotation_row_major) noexcept {
  std::array<double, 4> q{};
  const rg_status s = rg_rotation_to_quaternion(rotation_row_major.data(), q.data());
  if (s != RG_OK) return detail::constructor_status(s);
  return q;
}
inline std::array<double, 4> rotation_to_quaternion(const std::array<double, 9>& rotation_row_major) {
  return try_rotation_to_quaternion(rotation_row_major).value();
}

}  // namespace reactive_grasp

#endif  // REACTIVE_GRASP_HPP
