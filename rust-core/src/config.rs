//! The one table of the controller's parameters.
//!
//! Each parameter is written once below, in `config_table!`: name, type, default, unit,
//! valid range and one line of documentation. From that table come the Rust
//! [`InterpolatorConfig`] and [`ControllerConfig`], the range validation and [`PARAMS`], the
//! table the ABI, the header generator and the bindings iterate, and the macro
//! [`for_each_config_field!`](crate::for_each_config_field), which hands the fields' names (in
//! table order, by group) to a macro of the caller's: the C ABI expands it into its flat
//! struct of every parameter.
//! Only the checks between parameters (`d_min_m < d_max_m`, the periods) are written by hand,
//! in [`InterpolatorConfig::validate`] and [`ControllerConfig::validate`].
//!
//! # Defaults that differ from the paper, and why
//!
//! The defaults serve a real Franka cell (a camera that the hand hides, perception 30-200 ms
//! late, the robot's force estimate with an offset of several newtons, the gripper node's
//! reports). Where the paper's behaviour is wanted, these rows give it back:
//!
//! - `pick_enabled = true`: the paper's controller ends at the grasp event and has "no closed
//!   loop feedback during the closure of the gripper", a cause of its conveyor failures); the pick
//!   (docs/PICK.md) descends, closes, lifts and retries. `false`: the paper's phases only.
//! - `target_prediction_max_s = 0.3`, `target_filter_s = 0.03`: the paper uses the last
//!   perceived pose as it is ("no velocity model"); with the latency of a real camera the goal
//!   then lags the object by its speed times the latency, and detector noise reaches the
//!   joints. `0` and `0`: the paper's.
//! - `acceleration_feedforward = true`: the target's estimated acceleration is added to the
//!   rate of the PI's integral (the paper's PI lags an accelerating object, on its curved path
//!   by `v²/r / k_i`). `false`: the paper's.
//! - `virtual_orientation = false`: §4's virtual orientation; with the pick its pre-grasp on the
//!   approach axis takes that role (in physics the virtual orientation turned the hand into
//!   tabletop and handover objects). `true`: the paper's.
//! - `orientation_ki_per_s2 = 2.25`: an integral on the orientation error near the goal (the
//!   paper's Eq. 14 is proportional, and lags a turning object by `ω / K_R`). `0`: the paper's.
//! - The pick's rows (`pick_*`, `gripper_*`, `external_force_timeout_s`) have no counterpart
//!   in the paper. Among them, for a camera the hand hides and a force estimate with an
//!   offset: `pick_occlusion_timeout_s` (the descent's target may be this old; the closure
//!   moves on what the pick learned, not on perception), `pick_disagreement_m` and
//!   `pick_disagreement_sigmas` with `target_position_noise_m` (a perception that disagrees
//!   with the estimate beyond its noise stops the descent), `pick_descent_contact_force_n` (so
//!   does a finger meeting the object), `pick_force_tare_s` (the force reference taken before
//!   contact).
//! - `law = RG_LAW_OURS`; the paper's baselines are `RG_LAW_PIJ_OPEN_LOOP` (its PIJ) and
//!   `RG_LAW_VS` with `vs_axis_speed_fraction = 1/√3` (the same maximum end-effector speed);
//!   `RG_LAW_PIJ` is a closed-loop servo, stronger than the paper's PIJ.

use core::ffi::CStr;
use core::fmt;

use crate::error::Error;
pub use crate::param::{MAX_PARAM_MAGNITUDE, ParamInfo, ParamKind, ParamName, write_number};
use crate::trace::{MAX_DEGREE, MAX_HALF_WINDOW};

const INF: f64 = f64::INFINITY;

/// Largest `setpoint_period_s / sample_period_s` accepted: a 5 Hz planner on a 1 kHz
/// stream. Shaping a transition costs time proportional to its length in samples (every
/// sample's finite differences are checked), so this bounds the cost of
/// [`Interpolator::set_setpoint`](crate::interpolation::Interpolator::set_setpoint) and
/// [`Interpolator::request_stop`](crate::interpolation::Interpolator::request_stop) (and of the ramp-down
/// a [`Interpolator::sample`](crate::interpolation::Interpolator::sample) may start); the worst case is measured in docs/PERFORMANCE.md.
pub const MAX_SAMPLES_PER_SETPOINT: f64 = 200.0;

crate::value_enum::value_enum! {
    /// The control law that plans the setpoints (parameter `law`; explicit values, never
    /// renumbered). The baselines of §5.1 share the controller's target estimate, PI, orientation
    /// gains, resolution into joint velocities (damped pseudo-inverse, null-space tasks, braking
    /// before position limits), speed caps, limit shaping and grasp trigger
    /// (rust-core/src/baseline.rs) and run under the same pick phases; they have no line, no trace
    /// term and no obstacle regulation.
    pub enum ControlLaw {
        /// The reactive grasp controller (§3, the default).
        Ours = 0,
        /// Closed-loop pseudo-inverse Jacobian servo: `q̇ = J⁺ [v; ω]` every cycle from the measured
        /// pose, v from the same PI (a straight Cartesian path: stronger than the paper's PIJ).
        Pij = 1,
        /// Position-based visual servoing: the twist in the camera (tool) frame capped per axis (§5.1 baseline).
        Vs = 2,
        /// The paper's PIJ (§5.1): the joint velocity `J⁺ [v; ω]` computed when a perception arrives
        /// and applied open loop until the next one (a straight line in joint space, not in
        /// Cartesian space).
        PijOpenLoop = 3,
    }
}

crate::value_enum::value_enum! {
    /// Which distance `d` Eq. (25) regulates on (parameter `obstacle_distance`; explicit values,
    /// never renumbered).
    pub enum ObstacleDistance {
        /// The paper's: the arc along EE⁺ from the end-effector to the first blocked waypoint w_o.
        Waypoint = 0,
        /// The free arc: up to the waypoint before w_o plus that waypoint's clearance above d_min
        /// (with a 1-Lipschitz clearance, how far the path is certainly free), over d_max − d_min.
        FreeArc = 1,
    }
}

/// The Rust types a parameter may have, with their conversion to and from the `double` the
/// table's functions pass.
pub trait ParamValue: Copy {
    /// The kind of this type's parameters.
    const KIND: ParamKind;
    /// The value as the table passes it.
    fn to_f64(self) -> f64;
    /// The value from a `double` already accepted by [`ParamInfo::check`].
    fn from_f64(v: f64) -> Self;
}

/// [`ParamValue`] of a value enum, range-checked before conversion.
macro_rules! enum_param_value {
    ($($t:ty),*) => {$(
        impl ParamValue for $t {
            const KIND: ParamKind = ParamKind::Enum;
            fn to_f64(self) -> f64 {
                i32::from(self) as f64
            }
            fn from_f64(v: f64) -> Self {
                // Checked against the range (the enum's values) before: the fallback is not reached.
                Self::try_from(v as i32).unwrap_or(Self::FIRST)
            }
        }
    )*};
}

impl ParamValue for f64 {
    const KIND: ParamKind = ParamKind::Real;
    fn to_f64(self) -> f64 {
        self
    }
    fn from_f64(v: f64) -> Self {
        v
    }
}

impl ParamValue for usize {
    const KIND: ParamKind = ParamKind::Integer;
    fn to_f64(self) -> f64 {
        self as f64
    }
    fn from_f64(v: f64) -> Self {
        v as usize
    }
}

impl ControlLaw {
    const FIRST: Self = ControlLaw::Ours;
}

impl ObstacleDistance {
    const FIRST: Self = ObstacleDistance::Waypoint;
}

enum_param_value!(ControlLaw, ObstacleDistance);

impl ParamValue for bool {
    const KIND: ParamKind = ParamKind::Bool;
    fn to_f64(self) -> f64 {
        if self { 1.0 } else { 0.0 }
    }
    fn from_f64(v: f64) -> Self {
        v != 0.0
    }
}

/// A string literal with a NUL appended, as a C string (leading blanks of a doc line removed).
const fn c_text(s: &'static str) -> &'static CStr {
    match CStr::from_bytes_with_nul(s.trim_ascii_start().as_bytes()) {
        Ok(c) => c,
        Err(_) => panic!("a configuration table string holds a NUL"),
    }
}

impl ParamInfo {
    /// `Ok` if [`Self::accepts`] `value`, else the error naming this parameter.
    pub fn check(&'static self, value: f64) -> Result<(), Error> {
        if self.accepts(value) { Ok(()) } else { Err(Error::InvalidParameter { param: self, value }) }
    }
}

/// How to read and write a parameter's field.
#[derive(Clone, Copy)]
enum Access {
    Stream(fn(&InterpolatorConfig) -> f64, fn(&mut InterpolatorConfig, f64)),
    Planner(fn(&ControllerConfig) -> f64, fn(&mut ControllerConfig, f64)),
}

/// One row of the table: what it is and how to reach its field.
pub struct Param {
    /// Name, unit, documentation, kind, range.
    pub info: ParamInfo,
    access: Access,
}

impl Param {
    /// The parameter's value in `c`.
    pub fn get(&self, c: &ControllerConfig) -> f64 {
        match self.access {
            Access::Stream(get, _) => get(&c.stream),
            Access::Planner(get, _) => get(c),
        }
    }

    /// Sets the parameter in `c` if [`ParamInfo::check`] accepts `value` (else `c` is unchanged).
    pub fn set(&'static self, c: &mut ControllerConfig, value: f64) -> Result<(), Error> {
        self.info.check(value)?;
        match self.access {
            Access::Stream(_, set) => set(&mut c.stream, value),
            Access::Planner(_, set) => set(c, value),
        }
        Ok(())
    }

    /// The default value.
    pub fn default_value(&self) -> f64 {
        self.get(&ControllerConfig::default())
    }
}

impl fmt::Debug for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.info.fmt(f)
    }
}

/// The parameter of that name, with its index in [`PARAMS`].
pub fn find_param(name: &str) -> Option<(usize, &'static Param)> {
    PARAMS.iter().enumerate().find(|(_, p)| p.info.name() == name)
}

/// `gt`/`lt` bounds are exclusive, `ge`/`le` inclusive.
macro_rules! bound_exclusive {
    (gt) => {
        true
    };
    (ge) => {
        false
    };
    (lt) => {
        true
    };
    (le) => {
        false
    };
}

/// One [`Param`] of [`PARAMS`]; `$group` is the [`Access`] variant (which struct holds the field).
macro_rules! param_row {
    ($group:ident, $name:ident, $ty:ty, $unit:literal, $doc:literal, $lok:ident $lo:expr, $hik:ident $hi:expr) => {
        Param {
            info: ParamInfo {
                name: c_text(concat!(stringify!($name), "\0")),
                unit: c_text(concat!($unit, "\0")),
                doc: c_text(concat!($doc, "\0")),
                kind: <$ty as ParamValue>::KIND,
                type_name: stringify!($ty),
                min_value: $lo,
                max_value: $hi,
                min_exclusive: bound_exclusive!($lok),
                max_exclusive: bound_exclusive!($hik),
            },
            access: Access::$group(|c| ParamValue::to_f64(c.$name), |c, v| c.$name = ParamValue::from_f64(v)),
        }
    };
}

/// Generates everything listed in the module documentation from one row per parameter:
/// `/// doc` `name: type = default, "unit", (gt|ge min, lt|le max);`. The `stream` rows are
/// the fields of [`InterpolatorConfig`] (`ControllerConfig::stream`), the `planner` rows those
/// of [`ControllerConfig`]. (`$d` is a `$`, for the macro this one defines.)
macro_rules! config_table {
    (
        $d:tt
        stream { $( #[doc = $sdoc:literal] $sname:ident : $sty:ty = $sdef:expr, $sunit:literal,
                    ($slok:ident $slo:expr, $shik:ident $shi:expr); )* }
        planner { $( #[doc = $pdoc:literal] $pname:ident : $pty:ty = $pdef:expr, $punit:literal,
                     ($plok:ident $plo:expr, $phik:ident $phi:expr); )* }
    ) => {
        /// Parameters of the 1 kHz stream (§3.6), shared by the planner and the interpolator
        /// so that the two loops agree.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct InterpolatorConfig {
            $( #[doc = $sdoc] pub $sname: $sty, )*
        }

        impl Default for InterpolatorConfig {
            fn default() -> Self {
                Self { $( $sname: $sdef, )* }
            }
        }

        /// Flat parameters of the planner (defaults: for a real Franka cell; which differ from
        /// the paper and why: the module documentation).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct ControllerConfig {
            /// Periods, rise time and limit margins shared with the interpolator; the planner
            /// runs every `stream.setpoint_period_s`.
            pub stream: InterpolatorConfig,
            $( #[doc = $pdoc] pub $pname: $pty, )*
        }

        impl Default for ControllerConfig {
            fn default() -> Self {
                Self { stream: InterpolatorConfig::default(), $( $pname: $pdef, )* }
            }
        }

        /// The table, in the order of its rows (the stream group first).
        pub static PARAMS: &[Param] = &[
            $( param_row!(Stream, $sname, $sty, $sunit, $sdoc, $slok $slo, $shik $shi), )*
            $( param_row!(Planner, $pname, $pty, $punit, $pdoc, $plok $plo, $phik $phi), )*
        ];

        /// The type of each parameter's field, by the field's name (for [`for_each_config_field!`](crate::for_each_config_field)).
        #[allow(non_camel_case_types)]
        pub mod field_type {
            use super::*;
            $( #[doc = $sdoc] pub type $sname = $sty; )*
            $( #[doc = $pdoc] pub type $pname = $pty; )*
        }

        /// Calls the macro named by its argument with the configuration's field names in table
        /// order, by group: `callback! { stream { a, b, } planner { c, d, } }`. Each field's
        /// type is `reactive_grasp::config::field_type::<name>` and its value is
        /// `ControllerConfig::stream.<name>` (stream) or `ControllerConfig::<name>` (planner);
        /// its row of [`PARAMS`](crate::config::PARAMS) has the same index.
        #[macro_export]
        macro_rules! for_each_config_field {
            ($d($d callback:tt)*) => {
                $d($d callback)*! { stream { $( $sname, )* } planner { $( $pname, )* } }
            };
        }
    };
}

config_table! {
    $
    stream {
        /// Output period of the stream (1 ms for the Franka FCI).
        sample_period_s: f64 = 1e-3, "s", (gt 0.0, lt INF);
        /// Nominal period T_p of the planner's setpoints, at least sample_period_s; the planner runs at this period.
        setpoint_period_s: f64 = 1.0 / 60.0, "s", (gt 0.0, lt INF);
        /// Rise time T_c of a setpoint transition as a fraction of T_p (the paper uses 80 %).
        rise_fraction: f64 = 0.8, "", (gt 0.0, le 1.0);
        /// Fraction of the velocity, acceleration and jerk limits that the stream may use.
        limit_margin: f64 = 0.9, "", (gt 0.0, le 1.0);
        /// Distance kept from each joint position limit.
        position_margin_rad: f64 = 0.02, "rad", (ge 0.0, lt INF);
        /// Without a new setpoint for this long (at least setpoint_period_s), the stream ramps down to zero.
        stale_after_s: f64 = 0.05, "s", (gt 0.0, lt INF);
    }
    planner {
        /// δ, spacing of the waypoints of EE⁺ (§3.2).
        waypoint_spacing_m: f64 = 0.01, "m", (gt 0.0, lt INF);
        /// L, waypoints on each side of w_ee in the local fit (§3.3).
        window_half_size: usize = 5, "", (ge 1.0, le MAX_HALF_WINDOW as f64);
        /// D, degree of the local polynomials (§3.3).
        polynomial_degree: usize = 3, "", (ge 1.0, le MAX_DEGREE as f64);
        /// Restart the line from the tool when it is this far from its waypoint (pushed away).
        reanchor_distance_m: f64 = 0.05, "m", (gt 0.0, lt INF);
        /// ξ of Eq. (10), the position weight of K in Eq. (20).
        trace_gain_per_s: f64 = 4.0, "1/s", (ge 0.0, lt INF);
        /// K_R of Eq. (14), the orientation weight of K in Eq. (20).
        orientation_gain_per_s: f64 = 3.0, "1/s", (ge 0.0, lt INF);
        /// Integral gain on the orientation error within alpha_integral_zone_m of the goal (tracks a turning target without the lag of Eq. 14).
        orientation_ki_per_s2: f64 = 2.25, "1/s^2", (ge 0.0, lt INF);
        /// Cap of ours' advancing speed α along the line (§5).
        alpha_max_m_s: f64 = 0.3, "m/s", (gt 0.0, lt INF);
        /// Proportional gain of the PI that sets α from the remaining distance (§5).
        alpha_kp_per_s: f64 = 4.0, "1/s", (ge 0.0, lt INF);
        /// Integral gain of the PI that sets α (§5).
        alpha_ki_per_s2: f64 = 4.0, "1/s^2", (ge 0.0, lt INF);
        /// The PI of α integrates only within this remaining distance.
        alpha_integral_zone_m: f64 = 0.06, "m", (ge 0.0, lt INF);
        /// Within this distance of the goal the line law blends into a direct servo.
        terminal_distance_m: f64 = 0.015, "m", (ge 0.0, lt INF);
        /// Cap of the end-effector's linear speed, the same for every law (§5.1: the same maximum controlled velocity); the baselines' PI is capped at it too.
        linear_speed_max_m_s: f64 = 0.3, "m/s", (gt 0.0, lt INF);
        /// Cap of the end-effector's angular speed, the same for every law.
        angular_speed_max_rad_s: f64 = 1.5, "rad/s", (gt 0.0, lt INF);
        /// Eq. (25): full stop at this distance from the first blocked waypoint (less than d_max_m).
        d_min_m: f64 = 0.05, "m", (ge 0.0, lt INF);
        /// Eq. (25): full speed from this distance to the first blocked waypoint on.
        d_max_m: f64 = 0.25, "m", (gt 0.0, lt INF);
        /// Damping of the pseudo-inverse grows below this manipulability sqrt(det(J J^T)).
        manipulability_threshold: f64 = 0.01, "", (ge 0.0, lt INF);
        /// Largest damping of the pseudo-inverse (at zero manipulability).
        damping_max: f64 = 0.05, "", (gt 0.0, lt INF);
        /// Gain of the joint-limit task in the null space.
        nullspace_gain_per_s: f64 = 1.0, "1/s", (ge 0.0, lt INF);
        /// Gain of the posture task in the null space (pulls the redundant degree of freedom toward the rest posture).
        posture_gain_per_s: f64 = 0.5, "1/s", (ge 0.0, lt INF);
        /// Grasp event: largest distance of the tool from the goal.
        grasp_position_tolerance_m: f64 = 0.01, "m", (gt 0.0, lt INF);
        /// Grasp event: largest orientation error of the tool.
        grasp_orientation_tolerance_rad: f64 = 0.1, "rad", (gt 0.0, lt INF);
        /// Grasp event: largest speed of the tool relative to the target.
        grasp_velocity_tolerance_m_s: f64 = 0.05, "m/s", (gt 0.0, lt INF);
        /// A target older than this brings the arm to a smooth stop.
        target_timeout_s: f64 = 0.5, "s", (gt 0.0, lt INF);
        /// Virtual orientation along EE⁺ (§4, tasks 2-3). With pick_enabled the pre-grasp on the grasp's approach axis takes its role, and in physics it caused every remaining tabletop and handover failure of the pick (docs/RESULTS.md): leave it off with the pick.
        virtual_orientation: bool = false, "", (ge 0.0, le 1.0);
        /// Distance at which the virtual orientation has fully handed over to the grasp one.
        virtual_orientation_blend_m: f64 = 0.3, "m", (gt 0.0, lt INF);
        /// Time constant of the target-velocity estimate used by the grasp event.
        target_velocity_filter_s: f64 = 0.1, "s", (gt 0.0, lt INF);
        /// Time constant of the low-pass on the perceived target pose (0: none).
        target_filter_s: f64 = 0.03, "s", (ge 0.0, lt INF);
        /// Predict the target to the current time from its estimated velocity up to this horizon (0: no prediction, the paper's behaviour).
        target_prediction_max_s: f64 = 0.3, "s", (ge 0.0, lt INF);
        /// The control law (rg_control_law): 0 ours (§3), 1 PIJ as a closed-loop servo, 2 VS, 3 the paper's open-loop PIJ (the §5.1 baselines: same estimate, PI, speed caps, resolution with the null-space tasks, grasp trigger and pick phases; no line, no obstacle regulation).
        law: ControlLaw = ControlLaw::Ours, "", (ge 0.0, le 3.0);
        /// Eq. (25)'s distance d (rg_obstacle_distance): 0 the arc from the end-effector to the first blocked waypoint w_o (the paper's), 1 the free arc before w_o plus its clearance above d_min_m.
        obstacle_distance: ObstacleDistance = ObstacleDistance::Waypoint, "", (ge 0.0, le 1.0);
        /// Pick phases: pre-grasp, descent, closure, lift and retry over the control law (false: the paper's behaviour, phases 0-3 only).
        pick_enabled: bool = true, "", (ge 0.0, le 1.0);
        /// Pick: distance of the pre-grasp from the grasp pose, back along the approach axis (the grasp's tool z).
        pick_standoff_m: f64 = 0.05, "m", (ge 0.0, le 0.5);
        /// Pick: the descent starts when the tool is this close to the pre-grasp across the approach axis.
        pick_lateral_tolerance_m: f64 = 0.005, "m", (gt 0.0, lt INF);
        /// Pick: the descent starts when the tool is this close to the pre-grasp (and retreating ends).
        pick_pregrasp_tolerance_m: f64 = 0.01, "m", (gt 0.0, lt INF);
        /// Pick: the descent starts when the tool moves with the object to within this speed.
        pick_match_velocity_tolerance_m_s: f64 = 0.03, "m/s", (gt 0.0, lt INF);
        /// Pick: a descent whose lateral error grows beyond this goes back to the pre-grasp (same attempt).
        pick_abort_lateral_m: f64 = 0.015, "m", (gt 0.0, lt INF);
        /// Pick: cap of the advancing speed while descending and closing.
        pick_descent_speed_m_s: f64 = 0.1, "m/s", (gt 0.0, lt INF);
        /// Pick: the grasp event needs the relative speed along the approach axis under this (besides grasp_velocity_tolerance_m_s).
        pick_axial_velocity_tolerance_m_s: f64 = 0.01, "m/s", (gt 0.0, lt INF);
        /// Pick: lift height once the gripper holds.
        pick_lift_height_m: f64 = 0.1, "m", (ge 0.0, le 1.0);
        /// Pick: lift direction, x component (base frame; the direction is normalised, its norm must be at least 0.5).
        pick_lift_direction_x: f64 = 0.0, "", (gt -INF, lt INF);
        /// Pick: lift direction, y component (base frame).
        pick_lift_direction_y: f64 = 0.0, "", (gt -INF, lt INF);
        /// Pick: lift direction, z component (base frame; default straight up).
        pick_lift_direction_z: f64 = 1.0, "", (gt -INF, lt INF);
        /// Pick: cap of the advancing speed while lifting.
        pick_lift_speed_m_s: f64 = 0.1, "m/s", (gt 0.0, lt INF);
        /// Pick: the lift carries on with the object's velocity (across the lift direction) ramped down to zero over this time, so the object leaves its support moving with it.
        pick_lift_carry_s: f64 = 0.3, "s", (ge 0.0, lt INF);
        /// Pick: attempts before the pick fails (an empty closure or a slip starts the next one).
        pick_max_attempts: usize = 3, "", (ge 1.0, le 100.0);
        /// Pick: gripper opening commanded while approaching and retreating.
        gripper_width_m: f64 = 0.08, "m", (gt 0.0, lt INF);
        /// Pick: expected object width sent with the close command (a hint, e.g. franka_gripper's grasp width).
        gripper_grasp_width_m: f64 = 0.05, "m", (ge 0.0, lt INF);
        /// Pick: speed of the gripper commands, the rate of the opening between the fingers (franka_gripper's Move and Grasp speed; each finger at half).
        gripper_speed_m_s: f64 = 0.05, "m/s", (gt 0.0, lt INF);
        /// Pick: grasp force of the close command.
        gripper_force_n: f64 = 20.0, "N", (gt 0.0, lt INF);
        /// Pick: a closure without a settled gripper report for this long counts as empty (after the last attempt: RG_STOP_PICK_GRIPPER_TIMEOUT); a gripper commanded open that has not reported open this long after the approach or the retreat began fails the pick (RG_STOP_PICK_GRIPPER_TIMEOUT).
        gripper_timeout_s: f64 = 3.0, "s", (gt 0.0, lt INF);
        /// Pick: while closing, once the reported external force on the tool exceeds pick_contact_force_n, the tool yields to it at this velocity per newton beyond that force (an admittance: the object held by the fingers and by its support or a person's hand cannot load the joint impedance up to the collision reflex); 0 = no yielding.
        pick_closing_compliance_m_s_per_n: f64 = 0.002, "m/s/N", (ge 0.0, lt INF);
        /// Pick: while closing in contact, the integral (the velocity the tool moves with) learns the velocity of the object's holder from the force beyond pick_contact_force_n at this rate per newton (with the compliance, a PI on the force: a holder that speeds up leaves no lasting force); 0 = the integral held at contact.
        pick_closing_force_integral_m_s2_per_n: f64 = 0.02, "m/s^2/N", (ge 0.0, lt INF);
        /// Pick: the external force above which the closing tool is in contact (the correction toward the perceived object stops; the tool yields to the force beyond it and its integral learns from it); also the dead band of the force estimate.
        pick_contact_force_n: f64 = 3.0, "N", (gt 0.0, lt INF);
        /// Pick: the grasp event needs the tool centred on the object along the fingers' closing axis (the tool's y) within this: off-centre, one finger touches first and pushes the object with up to the grasp force, which a held object passes on to the arm.
        pick_closing_axis_tolerance_m: f64 = 0.003, "m", (gt 0.0, lt INF);
        /// An external force report older than this (controller clock) is not used.
        external_force_timeout_s: f64 = 0.1, "s", (gt 0.0, lt INF);
        /// Pick: an attempt that has not started its descent this long after it began (pre-grasp reached, moving with the object, gripper open) fails the pick (RG_STOP_PICK_APPROACH_TIMEOUT).
        pick_approach_timeout_s: f64 = 60.0, "s", (gt 0.0, lt INF);
        /// Pick: a descent that has not met the grasp tolerances after this long fails the pick (RG_STOP_PICK_DESCENT_TIMEOUT).
        pick_descent_timeout_s: f64 = 10.0, "s", (gt 0.0, lt INF);
        /// Pick: a lift that has not arrived this long after the gripper reported holding fails the pick, the gripper kept closed (RG_STOP_PICK_LIFT_TIMEOUT); more than pick_lift_carry_s.
        pick_lift_timeout_s: f64 = 10.0, "s", (gt 0.0, lt INF);
        /// Pick: a retreat that has not reached the pre-grasp with the gripper open after this long fails the pick (RG_STOP_PICK_RETREAT_TIMEOUT).
        pick_retreat_timeout_s: f64 = 10.0, "s", (gt 0.0, lt INF);
        /// Pick: in the descent (and backing off from it) the hand hides the object from a camera over the last centimetres: the target may be this old there before the arm stops (RG_STOP_TARGET_STALE), the grasp pose predicted over the whole age at the estimated velocity; the closure moves on what the pick learned of the object's motion and on the force, without perception; elsewhere target_timeout_s.
        pick_occlusion_timeout_s: f64 = 1.0, "s", (gt 0.0, lt INF);
        /// Pick: a perception farther than this (and than pick_disagreement_sigmas of its noise) across the approach axis from where the previous one, moved on at the estimated velocity, said the object would be (the object changed its motion) stops the descent at once: the tool backs off along the approach axis to the pre-grasp, then approaches again (same attempt). A fresh perception's disagreement along the closing axis also counts against the grasp event's centring.
        pick_disagreement_m: f64 = 0.005, "m", (gt 0.0, lt INF);
        /// Pick: time constant of the force reference (tare) taken while approaching, before any contact is possible, and subtracted from every external force report after it (a constant offset of the robot's estimate removed exactly); 0 = no tare.
        pick_force_tare_s: f64 = 0.2, "s", (ge 0.0, lt INF);
        /// VS: each camera-frame axis of the twist capped at this fraction of linear_speed_max_m_s (and of angular_speed_max_rad_s); 1/sqrt(3), the default, keeps the norm within the common cap (§5.1: the same maximum controlled velocity); 1 is VS's sensitivity row.
        vs_axis_speed_fraction: f64 = 0.5773502691896258, "", (gt 0.0, le 1.0);
        /// Feed the target's estimated acceleration forward into the integrals that learn its velocity (the PI of α of every law within alpha_integral_zone_m, the pick's servo and hold), until the next perception is due: no steady lag behind an object that accelerates (carried on a curve: v²/r); false: a lag of acceleration / alpha_ki_per_s2.
        acceleration_feedforward: bool = true, "", (ge 0.0, le 1.0);
        /// Time constant of the target-acceleration estimate (a low-pass of the change of the velocity estimate between perceptions).
        target_acceleration_filter_s: f64 = 0.2, "s", (gt 0.0, lt INF);
        /// Order of the object's symmetry about the grasp's approach axis (a cube grasped from above: 4; 1: none): of the equivalent grasp poses (turned about the tool z by 360°/order) the one nearest the current estimate is kept, so an object that turns is followed continuously whatever equivalent the detector reports.
        grasp_symmetry_order: usize = 1, "", (ge 1.0, le 360.0);
        /// Before the descent (approaching, retreating) the grasp moves to the symmetric equivalent nearest the tool when it is nearer the tool than the kept one by more than this (the first perception takes the nearest).
        grasp_symmetry_hysteresis_rad: f64 = 0.3, "rad", (ge 0.0, lt INF);
        /// The acceleration fed forward (acceleration_feedforward) is capped at this norm: the integrals follow a smooth motion (a carrier's curve, v²/r of a few cm/s²); an abrupt change (a belt that stops, a push, a cube sliding) is the descent's disagreement check's, and its estimate, late by the filters, would overshoot.
        target_acceleration_max_m_s2: f64 = 0.1, "m/s^2", (ge 0.0, lt INF);
        /// The perception's position noise, its standard deviation per axis (e.g. a camera's 1 mm): with target_velocity_filter_s it gives the noise of the innovation and of the velocity estimate of an object that keeps its motion, against which pick_disagreement_sigmas judges them; 0 = exact perception.
        target_position_noise_m: f64 = 0.001, "m", (ge 0.0, lt INF);
        /// Pick: the descent backs off once a perception after its start disagrees with the estimate by more than this many standard deviations of its noise (target_position_noise_m), and no less than pick_disagreement_m, across the approach axis, once the velocity estimate changed since the descent began by more than this many standard deviations of its change, or once a perception lies off the least-squares line through the descent's earlier perceptions but the last two by more than this many standard deviations of its residual (4.5: a false back-off once in about 8 000 perceptions of an object that keeps its motion, the three tests together).
        pick_disagreement_sigmas: f64 = 4.5, "", (gt 0.0, lt INF);
        /// Pick: a fresh external force report (the tare removed) above this during the descent means a finger met the object (it moved where the hand hid it): the descent backs off along the approach axis at once; above the force estimate's noise (about 1 N per axis), below franka_ros's collision reflex (20 N).
        pick_descent_contact_force_n: f64 = 8.0, "N", (gt 0.0, lt INF);
        /// Of a symmetric object's equivalent grasps (grasp_symmetry_order > 1), while it moves, the one whose fingers close most nearly across its motion (measured against the tool turned so; a cube: within 45° of across): what the estimate gets wrong along the motion (its lag, a belt that stops or restarts while the hand hides the object) moves the object along the open fingers instead of into one; an object at rest keeps the grasp chosen. For a camera that sees between the fingers (overhead): one beside the belt, with the fingers closing toward it, loses the object behind the near finger from 10 cm above. false: the equivalent nearest the tool.
        grasp_across_motion: bool = false, "", (ge 0.0, le 1.0);
        /// The object's speed across the approach axis from which it has a direction of motion for grasp_across_motion (above the velocity estimate's noise at rest, about 1.4 × 9 mm/s at 30 Hz and 1 mm noise, below a slow belt's 2 m/min).
        grasp_across_motion_speed_m_s: f64 = 0.025, "m/s", (gt 0.0, lt INF);
        /// Pick: the descent's proportional gain along the approach axis (across it alpha_kp_per_s), its speed capped at pick_descent_speed_m_s: the exponential tail from e₀ to e₁ lasts ln(e₀/e₁)/gain, and the hand hides the object over it (the object dead-reckoned on its estimated velocity, a change of its motion unseen); the grasp event's axial speed tolerance is met at pick_axial_velocity_tolerance_m_s / gain from the grasp pose.
        pick_descent_kp_per_s: f64 = 4.0, "1/s", (gt 0.0, lt INF);
    }
}

/// Checks `values` row by row: first that every real is finite (a NaN anywhere is reported as
/// such before any range), then each range.
fn check_rows(mut rows: impl Iterator<Item = (&'static Param, f64)> + Clone) -> Result<(), Error> {
    if let Some((p, v)) = rows.clone().find(|(_, v)| !v.is_finite()) {
        return p.info.check(v);
    }
    rows.try_for_each(|(p, v)| p.info.check(v))
}

impl InterpolatorConfig {
    /// Every stream parameter in its range, `sample_period_s <= setpoint_period_s <=
    /// stale_after_s`, and at most [`MAX_SAMPLES_PER_SETPOINT`] samples per setpoint.
    pub fn validate(&self) -> Result<(), Error> {
        check_rows(PARAMS.iter().filter_map(|p| match p.access {
            Access::Stream(get, _) => Some((p, get(self))),
            Access::Planner(..) => None,
        }))?;
        if self.setpoint_period_s < self.sample_period_s {
            return Err(Error::InvalidConfig { what: "setpoint_period_s must be >= sample_period_s" });
        }
        if self.setpoint_period_s > MAX_SAMPLES_PER_SETPOINT * self.sample_period_s {
            return Err(Error::InvalidConfig {
                what: "setpoint_period_s must be at most MAX_SAMPLES_PER_SETPOINT (200) sample periods",
            });
        }
        if self.stale_after_s < self.setpoint_period_s {
            return Err(Error::InvalidConfig { what: "stale_after_s must be >= setpoint_period_s" });
        }
        Ok(())
    }
}

impl ControllerConfig {
    /// Every parameter in its range, the stream's checks, and `d_min_m < d_max_m`.
    pub fn validate(&self) -> Result<(), Error> {
        check_rows(PARAMS.iter().map(|p| (p, p.get(self))))?;
        self.stream.validate()?;
        if self.d_min_m >= self.d_max_m {
            return Err(Error::InvalidConfig { what: "d_min_m must be < d_max_m" });
        }
        let lift = [self.pick_lift_direction_x, self.pick_lift_direction_y, self.pick_lift_direction_z];
        if lift.iter().map(|v| v * v).sum::<f64>() < 0.25 {
            return Err(Error::InvalidConfig { what: "pick_lift_direction_x/y/z must have a norm of at least 0.5" });
        }
        if self.pick_lift_timeout_s <= self.pick_lift_carry_s {
            return Err(Error::InvalidConfig { what: "pick_lift_timeout_s must be > pick_lift_carry_s" });
        }
        Ok(())
    }

    /// The value of the parameter `name`.
    pub fn param(&self, name: &str) -> Option<f64> {
        find_param(name).map(|(_, p)| p.get(self))
    }

    /// Sets the parameter `name` after checking its kind and range (the checks between
    /// parameters are [`Self::validate`]'s). On error `self` is unchanged.
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<(), Error> {
        match find_param(name) {
            Some((_, p)) => p.set(self, value),
            None => Err(Error::UnknownParameter { name: name.into() }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stream parameters: the first rows of [`PARAMS`].
    fn stream_params() -> impl Iterator<Item = &'static Param> {
        PARAMS.iter().filter(|p| matches!(p.access, Access::Stream(..)))
    }

    #[test]
    fn table_has_unique_names_and_valid_defaults() {
        let mut names = std::collections::HashSet::new();
        for p in PARAMS {
            assert!(names.insert(p.info.name()), "{} twice", p.info.name());
            assert!(p.info.accepts(p.default_value()), "default of {} out of its range", p.info.name());
            assert!(!p.info.doc().is_empty() && !p.info.doc().starts_with(' '));
        }
        assert_eq!(PARAMS.len(), 81);
        assert_eq!(stream_params().count(), 6);
        ControllerConfig::default().validate().unwrap();
    }

    #[test]
    fn a_huge_finite_parameter_is_refused_whatever_its_range() {
        let mut c = ControllerConfig::default();
        let e = c.set_param("alpha_kp_per_s", f64::MAX).unwrap_err();
        assert_eq!(
            e.to_string(),
            "alpha_kp_per_s = 1.7976931348623157e308 is beyond 1e9, the largest magnitude of any parameter"
        );
        assert_eq!(c, ControllerConfig::default());
        c.set_param("alpha_kp_per_s", MAX_PARAM_MAGNITUDE).unwrap();
        let cfg = ControllerConfig { trace_gain_per_s: 1e300, ..Default::default() };
        assert!(cfg.validate().is_err());
    }

    #[test]
    fn conversions_round_trip_and_set_param_names_the_parameter() {
        let mut c = ControllerConfig::default();
        for (k, p) in PARAMS.iter().enumerate() {
            let v = match p.info.kind {
                ParamKind::Bool => 1.0,
                ParamKind::Integer | ParamKind::Enum => p.info.max_value,
                ParamKind::Real if p.info.max_value.is_finite() => p.info.max_value,
                ParamKind::Real => 1.0 + k as f64,
            };
            p.set(&mut c, v).unwrap();
            assert_eq!(p.get(&c), v);
        }
        let before = c;
        let e = c.set_param("alpha_max_m_s", -1.0).unwrap_err();
        assert_eq!(e.to_string(), "alpha_max_m_s = -1 is out of range (0, inf) m/s");
        assert_eq!(c, before);
        let e = c.set_param("window_half_size", 2.5).unwrap_err();
        assert_eq!(e.to_string(), "window_half_size = 2.5 is not an integer in [1, 16]");
        let e = c.set_param("virtual_orientation", 0.5).unwrap_err();
        assert_eq!(e.to_string(), "virtual_orientation = 0.5 is not a bool (0 or 1)");
        assert!(c.set_param("no_such_thing", 1.0).is_err());
        assert_eq!(c, before);
        let e = ControllerConfig { d_min_m: 0.3, ..Default::default() }.validate().unwrap_err();
        assert!(e.to_string().contains("d_min_m must be < d_max_m"));
        // A NaN anywhere is reported before a range error earlier in the table.
        let c = ControllerConfig { alpha_max_m_s: -1.0, target_filter_s: f64::NAN, ..Default::default() };
        assert_eq!(c.validate().unwrap_err().to_string(), "target_filter_s = NaN is out of range [0, inf) s");
    }

    /// An enum parameter's range is exactly its enum's values, so that the range check is the
    /// check that a value is one of them; a C struct holding another value is refused.
    #[test]
    fn enum_parameters_range_over_their_values() {
        let values =
            |e: &crate::value_enum::ValueEnumInfo| e.variants.iter().map(|v| v.value as f64).collect::<Vec<_>>();
        for (name, e) in [("law", &ControlLaw::INFO), ("obstacle_distance", &ObstacleDistance::INFO)] {
            let (_, p) = find_param(name).unwrap();
            assert_eq!(p.info.kind, ParamKind::Enum);
            assert_eq!(p.info.type_name, e.name);
            let v = values(e);
            let range: Vec<f64> = (p.info.min_value as i32..=p.info.max_value as i32).map(f64::from).collect();
            assert_eq!(v, range, "{name}");
            assert!(!p.info.min_exclusive && !p.info.max_exclusive);
            let mut c = ControllerConfig::default();
            for x in v {
                c.set_param(name, x).unwrap();
                assert_eq!(c.param(name), Some(x));
            }
        }
        assert_eq!(ControllerConfig::default().law, ControlLaw::Ours);
        assert_eq!(ControllerConfig::default().obstacle_distance, ObstacleDistance::Waypoint);
    }

    #[test]
    fn numbers_are_written_readably() {
        let s = |v| {
            let mut o = String::new();
            write_number(&mut o, v).unwrap();
            o
        };
        assert_eq!(s(-1.0), "-1");
        assert_eq!(s(0.001), "0.001");
        assert_eq!(s(1e308), "1e308");
        assert_eq!(s(f64::INFINITY), "inf");
        assert_eq!(s(1e-9), "1e-9");
    }
}
