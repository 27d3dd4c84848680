//! The pick: a supervisor above the control law. The paper's controller (§3) ends at the
//! grasp event; to take the object the pick approaches a pre-grasp, descends along the
//! approach axis moving with the object, closes holding still relative to it, lifts, and
//! retries an empty closure. The state diagram, with every transition's condition, is in
//! docs/PICK.md; [`Pick::step`] is that diagram, one `match` arm per state.
//!
//! Each phase is a variant of [`PickPhase`] that owns its data. The pick owns its integral
//! (the velocity it learned the object moves with); it never writes into the law's state.
//! Per cycle, [`Pick::plan`] gives the law its goal ([`TrackGoal`]) and, in the phases that
//! move relative to the object, the tool's velocity; the law resolves it into joint
//! velocities (orientation, limits, resolution) and reports back; [`Pick::step`] then learns
//! and takes at most one transition. The approach axis is the grasp pose's tool z axis `z`
//! (pointing from the tool into the object), in the object's moving frame (the predicted grasp
//! pose):
//!
//! - APPROACHING: goal = pre-grasp `g − standoff·z`, the law's own advance with the object's
//!   velocity fed forward. Descent starts once the tool is there (lateral error across `z`
//!   and distance under their bounds), moving with the object, with the gripper open and the
//!   object perceived since the approach began; the pick's integral is preset with the
//!   object's velocity at that moment.
//! - DESCENDING: goal = the grasp pose `g`; the tool moves at `sat(k_p e) + I`, the
//!   proportional part capped at `pick_descent_speed_m_s`; along `z` the proportional servo
//!   alone (the integral's component along `z` is zero), at `pick_descent_kp_per_s` (the tail
//!   the hand hides the object over is short). The grasp event fires within the
//!   grasp tolerances with the relative speed along `z` under
//!   `pick_axial_velocity_tolerance_m_s`, centred along the closing axis (a fresh perception's
//!   disagreement counting against it). A perception showing that the object changed its
//!   motion beyond the perception's noise ([`Pick::disagreement_limits`]) backs off along `z`.
//!   So does a perception off the least-squares line through the descent's earlier ones
//!   (`Pick::off_the_line`).
//! - CLOSING: goal = `g + Δ`, `Δ` the tool's offset from the grasp pose when the event
//!   fired, except along the fingers' closing axis (the tool's y, where the tool centres on
//!   the object as the coupled fingers do): the tool holds still relative to the object. The
//!   integral's component along `z` is held at zero: what it learned in the descent, or the
//!   noise of the velocity estimate frozen into a hold, would press the object into its
//!   support. In contact (the caller's external force report above `pick_contact_force_n`)
//!   the correction toward the perceived object stops: gripped, the object only says where
//!   the hand is, and the correction would wind the joint impedance up against what holds the
//!   object (a belt, a person's hand) until the collision reflex. The tool then moves at
//!   `I + c·f'` (`f'` the force beyond `pick_contact_force_n`, `c` =
//!   `pick_closing_compliance_m_s_per_n`), `I` learning the holder's velocity from the force
//!   (`İ = k·f'`, `k` = `pick_closing_force_integral_m_s2_per_n`): a PI on the force, whose
//!   steady force against a holder accelerating at `a` is `f_c + a/k`.
//! - LIFTING: goal = the tool's position when the gripper reported holding + lift
//!   direction × height, carried on across the lift direction at the integral at that moment
//!   (the velocity it learned), ramped down to zero over `pick_lift_carry_s` (the object
//!   leaves its support moving with it, then stops); the integral follows the same ramp.
//! - RETREATING: goal = the pre-grasp again, gripper open, the integral preset with the
//!   object's velocity (the pre-grasp moves with it); nearer the object than the pre-grasp's
//!   distance along `z`, the tool rises along `z` only first (as backing off); then
//!   APPROACHING, a new attempt.
//! - DONE, FAILED: the law does not run; the command ramps to zero. DONE still watches for a
//!   slip; FAILED is final and carries its cause ([`PickFailure`]).
//!
//! Every phase that waits on the world is bounded in time by a configuration row
//! (`pick_approach_timeout_s`, `pick_descent_timeout_s`, `gripper_timeout_s`,
//! `pick_lift_timeout_s`, `pick_retreat_timeout_s`) and the attempts by `pick_max_attempts`:
//! the pick always ends. Nothing here resets the target estimate.

use nalgebra::Vector3;

use crate::config::ControllerConfig;
use crate::cycle::{Phase, StopReason};
use crate::error::Error;
use crate::estimate::VelocityFit;
use crate::goal::{GoalAdvance, TrackGoal};
use crate::orientation::log_so3;
use crate::spatial::Transform;

pub use crate::gripper::{ExternalForce, GripperCommand, GripperRequest, GripperState, MAX_EXTERNAL_FORCE_N};

impl ControllerConfig {
    /// The lift direction of the table (x, y, z rows), normalised; validation keeps its
    /// norm ≥ 0.5.
    pub fn pick_lift_direction(&self) -> Vector3<f64> {
        Vector3::new(self.pick_lift_direction_x, self.pick_lift_direction_y, self.pick_lift_direction_z).normalize()
    }
}

/// Why a pick failed (the stop reason of FAILED).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PickFailure {
    /// Every attempt ended in an empty closure or a slip.
    AttemptsExhausted,
    /// The gripper did not report the commanded opening in time, or the last closure had no
    /// settled report.
    GripperTimeout,
    /// An attempt did not start its descent within `pick_approach_timeout_s`.
    ApproachTimeout,
    /// The descent did not meet the grasp tolerances within `pick_descent_timeout_s`.
    DescentTimeout,
    /// The lift did not arrive within `pick_lift_timeout_s`.
    LiftTimeout,
    /// The retreat did not reach the pre-grasp within `pick_retreat_timeout_s`.
    RetreatTimeout,
}

impl PickFailure {
    /// The stop reason that names this cause.
    pub fn stop_reason(self) -> StopReason {
        match self {
            PickFailure::AttemptsExhausted => StopReason::PickFailed,
            PickFailure::GripperTimeout => StopReason::PickGripperTimeout,
            PickFailure::ApproachTimeout => StopReason::PickApproachTimeout,
            PickFailure::DescentTimeout => StopReason::PickDescentTimeout,
            PickFailure::LiftTimeout => StopReason::PickLiftTimeout,
            PickFailure::RetreatTimeout => StopReason::PickRetreatTimeout,
        }
    }
}

/// The lift's data, kept by DONE (a slip after the lift is still a miss).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lift {
    /// When the closure began (gripper reports from then on count).
    pub closed_since_s: f64,
    /// When the gripper reported holding.
    pub since_s: f64,
    /// The tool's goal at the lift's start: its position then + lift direction × height.
    pub goal: Transform,
    /// The integral when the lift began: carried on across the lift direction, ramped down.
    pub carry_velocity_m_s: Vector3<f64>,
}

/// A phase of the pick and the data it owns (see the module documentation and docs/PICK.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PickPhase {
    /// To the pre-grasp, the law's own advance.
    Approaching {
        /// When this phase began (the gripper's opening is bounded from then; the descent
        /// needs a perception stamped after it).
        since_s: f64,
        /// An aborted descent backs off along the approach axis first, moving with the
        /// object across it, until the tool is back at the pre-grasp's distance.
        backing_off: bool,
    },
    /// Along the approach axis toward the grasp pose.
    Descending {
        /// When the descent began.
        since_s: f64,
    },
    /// Holding still relative to the object while the gripper closes.
    Closing {
        /// When the closure began.
        since_s: f64,
        /// The pose the tool holds: the grasp pose at the event with the tool's offset
        /// across the closing axis, moved on since at the velocity the pick learned (the
        /// hand hides the object, and what perception still sees moves with the hand).
        base_T_hold: Transform,
        /// The external force reported contact: the tool yields to it.
        in_contact: bool,
    },
    /// Holding, lifting.
    Lifting(Lift),
    /// Lifted and holding.
    Done(Lift),
    /// Gripper open, back to the pre-grasp.
    Retreating {
        /// When the retreat began.
        since_s: f64,
    },
    /// Final.
    Failed {
        /// Why.
        cause: PickFailure,
        /// The object may be in the hand: the gripper stays closed.
        holding: bool,
    },
}

impl PickPhase {
    /// The phase as the planner output reports it.
    pub fn reported(&self) -> Phase {
        match self {
            PickPhase::Approaching { .. } => Phase::Approaching,
            PickPhase::Descending { .. } => Phase::Descending,
            PickPhase::Closing { .. } => Phase::Closing,
            PickPhase::Lifting(_) => Phase::Lifting,
            PickPhase::Done(_) => Phase::Done,
            PickPhase::Retreating { .. } => Phase::Retreating,
            PickPhase::Failed { .. } => Phase::Failed,
        }
    }
}

/// What the pick needs from one planner cycle, after the law ran.
#[derive(Debug, Clone, Copy)]
pub struct PickInput {
    /// Controller clock.
    pub t_s: f64,
    /// This planner cycle's period.
    pub dt_s: f64,
    /// The measured tool pose.
    pub base_T_tool: Transform,
    /// The measured tool velocity (base frame).
    pub tool_velocity_m_s: Vector3<f64>,
    /// The object's estimated velocity (base frame).
    pub target_velocity_m_s: Vector3<f64>,
    /// The grasp pose predicted to `t_s` (base frame).
    pub base_T_grasp: Transform,
    /// Perception time of the last target (controller clock).
    pub target_stamp_s: f64,
    /// The last perceived grasp position, as perceived at `target_stamp_s` (base frame).
    pub target_position_m: Vector3<f64>,
    /// The last perception's disagreement with the estimate
    /// ([`crate::estimate::TargetEstimator::innovation_m`]).
    pub target_innovation_m: Vector3<f64>,
    /// The standard deviation per axis of that disagreement for an object that keeps its
    /// motion ([`crate::estimate::TargetEstimator::innovation_sigma_m`]).
    pub target_innovation_sigma_m: f64,
    /// The standard deviation per axis of the velocity estimate's noise
    /// ([`crate::estimate::TargetEstimator::velocity_sigma_m_s`]).
    pub target_velocity_sigma_m_s: f64,
    /// The object's acceleration to feed forward into the integral ([`crate::acceleration`];
    /// zero when not fed forward).
    pub target_acceleration_m_s2: Vector3<f64>,
    /// The external speed scale in [0, 1].
    pub speed_scale: f64,
    /// The law ran this cycle at full speed (see [`crate::goal::Tracked::unslowed`]); false
    /// when it did not run.
    pub unslowed: bool,
}

/// What a cycle's transition asks of the controller.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PickEvents {
    /// The grasp event fired (DESCENDING → CLOSING).
    pub grasp_event: bool,
    /// The goal jumped: start a new line from the tool (the estimate stays).
    pub restart_line: bool,
    /// Back to APPROACHING: the law's advance takes over from the pick's integral (the
    /// velocity the tool moves with), so that the motion continues without a jump.
    pub law_integral_m_s: Option<Vector3<f64>>,
}

/// The pick supervisor (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pick {
    phase: PickPhase,
    /// 1-based attempt (0 before the first cycle with a target).
    attempt: u32,
    /// When the current attempt began (its approach is bounded from then).
    attempt_since_s: f64,
    /// The velocity the pick learned the object moves with (base frame).
    integral_m_s: Vector3<f64>,
    gripper: Option<GripperState>,
    force: Option<ExternalForce>,
    /// The force reference taken while approaching (the robot's estimate before any
    /// contact), with the stamp of the last report it took.
    force_tare: Option<(Vector3<f64>, f64)>,
    /// The object's estimated velocity when the descent began (what a change of its motion
    /// is measured against).
    descent_velocity_m_s: Vector3<f64>,
    /// The line through the perceptions since the descent began (`Pick::off_the_line`).
    descent_fit: VelocityFit,
    /// That line one and two perceptions ago: a new perception is judged against the line
    /// without the last two ([`Pick::off_the_line`]), which a change of motion has not bent yet.
    descent_fit_lag: [VelocityFit; 2],
}

impl Default for Pick {
    fn default() -> Self {
        Self {
            phase: PickPhase::Approaching { since_s: 0.0, backing_off: false },
            attempt: 0,
            attempt_since_s: 0.0,
            integral_m_s: Vector3::zeros(),
            gripper: None,
            force: None,
            force_tare: None,
            descent_velocity_m_s: Vector3::zeros(),
            descent_fit: VelocityFit::default(),
            descent_fit_lag: [VelocityFit::default(); 2],
        }
    }
}

/// The approach axis of a grasp pose: its tool z axis.
fn approach_axis(base_T_grasp: &Transform) -> Vector3<f64> {
    base_T_grasp.rotation.column(2).into_owned()
}

/// The fingers' closing axis of a grasp pose: its tool y axis.
fn closing_axis(base_T_grasp: &Transform) -> Vector3<f64> {
    base_T_grasp.rotation.column(1).into_owned()
}

/// `v` without its component along the unit vector `axis`.
fn across(v: &Vector3<f64>, axis: &Vector3<f64>) -> Vector3<f64> {
    v - axis * v.dot(axis)
}

/// `v` with its norm capped at `cap`.
fn capped(v: Vector3<f64>, cap: f64) -> Vector3<f64> {
    let n = v.norm();
    if n > cap { v * (cap / n) } else { v }
}

impl Pick {
    /// Forgets the pick (a new object: [`crate::controller::Controller::clear_target`]).
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// The current phase and its data.
    pub fn state(&self) -> &PickPhase {
        &self.phase
    }

    /// The current phase as reported (one of Approaching … Failed).
    pub fn phase(&self) -> Phase {
        self.phase.reported()
    }

    /// 1-based attempt of the current pick (0 before the first cycle with a target).
    pub fn attempt(&self) -> u32 {
        self.attempt
    }

    /// The velocity the pick learned the object moves with (base frame).
    pub fn integral_m_s(&self) -> &Vector3<f64> {
        &self.integral_m_s
    }

    /// The last gripper state reported.
    pub fn gripper_state(&self) -> Option<&GripperState> {
        self.gripper.as_ref()
    }

    /// Takes the caller's report (checked first; on error nothing changes).
    pub fn set_gripper_state(&mut self, state: &GripperState) -> Result<(), Error> {
        state.check()?;
        self.gripper = Some(*state);
        Ok(())
    }

    /// Takes the caller's external force report (checked first; on error nothing changes).
    pub fn set_external_force(&mut self, force: &ExternalForce) -> Result<(), Error> {
        force.check()?;
        self.force = Some(*force);
        Ok(())
    }

    /// The last external force reported.
    pub fn external_force(&self) -> Option<&ExternalForce> {
        self.force.as_ref()
    }

    /// Whether the closing tool is in contact (the correction toward the object stopped).
    pub fn in_contact(&self) -> bool {
        matches!(self.phase, PickPhase::Closing { in_contact: true, .. })
    }

    /// The reported force at `t_s` if fresh (within `external_force_timeout_s`, not from
    /// the future beyond it either), the tare removed.
    fn fresh_force_n(&self, cfg: &ControllerConfig, t_s: f64) -> Option<Vector3<f64>> {
        let tare = self.force_tare.map_or_else(Vector3::zeros, |(f, _)| f);
        self.fresh_report(cfg, t_s).map(|f| f.base_force_n - tare)
    }

    /// The last external force report if fresh at `t_s`, as reported.
    fn fresh_report(&self, cfg: &ControllerConfig, t_s: f64) -> Option<ExternalForce> {
        self.force.filter(|f| (t_s - f.stamp_s).abs() <= cfg.external_force_timeout_s)
    }

    /// The force reference: what the robot reports while approaching, before any contact is
    /// possible (its estimate's offset), low-passed over `pick_force_tare_s` per report (the
    /// first report taken as it is, so a constant offset is removed exactly).
    pub fn force_tare_n(&self) -> Option<&Vector3<f64>> {
        self.force_tare.as_ref().map(|(f, _)| f)
    }

    /// Takes a new fresh force report into the tare while approaching.
    fn learn_tare(&mut self, cfg: &ControllerConfig, t_s: f64) {
        if cfg.pick_force_tare_s <= 0.0 || !matches!(self.phase, PickPhase::Approaching { backing_off: false, .. }) {
            return;
        }
        let Some(f) = self.fresh_report(cfg, t_s) else { return };
        self.force_tare = match self.force_tare {
            None => Some((f.base_force_n, f.stamp_s)),
            Some((tare, last_s)) if f.stamp_s > last_s => {
                let k = 1.0 - (-(f.stamp_s - last_s) / cfg.pick_force_tare_s).exp();
                Some((tare + (f.base_force_n - tare) * k, f.stamp_s))
            }
            kept => kept,
        };
    }

    /// The force `f` beyond the contact force `f_c`: `f − f_c·f/|f|` (a dead band on the
    /// magnitude, continuous at it), zero under it.
    pub fn force_beyond_contact_n(cfg: &ControllerConfig, f: &Vector3<f64>) -> Vector3<f64> {
        let n = f.norm();
        if n <= cfg.pick_contact_force_n {
            return Vector3::zeros();
        }
        f * (1.0 - cfg.pick_contact_force_n / n)
    }

    /// The fresh force beyond the contact force (zero without a fresh report).
    fn fresh_force_beyond_n(&self, cfg: &ControllerConfig, t_s: f64) -> Vector3<f64> {
        Self::force_beyond_contact_n(cfg, &self.fresh_force_n(cfg, t_s).unwrap_or_else(Vector3::zeros))
    }

    /// Whether the phase needs a fresh target: not once the fingers close around the object
    /// (the closure moves on what the pick learned and on the force).
    pub fn needs_target(&self) -> bool {
        !matches!(
            self.phase,
            PickPhase::Closing { .. } | PickPhase::Lifting(_) | PickPhase::Done(_) | PickPhase::Failed { .. }
        )
    }

    /// The hand may hide the object: in the descent, and backing off from it (the tool starts
    /// where the descent stopped).
    fn may_be_occluded(&self) -> bool {
        matches!(self.phase, PickPhase::Descending { .. } | PickPhase::Approaching { backing_off: true, .. })
    }

    /// How old the target may be in this phase before the arm stops (`None`: any age). Where
    /// the hand may hide the object (the descent, backing off): up to
    /// `pick_occlusion_timeout_s` (at least `target_timeout_s`).
    pub fn target_timeout_s(&self, cfg: &ControllerConfig) -> Option<f64> {
        match self.phase {
            _ if !self.needs_target() => None,
            _ if self.may_be_occluded() => Some(cfg.pick_occlusion_timeout_s.max(cfg.target_timeout_s)),
            _ => Some(cfg.target_timeout_s),
        }
    }

    /// The longest prediction of the grasp pose in this phase: where the hand may hide the
    /// object, over the whole age the target may have there (the hidden object moves on at
    /// its estimated velocity), else `target_prediction_max_s`.
    pub fn prediction_max_s(&self, cfg: &ControllerConfig) -> f64 {
        if self.may_be_occluded() {
            cfg.target_prediction_max_s.max(cfg.pick_occlusion_timeout_s)
        } else {
            cfg.target_prediction_max_s
        }
    }

    /// The stop reason of a phase that commands zero (Done, Failed).
    pub fn stop_reason(&self) -> Option<StopReason> {
        match self.phase {
            PickPhase::Done(_) => Some(StopReason::PickDone),
            PickPhase::Failed { cause, .. } => Some(cause.stop_reason()),
            _ => None,
        }
    }

    /// The gripper command of the current phase.
    pub fn gripper_request(&self, cfg: &ControllerConfig) -> GripperRequest {
        let (command, width_m) = match self.phase {
            PickPhase::Closing { .. }
            | PickPhase::Lifting(_)
            | PickPhase::Done(_)
            | PickPhase::Failed { holding: true, .. } => (GripperCommand::Close, cfg.gripper_grasp_width_m),
            _ => (GripperCommand::Open, cfg.gripper_width_m),
        };
        GripperRequest { command, width_m, speed_m_s: cfg.gripper_speed_m_s, force_n: cfg.gripper_force_n }
    }

    /// The pose the tool should be at, at `t_s`, in this phase, given the predicted grasp pose.
    pub fn goal(&self, cfg: &ControllerConfig, base_T_grasp: &Transform, t_s: f64) -> Transform {
        let z = approach_axis(base_T_grasp);
        let along_z = |offset_m: f64| Transform::new(base_T_grasp.rotation, base_T_grasp.translation_m + z * offset_m);
        match &self.phase {
            PickPhase::Approaching { .. } | PickPhase::Retreating { .. } => along_z(-cfg.pick_standoff_m),
            PickPhase::Descending { .. } | PickPhase::Failed { .. } => along_z(0.0),
            PickPhase::Closing { base_T_hold, .. } => Self::hold_turning_with_object(base_T_hold, base_T_grasp),
            PickPhase::Lifting(lift) | PickPhase::Done(lift) => {
                let (_, carried_m) = Self::carry(cfg, lift, t_s);
                Transform::new(lift.goal.rotation, lift.goal.translation_m + carried_m)
            }
        }
    }

    /// The closure's goal: the hold position, in the object's grasp orientation as estimated now
    /// (an object that turns, carried on a curve, turns by ~10° while the fingers close: a
    /// fixed hold orientation would put a finger on a corner). Hidden by the hand, the estimate
    /// keeps the last perceived orientation, the hold's at the event.
    fn hold_turning_with_object(base_T_hold: &Transform, base_T_grasp: &Transform) -> Transform {
        Transform::new(base_T_grasp.rotation, base_T_hold.translation_m)
    }

    /// This cycle's goal for the law, `None` in DONE and FAILED (the law does not run). On the
    /// way to the pre-grasp, the law's own advance with the object's velocity fed forward;
    /// in the phases that move relative to the object (descent, closure, lift, retreat) a
    /// straight servo in the object's moving frame, `sat(k_p e) + I`: the proportional part
    /// capped at the phase's speed and the integral fed forward in full, so the tool keeps
    /// the object's speed whatever the direction of `e`.
    ///
    /// In CLOSING after contact: the integral (learning from the force since contact) plus
    /// the yield `c·f'` to the reported force beyond the contact force
    /// ([`Pick::force_beyond_contact_n`]), no correction toward the goal: the object held by
    /// the fingers moves with the hand, so its perceived (noisy, late) pose only says where
    /// the hand is, and a correction toward it would wind the joint impedance up against
    /// the object's support or holder until the collision reflex.
    pub fn plan(
        &self,
        cfg: &ControllerConfig,
        base_T_grasp: &Transform,
        tool_m: &Vector3<f64>,
        speed_scale: f64,
        t_s: f64,
    ) -> Option<TrackGoal> {
        let base_T_goal = self.goal(cfg, base_T_grasp, t_s);
        let advance = match self.phase {
            PickPhase::Done(_) | PickPhase::Failed { .. } => return None,
            _ if self.rises_first(cfg, base_T_grasp, tool_m) => {
                // Along the approach axis only, moving with the object across it.
                let z = approach_axis(base_T_grasp);
                let to_goal = z * z.dot(&(base_T_goal.translation_m - tool_m));
                capped(to_goal * cfg.alpha_kp_per_s, cfg.pick_descent_speed_m_s * speed_scale) + self.integral_m_s
            }
            PickPhase::Approaching { .. } => {
                return Some(TrackGoal {
                    base_T_goal,
                    advance: GoalAdvance::LawWithObjectVelocity,
                    virtual_orientation: true,
                });
            }
            PickPhase::Closing { in_contact: true, .. } => {
                self.integral_m_s + self.fresh_force_beyond_n(cfg, t_s) * cfg.pick_closing_compliance_m_s_per_n
            }
            _ => {
                let to_goal = base_T_goal.translation_m - tool_m;
                let proportional = self.proportional_m_s(cfg, &approach_axis(base_T_grasp), &to_goal);
                capped(proportional, self.servo_cap_m_s(cfg) * speed_scale) + self.integral_m_s
            }
        };
        Some(TrackGoal { base_T_goal, advance: GoalAdvance::Servo(advance), virtual_orientation: false })
    }

    /// The tool moves along the approach axis only (and with the object across it): backing
    /// off from a descent, and retreating while nearer the object along the axis than the
    /// pre-grasp's distance, so that an open hand leaves the object the way it came instead of
    /// sweeping across it toward a pre-grasp that moved (a closure that missed the object
    /// where it was hidden).
    fn rises_first(&self, cfg: &ControllerConfig, base_T_grasp: &Transform, tool_m: &Vector3<f64>) -> bool {
        let z = approach_axis(base_T_grasp);
        let to_pregrasp = base_T_grasp.translation_m - z * cfg.pick_standoff_m - tool_m;
        match self.phase {
            PickPhase::Approaching { backing_off, .. } => backing_off,
            PickPhase::Retreating { .. } => z.dot(&to_pregrasp) < -cfg.pick_pregrasp_tolerance_m,
            _ => false,
        }
    }

    /// The servo's proportional part for the error `e` (before its cap): `k_p e`, in the descent
    /// along the approach axis `z` at `pick_descent_kp_per_s` instead (its exponential tail, the
    /// last centimetres the hand hides the object, lasts `ln(e₀/e₁)/k` from `e₀` to `e₁`).
    fn proportional_m_s(&self, cfg: &ControllerConfig, z: &Vector3<f64>, e: &Vector3<f64>) -> Vector3<f64> {
        match self.phase {
            PickPhase::Descending { .. } => {
                let along = z * z.dot(e);
                along * cfg.pick_descent_kp_per_s + (e - along) * cfg.alpha_kp_per_s
            }
            _ => e * cfg.alpha_kp_per_s,
        }
    }

    /// The cap of the servo's proportional part in the phases that move relative to the object.
    fn servo_cap_m_s(&self, cfg: &ControllerConfig) -> f64 {
        match self.phase {
            PickPhase::Lifting(_) => cfg.pick_lift_speed_m_s,
            PickPhase::Retreating { .. } => cfg.alpha_max_m_s,
            _ => cfg.pick_descent_speed_m_s,
        }
    }

    /// The lift's carry at `t_s`: the velocity (across the lift direction) ramped linearly
    /// to zero over `pick_lift_carry_s`, and the distance it has carried the goal.
    fn carry(cfg: &ControllerConfig, lift: &Lift, t_s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let v0 = across(&lift.carry_velocity_m_s, &cfg.pick_lift_direction());
        let big_t = cfg.pick_lift_carry_s;
        let tau = (t_s - lift.since_s).clamp(0.0, big_t);
        if big_t <= 0.0 {
            return (Vector3::zeros(), Vector3::zeros());
        }
        (v0 * (1.0 - tau / big_t), v0 * (tau - 0.5 * tau * tau / big_t))
    }

    /// A report of a gripper that stopped moving, stamped after `since_s` (the close
    /// command) and closed (holding, or narrower than the commanded opening): `Some(holding)`.
    /// A report stamped at the command's instant, or a still open hand, says what the gripper
    /// did before it heard the command.
    fn settled_since(&self, cfg: &ControllerConfig, since_s: f64) -> Option<bool> {
        self.gripper
            .filter(|g| g.stamp_s > since_s && !g.moving && (g.holding || g.width_m < 0.9 * cfg.gripper_width_m))
            .map(|g| g.holding)
    }

    /// Open (or never reported): the descent may start.
    fn gripper_open(&self, cfg: &ControllerConfig) -> bool {
        self.gripper.is_none_or(|g| !g.moving && !g.holding && g.width_m >= 0.9 * cfg.gripper_width_m)
    }

    /// What the integral learns this cycle, before the transition. In the servo phases,
    /// `I += k_i e dt` within the integral zone while the law ran at full speed and the
    /// servo's proportional part is not at its cap (conditional anti-windup), its norm capped
    /// at α_max × the speed scale; then each phase's own rule (module documentation).
    fn learn(&mut self, cfg: &ControllerConfig, input: &PickInput) {
        let z = approach_axis(&input.base_T_grasp);
        let e = self.goal(cfg, &input.base_T_grasp, input.t_s).translation_m - input.base_T_tool.translation_m;
        // Not while closing: the hold pose moves at the integral itself, and the perceived
        // pose the error would come from is hidden or moves with the hand.
        let rising = self.rises_first(cfg, &input.base_T_grasp, &input.base_T_tool.translation_m);
        let servo = matches!(self.phase, PickPhase::Descending { .. } | PickPhase::Retreating { .. }) && !rising;
        if servo
            && input.unslowed
            && e.norm() < cfg.alpha_integral_zone_m
            && self.proportional_m_s(cfg, &z, &e).norm() <= self.servo_cap_m_s(cfg) * input.speed_scale
        {
            self.integral_m_s = capped(
                self.integral_m_s + e * (cfg.alpha_ki_per_s2 * input.dt_s),
                cfg.alpha_max_m_s * input.speed_scale,
            );
        }
        self.feed_forward_acceleration(cfg, input);
        match self.phase {
            // Nothing integrated along the approach axis (no overshoot into the support, no
            // noise of the velocity estimate along it); across it the integral keeps learning.
            PickPhase::Descending { .. } | PickPhase::Closing { in_contact: false, .. } => {
                self.integral_m_s -= z * self.integral_m_s.dot(&z);
            }
            // Backing off (and a retreat rising to the pre-grasp's distance) moves with the
            // object as now estimated (it may have changed its motion).
            _ if rising => {
                self.integral_m_s = capped(input.target_velocity_m_s, cfg.alpha_max_m_s * input.speed_scale);
            }
            // In contact: the integral learns the velocity of what holds the object from the
            // force (the perceived pose only says where the hand is now).
            PickPhase::Closing { in_contact: true, .. } => {
                self.integral_m_s += self.fresh_force_beyond_n(cfg, input.t_s)
                    * (cfg.pick_closing_force_integral_m_s2_per_n * input.dt_s);
            }
            PickPhase::Lifting(lift) | PickPhase::Done(lift) => {
                self.integral_m_s = Self::carry(cfg, &lift, input.t_s).0;
            }
            _ => {}
        }
        if let PickPhase::Closing { base_T_hold, .. } = &mut self.phase {
            base_T_hold.translation_m += self.integral_m_s * input.dt_s;
        }
        self.learn_tare(cfg, input.t_s);
    }

    /// `İ = k_i e + a` in the servo phases and the hold before contact (see
    /// [`crate::acceleration`]): the integral, and with it the hold pose, follows an object
    /// that accelerates (on a curve, its centripetal acceleration) without a steady lag.
    fn feed_forward_acceleration(&mut self, cfg: &ControllerConfig, input: &PickInput) {
        let fed = matches!(
            self.phase,
            PickPhase::Descending { .. } | PickPhase::Retreating { .. } | PickPhase::Closing { in_contact: false, .. }
        );
        if fed && input.unslowed {
            self.integral_m_s = capped(
                self.integral_m_s + input.target_acceleration_m_s2 * input.dt_s,
                cfg.alpha_max_m_s * input.speed_scale,
            );
        }
    }

    /// Whether the grasp may move to another of a symmetric object's equivalent grasp poses
    /// ([`crate::grasp_symmetry`]): before the descent (approaching, retreating), not from it on.
    pub fn may_change_grasp(&self) -> bool {
        matches!(self.phase, PickPhase::Approaching { backing_off: false, .. } | PickPhase::Retreating { .. })
    }

    /// An empty closure or a slip (or a closure without a settled report, `cause`): retreat
    /// for a new attempt, or fail when none is left.
    fn missed(&self, cfg: &ControllerConfig, t_s: f64, cause: PickFailure) -> PickPhase {
        if self.attempt as usize >= cfg.pick_max_attempts {
            PickPhase::Failed { cause, holding: false }
        } else {
            PickPhase::Retreating { since_s: t_s }
        }
    }

    /// The transition of this cycle, if any: the state diagram of docs/PICK.md, one arm per
    /// state, each condition in the order the diagram lists it.
    fn next(&self, cfg: &ControllerConfig, input: &PickInput) -> Option<PickPhase> {
        let t = input.t_s;
        let grasp = &input.base_T_grasp;
        let z = approach_axis(grasp);
        let p = input.base_T_tool.translation_m;
        let v_rel = input.tool_velocity_m_s - input.target_velocity_m_s;
        let orientation_ok = log_so3(&(grasp.rotation.transpose() * input.base_T_tool.rotation)).norm()
            <= cfg.grasp_orientation_tolerance_rad;
        let to_pregrasp = grasp.translation_m - z * cfg.pick_standoff_m - p;
        let to_grasp = grasp.translation_m - p;
        let failed = |cause| Some(PickPhase::Failed { cause, holding: false });
        match self.phase {
            PickPhase::Approaching { backing_off: true, .. } => {
                if z.dot(&to_pregrasp) >= -cfg.pick_pregrasp_tolerance_m {
                    // Back at the pre-grasp's distance: the law's approach again, which starts
                    // a descent only once the object is perceived again.
                    Some(PickPhase::Approaching { since_s: t, backing_off: false })
                } else if t - self.attempt_since_s > cfg.pick_approach_timeout_s {
                    failed(PickFailure::ApproachTimeout)
                } else {
                    None
                }
            }
            PickPhase::Approaching { since_s, .. } => {
                if across(&to_pregrasp, &z).norm() <= cfg.pick_lateral_tolerance_m
                    && to_pregrasp.norm() <= cfg.pick_pregrasp_tolerance_m
                    && v_rel.norm() <= cfg.pick_match_velocity_tolerance_m_s
                    && orientation_ok
                    && self.gripper_open(cfg)
                    // Perceived since this approach began: not a descent on what was seen before
                    // a back-off or a retreat (the hand may have hidden the object since).
                    && input.target_stamp_s > since_s
                {
                    Some(PickPhase::Descending { since_s: t })
                } else if t - since_s > cfg.gripper_timeout_s && !self.gripper_open(cfg) {
                    failed(PickFailure::GripperTimeout)
                } else if t - self.attempt_since_s > cfg.pick_approach_timeout_s {
                    failed(PickFailure::ApproachTimeout)
                } else {
                    None
                }
            }
            PickPhase::Descending { since_s } => {
                let y = closing_axis(grasp);
                // Perceived since the descent began, and not stale: what perception confirms.
                let fresh = input.target_stamp_s > since_s && t - input.target_stamp_s <= cfg.target_timeout_s;
                if (input.target_stamp_s > since_s && self.motion_changed(cfg, input, &z))
                    || across(&to_grasp, &z).norm() > cfg.pick_abort_lateral_m
                    || self.fresh_force_n(cfg, t).is_some_and(|f| f.norm() > cfg.pick_descent_contact_force_n)
                {
                    // The object changed its motion (a new perception disagrees with the
                    // estimate), got away, or a finger met it (where the hand hid it): back off
                    // along the approach axis at once, then approach again (same attempt).
                    Some(PickPhase::Approaching { since_s: t, backing_off: true })
                } else if cfg.grasp_tolerances_met(to_grasp.norm(), 0.0, v_rel.norm())
                    && orientation_ok
                    && v_rel.dot(&z).abs() <= cfg.pick_axial_velocity_tolerance_m_s
                    // Centred as far as perception confirms the estimate: a fresh perception's
                    // disagreement along the closing axis counts against the tolerance; a stale
                    // one (the hand hides the object) has been taken into the estimate already.
                    && to_grasp.dot(&y).abs() + if fresh { input.target_innovation_m.dot(&y).abs() } else { 0.0 }
                        <= cfg.pick_closing_axis_tolerance_m
                {
                    // Along the fingers' closing axis (the tool's y) the tool centres on the
                    // object (the fingers close symmetrically); across it, it keeps its offset.
                    // From here the hold pose moves at the learned velocity, not with perception.
                    let hold_offset_m = -across(&to_grasp, &y);
                    let base_T_hold = Transform::new(grasp.rotation, grasp.translation_m + hold_offset_m);
                    Some(PickPhase::Closing { since_s: t, base_T_hold, in_contact: false })
                } else if t - since_s > cfg.pick_descent_timeout_s {
                    failed(PickFailure::DescentTimeout)
                } else {
                    None
                }
            }
            PickPhase::Closing { since_s, base_T_hold, in_contact } => match self.settled_since(cfg, since_s) {
                Some(true) => Some(PickPhase::Lifting(Lift {
                    closed_since_s: since_s,
                    since_s: t,
                    goal: Transform::new(
                        input.base_T_tool.rotation,
                        p + cfg.pick_lift_direction() * cfg.pick_lift_height_m,
                    ),
                    // The velocity the pick learned (smoother than the perceived one).
                    carry_velocity_m_s: self.integral_m_s,
                })),
                Some(false) => Some(self.missed(cfg, t, PickFailure::AttemptsExhausted)),
                None if t - since_s > cfg.gripper_timeout_s => Some(self.missed(cfg, t, PickFailure::GripperTimeout)),
                None if !in_contact
                    && self.fresh_force_n(cfg, t).is_some_and(|f| f.norm() > cfg.pick_contact_force_n) =>
                {
                    Some(PickPhase::Closing { since_s, base_T_hold, in_contact: true })
                }
                None => None,
            },
            PickPhase::Lifting(lift) => {
                if self.settled_since(cfg, lift.closed_since_s) == Some(false) {
                    Some(self.missed(cfg, t, PickFailure::AttemptsExhausted)) // slipped
                } else if t - lift.since_s >= cfg.pick_lift_carry_s
                    && (self.goal(cfg, grasp, t).translation_m - p).norm() <= cfg.grasp_position_tolerance_m
                {
                    Some(PickPhase::Done(lift))
                } else if t - lift.since_s > cfg.pick_lift_timeout_s {
                    Some(PickPhase::Failed { cause: PickFailure::LiftTimeout, holding: true })
                } else {
                    None
                }
            }
            PickPhase::Done(lift) if self.settled_since(cfg, lift.closed_since_s) == Some(false) => {
                Some(self.missed(cfg, t, PickFailure::AttemptsExhausted)) // slipped
            }
            PickPhase::Done(_) => None,
            PickPhase::Retreating { since_s } => {
                if to_pregrasp.norm() <= cfg.pick_pregrasp_tolerance_m && self.gripper_open(cfg) {
                    Some(PickPhase::Approaching { since_s: t, backing_off: false })
                } else if t - since_s > cfg.gripper_timeout_s && !self.gripper_open(cfg) {
                    failed(PickFailure::GripperTimeout)
                } else if t - since_s > cfg.pick_retreat_timeout_s {
                    failed(PickFailure::RetreatTimeout)
                } else {
                    None
                }
            }
            PickPhase::Failed { .. } => None,
        }
    }

    /// The limits of the descent's disagreement tests: the innovation's (across the approach
    /// axis) and the velocity estimate's change since the descent began, each
    /// `pick_disagreement_sigmas` standard deviations of its noise for an object that keeps
    /// its motion (the change of two velocity estimates far apart: `√2·σ_v`), and no less
    /// than `pick_disagreement_m` (the velocity's: over `target_velocity_filter_s`, the sum of
    /// the innovations a velocity change leaves, `Δv·τ`).
    pub fn disagreement_limits(cfg: &ControllerConfig, input: &PickInput) -> (f64, f64) {
        let n = cfg.pick_disagreement_sigmas;
        (
            cfg.pick_disagreement_m.max(n * input.target_innovation_sigma_m),
            (cfg.pick_disagreement_m / cfg.target_velocity_filter_s)
                .max(n * core::f64::consts::SQRT_2 * input.target_velocity_sigma_m_s),
        )
    }

    /// The object changed its motion during the descent: the last perception disagrees with
    /// the estimate, or the velocity estimate moved away from the one the descent began with,
    /// across the approach axis `z`, beyond [`Pick::disagreement_limits`]. The innovation
    /// alone sees a change of `Δv` only once it exceeds the limit within one period; the
    /// velocity estimate accumulates it (`Δv·(1 − (1−k)^m)` after `m` perceptions).
    fn motion_changed(&self, cfg: &ControllerConfig, input: &PickInput, z: &Vector3<f64>) -> bool {
        let (innovation_limit_m, velocity_limit_m_s) = Self::disagreement_limits(cfg, input);
        across(&input.target_innovation_m, z).norm() > innovation_limit_m
            || across(&(input.target_velocity_m_s - self.descent_velocity_m_s), z).norm() > velocity_limit_m_s
            || self.off_the_line(cfg, input, z)
    }

    /// A new perception of the descent lies off the line through the descent's earlier ones
    /// but the last two (which the change may already have bent toward it: a slow change shows
    /// over three perceptions), across `z`, by more than `pick_disagreement_sigmas` standard deviations of its residual
    /// for an object that keeps its motion ([`VelocityFit::residual_sigma_m`]:
    /// `σ·√(1 + 1/n + (t − t̄)²/Σ(tⱼ − t̄)²)`, near `σ` once the line has a few perceptions,
    /// where the innovation's is `1.63·σ` at 30 Hz) and than `pick_disagreement_m`. A velocity
    /// step `Δv` at `t₀` puts the perception at `t` `Δv·(t − t₀)` off the line.
    fn off_the_line(&self, cfg: &ControllerConfig, input: &PickInput, z: &Vector3<f64>) -> bool {
        let fit = &self.descent_fit_lag[1];
        match (fit.position_m(input.target_stamp_s), self.descent_fit.last_stamp_s()) {
            (Some(line_m), Some(last_s)) if input.target_stamp_s > last_s => {
                let limit_m = cfg.pick_disagreement_m.max(
                    cfg.pick_disagreement_sigmas
                        * fit.residual_sigma_m(cfg.target_position_noise_m, input.target_stamp_s),
                );
                across(&(input.target_position_m - line_m), z).norm() > limit_m
            }
            _ => false,
        }
    }

    /// One cycle after the law ran: the integral learns (`learn`), then at most one
    /// transition (`next`) with its entry action.
    pub fn step(&mut self, cfg: &ControllerConfig, input: &PickInput) -> PickEvents {
        let mut ev = PickEvents::default();
        if self.attempt == 0 {
            self.attempt = 1;
            self.attempt_since_s = input.t_s;
            self.phase = PickPhase::Approaching { since_s: input.t_s, backing_off: false };
        }
        self.learn(cfg, input);
        let next = self.next(cfg, input);
        // A perception of the descent that keeps its motion joins the descent's line.
        if let (PickPhase::Descending { since_s }, None) = (self.phase, next)
            && input.target_stamp_s > since_s
            && self.descent_fit.last_stamp_s().is_none_or(|s| input.target_stamp_s > s)
        {
            self.descent_fit_lag = [self.descent_fit, self.descent_fit_lag[0]];
            self.descent_fit.add(input.target_stamp_s, &input.target_position_m);
        }
        let Some(next) = next else {
            return ev;
        };
        // Contact changes the closure's law, not its goal: the line goes on.
        ev.restart_line = !matches!(
            (self.phase, next),
            (PickPhase::Closing { in_contact: false, .. }, PickPhase::Closing { in_contact: true, .. })
        );
        match next {
            // The descent's goal is a standoff away: start it at the object's speed.
            PickPhase::Descending { .. } => {
                self.integral_m_s = capped(input.target_velocity_m_s, cfg.alpha_max_m_s);
                self.descent_velocity_m_s = input.target_velocity_m_s;
                self.descent_fit = VelocityFit::default();
                self.descent_fit_lag = [VelocityFit::default(); 2];
            }
            PickPhase::Closing { in_contact: false, .. } => ev.grasp_event = true,
            // The pre-grasp moves with the object.
            PickPhase::Retreating { .. } => self.integral_m_s = capped(input.target_velocity_m_s, cfg.alpha_max_m_s),
            // Backing off: the object's velocity as now estimated (learned each cycle).
            PickPhase::Approaching { backing_off: true, .. } => {
                self.integral_m_s = capped(input.target_velocity_m_s, cfg.alpha_max_m_s);
            }
            PickPhase::Approaching { .. } => {
                if matches!(self.phase, PickPhase::Retreating { .. }) {
                    self.attempt += 1;
                    self.attempt_since_s = input.t_s;
                }
                ev.law_integral_m_s = Some(self.integral_m_s);
            }
            _ => {}
        }
        self.phase = next;
        ev
    }
}
