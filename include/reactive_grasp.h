/*
 * reactive_grasp C ABI, version RG_ABI_VERSION. Generated from rust-ffi/src (cbindgen and
 * tools/rg-header): do not edit; regenerate with `cargo run -p rg-header -- --write`.
 *
 * Statuses. Every function but the `_free`, `_last_error`, `rg_status_str`, `rg_abi_version`
 * and `rg_config_param_count` ones returns an rg_status: RG_OK (0) or the reason of the
 * failure, with a message naming the bad argument in the handle's `rg_*_last_error(handle)`
 * (calls on a handle) or the thread's `rg_last_error()` (calls without a handle: the `_new`
 * functions, `rg_config_*`, `rg_cycle_input_init`, `rg_panda_q_ready`, `rg_rotation_to_quaternion`,
 * `rg_interaction_cylinder_speed_scale`); a success clears that message. Out-parameters are
 * written only on success (the one exception: RG_ERR_BUFFER_TOO_SMALL writes the size needed).
 * No panic crosses the boundary: an internal error returns RG_ERR_PANIC and poisons the handle
 * (every later call on it returns RG_ERR_POISONED; `_free` still works). Values arriving from C
 * are checked: NULL pointers, array lengths (against the model's DoF), NaN/Inf, enum values,
 * ranges. The library never writes to stdout or stderr.
 *
 * Ownership. Each `rg_X_new*` handle is freed by the caller with `rg_X_free` (NULL: nothing).
 * A controller or interpolator copies what it needs from the model it is made from, which may
 * be freed first. Every string the library returns is owned by the library and must not be
 * freed: `rg_status_str()` and the strings of rg_param_info are static; a `_last_error`
 * message is valid until the next call on the same handle (`rg_last_error()`: the next call
 * without a handle on the same thread). The library keeps no caller pointer beyond a call,
 * except the clearance callback and its `user` pointer (until replaced or the controller is
 * freed).
 *
 * Threads. A handle is used by one thread at a time (calls on one handle never run
 * concurrently, including a `const` model passed to `rg_controller_new` /
 * `rg_interpolator_new`). Different handles may be used concurrently from different threads:
 * the planner thread owns the rg_controller and the 1 kHz thread the rg_interpolator. The
 * calls without a handle may run on any thread at any time. The clearance callback runs on the
 * thread calling `rg_controller_step` (or `rg_controller_update`). `rg_interpolator_sample` and
 * `rg_interpolator_set_setpoint` never allocate, lock, log or call back.
 *
 * Units and frames are in the names: SI units (`_m`, `_rad`, `_s`, `_m_s`, `_rad_s`,
 * `_rad_s2`, `_per_s`), `a_T_b` is the pose of frame b in frame a; a pose is a position
 * [x, y, z] in metres and a unit quaternion [x, y, z, w]; matrices are row-major. Arrays are
 * passed as (pointer, length).
 *
 * struct_size. rg_config and rg_cycle_input start with `struct_size`, which `rg_config_init` /
 * `rg_cycle_input_init` set to the sizeof the caller was compiled with; the library refuses a
 * struct whose struct_size is not its own (RG_ERR_INCOMPATIBLE_STRUCT), so a header/library
 * mismatch is an error, never a misread. Always start from `rg_config_init` (or
 * `rg_controller_get_config`) and `rg_cycle_input_init`.
 *
 * The planner cycle. `rg_controller_step(controller, &input, &output)` is the per-cycle call:
 * one rg_cycle_input carries the measured joints and time and, each when present, a target, a
 * gripper report, an external force and a speed scale, all validated before any is applied;
 * `rg_controller_update` and the setters are conveniences equivalent to a step with only their
 * fields.
 *
 * Configuration. Every field of rg_config is documented below with its unit, default and
 * range; the same table is available at run time (`rg_config_param_count`,
 * `rg_config_param_info`, `rg_config_get_param`, `rg_config_set_param`) and as the
 * RG_CONFIG_PARAMS X-macro.
 */

#ifndef REACTIVE_GRASP_H
#define REACTIVE_GRASP_H

#include <stddef.h>
#include <stdint.h>

// Controller phase, in the planner output. Values are stable (the ABI carries them): never renumber.
enum rg_phase
#if defined(__cplusplus) || __STDC_VERSION__ >= 202311L
  : int32_t
#endif // defined(__cplusplus) || __STDC_VERSION__ >= 202311L
 {
    // No target yet.
    RG_PHASE_IDLE = 0,
    // Moving along the line toward the target.
    RG_PHASE_APPROACHING = 1,
    // Within the grasp tolerances (latched); the tool keeps tracking the target.
    RG_PHASE_GRASP_READY = 2,
    // Commanding a smooth stop (the stop reason says why).
    RG_PHASE_STOPPING = 3,
    // Pick: at the pre-grasp and moving with the object, descending along the approach axis.
    RG_PHASE_DESCENDING = 4,
    // Pick: the grasp event fired, the gripper is commanded closed; the tool follows the object across the approach axis and holds still along it.
    RG_PHASE_CLOSING = 5,
    // Pick: the gripper reports holding; lifting along the lift direction by the lift height.
    RG_PHASE_LIFTING = 6,
    // Pick: lifted and holding; zero command (ramped), the object in the hand.
    RG_PHASE_DONE = 7,
    // Pick: empty closure, slip or a closure without a settled gripper report; the gripper commanded open, backing off to the pre-grasp, then approaching again (a new attempt).
    RG_PHASE_RETREATING = 8,
    // Pick: ended without the object, the stop reason says why (attempts exhausted, or a phase outlasted its time bound); smooth stop, gripper open (closed after a lift that timed out: it may hold the object).
    RG_PHASE_FAILED = 9,
};
#ifndef __cplusplus
#if __STDC_VERSION__ >= 202311L
typedef enum rg_phase rg_phase;
#else
typedef int32_t rg_phase;
#endif // __STDC_VERSION__ >= 202311L
#endif // __cplusplus

// Why the command is (ramping) to zero, in the planner output. Values are
// stable (the ABI carries them): never renumber.
enum rg_stop_reason
#if defined(__cplusplus) || __STDC_VERSION__ >= 202311L
  : int32_t
#endif // defined(__cplusplus) || __STDC_VERSION__ >= 202311L
 {
    // Not stopping.
    RG_STOP_NONE = 0,
    // No target has been set (or it was cleared).
    RG_STOP_NO_TARGET = 1,
    // The target is older than `target_timeout_s`.
    RG_STOP_TARGET_STALE = 2,
    // An obstacle within `d_min_m` of the path stopped the advance (Eq. 25).
    RG_STOP_OBSTACLE_ON_PATH = 3,
    // The clearance query failed: treated as blocked at the tool.
    RG_STOP_CLEARANCE_QUERY_FAILED = 4,
    // A stop was requested (until resumed).
    RG_STOP_REQUESTED = 5,
    // The pick finished: the arm holds the object.
    RG_STOP_PICK_DONE = 6,
    // The pick's attempts are exhausted (each ended in an empty closure or a slip).
    RG_STOP_PICK_FAILED = 7,
    // The pick failed: the gripper did not report the commanded opening within `gripper_timeout_s` (approaching or retreating), or the last attempt's closure had no settled report within it.
    RG_STOP_PICK_GRIPPER_TIMEOUT = 8,
    // The pick failed: an attempt did not reach the pre-grasp (matched to the object, gripper open) within `pick_approach_timeout_s`.
    RG_STOP_PICK_APPROACH_TIMEOUT = 9,
    // The pick failed: the descent did not meet the grasp tolerances within `pick_descent_timeout_s`.
    RG_STOP_PICK_DESCENT_TIMEOUT = 10,
    // The pick failed: the lift did not arrive within `pick_lift_timeout_s` (the gripper stays closed).
    RG_STOP_PICK_LIFT_TIMEOUT = 11,
    // The pick failed: the retreat did not reach the pre-grasp within `pick_retreat_timeout_s`.
    RG_STOP_PICK_RETREAT_TIMEOUT = 12,
};
#ifndef __cplusplus
#if __STDC_VERSION__ >= 202311L
typedef enum rg_stop_reason rg_stop_reason;
#else
typedef int32_t rg_stop_reason;
#endif // __STDC_VERSION__ >= 202311L
#endif // __cplusplus

// State of the 1 kHz output stream. Values are stable (the ABI carries them): never renumber.
enum rg_stream_state
#if defined(__cplusplus) || __STDC_VERSION__ >= 202311L
  : int32_t
#endif // defined(__cplusplus) || __STDC_VERSION__ >= 202311L
 {
    // Following the planner's setpoints.
    RG_STREAM_TRACKING = 0,
    // No fresh setpoint (or a stop request): ramping down to zero.
    RG_STREAM_RAMPING_DOWN = 1,
    // Ramped down: the output is zero.
    RG_STREAM_STOPPED = 2,
};
#ifndef __cplusplus
#if __STDC_VERSION__ >= 202311L
typedef enum rg_stream_state rg_stream_state;
#else
typedef int32_t rg_stream_state;
#endif // __STDC_VERSION__ >= 202311L
#endif // __cplusplus

// Joint type of a joint description. Values are stable (the ABI carries them): never renumber.
enum rg_joint_kind
#if defined(__cplusplus) || __STDC_VERSION__ >= 202311L
  : int32_t
#endif // defined(__cplusplus) || __STDC_VERSION__ >= 202311L
 {
    // Rotation about the axis, within position limits.
    RG_JOINT_REVOLUTE = 0,
    // Translation along the axis.
    RG_JOINT_PRISMATIC = 1,
    // No motion: folded into the chain.
    RG_JOINT_FIXED = 2,
    // Revolute without position limits.
    RG_JOINT_CONTINUOUS = 3,
};
#ifndef __cplusplus
#if __STDC_VERSION__ >= 202311L
typedef enum rg_joint_kind rg_joint_kind;
#else
typedef int32_t rg_joint_kind;
#endif // __STDC_VERSION__ >= 202311L
#endif // __cplusplus

// Kind of a parameter's value (explicit values, never renumbered).
enum rg_param_kind
#if defined(__cplusplus) || __STDC_VERSION__ >= 202311L
  : int32_t
#endif // defined(__cplusplus) || __STDC_VERSION__ >= 202311L
 {
    // A real number (`f64`).
    RG_PARAM_REAL = 0,
    // An unsigned integer (`usize`); passed as a double holding an integer.
    RG_PARAM_INTEGER = 1,
    // A boolean; passed as 0.0 / 1.0.
    RG_PARAM_BOOL = 2,
    // A value enum; passed as a double holding one of the enum's values, which are the
    // integers of the parameter's range.
    RG_PARAM_ENUM = 3,
};
#ifndef __cplusplus
#if __STDC_VERSION__ >= 202311L
typedef enum rg_param_kind rg_param_kind;
#else
typedef int32_t rg_param_kind;
#endif // __STDC_VERSION__ >= 202311L
#endif // __cplusplus

// The control law that plans the setpoints (parameter `law`; explicit values, never
// renumbered). The baselines of §5.1 share the controller's target estimate, PI, orientation
// gains, resolution into joint velocities (damped pseudo-inverse, null-space tasks, braking
// before position limits), speed caps, limit shaping and grasp trigger
// (rust-core/src/baseline.rs) and run under the same pick phases; they have no line, no trace
// term and no obstacle regulation.
enum rg_control_law
#if defined(__cplusplus) || __STDC_VERSION__ >= 202311L
  : int32_t
#endif // defined(__cplusplus) || __STDC_VERSION__ >= 202311L
 {
    // The reactive grasp controller (§3, the default).
    RG_LAW_OURS = 0,
    // Closed-loop pseudo-inverse Jacobian servo: `q̇ = J⁺ [v; ω]` every cycle from the measured
    // pose, v from the same PI (a straight Cartesian path: stronger than the paper's PIJ).
    RG_LAW_PIJ = 1,
    // Position-based visual servoing: the twist in the camera (tool) frame capped per axis (§5.1 baseline).
    RG_LAW_VS = 2,
    // The paper's PIJ (§5.1): the joint velocity `J⁺ [v; ω]` computed when a perception arrives
    // and applied open loop until the next one (a straight line in joint space, not in
    // Cartesian space).
    RG_LAW_PIJ_OPEN_LOOP = 3,
};
#ifndef __cplusplus
#if __STDC_VERSION__ >= 202311L
typedef enum rg_control_law rg_control_law;
#else
typedef int32_t rg_control_law;
#endif // __STDC_VERSION__ >= 202311L
#endif // __cplusplus

// Which distance `d` Eq. (25) regulates on (parameter `obstacle_distance`; explicit values,
// never renumbered).
enum rg_obstacle_distance
#if defined(__cplusplus) || __STDC_VERSION__ >= 202311L
  : int32_t
#endif // defined(__cplusplus) || __STDC_VERSION__ >= 202311L
 {
    // The paper's: the arc along EE⁺ from the end-effector to the first blocked waypoint w_o.
    RG_OBSTACLE_DISTANCE_WAYPOINT = 0,
    // The free arc: up to the waypoint before w_o plus that waypoint's clearance above d_min
    // (with a 1-Lipschitz clearance, how far the path is certainly free), over d_max − d_min.
    RG_OBSTACLE_DISTANCE_FREE_ARC = 1,
};
#ifndef __cplusplus
#if __STDC_VERSION__ >= 202311L
typedef enum rg_obstacle_distance rg_obstacle_distance;
#else
typedef int32_t rg_obstacle_distance;
#endif // __STDC_VERSION__ >= 202311L
#endif // __cplusplus

// What the caller should do with the gripper, in the planner output
// (a level, repeated every cycle). Values are stable (the ABI carries them): never renumber.
enum rg_gripper_command
#if defined(__cplusplus) || __STDC_VERSION__ >= 202311L
  : int32_t
#endif // defined(__cplusplus) || __STDC_VERSION__ >= 202311L
 {
    // No request (pick disabled, or no target).
    RG_GRIPPER_NONE = 0,
    // Open to gripper_width_m at gripper_speed_m_s.
    RG_GRIPPER_OPEN = 1,
    // Grasp: close at gripper_speed_m_s with gripper_force_n.
    RG_GRIPPER_CLOSE = 2,
};
#ifndef __cplusplus
#if __STDC_VERSION__ >= 202311L
typedef enum rg_gripper_command rg_gripper_command;
#else
typedef int32_t rg_gripper_command;
#endif // __STDC_VERSION__ >= 202311L
#endif // __cplusplus

// The desired joint velocity exceeded a joint's limit and was scaled down.
#define RG_FLAG_JOINT_VELOCITY_SATURATED 1

// The setpoint change was limited to what one transition can do.
#define RG_FLAG_STEP_LIMITED 2

// A joint is braking before its position limit.
#define RG_FLAG_POSITION_BRAKING 4

// The target is beyond the arm's reach: the motion saturates toward it.
#define RG_FLAG_OUT_OF_REACH 8

// The pseudo-inverse is damped (near a singularity).
#define RG_FLAG_NEAR_SINGULARITY 16

// The local fit was degenerate; the straight line direction was used.
#define RG_FLAG_FIT_FALLBACK 32

// The Cartesian speed cap was active.
#define RG_FLAG_CARTESIAN_SPEED_CAPPED 64

// The rg_config parameters in table order, for X-macros: X(field name, C type, rg_param_kind).
#define RG_CONFIG_PARAMS(X) \
    X(sample_period_s, double, RG_PARAM_REAL) \
    X(setpoint_period_s, double, RG_PARAM_REAL) \
    X(rise_fraction, double, RG_PARAM_REAL) \
    X(limit_margin, double, RG_PARAM_REAL) \
    X(position_margin_rad, double, RG_PARAM_REAL) \
    X(stale_after_s, double, RG_PARAM_REAL) \
    X(waypoint_spacing_m, double, RG_PARAM_REAL) \
    X(window_half_size, size_t, RG_PARAM_INTEGER) \
    X(polynomial_degree, size_t, RG_PARAM_INTEGER) \
    X(reanchor_distance_m, double, RG_PARAM_REAL) \
    X(trace_gain_per_s, double, RG_PARAM_REAL) \
    X(orientation_gain_per_s, double, RG_PARAM_REAL) \
    X(orientation_ki_per_s2, double, RG_PARAM_REAL) \
    X(alpha_max_m_s, double, RG_PARAM_REAL) \
    X(alpha_kp_per_s, double, RG_PARAM_REAL) \
    X(alpha_ki_per_s2, double, RG_PARAM_REAL) \
    X(alpha_integral_zone_m, double, RG_PARAM_REAL) \
    X(terminal_distance_m, double, RG_PARAM_REAL) \
    X(linear_speed_max_m_s, double, RG_PARAM_REAL) \
    X(angular_speed_max_rad_s, double, RG_PARAM_REAL) \
    X(d_min_m, double, RG_PARAM_REAL) \
    X(d_max_m, double, RG_PARAM_REAL) \
    X(manipulability_threshold, double, RG_PARAM_REAL) \
    X(damping_max, double, RG_PARAM_REAL) \
    X(nullspace_gain_per_s, double, RG_PARAM_REAL) \
    X(posture_gain_per_s, double, RG_PARAM_REAL) \
    X(grasp_position_tolerance_m, double, RG_PARAM_REAL) \
    X(grasp_orientation_tolerance_rad, double, RG_PARAM_REAL) \
    X(grasp_velocity_tolerance_m_s, double, RG_PARAM_REAL) \
    X(target_timeout_s, double, RG_PARAM_REAL) \
    X(virtual_orientation, uint8_t, RG_PARAM_BOOL) \
    X(virtual_orientation_blend_m, double, RG_PARAM_REAL) \
    X(target_velocity_filter_s, double, RG_PARAM_REAL) \
    X(target_filter_s, double, RG_PARAM_REAL) \
    X(target_prediction_max_s, double, RG_PARAM_REAL) \
    X(law, rg_control_law, RG_PARAM_ENUM) \
    X(obstacle_distance, rg_obstacle_distance, RG_PARAM_ENUM) \
    X(pick_enabled, uint8_t, RG_PARAM_BOOL) \
    X(pick_standoff_m, double, RG_PARAM_REAL) \
    X(pick_lateral_tolerance_m, double, RG_PARAM_REAL) \
    X(pick_pregrasp_tolerance_m, double, RG_PARAM_REAL) \
    X(pick_match_velocity_tolerance_m_s, double, RG_PARAM_REAL) \
    X(pick_abort_lateral_m, double, RG_PARAM_REAL) \
    X(pick_descent_speed_m_s, double, RG_PARAM_REAL) \
    X(pick_axial_velocity_tolerance_m_s, double, RG_PARAM_REAL) \
    X(pick_lift_height_m, double, RG_PARAM_REAL) \
    X(pick_lift_direction_x, double, RG_PARAM_REAL) \
    X(pick_lift_direction_y, double, RG_PARAM_REAL) \
    X(pick_lift_direction_z, double, RG_PARAM_REAL) \
    X(pick_lift_speed_m_s, double, RG_PARAM_REAL) \
    X(pick_lift_carry_s, double, RG_PARAM_REAL) \
    X(pick_max_attempts, size_t, RG_PARAM_INTEGER) \
    X(gripper_width_m, double, RG_PARAM_REAL) \
    X(gripper_grasp_width_m, double, RG_PARAM_REAL) \
    X(gripper_speed_m_s, double, RG_PARAM_REAL) \
    X(gripper_force_n, double, RG_PARAM_REAL) \
    X(gripper_timeout_s, double, RG_PARAM_REAL) \
    X(pick_closing_compliance_m_s_per_n, double, RG_PARAM_REAL) \
    X(pick_closing_force_integral_m_s2_per_n, double, RG_PARAM_REAL) \
    X(pick_contact_force_n, double, RG_PARAM_REAL) \
    X(pick_closing_axis_tolerance_m, double, RG_PARAM_REAL) \
    X(external_force_timeout_s, double, RG_PARAM_REAL) \
    X(pick_approach_timeout_s, double, RG_PARAM_REAL) \
    X(pick_descent_timeout_s, double, RG_PARAM_REAL) \
    X(pick_lift_timeout_s, double, RG_PARAM_REAL) \
    X(pick_retreat_timeout_s, double, RG_PARAM_REAL) \
    X(pick_occlusion_timeout_s, double, RG_PARAM_REAL) \
    X(pick_disagreement_m, double, RG_PARAM_REAL) \
    X(pick_force_tare_s, double, RG_PARAM_REAL) \
    X(vs_axis_speed_fraction, double, RG_PARAM_REAL) \
    X(acceleration_feedforward, uint8_t, RG_PARAM_BOOL) \
    X(target_acceleration_filter_s, double, RG_PARAM_REAL) \
    X(grasp_symmetry_order, size_t, RG_PARAM_INTEGER) \
    X(grasp_symmetry_hysteresis_rad, double, RG_PARAM_REAL) \
    X(target_acceleration_max_m_s2, double, RG_PARAM_REAL) \
    X(target_position_noise_m, double, RG_PARAM_REAL) \
    X(pick_disagreement_sigmas, double, RG_PARAM_REAL) \
    X(pick_descent_contact_force_n, double, RG_PARAM_REAL) \
    X(grasp_across_motion, uint8_t, RG_PARAM_BOOL) \
    X(grasp_across_motion_speed_m_s, double, RG_PARAM_REAL) \
    X(pick_descent_kp_per_s, double, RG_PARAM_REAL)

// Parameters of the planner and of the 1 kHz stream (one struct for both, so the two loops
// agree). Initialise with `rg_config_init`, which also sets `struct_size`; change fields
// (directly, or by name with `rg_config_set_param`, which checks the value); pass to
// `rg_controller_new` / `rg_interpolator_new`. Each field: what it is; its unit, default
// and valid range (the table `rg_config_param_info` returns; `rg_config_validate` also
// checks sample_period_s <= setpoint_period_s <= stale_after_s and d_min_m < d_max_m).
typedef struct rg_config {
    // `sizeof(rg_config)` as the caller compiled it: checked against this library's.
    size_t struct_size;
    // Output period of the stream (1 ms for the Franka FCI).
    // [s], default 0.001, range (0, inf).
    double sample_period_s;
    // Nominal period T_p of the planner's setpoints, at least sample_period_s; the planner runs at this period.
    // [s], default 0.016666666666666666, range (0, inf).
    double setpoint_period_s;
    // Rise time T_c of a setpoint transition as a fraction of T_p (the paper uses 80 %).
    // default 0.8, range (0, 1].
    double rise_fraction;
    // Fraction of the velocity, acceleration and jerk limits that the stream may use.
    // default 0.9, range (0, 1].
    double limit_margin;
    // Distance kept from each joint position limit.
    // [rad], default 0.02, range [0, inf).
    double position_margin_rad;
    // Without a new setpoint for this long (at least setpoint_period_s), the stream ramps down to zero.
    // [s], default 0.05, range (0, inf).
    double stale_after_s;
    // δ, spacing of the waypoints of EE⁺ (§3.2).
    // [m], default 0.01, range (0, inf).
    double waypoint_spacing_m;
    // L, waypoints on each side of w_ee in the local fit (§3.3).
    // default 5, range [1, 16].
    size_t window_half_size;
    // D, degree of the local polynomials (§3.3).
    // default 3, range [1, 4].
    size_t polynomial_degree;
    // Restart the line from the tool when it is this far from its waypoint (pushed away).
    // [m], default 0.05, range (0, inf).
    double reanchor_distance_m;
    // ξ of Eq. (10), the position weight of K in Eq. (20).
    // [1/s], default 4, range [0, inf).
    double trace_gain_per_s;
    // K_R of Eq. (14), the orientation weight of K in Eq. (20).
    // [1/s], default 3, range [0, inf).
    double orientation_gain_per_s;
    // Integral gain on the orientation error within alpha_integral_zone_m of the goal (tracks a turning target without the lag of Eq. 14).
    // [1/s^2], default 2.25, range [0, inf).
    double orientation_ki_per_s2;
    // Cap of ours' advancing speed α along the line (§5).
    // [m/s], default 0.3, range (0, inf).
    double alpha_max_m_s;
    // Proportional gain of the PI that sets α from the remaining distance (§5).
    // [1/s], default 4, range [0, inf).
    double alpha_kp_per_s;
    // Integral gain of the PI that sets α (§5).
    // [1/s^2], default 4, range [0, inf).
    double alpha_ki_per_s2;
    // The PI of α integrates only within this remaining distance.
    // [m], default 0.06, range [0, inf).
    double alpha_integral_zone_m;
    // Within this distance of the goal the line law blends into a direct servo.
    // [m], default 0.015, range [0, inf).
    double terminal_distance_m;
    // Cap of the end-effector's linear speed, the same for every law (§5.1: the same maximum controlled velocity); the baselines' PI is capped at it too.
    // [m/s], default 0.3, range (0, inf).
    double linear_speed_max_m_s;
    // Cap of the end-effector's angular speed, the same for every law.
    // [rad/s], default 1.5, range (0, inf).
    double angular_speed_max_rad_s;
    // Eq. (25): full stop at this distance from the first blocked waypoint (less than d_max_m).
    // [m], default 0.05, range [0, inf).
    double d_min_m;
    // Eq. (25): full speed from this distance to the first blocked waypoint on.
    // [m], default 0.25, range (0, inf).
    double d_max_m;
    // Damping of the pseudo-inverse grows below this manipulability sqrt(det(J J^T)).
    // default 0.01, range [0, inf).
    double manipulability_threshold;
    // Largest damping of the pseudo-inverse (at zero manipulability).
    // default 0.05, range (0, inf).
    double damping_max;
    // Gain of the joint-limit task in the null space.
    // [1/s], default 1, range [0, inf).
    double nullspace_gain_per_s;
    // Gain of the posture task in the null space (pulls the redundant degree of freedom toward the rest posture).
    // [1/s], default 0.5, range [0, inf).
    double posture_gain_per_s;
    // Grasp event: largest distance of the tool from the goal.
    // [m], default 0.01, range (0, inf).
    double grasp_position_tolerance_m;
    // Grasp event: largest orientation error of the tool.
    // [rad], default 0.1, range (0, inf).
    double grasp_orientation_tolerance_rad;
    // Grasp event: largest speed of the tool relative to the target.
    // [m/s], default 0.05, range (0, inf).
    double grasp_velocity_tolerance_m_s;
    // A target older than this brings the arm to a smooth stop.
    // [s], default 0.5, range (0, inf).
    double target_timeout_s;
    // Virtual orientation along EE⁺ (§4, tasks 2-3). With pick_enabled the pre-grasp on the grasp's approach axis takes its role, and in physics it caused every remaining tabletop and handover failure of the pick (docs/RESULTS.md): leave it off with the pick.
    // default 0, 0 or 1 (any other byte is refused).
    uint8_t virtual_orientation;
    // Distance at which the virtual orientation has fully handed over to the grasp one.
    // [m], default 0.3, range (0, inf).
    double virtual_orientation_blend_m;
    // Time constant of the target-velocity estimate used by the grasp event.
    // [s], default 0.1, range (0, inf).
    double target_velocity_filter_s;
    // Time constant of the low-pass on the perceived target pose (0: none).
    // [s], default 0.03, range [0, inf).
    double target_filter_s;
    // Predict the target to the current time from its estimated velocity up to this horizon (0: no prediction, the paper's behaviour).
    // [s], default 0.3, range [0, inf).
    double target_prediction_max_s;
    // The control law (rg_control_law): 0 ours (§3), 1 PIJ as a closed-loop servo, 2 VS, 3 the paper's open-loop PIJ (the §5.1 baselines: same estimate, PI, speed caps, resolution with the null-space tasks, grasp trigger and pick phases; no line, no obstacle regulation).
    // default RG_LAW_OURS, range [0, 3].
    rg_control_law law;
    // Eq. (25)'s distance d (rg_obstacle_distance): 0 the arc from the end-effector to the first blocked waypoint w_o (the paper's), 1 the free arc before w_o plus its clearance above d_min_m.
    // default RG_OBSTACLE_DISTANCE_WAYPOINT, range [0, 1].
    rg_obstacle_distance obstacle_distance;
    // Pick phases: pre-grasp, descent, closure, lift and retry over the control law (false: the paper's behaviour, phases 0-3 only).
    // default 1, 0 or 1 (any other byte is refused).
    uint8_t pick_enabled;
    // Pick: distance of the pre-grasp from the grasp pose, back along the approach axis (the grasp's tool z).
    // [m], default 0.05, range [0, 0.5].
    double pick_standoff_m;
    // Pick: the descent starts when the tool is this close to the pre-grasp across the approach axis.
    // [m], default 0.005, range (0, inf).
    double pick_lateral_tolerance_m;
    // Pick: the descent starts when the tool is this close to the pre-grasp (and retreating ends).
    // [m], default 0.01, range (0, inf).
    double pick_pregrasp_tolerance_m;
    // Pick: the descent starts when the tool moves with the object to within this speed.
    // [m/s], default 0.03, range (0, inf).
    double pick_match_velocity_tolerance_m_s;
    // Pick: a descent whose lateral error grows beyond this goes back to the pre-grasp (same attempt).
    // [m], default 0.015, range (0, inf).
    double pick_abort_lateral_m;
    // Pick: cap of the advancing speed while descending and closing.
    // [m/s], default 0.1, range (0, inf).
    double pick_descent_speed_m_s;
    // Pick: the grasp event needs the relative speed along the approach axis under this (besides grasp_velocity_tolerance_m_s).
    // [m/s], default 0.01, range (0, inf).
    double pick_axial_velocity_tolerance_m_s;
    // Pick: lift height once the gripper holds.
    // [m], default 0.1, range [0, 1].
    double pick_lift_height_m;
    // Pick: lift direction, x component (base frame; the direction is normalised, its norm must be at least 0.5).
    // default 0, range (-inf, inf).
    double pick_lift_direction_x;
    // Pick: lift direction, y component (base frame).
    // default 0, range (-inf, inf).
    double pick_lift_direction_y;
    // Pick: lift direction, z component (base frame; default straight up).
    // default 1, range (-inf, inf).
    double pick_lift_direction_z;
    // Pick: cap of the advancing speed while lifting.
    // [m/s], default 0.1, range (0, inf).
    double pick_lift_speed_m_s;
    // Pick: the lift carries on with the object's velocity (across the lift direction) ramped down to zero over this time, so the object leaves its support moving with it.
    // [s], default 0.3, range [0, inf).
    double pick_lift_carry_s;
    // Pick: attempts before the pick fails (an empty closure or a slip starts the next one).
    // default 3, range [1, 100].
    size_t pick_max_attempts;
    // Pick: gripper opening commanded while approaching and retreating.
    // [m], default 0.08, range (0, inf).
    double gripper_width_m;
    // Pick: expected object width sent with the close command (a hint, e.g. franka_gripper's grasp width).
    // [m], default 0.05, range [0, inf).
    double gripper_grasp_width_m;
    // Pick: speed of the gripper commands, the rate of the opening between the fingers (franka_gripper's Move and Grasp speed; each finger at half).
    // [m/s], default 0.05, range (0, inf).
    double gripper_speed_m_s;
    // Pick: grasp force of the close command.
    // [N], default 20, range (0, inf).
    double gripper_force_n;
    // Pick: a closure without a settled gripper report for this long counts as empty (after the last attempt: RG_STOP_PICK_GRIPPER_TIMEOUT); a gripper commanded open that has not reported open this long after the approach or the retreat began fails the pick (RG_STOP_PICK_GRIPPER_TIMEOUT).
    // [s], default 3, range (0, inf).
    double gripper_timeout_s;
    // Pick: while closing, once the reported external force on the tool exceeds pick_contact_force_n, the tool yields to it at this velocity per newton beyond that force (an admittance: the object held by the fingers and by its support or a person's hand cannot load the joint impedance up to the collision reflex); 0 = no yielding.
    // [m/s/N], default 0.002, range [0, inf).
    double pick_closing_compliance_m_s_per_n;
    // Pick: while closing in contact, the integral (the velocity the tool moves with) learns the velocity of the object's holder from the force beyond pick_contact_force_n at this rate per newton (with the compliance, a PI on the force: a holder that speeds up leaves no lasting force); 0 = the integral held at contact.
    // [m/s^2/N], default 0.02, range [0, inf).
    double pick_closing_force_integral_m_s2_per_n;
    // Pick: the external force above which the closing tool is in contact (the correction toward the perceived object stops; the tool yields to the force beyond it and its integral learns from it); also the dead band of the force estimate.
    // [N], default 3, range (0, inf).
    double pick_contact_force_n;
    // Pick: the grasp event needs the tool centred on the object along the fingers' closing axis (the tool's y) within this: off-centre, one finger touches first and pushes the object with up to the grasp force, which a held object passes on to the arm.
    // [m], default 0.003, range (0, inf).
    double pick_closing_axis_tolerance_m;
    // An external force report older than this (controller clock) is not used.
    // [s], default 0.1, range (0, inf).
    double external_force_timeout_s;
    // Pick: an attempt that has not started its descent this long after it began (pre-grasp reached, moving with the object, gripper open) fails the pick (RG_STOP_PICK_APPROACH_TIMEOUT).
    // [s], default 60, range (0, inf).
    double pick_approach_timeout_s;
    // Pick: a descent that has not met the grasp tolerances after this long fails the pick (RG_STOP_PICK_DESCENT_TIMEOUT).
    // [s], default 10, range (0, inf).
    double pick_descent_timeout_s;
    // Pick: a lift that has not arrived this long after the gripper reported holding fails the pick, the gripper kept closed (RG_STOP_PICK_LIFT_TIMEOUT); more than pick_lift_carry_s.
    // [s], default 10, range (0, inf).
    double pick_lift_timeout_s;
    // Pick: a retreat that has not reached the pre-grasp with the gripper open after this long fails the pick (RG_STOP_PICK_RETREAT_TIMEOUT).
    // [s], default 10, range (0, inf).
    double pick_retreat_timeout_s;
    // Pick: in the descent (and backing off from it) the hand hides the object from a camera over the last centimetres: the target may be this old there before the arm stops (RG_STOP_TARGET_STALE), the grasp pose predicted over the whole age at the estimated velocity; the closure moves on what the pick learned of the object's motion and on the force, without perception; elsewhere target_timeout_s.
    // [s], default 1, range (0, inf).
    double pick_occlusion_timeout_s;
    // Pick: a perception farther than this (and than pick_disagreement_sigmas of its noise) across the approach axis from where the previous one, moved on at the estimated velocity, said the object would be (the object changed its motion) stops the descent at once: the tool backs off along the approach axis to the pre-grasp, then approaches again (same attempt). A fresh perception's disagreement along the closing axis also counts against the grasp event's centring.
    // [m], default 0.005, range (0, inf).
    double pick_disagreement_m;
    // Pick: time constant of the force reference (tare) taken while approaching, before any contact is possible, and subtracted from every external force report after it (a constant offset of the robot's estimate removed exactly); 0 = no tare.
    // [s], default 0.2, range [0, inf).
    double pick_force_tare_s;
    // VS: each camera-frame axis of the twist capped at this fraction of linear_speed_max_m_s (and of angular_speed_max_rad_s); 1/sqrt(3), the default, keeps the norm within the common cap (§5.1: the same maximum controlled velocity); 1 is VS's sensitivity row.
    // default 0.5773502691896258, range (0, 1].
    double vs_axis_speed_fraction;
    // Feed the target's estimated acceleration forward into the integrals that learn its velocity (the PI of α of every law within alpha_integral_zone_m, the pick's servo and hold), until the next perception is due: no steady lag behind an object that accelerates (carried on a curve: v²/r); false: a lag of acceleration / alpha_ki_per_s2.
    // default 1, 0 or 1 (any other byte is refused).
    uint8_t acceleration_feedforward;
    // Time constant of the target-acceleration estimate (a low-pass of the change of the velocity estimate between perceptions).
    // [s], default 0.2, range (0, inf).
    double target_acceleration_filter_s;
    // Order of the object's symmetry about the grasp's approach axis (a cube grasped from above: 4; 1: none): of the equivalent grasp poses (turned about the tool z by 360°/order) the one nearest the current estimate is kept, so an object that turns is followed continuously whatever equivalent the detector reports.
    // default 1, range [1, 360].
    size_t grasp_symmetry_order;
    // Before the descent (approaching, retreating) the grasp moves to the symmetric equivalent nearest the tool when it is nearer the tool than the kept one by more than this (the first perception takes the nearest).
    // [rad], default 0.3, range [0, inf).
    double grasp_symmetry_hysteresis_rad;
    // The acceleration fed forward (acceleration_feedforward) is capped at this norm: the integrals follow a smooth motion (a carrier's curve, v²/r of a few cm/s²); an abrupt change (a belt that stops, a push, a cube sliding) is the descent's disagreement check's, and its estimate, late by the filters, would overshoot.
    // [m/s^2], default 0.1, range [0, inf).
    double target_acceleration_max_m_s2;
    // The perception's position noise, its standard deviation per axis (e.g. a camera's 1 mm): with target_velocity_filter_s it gives the noise of the innovation and of the velocity estimate of an object that keeps its motion, against which pick_disagreement_sigmas judges them; 0 = exact perception.
    // [m], default 0.001, range [0, inf).
    double target_position_noise_m;
    // Pick: the descent backs off once a perception after its start disagrees with the estimate by more than this many standard deviations of its noise (target_position_noise_m), and no less than pick_disagreement_m, across the approach axis, once the velocity estimate changed since the descent began by more than this many standard deviations of its change, or once a perception lies off the least-squares line through the descent's earlier perceptions but the last two by more than this many standard deviations of its residual (4.5: a false back-off once in about 8 000 perceptions of an object that keeps its motion, the three tests together).
    // default 4.5, range (0, inf).
    double pick_disagreement_sigmas;
    // Pick: a fresh external force report (the tare removed) above this during the descent means a finger met the object (it moved where the hand hid it): the descent backs off along the approach axis at once; above the force estimate's noise (about 1 N per axis), below franka_ros's collision reflex (20 N).
    // [N], default 8, range (0, inf).
    double pick_descent_contact_force_n;
    // Of a symmetric object's equivalent grasps (grasp_symmetry_order > 1), while it moves, the one whose fingers close most nearly across its motion (measured against the tool turned so; a cube: within 45° of across): what the estimate gets wrong along the motion (its lag, a belt that stops or restarts while the hand hides the object) moves the object along the open fingers instead of into one; an object at rest keeps the grasp chosen. For a camera that sees between the fingers (overhead): one beside the belt, with the fingers closing toward it, loses the object behind the near finger from 10 cm above. false: the equivalent nearest the tool.
    // default 0, 0 or 1 (any other byte is refused).
    uint8_t grasp_across_motion;
    // The object's speed across the approach axis from which it has a direction of motion for grasp_across_motion (above the velocity estimate's noise at rest, about 1.4 × 9 mm/s at 30 Hz and 1 mm noise, below a slow belt's 2 m/min).
    // [m/s], default 0.025, range (0, inf).
    double grasp_across_motion_speed_m_s;
    // Pick: the descent's proportional gain along the approach axis (across it alpha_kp_per_s), its speed capped at pick_descent_speed_m_s: the exponential tail from e₀ to e₁ lasts ln(e₀/e₁)/gain, and the hand hides the object over it (the object dead-reckoned on its estimated velocity, a change of its motion unseen); the grasp event's axial speed tolerance is met at pick_axial_velocity_tolerance_m_s / gain from the grasp pose.
    // [1/s], default 4, range (0, inf).
    double pick_descent_kp_per_s;
} rg_config;

// Version of this ABI; bumped on any incompatible change. Compare with `rg_abi_version()`.
#define RG_ABI_VERSION 3

// Largest number of actuated joints of a model (the arrays of `rg_planner_output` have this size).
#define RG_MAX_DOF 7

// Capacity of the per-handle last-error message, NUL included.
#define RG_ERROR_CAPACITY 256

// What the caller reports about the gripper (`rg_controller_set_gripper_state`).
//
// `moving` and `holding` are C-safe booleans: 1 (true) or 0 (false), any other byte refused.
// `moving` must be 1 from the moment a command (a change of `gripper_command` or
// `gripper_width_m`) is sent until the motion it started has finished, including the time
// before the hand starts: a report with `moving` 0 stamped at or after the grasp event's
// cycle is the closure's outcome (`holding` 1: lift; 0: the closure was empty, retry or
// fail), and a report of a hand at rest, open (`holding` 0, `width_m` at least 0.9 ×
// `gripper_width_m`), lets the descent start. After a successful closure, a report with `moving`
// 0 and `holding` 0 is a slip. `holding` is the hand's judgement that it holds an
// object: with franka_gripper, the last grasp action succeeded (the fingers stopped within the
// grasp goal's epsilon of its width: the epsilon is the caller's, the grasp width is
// `gripper_grasp_width_m`), no open since, and the width not below the grasp width minus the
// inner epsilon.
typedef struct rg_gripper_state {
    // Controller clock, as the targets' stamps.
    double stamp_s;
    // Measured opening between the fingers.
    double width_m;
    // The fingers are still moving (closing or opening not finished).
    // 1 (true) or 0 (false); any other byte is refused (`RG_ERR_OUT_OF_RANGE` naming the field).
    uint8_t moving;
    // The gripper's own judgement: an object is held between the fingers under force.
    // 1 (true) or 0 (false); any other byte is refused (`RG_ERR_OUT_OF_RANGE` naming the field).
    uint8_t holding;
} rg_gripper_state;

// What the caller reports about the external force on the tool
// (`rg_controller_set_external_force`), in the base frame. franka_ros' `F_ext` (libfranka's
// `K_F_ext_hat_K`) is expressed in the stiffness frame `<arm_id>_K`, not the base frame: rotate
// it into the base frame (libfranka's `O_F_ext_hat_K` is the same force in the base frame), and
// negate it (see `base_force_n`).
typedef struct rg_external_force {
    // Controller clock, as the targets' stamps.
    double stamp_s;
    // The force the environment exerts on the robot at the tool (base frame; franka_ros'
    // `F_ext`, libfranka's `O_F_ext_hat_K`, is the force the robot exerts: negate it).
    double base_force_n[3];
} rg_external_force;

// One planner cycle's result (see the Rust `PlannerOutput`). Arrays hold `dof` entries.
typedef struct rg_planner_output {
    // Number of valid entries of the joint arrays (the model's DoF).
    size_t dof;
    // The setpoint for the interpolator, already inside the limits' per-step budget.
    double qd_setpoint_rad_s[RG_MAX_DOF];
    // Where the controller is after this cycle.
    rg_phase phase;
    // Why the command is (ramping) to zero (`StopReason::None` while tracking).
    rg_stop_reason stop_reason;
    // True in the one cycle in which the grasp tolerances were first met (close the gripper).
    // 1 (true) or 0 (false).
    uint8_t grasp_event;
    // Advancing speed α after all scales.
    double alpha_m_s;
    // Collision regulation scale (Eq. 25) × external speed scale.
    double velocity_scale;
    // Distance from the tool to the (predicted) goal position (with the pick phases: to the
    // grasp pose, whatever the phase's goal).
    double distance_to_target_m;
    // Angle of the rotation from the tool's orientation to the grasp orientation.
    double orientation_error_rad;
    // True when a waypoint of EE⁺ (or the tool) is within `d_min` of an obstacle (§3.7).
    // 1 (true) or 0 (false).
    uint8_t blocked;
    // First blocked waypoint of EE⁺ (base frame; valid when `blocked`).
    double blocked_waypoint_m[3];
    // Arc length along EE⁺ from the tool to the blocked waypoint (∞ when not blocked).
    double distance_to_blocked_m;
    // Smallest clearance reported for the queried points.
    double min_clearance_m;
    // Yoshikawa manipulability `√det(J Jᵀ)` at the measured configuration.
    double manipulability;
    // Damping of the pseudo-inverse (0 away from singularities).
    double damping;
    // Bits of the `flags` module: what limited the command in this cycle.
    uint32_t flags;
    // Forward kinematics of the measured configuration.
    // Its position.
    double base_T_tool_position_m[3];
    // Its orientation (x, y, z, w).
    double base_T_tool_quat_xyzw[4];
    // Estimated target velocity (base frame).
    double target_velocity_m_s[3];
    // The gripper's desired state, repeated every cycle (a level, not an edge: send it when it
    // changes); no command with the pick disabled.
    // What the gripper should do.
    // An `rg_gripper_command` value (take one this header does not list, from a newer library, as none).
    int32_t gripper_command;
    // Opening for Open, the expected object width for Close.
    double gripper_width_m;
    // Speed of the opening between the fingers (the width's rate, franka_gripper's Move and
    // Grasp `speed`: each finger moves at half of it).
    double gripper_speed_m_s;
    // Grasp force for Close.
    double gripper_force_n;
    // 1-based attempt of the current pick (0: no target yet, or the pick disabled).
    uint32_t attempt;
} rg_planner_output;

// One joint as a URDF describes it (what walking a chain with urdfdom yields), plus the
// acceleration and jerk limits a URDF does not carry. Fixed joints are folded into the
// chain. Accepted (else `RG_ERR_INVALID_MODEL` naming the joint and the bound,
// `RG_ERR_NON_FINITE` for NaN/Inf): the origin within 10 m of the parent frame
// (`MAX_POSITION_M`); `q_min < q_max`, within ±1000 rad for a revolute joint
// (`MAX_JOINT_RANGE_RAD`), ±10 m for a prismatic one; `qd_max` in [1e-3, 100]
// (`MAX_JOINT_VELOCITY`), `qdd_max` in [1e-3, 1e4] (`MAX_JOINT_ACCELERATION`), `qddd_max` in
// [1e-3, 1e7] (`MAX_JOINT_JERK`), the lower bound `MIN_JOINT_LIMIT`: physical magnitudes, so
// that no accepted model makes an output non-finite (a placeholder such as DBL_MAX is refused).
typedef struct rg_joint_desc {
    // Revolute, prismatic, fixed or continuous.
    // An `rg_joint_kind` value (any other is refused: `RG_ERR_INVALID_ENUM`).
    int32_t kind;
    // `parent_T_joint` translation.
    double origin_xyz_m[3];
    // `parent_T_joint` rotation, URDF roll-pitch-yaw.
    double origin_rpy_rad[3];
    // Motion axis in the joint frame (need not be normalised; must be non-zero).
    double axis[3];
    // Lower position limit (rad or m; ignored for fixed and continuous joints).
    double q_min;
    // Upper position limit.
    double q_max;
    // Velocity limit (rad/s or m/s).
    double qd_max;
    // Acceleration limit (rad/s² or m/s²).
    double qdd_max;
    // Jerk limit (rad/s³ or m/s³).
    double qddd_max;
} rg_joint_desc;

// Per-joint limits of a model (entries past `dof` are 0).
typedef struct rg_joint_limits {
    // Number of valid entries of the joint arrays (the model's DoF).
    size_t dof;
    // Lower position limits.
    double q_min_rad[RG_MAX_DOF];
    // Upper position limits.
    double q_max_rad[RG_MAX_DOF];
    // Velocity limits.
    double qd_max_rad_s[RG_MAX_DOF];
    // Acceleration limits.
    double qdd_max_rad_s2[RG_MAX_DOF];
    // Jerk limits.
    double qddd_max_rad_s3[RG_MAX_DOF];
} rg_joint_limits;

// The operator's interaction area (§4.3): an upright cylinder in the base frame.
typedef struct rg_interaction_cylinder {
    // Centre of the bottom disc (base frame).
    double base_center_m[3];
    // Radius of the cylinder.
    double radius_m;
    // Height of the cylinder.
    double height_m;
} rg_interaction_cylinder;

// Status of every call. Values are stable: never renumbered, only appended.
enum rg_status
#if defined(__cplusplus) || __STDC_VERSION__ >= 202311L
  : int32_t
#endif // defined(__cplusplus) || __STDC_VERSION__ >= 202311L
 {
    // Success.
    RG_OK = 0,
    // A required pointer was NULL.
    RG_ERR_NULL_POINTER = 1,
    // An array length does not match (usually the robot's DoF).
    RG_ERR_WRONG_LENGTH = 2,
    // A number was NaN or infinite.
    RG_ERR_NON_FINITE = 3,
    // A quaternion's norm differs from 1 by more than 1e-3.
    RG_ERR_NON_UNIT_QUATERNION = 4,
    // A frame name or id that was never registered.
    RG_ERR_UNKNOWN_FRAME = 5,
    // A configuration value outside its documented range.
    RG_ERR_INVALID_CONFIG = 6,
    // A robot description that is not a serial chain the controller supports.
    RG_ERR_INVALID_MODEL = 7,
    // A value outside its documented range (a speed scale outside [0, 1], time going back).
    RG_ERR_OUT_OF_RANGE = 8,
    // An enum value from C that is not one of the documented values.
    RG_ERR_INVALID_ENUM = 9,
    // The model's number of actuated joints is not supported (6 or 7).
    RG_ERR_UNSUPPORTED_DOF = 10,
    // A string that is not valid UTF-8.
    RG_ERR_INVALID_UTF8 = 11,
    // A caller buffer is too small (the needed size is reported through the out count).
    RG_ERR_BUFFER_TOO_SMALL = 12,
    // The `struct_size` of a configuration struct does not match this library.
    RG_ERR_INCOMPATIBLE_STRUCT = 13,
    // The handle caught a panic earlier and refuses further calls.
    RG_ERR_POISONED = 14,
    // An internal error was caught at the boundary (the handle is now poisoned).
    RG_ERR_PANIC = 15,
    // A parameter name that is not in the configuration table.
    RG_ERR_UNKNOWN_PARAMETER = 16,
};
#ifndef __cplusplus
#if __STDC_VERSION__ >= 202311L
typedef enum rg_status rg_status;
#else
typedef int32_t rg_status;
#endif // __STDC_VERSION__ >= 202311L
#endif // __cplusplus

// The planner: one `rg_controller_step` per planner period.
typedef struct rg_controller rg_controller;

// The 1 kHz micro-interpolator; owned by the real-time loop.
typedef struct rg_interpolator rg_interpolator;

// A robot model (serial chain) with its kinematics workspace.
typedef struct rg_model rg_model;

// One row of the configuration table. All strings are static, NUL-terminated and owned by the
// library: never free them.
typedef struct rg_param_info {
    // The `rg_config` field name, e.g. "alpha_max_m_s".
    const char *name;
    // "m/s", "rad", "1/s", "s", ... ("" for none).
    const char *unit;
    // One line of documentation.
    const char *doc;
    // An `rg_param_kind` value.
    int32_t kind;
    // The value `rg_config_init` writes.
    double default_value;
    // Lower bound of the valid range.
    double min_value;
    // Upper bound of the valid range (may be +INFINITY).
    double max_value;
    // 1: the value must be > `min_value`; 0: >=.
    uint8_t min_exclusive;
    // 1: the value must be < `max_value`; 0: <=.
    uint8_t max_exclusive;
    // Byte offset of the field in `rg_config` (`offsetof(rg_config, name)`).
    size_t offset;
} rg_param_info;

// Clearance query: write the distance (m) from `points_xyz_m[3k..3k+3]` to the nearest
// obstacle into `clearance_m[k]` for k < n; return 0 on success. Any other value makes the
// controller treat the path as blocked at the tool (the arm stops smoothly). Must not throw.
typedef int32_t (*rg_clearance_fn)(void *user,
                                   const double *points_xyz_m,
                                   size_t n,
                                   double *clearance_m);

// One planner cycle's input, for `rg_controller_step`: the measured joints and time, and
// whatever else arrived since the previous cycle, each part present when its `has_` byte is 1
// (0: absent, the controller keeps its last value; any other byte is refused with
// `RG_ERR_OUT_OF_RANGE` naming the field). Start from `rg_cycle_input_init`.
typedef struct rg_cycle_input {
    // sizeof(rg_cycle_input) as the caller was compiled with (`rg_cycle_input_init` sets it).
    size_t struct_size;
    // Controller time (finite, within ±1e10 s, never decreasing).
    double t_s;
    // The measured joint positions, `n_q` of them (the model's DoF).
    const double *q_rad;
    // Length of `q_rad`.
    size_t n_q;
    // The measured joint velocities, `n_qd` of them (the model's DoF), or NULL (not measured).
    const double *qd_rad_s;
    // Length of `qd_rad_s` (unread when it is NULL).
    size_t n_qd;
    // 1: a new target perception (the `target_` fields), as `rg_controller_set_target`.
    uint8_t has_target;
    // The target's perception time (controller clock).
    double target_stamp_s;
    // The frame of the target's pose, an id from `rg_controller_add_frame` (0: the base frame).
    size_t target_frame_id;
    // The desired tool position for the grasp in the target's frame.
    double target_frame_T_goal_position_m[3];
    // The desired tool orientation for the grasp in the target's frame, a unit quaternion.
    double target_frame_T_goal_quat_xyzw[4];
    // 1: a new gripper report (`gripper_state`), as `rg_controller_set_gripper_state`.
    uint8_t has_gripper_state;
    // The gripper report.
    rg_gripper_state gripper_state;
    // 1: a new external force report (`external_force`), as `rg_controller_set_external_force`.
    uint8_t has_external_force;
    // The external force report.
    rg_external_force external_force;
    // 1: a new external speed scale (`speed_scale`), as `rg_controller_set_speed_scale`.
    uint8_t has_speed_scale;
    // External speed scale in [0, 1].
    double speed_scale;
} rg_cycle_input;

#ifdef __cplusplus
extern "C" {
#endif // __cplusplus

// Writes the default parameters (the paper's setup) into `*config`, `struct_size` included.
rg_status rg_config_init(rg_config *config);

// Number of parameters in the table (the fields of `rg_config` but `struct_size`).
size_t rg_config_param_count(void);

// Row `index` (0 ≤ index < `rg_config_param_count()`, in the order of the `rg_config`
// fields) of the table into `*info`; `RG_ERR_OUT_OF_RANGE` for a bad index.
rg_status rg_config_param_info(size_t index, struct rg_param_info *info);

// The index in the table of the parameter `name`; `RG_ERR_UNKNOWN_PARAMETER` (the message
// names it) if there is none.
rg_status rg_config_param_index(const char *name, size_t *index);

// The value of the parameter `name` in `*config` (an integer or a boolean as 0.0 / 1.0; what C
// wrote into the field, unchecked: a boolean byte of 2 reads 2.0).
rg_status rg_config_get_param(const rg_config *config, const char *name, double *value);

// Sets the parameter `name` of `*config` to `value` after checking its kind (an integer, a
// bool as 0.0 or 1.0), its range (`rg_config_param_info`) and |value| ≤ 1e9 for every parameter
// (`MAX_PARAM_MAGNITUDE`: an unbounded range still refuses absurd values); the error
// (`rg_last_error()`) names the parameter, e.g.
// "alpha_max_m_s = -1 is out of range (0, inf) m/s". On error `*config` is unchanged. The
// checks between parameters (`d_min_m < d_max_m`, the periods) are `rg_config_validate`'s.
rg_status rg_config_set_param(rg_config *config, const char *name, double value);

// Checks what `rg_controller_new` checks: `struct_size`, the range of every field (its table
// range and within ±1e9) and the checks between fields (`d_min_m < d_max_m`, `sample_period_s <=
// setpoint_period_s <= stale_after_s`, at most 200 samples per setpoint: `setpoint_period_s /
// sample_period_s <= 200`, `MAX_SAMPLES_PER_SETPOINT`); the error names the parameter(s).
rg_status rg_config_validate(const rg_config *config);

// A controller for `model` (copied) with `config` (NULL: defaults).
rg_status rg_controller_new(const struct rg_model *model,
                            const rg_config *config,
                            struct rg_controller **out);

// Frees a controller (NULL: nothing).
void rg_controller_free(struct rg_controller *controller);

// The message of the last failed call on this controller ("" after a success). Valid until
// the next call on the handle. Never NULL for a non-NULL handle.
const char *rg_controller_last_error(const struct rg_controller *controller);

// Number of actuated joints of the controller's model.
rg_status rg_controller_dof(struct rg_controller *controller, size_t *dof);

// Replaces the tunable parameters at run time (α_max, gains, d_min/d_max, …); the stream
// parameters and the waypoint spacing must stay those the controller was made with.
rg_status rg_controller_set_config(struct rg_controller *controller, const rg_config *config);

// The current parameters.
rg_status rg_controller_get_config(struct rg_controller *controller, rg_config *config);

// Names the base frame (for example "panda_link0"), so targets can name it.
rg_status rg_controller_set_base_frame_name(struct rg_controller *controller, const char *name);

// Registers a frame targets may be expressed in, by its pose in the base frame
// (`base_T_frame`), its position within 10 m of the base frame's origin (`MAX_POSITION_M`) and
// its quaternion of norm 1 ± 1e-3. Call at initialisation (it allocates). Writes the frame's id.
rg_status rg_controller_add_frame(struct rg_controller *controller,
                                  const char *name,
                                  const double *base_T_frame_position_m,
                                  const double *base_T_frame_quat_xyzw,
                                  size_t *frame_id);

// The id of a registered frame by name (`RG_ERR_UNKNOWN_FRAME` if none).
rg_status rg_controller_frame_id(struct rg_controller *controller,
                                 const char *name,
                                 size_t *frame_id);

// The desired tool pose for the grasp, `frame_T_goal`, perceived at `stamp_s` (controller
// clock, finite and within ±1e10 s), in the frame of id `frame_id` (0 is the base frame), its
// position within 10 m of that frame's origin. A rejected target leaves the last good one in
// place. A convenience: the same as the target of an `rg_controller_step` (`has_target` 1), with
// the same rules, applied at once.
rg_status rg_controller_set_target(struct rg_controller *controller,
                                   double stamp_s,
                                   size_t frame_id,
                                   const double *frame_T_goal_position_m,
                                   const double *frame_T_goal_quat_xyzw);

// Forgets the target, the path and the grasp latch (before the next object).
rg_status rg_controller_clear_target(struct rg_controller *controller);

// Reports the gripper's state (the pick phases' feedback: holding, or an empty closure).
// Rejects NULL, a stamp beyond ±1e10 s or non-finite, a width that is non-finite or outside
// [0, 10] m; on error nothing changes. Only the newest report counts (see `rg_gripper_state`
// for what `moving` and `holding` must mean): report after every change, at least once per
// planner period while a command is executing; a closure with no report that has stopped moving
// within `gripper_timeout_s` of the grasp event counts as empty. A convenience: the same as the
// gripper state of an `rg_controller_step` (`has_gripper_state` 1), applied at once.
rg_status rg_controller_set_gripper_state(struct rg_controller *controller,
                                          const rg_gripper_state *state);

// Reports the external force on the tool (the pick's compliant closure: once in contact
// while closing, the tool yields to it; see `pick_closing_compliance_m_s_per_n`). Rejects
// NULL, a stamp beyond ±1e10 s or non-finite, a component non-finite or beyond ±1e4 N; on
// error nothing changes. Reports older than `external_force_timeout_s` (0.1 s by default) are
// not used: report faster than 1 / `external_force_timeout_s` (10 Hz), best once per planner
// period (60 Hz; franka_state_controller publishes `F_ext` at 30 Hz by default). The frame is
// the base frame: see `rg_external_force`. A convenience: the same as the external force of an
// `rg_controller_step` (`has_external_force` 1), applied at once.
rg_status rg_controller_set_external_force(struct rg_controller *controller,
                                           const rg_external_force *force);

// External speed scale in [0, 1] (for example a person near the robot, §4.3). A convenience: the
// same as the speed scale of an `rg_controller_step` (`has_speed_scale` 1), applied at once.
rg_status rg_controller_set_speed_scale(struct rg_controller *controller, double scale);

// Commands a smooth stop until `rg_controller_resume`.
rg_status rg_controller_request_stop(struct rg_controller *controller);

// Ends a stop requested by `rg_controller_request_stop`.
rg_status rg_controller_resume(struct rg_controller *controller);

// Sets the clearance query asked about the tool and the waypoints of EE⁺ (NULL callback: no
// obstacles). `user` is passed back unchanged. How often a cycle (`rg_controller_step`,
// `rg_controller_update`) calls it: `rg_controller_step`'s documentation.
rg_status rg_controller_set_clearance_callback(struct rg_controller *controller,
                                               rg_clearance_fn callback,
                                               void *user);

// Writes an input with nothing present (no joints: set `t_s`, `q_rad`, `n_q` before a step),
// `struct_size` set.
rg_status rg_cycle_input_init(struct rg_cycle_input *input);

// THE per-cycle call: one planner cycle with everything that arrived since the previous one
// (`rg_cycle_input`). Every part is validated before any is applied: the measured joints (as
// `rg_controller_update`), then each present part by the rules of its setter
// (`rg_controller_set_target`, `_set_gripper_state`, `_set_external_force`, `_set_speed_scale`);
// a refused input (NULL, a `struct_size` that is not this library's sizeof(rg_cycle_input):
// `RG_ERR_INCOMPATIBLE_STRUCT`, a presence byte other than 0/1, NaN/Inf, a wrong length, an
// unknown frame, a value out of range) changes no state and leaves `*output` unwritten. On
// success the present parts are applied, then the cycle runs on them and writes `*output`. The
// clearance callback is called as documented here: with `law` `RG_LAW_OURS`, exactly once in a
// cycle that tracks a target (at most 256 points: the tool, then the waypoints of EE⁺ up to
// `d_max_m` plus one `waypoint_spacing_m` ahead), not at all in a rejected cycle, without a
// target, with a stale target (older than `target_timeout_s` while the motion needs it) or a
// stop requested; with `RG_LAW_PIJ` and `RG_LAW_VS` (no obstacle regulation) never.
rg_status rg_controller_step(struct rg_controller *controller,
                             const struct rg_cycle_input *input,
                             rg_planner_output *output);

// One planner cycle with the measured joints only: the same as `rg_controller_step` with
// nothing else present (a convenience; targets and reports then come through the setters). At
// controller time `t_s` (finite, within ±1e10 s, never decreasing) with the measured joint
// positions `q_rad[0..n_q]` and, optionally (NULL), velocities `qd_rad_s[0..n_qd]`. Each
// position must lie within its joint's range widened by 0.1 rad (or m; `Q_RANGE_TOLERANCE`: a
// robot braking at its limit is measured slightly beyond it), within ±1000 rad for a continuous
// joint; each velocity within 2 × its joint's velocity limit (`MEASURED_VELOCITY_FACTOR`); else
// `RG_ERR_OUT_OF_RANGE`. Writes `*output` only on success; a rejected cycle changes no state.
// The clearance callback: as `rg_controller_step`.
rg_status rg_controller_update(struct rg_controller *controller,
                               double t_s,
                               const double *q_rad,
                               size_t n_q,
                               const double *qd_rad_s,
                               size_t n_qd,
                               rg_planner_output *output);

// Copies EE⁺ (from the current waypoint to the goal) as xyz triples into
// `points_xyz_m[0..3·capacity]` and writes the number of points to `*n_points`. If
// `capacity` is too small, nothing is copied, `*n_points` is the number needed and the
// status is `RG_ERR_BUFFER_TOO_SMALL`; a capacity no buffer can have (3·capacity doubles
// beyond the address space) is `RG_ERR_OUT_OF_RANGE`.
rg_status rg_controller_path_plus(struct rg_controller *controller,
                                  double *points_xyz_m,
                                  size_t capacity,
                                  size_t *n_points);

// Copies EE⁻ (executed waypoints, oldest first, bounded history), as `rg_controller_path_plus`.
rg_status rg_controller_path_minus(struct rg_controller *controller,
                                   double *points_xyz_m,
                                   size_t capacity,
                                   size_t *n_points);

// The message of the last failed call without a handle (`*_new`, `rg_config_init`,
// `rg_rotation_to_quaternion`, `rg_interaction_cylinder_speed_scale`) on the calling
// thread; "" after a success. Valid until the next such call on this thread.
const char *rg_last_error(void);

// A stream at rest at `q_rad[0..n]` (each within its joint's range ± 0.1 rad) for `model`'s
// limits, with the stream parameters of `config` (NULL: defaults; validated as
// `rg_config_validate` does, so at most 200 samples per setpoint).
rg_status rg_interpolator_new(const struct rg_model *model,
                              const rg_config *config,
                              const double *q_rad,
                              size_t n,
                              struct rg_interpolator **out);

// Frees an interpolator (NULL: nothing).
void rg_interpolator_free(struct rg_interpolator *interpolator);

// The message of the last failed call on this interpolator.
const char *rg_interpolator_last_error(const struct rg_interpolator *interpolator);

// A new setpoint `qd_rad_s[0..n]` from the planner, taking effect from the next sample (any
// finite value: the stream clamps it to what the limits allow); `q_measured_rad` (NULL allowed,
// else `n_q` = DoF, each within its joint's range ± 0.1 rad) resynchronises the position estimate
// used to brake before position limits. Allocation-free.
rg_status rg_interpolator_set_setpoint(struct rg_interpolator *interpolator,
                                       const double *qd_rad_s,
                                       size_t n,
                                       const double *q_measured_rad,
                                       size_t n_q);

// Emits the next 1 kHz sample into `qd_rad_s[0..n]` and, if non-NULL, the stream state.
// Real-time safe: no allocation, lock, log or callback.
rg_status rg_interpolator_sample(struct rg_interpolator *interpolator,
                                 double *qd_rad_s,
                                 size_t n,
                                 rg_stream_state *state);

// Number of joints of the stream.
rg_status rg_interpolator_dof(struct rg_interpolator *interpolator, size_t *dof);

// Ramp down to zero now (smoothly, inside the limits), until the next setpoint.
rg_status rg_interpolator_request_stop(struct rg_interpolator *interpolator);

// Restarts the stream at `q_rad[0..n_q]` (each within its joint's range ± 0.1 rad) with the
// joints moving at `qd_rad_s[0..n_qd]` (a controller taking over a moving robot): it continues
// from that velocity and ramps down inside the limits until the next setpoint. Any velocity up
// to the joint's full limit is accepted and braked inside the full limits: above `limit_margin`
// × the limit the joint brakes to rest at the margined acceleration and jerk first, and takes
// setpoints again once at rest. A velocity beyond a joint's limit is `RG_ERR_OUT_OF_RANGE`; on
// error nothing changes. Allocation-free.
rg_status rg_interpolator_restart(struct rg_interpolator *interpolator,
                                  const double *q_rad,
                                  size_t n_q,
                                  const double *qd_rad_s,
                                  size_t n_qd);

// The stream's future if no setpoint, stop or restart comes, without changing the stream: the
// samples `rg_interpolator_sample` would emit, sample k in `qd_rad_s[k·dof .. (k+1)·dof]`, until
// the stream is stopped (its last sample, all zeros, included) or `capacity` samples are
// written. Writes the count to `*n_samples` and, if `state` is non-NULL, the stream state after
// the last one (`RG_STREAM_STOPPED` unless `capacity` was too small). For a consumer that
// executes timestamped samples ahead of time: what it holds always ends at rest inside the
// limits. `capacity · dof` doubles beyond the address space is `RG_ERR_OUT_OF_RANGE`.
// Allocation-free, O(capacity); no lock, log or callback.
rg_status rg_interpolator_preview(struct rg_interpolator *interpolator,
                                  double *qd_rad_s,
                                  size_t capacity,
                                  size_t *n_samples,
                                  rg_stream_state *state);

// The joint position implied by the emitted stream (`q_rad[0..n]`).
rg_status rg_interpolator_position_estimate(struct rg_interpolator *interpolator,
                                            double *q_rad,
                                            size_t n);

// The ABI version of the loaded library (`RG_ABI_VERSION` of the header it was built with).
uint32_t rg_abi_version(void);

// A static, NUL-terminated description of a status value (never NULL).
const char *rg_status_str(int32_t status);

// The Panda's "ready" configuration (franka_ros home) into `q_rad[0..n]`, n = 7.
rg_status rg_panda_q_ready(double *q_rad, size_t n);

// Speed scale in [`min_scale`, 1] for a tool at `p_m` near the operator's area (§4.3): 1
// beyond `slow_distance_m` from the cylinder, falling linearly to `min_scale` at its boundary.
rg_status rg_interaction_cylinder_speed_scale(const rg_interaction_cylinder *cylinder,
                                              const double *p_m,
                                              double slow_distance_m,
                                              double min_scale,
                                              double *scale);

// Converts a row-major rotation matrix to a quaternion `(x, y, z, w)` (for callers that
// hold poses as matrices). The matrix must be orthonormal within 1e-6.
rg_status rg_rotation_to_quaternion(const double *rotation_row_major, double *quat_xyzw);

// The built-in Franka Panda of `panda.urdf` (base `panda_link0`, tool `panda_hand_tcp`)
// with the limits of the Franka Control Interface.
rg_status rg_model_new_panda(struct rg_model **out);

// A model from `n` joint descriptions ordered base → tip (fixed joints allowed and folded
// in), at most 256 (`RG_ERR_OUT_OF_RANGE` beyond). The number of actuated joints must be 6 or 7.
// Each description within the bounds of `rg_joint_desc` (origins within 10 m, limits of
// physical magnitude), else `RG_ERR_INVALID_MODEL` naming the joint and the bound.
rg_status rg_model_new_from_joints(const rg_joint_desc *joints, size_t n, struct rg_model **out);

// Frees a model (NULL: nothing). Controllers and interpolators made from it keep their own copy.
void rg_model_free(struct rg_model *model);

// Number of actuated joints. (Model functions take a non-const handle because the handle
// records the last error and, for kinematics, holds the workspace.)
rg_status rg_model_dof(struct rg_model *model, size_t *dof);

// The model's joint limits.
rg_status rg_model_limits(struct rg_model *model, rg_joint_limits *limits);

// Sets the tool offset `flange_T_tool` (position + quaternion x, y, z, w), where the
// "flange" is the frame the described chain ends in (for `rg_model_new_panda`,
// `panda_hand_tcp`; for a joint array, the child frame of its last joint). It replaces any
// previous offset (it does not compose with it). Use it for another gripper or a grasp depth.
// The position within 10 m of the flange (`MAX_POSITION_M`), the quaternion of norm 1 ± 1e-3.
rg_status rg_model_set_tool(struct rg_model *model,
                            const double *position_m,
                            const double *quat_xyzw);

// Forward kinematics at `q_rad[0..n]` (n = DoF): `base_T_tool` as position and quaternion;
// optionally (non-NULL) the row-major rotation (9 values) and the 6×n geometric Jacobian in
// the base frame, row-major, linear rows first (`jacobian_len` must be 6·n).
rg_status rg_model_forward_kinematics(struct rg_model *model,
                                      const double *q_rad,
                                      size_t n,
                                      double *base_T_tool_position_m,
                                      double *base_T_tool_quat_xyzw,
                                      double *base_R_tool_row_major,
                                      double *jacobian_row_major,
                                      size_t jacobian_len);

// The message of the last failed call on this model.
const char *rg_model_last_error(const struct rg_model *model);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* REACTIVE_GRASP_H */
