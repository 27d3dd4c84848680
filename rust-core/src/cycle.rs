//! One planner cycle's input and output, and the output's vocabulary: the phase, why the
//! command is (ramping) to zero, and the flags of what limited it. Below the controller, the
//! control laws and the pick supervisor, which all speak it.

use crate::error::{Error, check_finite};
use crate::gripper::{ExternalForce, GripperRequest, GripperState};
use crate::spatial::Transform;

crate::value_enum::value_enum! {
    /// Controller phase, in the planner output. Values are stable (the ABI carries them): never renumber.
    pub enum Phase {
        /// No target yet.
        Idle = 0,
        /// Moving along the line toward the target.
        Approaching = 1,
        /// Within the grasp tolerances (latched); the tool keeps tracking the target.
        GraspReady = 2,
        /// Commanding a smooth stop (the stop reason says why).
        Stopping = 3,
        /// Pick: at the pre-grasp and moving with the object, descending along the approach axis.
        Descending = 4,
        /// Pick: the grasp event fired, the gripper is commanded closed; the tool follows the object across the approach axis and holds still along it.
        Closing = 5,
        /// Pick: the gripper reports holding; lifting along the lift direction by the lift height.
        Lifting = 6,
        /// Pick: lifted and holding; zero command (ramped), the object in the hand.
        Done = 7,
        /// Pick: empty closure, slip or a closure without a settled gripper report; the gripper commanded open, backing off to the pre-grasp, then approaching again (a new attempt).
        Retreating = 8,
        /// Pick: ended without the object, the stop reason says why (attempts exhausted, or a phase outlasted its time bound); smooth stop, gripper open (closed after a lift that timed out: it may hold the object).
        Failed = 9,
    }
}

// Not derived: value_enum! takes no `#[default]` on a variant.
#[allow(clippy::derivable_impls)]
impl Default for Phase {
    fn default() -> Self {
        Phase::Idle
    }
}

crate::value_enum::value_enum! {
    /// Why the command is (ramping) to zero, in the planner output. Values are
    /// stable (the ABI carries them): never renumber.
    pub enum StopReason {
        /// Not stopping.
        None = 0,
        /// No target has been set (or it was cleared).
        NoTarget = 1,
        /// The target is older than `target_timeout_s`.
        TargetStale = 2,
        /// An obstacle within `d_min_m` of the path stopped the advance (Eq. 25).
        ObstacleOnPath = 3,
        /// The clearance query failed: treated as blocked at the tool.
        ClearanceQueryFailed = 4,
        /// A stop was requested (until resumed).
        StopRequested = 5,
        /// The pick finished: the arm holds the object.
        PickDone = 6,
        /// The pick's attempts are exhausted (each ended in an empty closure or a slip).
        PickFailed = 7,
        /// The pick failed: the gripper did not report the commanded opening within `gripper_timeout_s` (approaching or retreating), or the last attempt's closure had no settled report within it.
        PickGripperTimeout = 8,
        /// The pick failed: an attempt did not reach the pre-grasp (matched to the object, gripper open) within `pick_approach_timeout_s`.
        PickApproachTimeout = 9,
        /// The pick failed: the descent did not meet the grasp tolerances within `pick_descent_timeout_s`.
        PickDescentTimeout = 10,
        /// The pick failed: the lift did not arrive within `pick_lift_timeout_s` (the gripper stays closed).
        PickLiftTimeout = 11,
        /// The pick failed: the retreat did not reach the pre-grasp within `pick_retreat_timeout_s`.
        PickRetreatTimeout = 12,
    }
}

// Not derived: value_enum! takes no `#[default]` on a variant.
#[allow(clippy::derivable_impls)]
impl Default for StopReason {
    fn default() -> Self {
        StopReason::None
    }
}

/// One bit of [`PlannerOutput::flags`]: its name, value and documentation.
#[derive(Debug)]
pub struct FlagInfo {
    /// The constant's name in [`flags`], e.g. `STEP_LIMITED`.
    pub name: &'static str,
    /// The bit.
    pub value: u32,
    /// The documentation lines.
    pub doc: &'static [&'static str],
}

/// Declares each bit once: the constant and its row of `ALL`.
macro_rules! flag_bits {
    ($( $(#[doc = $doc:literal])* $name:ident = $value:literal; )*) => {
        $( $(#[doc = $doc])* pub const $name: u32 = $value; )*
        /// Every bit, in value order (for the ABI's header and the bindings).
        pub const ALL: &[super::FlagInfo] = &[ $( super::FlagInfo { name: stringify!($name), value: $value, doc: &[$($doc),*] }, )* ];
    };
}

/// Bits of [`PlannerOutput::flags`]. Values are stable (the ABI carries them).
pub mod flags {
    flag_bits! {
        /// The desired joint velocity exceeded a joint's limit and was scaled down.
        JOINT_VELOCITY_SATURATED = 1;
        /// The setpoint change was limited to what one transition can do.
        STEP_LIMITED = 2;
        /// A joint is braking before its position limit.
        POSITION_BRAKING = 4;
        /// The target is beyond the arm's reach: the motion saturates toward it.
        OUT_OF_REACH = 8;
        /// The pseudo-inverse is damped (near a singularity).
        NEAR_SINGULARITY = 16;
        /// The local fit was degenerate; the straight line direction was used.
        FIT_FALLBACK = 32;
        /// The Cartesian speed cap was active.
        CARTESIAN_SPEED_CAPPED = 64;
    }
}

/// A named frame the targets may be expressed in.
pub type FrameId = usize;

/// A perceived target as one cycle's input carries it: the desired tool pose for the grasp,
/// `frame_T_goal`, perceived at `stamp_s`, in the registered frame `frame`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetInput {
    /// Perception time (controller clock).
    pub stamp_s: f64,
    /// A frame registered with the controller (0: the base frame).
    pub frame: FrameId,
    /// The desired tool pose in `frame`.
    pub frame_T_goal: Transform,
}

/// One planner cycle's input: the measured joints and time, and what else arrived since the
/// previous cycle (each `None` keeps the controller's last value). The cycle validates every
/// part before it applies any: a refused input changes nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerInput<const N: usize> {
    /// Controller clock, the same clock as the targets' stamps.
    pub t_s: f64,
    /// Measured joint positions.
    pub q_rad: [f64; N],
    /// Measured joint velocity, if available (used for the grasp velocity match).
    pub qd_rad_s: Option<[f64; N]>,
    /// A new perception of the target.
    pub target: Option<TargetInput>,
    /// A new report of the gripper (the pick phases' feedback).
    pub gripper: Option<GripperState>,
    /// A new report of the external force on the tool (the pick's compliant closure).
    pub external_force: Option<ExternalForce>,
    /// A new external speed scale in [0, 1].
    pub speed_scale: Option<f64>,
}

impl<const N: usize> PlannerInput<N> {
    /// The measured joints and time only (nothing else new this cycle).
    pub fn measured(t_s: f64, q_rad: [f64; N], qd_rad_s: Option<[f64; N]>) -> Self {
        Self { t_s, q_rad, qd_rad_s, target: None, gripper: None, external_force: None, speed_scale: None }
    }
}

crate::declare::declared_struct! {
    $ for_each_planner_output_field;
    /// One planner cycle's output.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct PlannerOutput<const N: usize> {
        /// The setpoint for the interpolator, already inside the limits' per-step budget.
        pub qd_setpoint_rad_s: [f64; N],
        /// Where the controller is after this cycle.
        pub phase: Phase,
        /// Why the command is (ramping) to zero ([`StopReason::None`] while tracking).
        pub stop_reason: StopReason,
        /// True in the one cycle in which the grasp tolerances were first met (close the gripper).
        pub grasp_event: bool,
        /// Advancing speed α after all scales.
        pub alpha_m_s: f64,
        /// Collision regulation scale (Eq. 25) × external speed scale.
        pub velocity_scale: f64,
        /// Distance from the tool to the (predicted) goal position (with the pick phases: to the
        /// grasp pose, whatever the phase's goal).
        pub distance_to_target_m: f64,
        /// Angle of the rotation from the tool's orientation to the grasp orientation.
        pub orientation_error_rad: f64,
        /// True when a waypoint of EE⁺ (or the tool) is within `d_min` of an obstacle (§3.7).
        pub blocked: bool,
        /// First blocked waypoint of EE⁺ (base frame; valid when `blocked`).
        pub blocked_waypoint_m: [f64; 3],
        /// Arc length along EE⁺ from the tool to the blocked waypoint (∞ when not blocked).
        pub distance_to_blocked_m: f64,
        /// Smallest clearance reported for the queried points.
        pub min_clearance_m: f64,
        /// Yoshikawa manipulability `√det(J Jᵀ)` at the measured configuration.
        pub manipulability: f64,
        /// Damping of the pseudo-inverse (0 away from singularities).
        pub damping: f64,
        /// Bits of the `flags` module: what limited the command in this cycle.
        pub flags: u32,
        /// Forward kinematics of the measured configuration.
        pub base_T_tool: Transform,
        /// Estimated target velocity (base frame).
        pub target_velocity_m_s: [f64; 3],
        /// The gripper's desired state, repeated every cycle (a level, not an edge: send it when it
        /// changes); no command with the pick disabled.
        pub gripper: GripperRequest,
        /// 1-based attempt of the current pick (0: no target yet, or the pick disabled).
        pub attempt: u32,
    }
}

impl<const N: usize> Default for PlannerOutput<N> {
    fn default() -> Self {
        Self {
            qd_setpoint_rad_s: [0.0; N],
            phase: Phase::Idle,
            stop_reason: StopReason::NoTarget,
            grasp_event: false,
            alpha_m_s: 0.0,
            velocity_scale: 0.0,
            distance_to_target_m: f64::INFINITY,
            orientation_error_rad: 0.0,
            blocked: false,
            blocked_waypoint_m: [0.0; 3],
            distance_to_blocked_m: f64::INFINITY,
            min_clearance_m: f64::INFINITY,
            manipulability: 0.0,
            damping: 0.0,
            flags: 0,
            base_T_tool: Transform::identity(),
            target_velocity_m_s: [0.0; 3],
            gripper: GripperRequest::default(),
            attempt: 0,
        }
    }
}

/// Checks that a cycle's output holds only finite numbers, apart from the `+∞` that
/// `distance_to_target_m`, `distance_to_blocked_m` and `min_clearance_m` use for "none".
pub fn check_output_finite<const N: usize>(o: &PlannerOutput<N>) -> Result<(), Error> {
    const WHAT: &str = "planner output";
    let none_or_finite = |v: f64| v.is_finite() || v == f64::INFINITY;
    // Every cycle: one branch-free pass over all of them; the search below, for the error's
    // index, only when something is not finite.
    let all_finite = |v: &[f64]| v.iter().fold(true, |ok, x| ok & x.is_finite());
    let scalars = [o.alpha_m_s, o.velocity_scale, o.orientation_error_rad, o.manipulability, o.damping];
    let nones = [o.distance_to_target_m, o.distance_to_blocked_m, o.min_clearance_m];
    if all_finite(&o.qd_setpoint_rad_s)
        & all_finite(&scalars)
        & all_finite(&o.blocked_waypoint_m)
        & all_finite(&o.target_velocity_m_s)
        & all_finite(o.base_T_tool.translation_m.as_slice())
        & all_finite(o.base_T_tool.rotation.as_slice())
        & nones.iter().fold(true, |ok, v| ok & none_or_finite(*v))
    {
        return Ok(());
    }
    check_finite(WHAT, &o.qd_setpoint_rad_s)?;
    check_finite(WHAT, &[o.alpha_m_s, o.velocity_scale, o.orientation_error_rad, o.manipulability, o.damping])?;
    check_finite(WHAT, &o.blocked_waypoint_m)?;
    check_finite(WHAT, &o.target_velocity_m_s)?;
    check_finite(WHAT, o.base_T_tool.translation_m.as_slice())?;
    check_finite(WHAT, o.base_T_tool.rotation.as_slice())?;
    match [o.distance_to_target_m, o.distance_to_blocked_m, o.min_clearance_m].iter().position(|v| !none_or_finite(*v))
    {
        Some(index) => Err(Error::NonFinite { what: WHAT, index }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every number of the output, one at a time made NaN, +∞ or −∞, is refused (with its
    /// index in its group), except the `+∞` that the three distances use for "none".
    #[test]
    fn output_check_refuses_every_non_finite_number() {
        let base = PlannerOutput::<7>::default();
        assert_eq!(check_output_finite(&base), Ok(()));
        type Field = fn(&mut PlannerOutput<7>) -> &mut f64;
        let mut fields: Vec<(Field, usize, bool)> = Vec::new();
        for i in 0..7 {
            let g: [Field; 7] = [
                |o| &mut o.qd_setpoint_rad_s[0],
                |o| &mut o.qd_setpoint_rad_s[1],
                |o| &mut o.qd_setpoint_rad_s[2],
                |o| &mut o.qd_setpoint_rad_s[3],
                |o| &mut o.qd_setpoint_rad_s[4],
                |o| &mut o.qd_setpoint_rad_s[5],
                |o| &mut o.qd_setpoint_rad_s[6],
            ];
            fields.push((g[i], i, false));
        }
        fields.push((|o| &mut o.alpha_m_s, 0, false));
        fields.push((|o| &mut o.velocity_scale, 1, false));
        fields.push((|o| &mut o.orientation_error_rad, 2, false));
        fields.push((|o| &mut o.manipulability, 3, false));
        fields.push((|o| &mut o.damping, 4, false));
        fields.push((|o| &mut o.blocked_waypoint_m[0], 0, false));
        fields.push((|o| &mut o.blocked_waypoint_m[2], 2, false));
        fields.push((|o| &mut o.target_velocity_m_s[1], 1, false));
        fields.push((|o| &mut o.base_T_tool.translation_m[2], 2, false));
        fields.push((|o| &mut o.base_T_tool.rotation[(0, 0)], 0, false));
        fields.push((|o| &mut o.base_T_tool.rotation[(2, 2)], 8, false));
        fields.push((|o| &mut o.distance_to_target_m, 0, true));
        fields.push((|o| &mut o.distance_to_blocked_m, 1, true));
        fields.push((|o| &mut o.min_clearance_m, 2, true));
        for (field, index, none_allowed) in fields {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut o = base;
                *field(&mut o) = bad;
                let expected = if none_allowed && bad == f64::INFINITY {
                    Ok(())
                } else {
                    Err(Error::NonFinite { what: "planner output", index })
                };
                assert_eq!(check_output_finite(&o), expected, "value {bad}, index {index}");
            }
        }
    }
}
