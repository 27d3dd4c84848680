//! The pick phases (issue 13): what the paper's controller (§3, which ends at the grasp
//! event) becomes when it has to take the object: approach a pre-grasp, descend along the
//! approach axis moving with the object, close holding still relative to it, lift, and
//! retry an empty closure.
//!
//! The phases change only the goal that §3.2-§3.5 track and the advance PI's integral
//! (§5); the line, the trace controller and the regulation (Eq. 25) stay the way to every
//! goal. The approach axis is the grasp pose's tool z axis `z` (pointing from the tool
//! into the object), in the object's moving frame (the predicted grasp pose):
//!
//! - APPROACHING: goal = pre-grasp `g − standoff·z`. Descent starts once the tool is
//!   there (lateral error across `z` and distance under their bounds) and moving with the
//!   object; the PI's integral is preset with the object's velocity at that moment.
//! - DESCENDING: goal = the grasp pose `g`, the advance capped at `pick_descent_speed_m_s`;
//!   along `z` the proportional servo alone (the integral's component along `z` is zero).
//!   The grasp event fires within the grasp tolerances with the relative speed along `z`
//!   under `pick_axial_velocity_tolerance_m_s`.
//! - CLOSING: goal = `g + Δ`, `Δ` the tool's offset from the grasp pose when the event
//!   fired, except along the fingers' closing axis (the tool's y, where the tool centres on
//!   the object as the coupled fingers do): the tool holds still relative to the object
//!   (follows it, and once the fingers touch it and the perceived object moves with the
//!   hand, chases nothing). The PI
//!   integral's component along `z` is held at zero: what it learned in the descent, or the
//!   noise of the velocity estimate frozen into a hold, would press the object into its
//!   support (once the fingers touch it the perceived object moves with the hand; on a
//!   support or in a person's hand the proportional servo alone holds it).
//!   In contact (the caller's external force report above `pick_contact_force_n`) the
//!   correction toward the perceived object stops: gripped, the object only says where the
//!   hand is, and the correction would wind the joint impedance up against what holds the
//!   object (a belt, a person's hand) until the collision reflex. The tool then moves at
//!   `I + c·f'` (`f'` the force beyond `pick_contact_force_n`, `c` =
//!   `pick_closing_compliance_m_s_per_n`), `I` learning the holder's velocity from the force
//!   (`İ = k·f'`, `k` = `pick_closing_force_integral_m_s2_per_n`): a PI on the force, whose
//!   steady force against a holder accelerating at `a` is `f_c + a/k`.
//! - LIFTING: goal = the tool's position when the gripper reported holding + lift
//!   direction × height, carried on across the lift direction at `v_e`, the PI integral at
//!   that moment (the velocity it learned), ramped down to zero over `pick_lift_carry_s`
//!   (the object leaves its support moving with it, then stops); the integral follows the
//!   same ramp.
//! - RETREATING: goal = the pre-grasp again, gripper open; then APPROACHING, a new attempt.
//!
//! On the way to the pre-grasp the object's velocity is fed forward (see
//! [`Pick::feedforward_m_s`]: the line law only passes `I·S`, and α_max alone catches up
//! with a fast belt slowly); the phases after it servo in the object's moving frame with
//! the integral fed forward in full ([`Pick::servo_velocity_m_s`]). Nothing here resets
//! the target estimate, and the integrals are carried across the phases.

use nalgebra::Vector3;

use crate::advance::AdvancePi;
use crate::config::ControllerConfig;
use crate::controller::{Phase, StopReason};
use crate::error::Error;
use crate::orientation::log_so3;
use crate::spatial::Transform;

crate::ffi::abi_enum! {
    /// What the caller should do with the gripper, in `rg_planner_output.gripper_command`
    /// (a level, repeated every cycle). Values are part of the C ABI: never renumber.
    pub enum GripperCommand as rg_gripper_command {
        /// No request (pick disabled, or no target).
        None = 0 as RG_GRIPPER_NONE,
        /// Open to gripper_width_m at gripper_speed_m_s.
        Open = 1 as RG_GRIPPER_OPEN,
        /// Grasp: close at gripper_speed_m_s with gripper_force_n.
        Close = 2 as RG_GRIPPER_CLOSE,
    }
}

/// What the caller reports about the gripper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperState {
    /// Controller clock, as the targets' stamps.
    pub stamp_s: f64,
    /// Measured opening between the fingers.
    pub width_m: f64,
    /// The fingers are still moving (closing or opening not finished).
    pub moving: bool,
    /// The gripper's own judgement: an object is held between the fingers under force.
    pub holding: bool,
}

impl GripperState {
    /// Rejects a stamp outside the controller's clock range (the same check as a cycle's
    /// `t_s` and a target's stamp), a non-finite width and a width outside
    /// `[0, MAX_POSITION_M]`.
    pub fn check(&self) -> Result<(), Error> {
        crate::error::check_time("gripper stamp_s", "gripper stamp_s beyond ±MAX_TIME_S (1e10 s)", self.stamp_s)?;
        crate::error::check_finite("gripper width_m", &[self.width_m])?;
        if !(0.0..=crate::spatial::MAX_POSITION_M).contains(&self.width_m) {
            return Err(Error::OutOfRange { what: "gripper width_m", value: self.width_m });
        }
        Ok(())
    }
}

/// The largest external force a report may carry (far beyond what a Panda measures).
pub const MAX_EXTERNAL_FORCE_N: f64 = 1e4;

/// What the caller reports about the external force on the tool: the force the environment
/// exerts on the robot, at the tool, in the base frame (libfranka's `O_F_ext_hat_K` is the
/// force the robot exerts, the opposite sign: franka_ros' `F_ext` negated).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalForce {
    /// Controller clock, as the targets' stamps.
    pub stamp_s: f64,
    /// The force on the tool (base frame).
    pub base_force_n: Vector3<f64>,
}

impl ExternalForce {
    /// Rejects a stamp outside the controller's clock range, a non-finite force and a
    /// component beyond [`MAX_EXTERNAL_FORCE_N`].
    pub fn check(&self) -> Result<(), Error> {
        crate::error::check_time("force stamp_s", "force stamp_s beyond ±MAX_TIME_S (1e10 s)", self.stamp_s)?;
        crate::error::check_finite("base_force_n", self.base_force_n.as_slice())?;
        if let Some(&v) = self.base_force_n.iter().find(|v| v.abs() > MAX_EXTERNAL_FORCE_N) {
            return Err(Error::OutOfRange { what: "base_force_n beyond ±MAX_EXTERNAL_FORCE_N (1e4 N)", value: v });
        }
        Ok(())
    }
}

/// The gripper command of a cycle, as `rg_planner_output` carries it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperRequest {
    /// The gripper's desired state.
    pub command: GripperCommand,
    /// Opening for Open, the expected object width for Close.
    pub width_m: f64,
    /// Speed of the opening between the fingers (the width's rate, franka_gripper's `speed`).
    pub speed_m_s: f64,
    /// Grasp force for Close.
    pub force_n: f64,
}

impl Default for GripperRequest {
    fn default() -> Self {
        Self { command: GripperCommand::None, width_m: 0.0, speed_m_s: 0.0, force_n: 0.0 }
    }
}

impl ControllerConfig {
    /// The lift direction of the table (x, y, z rows), normalised; validation keeps its
    /// norm ≥ 0.5.
    pub fn pick_lift_direction(&self) -> Vector3<f64> {
        Vector3::new(self.pick_lift_direction_x, self.pick_lift_direction_y, self.pick_lift_direction_z).normalize()
    }
}

/// What the phases need from one planner cycle.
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
}

/// What a cycle's transition asks of the controller.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PickEvents {
    /// The grasp event fired (DESCENDING → CLOSING).
    pub grasp_event: bool,
    /// The goal jumped: start a new line from the tool (the estimate and integrals stay).
    pub restart_line: bool,
}

/// The pick state machine over the controller (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pick {
    phase: Phase,
    attempt: u32,
    closing_since_s: f64,
    hold_offset_m: Vector3<f64>,
    carry_velocity_m_s: Vector3<f64>,
    lift_since_s: f64,
    lift_goal: Transform,
    gripper: Option<GripperState>,
    force: Option<ExternalForce>,
    /// In contact while closing: the velocity the tool moves with, the PI integral at contact
    /// then learning from the force (it replaces the PI's own integral every cycle).
    contact_integral_m_s: Option<Vector3<f64>>,
}

impl Default for Pick {
    fn default() -> Self {
        Self {
            phase: Phase::Approaching,
            attempt: 0,
            closing_since_s: 0.0,
            hold_offset_m: Vector3::zeros(),
            carry_velocity_m_s: Vector3::zeros(),
            lift_since_s: 0.0,
            lift_goal: Transform::identity(),
            gripper: None,
            force: None,
            contact_integral_m_s: None,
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

impl Pick {
    /// Forgets the pick (a new object: [`crate::controller::Controller::clear_target`]).
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// The current phase (one of Approaching … Failed).
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// 1-based attempt of the current pick (0 before the first cycle with a target).
    pub fn attempt(&self) -> u32 {
        self.attempt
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
        self.contact_integral_m_s.is_some()
    }

    /// The reported force at `t_s` if fresh (within `external_force_timeout_s`, not from
    /// the future beyond it either).
    fn fresh_force_n(&self, cfg: &ControllerConfig, t_s: f64) -> Option<Vector3<f64>> {
        self.force.filter(|f| (t_s - f.stamp_s).abs() <= cfg.external_force_timeout_s).map(|f| f.base_force_n)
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

    /// Whether the phase needs a fresh target: not once the object is in the hand.
    pub fn needs_target(&self) -> bool {
        !matches!(self.phase, Phase::Lifting | Phase::Done | Phase::Failed)
    }

    /// The stop reason of a phase that commands zero (Done, Failed).
    pub fn stop_reason(&self) -> Option<StopReason> {
        match self.phase {
            Phase::Done => Some(StopReason::PickDone),
            Phase::Failed => Some(StopReason::PickFailed),
            _ => None,
        }
    }

    /// The gripper command of the current phase.
    pub fn gripper_request(&self, cfg: &ControllerConfig) -> GripperRequest {
        let (command, width_m) = match self.phase {
            Phase::Closing | Phase::Lifting | Phase::Done => (GripperCommand::Close, cfg.gripper_grasp_width_m),
            _ => (GripperCommand::Open, cfg.gripper_width_m),
        };
        GripperRequest { command, width_m, speed_m_s: cfg.gripper_speed_m_s, force_n: cfg.gripper_force_n }
    }

    /// The pose the controller tracks at `t_s` in this phase, given the predicted grasp pose.
    pub fn goal(&self, cfg: &ControllerConfig, base_T_grasp: &Transform, t_s: f64) -> Transform {
        let z = approach_axis(base_T_grasp);
        let offset = match self.phase {
            Phase::Approaching | Phase::Retreating => -cfg.pick_standoff_m,
            Phase::Closing => {
                return Transform::new(base_T_grasp.rotation, base_T_grasp.translation_m + self.hold_offset_m);
            }
            Phase::Lifting | Phase::Done | Phase::Failed => {
                let (_, carried_m) = self.carry(cfg, t_s);
                let p = self.lift_goal.translation_m + carried_m;
                return Transform::new(self.lift_goal.rotation, p);
            }
            _ => 0.0,
        };
        Transform::new(base_T_grasp.rotation, base_T_grasp.translation_m + z * offset)
    }

    /// The advance of the phases that move relative to the object (descent, closure, lift,
    /// retreat): `sat(k_p e) + I`, the proportional part capped at the phase's speed and the
    /// PI's integral (preset with the object's velocity) fed forward in full, so the tool
    /// keeps the belt's speed whatever the direction of `e`. `None`: the paper's line law
    /// (the approach to the pre-grasp).
    ///
    /// In CLOSING after contact: the integral (learning from the force since contact) plus
    /// the yield `c·f'` to the reported force beyond the contact force
    /// ([`Pick::force_beyond_contact_n`]), no correction toward the goal: the object held by
    /// the fingers moves with the hand, so its perceived (noisy, late) pose only says where
    /// the hand is, and a correction toward it would wind the joint impedance up against
    /// the object's support or holder (a belt, a person's hand) until the collision reflex.
    pub fn servo_velocity_m_s(
        &self,
        cfg: &ControllerConfig,
        to_goal_m: &Vector3<f64>,
        pi: &AdvancePi,
        speed_scale: f64,
        t_s: f64,
    ) -> Option<Vector3<f64>> {
        let cap = match self.phase {
            Phase::Descending | Phase::Closing => cfg.pick_descent_speed_m_s,
            Phase::Lifting => cfg.pick_lift_speed_m_s,
            Phase::Retreating => cfg.alpha_max_m_s,
            _ => return None,
        } * speed_scale;
        if let (Phase::Closing, Some(i)) = (self.phase, self.contact_integral_m_s) {
            let f = self.fresh_force_n(cfg, t_s).unwrap_or_else(Vector3::zeros);
            return Some(i + Self::force_beyond_contact_n(cfg, &f) * cfg.pick_closing_compliance_m_s_per_n);
        }
        let mut v = to_goal_m * cfg.alpha_kp_per_s;
        let n = v.norm();
        if n > cap {
            v *= cap / n;
        }
        Some(v + pi.integral_m_s())
    }

    /// The feedforward added to the paper's line law on the way to the pre-grasp: the PI
    /// integral's component across the line direction `s`, weighted by the line law's weight
    /// (the line law passes only `I·S`; the terminal servo already the whole integral), and
    /// outside the integral zone, where the integral has not learned the object's motion, the
    /// rest of the estimated object velocity `v − I` (continuous at the zone's edge, where
    /// the integral is preset with `v`).
    pub fn feedforward_m_s(
        pi: &AdvancePi,
        s: &Vector3<f64>,
        line_weight: f64,
        target_velocity_m_s: &Vector3<f64>,
        in_integral_zone: bool,
    ) -> Vector3<f64> {
        let i = pi.integral_m_s();
        let learned = across(i, s) * line_weight;
        if in_integral_zone { learned } else { learned + (target_velocity_m_s - i) }
    }

    /// The lift's carry at `t_s`: the velocity `v_e` (across the lift direction) ramped
    /// linearly to zero over `pick_lift_carry_s`, and the distance it has carried the goal.
    fn carry(&self, cfg: &ControllerConfig, t_s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let v0 = across(&self.carry_velocity_m_s, &cfg.pick_lift_direction());
        let big_t = cfg.pick_lift_carry_s;
        let tau = (t_s - self.lift_since_s).clamp(0.0, big_t);
        if big_t <= 0.0 {
            return (Vector3::zeros(), Vector3::zeros());
        }
        (v0 * (1.0 - tau / big_t), v0 * (tau - 0.5 * tau * tau / big_t))
    }

    /// A fresh report (stamped at or after `since_s`) of a gripper that stopped moving:
    /// `Some(holding)`.
    fn settled_since(&self, since_s: f64) -> Option<bool> {
        self.gripper.filter(|g| g.stamp_s >= since_s && !g.moving).map(|g| g.holding)
    }

    /// Open (or never reported): the descent may start.
    fn gripper_open(&self, cfg: &ControllerConfig) -> bool {
        self.gripper.is_none_or(|g| !g.moving && !g.holding && g.width_m >= 0.9 * cfg.gripper_width_m)
    }

    fn enter(&mut self, phase: Phase, ev: &mut PickEvents) {
        self.phase = phase;
        ev.restart_line = true;
    }

    /// An empty closure or a slip: retreat for a new attempt, or fail when none is left.
    fn missed(&mut self, cfg: &ControllerConfig, ev: &mut PickEvents) {
        let next = if self.attempt as usize >= cfg.pick_max_attempts { Phase::Failed } else { Phase::Retreating };
        self.enter(next, ev);
    }

    /// One cycle's transition, after the controller computed this cycle's command.
    pub fn step(&mut self, cfg: &ControllerConfig, input: &PickInput, pi: &mut AdvancePi) -> PickEvents {
        let mut ev = PickEvents::default();
        self.attempt = self.attempt.max(1);
        let grasp = &input.base_T_grasp;
        let z = approach_axis(grasp);
        let p = input.base_T_tool.translation_m;
        let v_rel = input.tool_velocity_m_s - input.target_velocity_m_s;
        let orientation_ok = log_so3(&(grasp.rotation.transpose() * input.base_T_tool.rotation)).norm()
            <= cfg.grasp_orientation_tolerance_rad;
        let to_pregrasp = grasp.translation_m - z * cfg.pick_standoff_m - p;
        let to_grasp = grasp.translation_m - p;
        match self.phase {
            Phase::Approaching
                if across(&to_pregrasp, &z).norm() <= cfg.pick_lateral_tolerance_m
                    && to_pregrasp.norm() <= cfg.pick_pregrasp_tolerance_m
                    && v_rel.norm() <= cfg.pick_match_velocity_tolerance_m_s
                    && orientation_ok
                    && self.gripper_open(cfg) =>
            {
                // The descent's goal is a standoff away: start it at the object's speed.
                pi.preset(&input.target_velocity_m_s, cfg.alpha_max_m_s);
                self.enter(Phase::Descending, &mut ev);
            }
            Phase::Descending => {
                // The descent along the axis is the proportional servo alone (no overshoot
                // into the support, no noise of the velocity estimate along it); the integral
                // keeps learning the motion across it.
                pi.set_component(&z, 0.0);
                if across(&to_grasp, &z).norm() > cfg.pick_abort_lateral_m {
                    // The object got away (a speed change): back to the hover, same attempt.
                    self.enter(Phase::Approaching, &mut ev);
                } else if cfg.grasp_tolerances_met(to_grasp.norm(), 0.0, v_rel.norm())
                    && orientation_ok
                    && v_rel.dot(&z).abs() <= cfg.pick_axial_velocity_tolerance_m_s
                    && to_grasp.dot(&closing_axis(grasp)).abs() <= cfg.pick_closing_axis_tolerance_m
                {
                    // Along the fingers' closing axis (the tool's y) the tool centres on the object
                    // (the fingers close symmetrically); across it, it keeps its offset.
                    self.hold_offset_m = -across(&to_grasp, &closing_axis(grasp));
                    self.closing_since_s = input.t_s;
                    self.contact_integral_m_s = None;
                    ev.grasp_event = true;
                    self.enter(Phase::Closing, &mut ev);
                }
            }
            Phase::Closing => {
                // Nothing integrated along the approach axis (see the module docs).
                pi.set_component(&z, 0.0);
                match self.contact_integral_m_s {
                    // In contact: the integral learns the velocity of what holds the object from
                    // the force (the perceived pose only says where the hand is now).
                    Some(i) => {
                        let f = self.fresh_force_n(cfg, input.t_s).unwrap_or_else(Vector3::zeros);
                        let i = i + Self::force_beyond_contact_n(cfg, &f)
                            * (cfg.pick_closing_force_integral_m_s2_per_n * input.dt_s);
                        self.contact_integral_m_s = Some(i);
                        pi.preset(&i, f64::INFINITY);
                    }
                    None if self.fresh_force_n(cfg, input.t_s).is_some_and(|f| f.norm() > cfg.pick_contact_force_n) => {
                        self.contact_integral_m_s = Some(*pi.integral_m_s());
                    }
                    None => {}
                }
                match self.settled_since(self.closing_since_s) {
                    Some(true) => {
                        let d = cfg.pick_lift_direction();
                        self.lift_goal = Transform::new(input.base_T_tool.rotation, p + d * cfg.pick_lift_height_m);
                        // The velocity the PI learned (smoother than the perceived one).
                        self.carry_velocity_m_s = *pi.integral_m_s();
                        self.lift_since_s = input.t_s;
                        self.enter(Phase::Lifting, &mut ev);
                    }
                    Some(false) => self.missed(cfg, &mut ev),
                    None if input.t_s - self.closing_since_s > cfg.gripper_timeout_s => self.missed(cfg, &mut ev),
                    None => {}
                }
            }
            Phase::Lifting | Phase::Done => {
                pi.preset(&self.carry(cfg, input.t_s).0, f64::INFINITY);
                if self.settled_since(self.closing_since_s) == Some(false) {
                    self.missed(cfg, &mut ev); // slipped
                } else if self.phase == Phase::Lifting
                    && input.t_s - self.lift_since_s >= cfg.pick_lift_carry_s
                    && (self.goal(cfg, grasp, input.t_s).translation_m - p).norm() <= cfg.grasp_position_tolerance_m
                {
                    self.enter(Phase::Done, &mut ev);
                }
            }
            Phase::Retreating if to_pregrasp.norm() <= cfg.pick_pregrasp_tolerance_m && self.gripper_open(cfg) => {
                self.attempt += 1;
                self.enter(Phase::Approaching, &mut ev);
            }
            _ => {}
        }
        ev
    }
}
