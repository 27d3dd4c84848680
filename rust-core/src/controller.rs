//! The planner: one [`Controller::update`] per planner period (60 Hz by default) turns
//! the measured joint state and the latest target into a joint-velocity setpoint for
//! the [`crate::interpolation::Interpolator`].
//!
//! Per cycle: the input checks and forward kinematics; then the supervisor chooses the goal
//! ([`crate::goal::TrackGoal`]): the predicted grasp pose (the paper's behaviour, with its
//! latched grasp trigger) or, with `pick_enabled`, the pick's ([`crate::pick`]); the control
//! law tracks it; then the limit shaping of the setpoint. Ours (§3): EE⁻/EE⁺ update (§3.2);
//! local fit and `C̄`, `C̄_p`, `S` (§3.3); α from the PI (§5); orientation error (§3.4,
//! optionally the virtual orientation of §4); clearance of EE⁺ and Eq. (25) (§3.7); Eq. (20)
//! through the damped pseudo-inverse with the joint-limit task in the null space (§3.5). With the
//! parameter `law` set to a §5.1 baseline (PIJ, VS) that baseline's steps track the same goal
//! (`baseline.rs`, on the same state). After construction nothing here allocates.

use nalgebra::{SVector, Vector3};

use crate::advance::{Advance, AdvanceGains, AdvancePi};
pub use crate::config::{ControlLaw, ControllerConfig};
use crate::error::{Error, check_finite, check_time};
use crate::estimate::{EstimatorParams, TargetEstimate, TargetEstimator, check_target_pose};
use crate::goal::{GoalAdvance, TrackGoal, Tracked};
use crate::kinematics::{KinematicsData, forward_kinematics};
use crate::law::{eq20_twist, joint_limit_gradient, resolve_within_bounds};
use crate::limits::{StepBudget, shape_setpoint};
use crate::line::LinePath;
use crate::model::{JointLimits, RobotModel};
use crate::orientation::{angular_correction_base, log_so3, virtual_orientation};
use crate::pick::{ExternalForce, GripperRequest, GripperState, Pick, PickInput};
use crate::regulation::{ClearanceQuery, regulate};
use crate::spatial::{Transform, check_position};
pub use crate::status::{Phase, StopReason, flags};
use crate::trace::{MAX_WINDOW, TraceEval, TraceFit};

#[path = "baseline.rs"]
mod baseline;

/// Largest number of points of EE⁺ asked in one clearance query.
pub const MAX_QUERY_POINTS: usize = 256;
/// Eq. (25) alone only approaches `d_min` asymptotically (speed ∝ remaining free arc);
/// below this scale the regulation latches a full stop, i.e. the arm comes to rest with
/// 10 % of `d_max − d_min` of free path left, and above `RESUME_SCALE` it releases.
const STOP_SCALE: f64 = 0.1;
const RESUME_SCALE: f64 = 0.2;

/// EE⁺ turning by more than 60° between cycles restarts the line from the tool.
const CORNER_COS: f64 = 0.5;

/// Capacity of EE⁺ (longer lines get a larger spacing) and of the EE⁻ history.
pub const MAX_PATH_POINTS: usize = 1024;

impl ControllerConfig {
    /// The parameters of the target estimate.
    pub fn estimator_params(&self) -> EstimatorParams {
        EstimatorParams {
            velocity_filter_s: self.target_velocity_filter_s,
            pose_filter_s: self.target_filter_s,
            prediction_max_s: self.target_prediction_max_s,
        }
    }

    /// The grasp event's condition: within the position and orientation tolerances and
    /// moving with the target (relative speed of the tool).
    pub fn grasp_tolerances_met(&self, distance_m: f64, orientation_error_rad: f64, relative_speed_m_s: f64) -> bool {
        distance_m <= self.grasp_position_tolerance_m
            && orientation_error_rad <= self.grasp_orientation_tolerance_rad
            && relative_speed_m_s <= self.grasp_velocity_tolerance_m_s
    }

    /// One step of the orientation integral, `I += k_i ω dt`, its norm capped at half the
    /// angular speed cap (a target that keeps turning is tracked without the lag `ω / K_R`).
    pub fn integrate_orientation(&self, integral_rad_s: &mut Vector3<f64>, omega: &Vector3<f64>, dt_s: f64) {
        *integral_rad_s += omega * (self.orientation_ki_per_s2 * dt_s);
        let n = integral_rad_s.norm();
        let cap = 0.5 * self.angular_speed_max_rad_s;
        if n > cap {
            *integral_rad_s *= cap / n;
        }
    }

    /// The gains of the advance PI.
    pub fn advance_gains(&self) -> AdvanceGains {
        AdvanceGains {
            alpha_max_m_s: self.alpha_max_m_s,
            kp_per_s: self.alpha_kp_per_s,
            ki_per_s2: self.alpha_ki_per_s2,
            integral_zone_m: self.alpha_integral_zone_m,
            terminal_m: self.terminal_distance_m,
        }
    }
}

/// One planner cycle's input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerInput<const N: usize> {
    /// Controller clock, the same clock as the targets' stamps.
    pub t_s: f64,
    /// Measured joint positions.
    pub q_rad: [f64; N],
    /// Measured joint velocity, if available (used for the grasp velocity match).
    pub qd_rad_s: Option<[f64; N]>,
}

/// One planner cycle's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerOutput<const N: usize> {
    /// The setpoint for the interpolator, already inside the limits' per-step budget.
    pub qd_setpoint_rad_s: [f64; N],
    /// Where the controller is after this cycle.
    pub phase: Phase,
    /// Why the command is (ramping) to zero, [`StopReason::None`] while tracking.
    pub stop_reason: StopReason,
    /// True in the one cycle in which the grasp tolerances were first met.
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
    /// Bits of [`flags`].
    pub flags: u32,
    /// Forward kinematics of the measured configuration.
    pub base_T_tool: Transform,
    /// Estimated target velocity (base frame).
    pub target_velocity_m_s: [f64; 3],
    /// The gripper's desired state (pick phases; `None` with the pick disabled).
    pub gripper: GripperRequest,
    /// 1-based attempt of the current pick (0: no target yet, or the pick disabled).
    pub attempt: u32,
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

/// A named frame the targets may be expressed in.
pub type FrameId = usize;
/// The robot's base frame, always registered.
pub const BASE_FRAME: FrameId = 0;

/// Checks a planner cycle's input and advances the planner clock `last_t_s`. Returns the
/// time since the previous cycle, at most five periods (a stalled caller does not integrate
/// one long step), one period at the first cycle. The joint state must be one the arm can
/// have ([`JointLimits::check_positions`], [`JointLimits::check_velocities`]); on error
/// `last_t_s` is unchanged.
pub fn begin_cycle<const N: usize>(
    input: &PlannerInput<N>,
    limits: &JointLimits<N>,
    last_t_s: &mut Option<f64>,
    period_s: f64,
) -> Result<f64, Error> {
    check_time("t_s", "t_s beyond ±MAX_TIME_S (1e10 s)", input.t_s)?;
    limits.check_positions("q_rad", &input.q_rad)?;
    if let Some(qd) = &input.qd_rad_s {
        limits.check_velocities("qd_rad_s", qd)?;
    }
    let dt = match *last_t_s {
        Some(last) if input.t_s < last => {
            return Err(Error::OutOfRange { what: "t_s went backwards", value: input.t_s });
        }
        Some(last) => (input.t_s - last).min(5.0 * period_s),
        None => period_s,
    };
    *last_t_s = Some(input.t_s);
    Ok(dt)
}

/// Checks that a cycle's output holds only finite numbers, apart from the `+∞` that
/// `distance_to_target_m`, `distance_to_blocked_m` and `min_clearance_m` use for "none".
pub fn check_output_finite<const N: usize>(o: &PlannerOutput<N>) -> Result<(), Error> {
    const WHAT: &str = "planner output";
    let none_or_finite = |v: f64| v.is_finite() || v == f64::INFINITY;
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

/// [`shape_setpoint`] and the [`flags`] that report what it changed.
pub fn shape_setpoint_flags<const N: usize>(
    budget: &StepBudget<N>,
    q_rad: &[f64; N],
    qd_previous: &[f64; N],
    qd_desired: &[f64; N],
    qd_out: &mut [f64; N],
) -> u32 {
    let report = shape_setpoint(budget, q_rad, qd_previous, qd_desired, qd_out);
    let mut f = 0;
    if report.step_scale < 1.0 {
        f |= flags::STEP_LIMITED;
    }
    if report.clamped {
        f |= flags::POSITION_BRAKING;
    }
    f
}

/// What the advance step (§3.5 / §5) hands to the orientation and twist steps.
#[derive(Debug, Clone, Copy)]
struct AdvanceStep {
    /// Predicted goal − tool position (base frame).
    to_goal: Vector3<f64>,
    distance_m: f64,
    adv: Advance,
}

/// The reactive grasp planner for an `N`-joint arm.
#[derive(Debug, Clone)]
pub struct Controller<const N: usize> {
    model: RobotModel<N>,
    config: ControllerConfig,
    budget: StepBudget<N>,
    kin: KinematicsData<N>,
    line: LinePath,
    frames: Vec<(String, Transform)>,
    estimate: TargetEstimator,
    pi: AdvancePi,
    orientation_integral_rad_s: Vector3<f64>,
    speed_scale: f64,
    stop_requested: bool,
    grasp_latched: bool,
    pick: Pick,
    obstacle_stop: bool,
    in_integral_zone: bool,
    qd_previous: [f64; N],
    rest_posture_rad: Option<[f64; N]>,
    last_t_s: Option<f64>,
    window: [Vector3<f64>; MAX_WINDOW],
    query_points: [[f64; 3]; MAX_QUERY_POINTS],
    query_clearance: [f64; MAX_QUERY_POINTS],
}

impl<const N: usize> Controller<N> {
    /// A controller for `model` (at least 6 joints) with `config` (validated).
    /// Allocates here (frames); nothing afterwards but [`Self::add_frame`].
    pub fn new(model: RobotModel<N>, config: ControllerConfig) -> Result<Self, Error> {
        config.validate()?;
        check_position("flange_T_tool translation_m", model.flange_T_tool().translation_m.as_slice())?;
        if N < 6 {
            return Err(Error::InvalidModel {
                what: "the controller needs at least 6 joints (3 position + 3 orientation)",
                joint: N,
            });
        }
        Ok(Self {
            budget: config.stream.budget(&model.limits),
            model,
            config,
            kin: KinematicsData::new(),
            line: LinePath::new(config.waypoint_spacing_m, MAX_PATH_POINTS, MAX_PATH_POINTS),
            frames: vec![("base".to_string(), Transform::identity())],
            estimate: TargetEstimator::default(),
            pi: AdvancePi::default(),
            orientation_integral_rad_s: Vector3::zeros(),
            speed_scale: 1.0,
            stop_requested: false,
            grasp_latched: false,
            pick: Pick::default(),
            obstacle_stop: false,
            in_integral_zone: false,
            qd_previous: [0.0; N],
            rest_posture_rad: None,
            last_t_s: None,
            window: [Vector3::zeros(); MAX_WINDOW],
            query_points: [[0.0; 3]; MAX_QUERY_POINTS],
            query_clearance: [0.0; MAX_QUERY_POINTS],
        })
    }

    /// The robot model the controller was made with.
    pub fn model(&self) -> &RobotModel<N> {
        &self.model
    }

    /// The current configuration.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// Changes tunable parameters at run time (α_max, gains, d_min/d_max, …). The
    /// stream parameters (periods, margins) must stay those the interpolator runs with.
    pub fn set_config(&mut self, config: ControllerConfig) -> Result<(), Error> {
        config.validate()?;
        if config.stream != self.config.stream || config.waypoint_spacing_m != self.config.waypoint_spacing_m {
            return Err(Error::InvalidConfig {
                what: "stream parameters and waypoint spacing cannot change at run time",
            });
        }
        self.config = config;
        Ok(())
    }

    /// Registers a frame for targets (`base_T_frame`: the frame's pose in the base
    /// frame), e.g. a calibrated camera. Name the base frame itself by `base_name` at
    /// init with [`Self::set_base_frame_name`]. Call at initialisation: this allocates.
    pub fn add_frame(&mut self, name: &str, base_T_frame: Transform) -> Result<FrameId, Error> {
        check_position("base_T_frame.translation_m", base_T_frame.translation_m.as_slice())?;
        check_finite("base_T_frame.rotation", base_T_frame.rotation.as_slice())?;
        if self.frame_id(name).is_some() {
            return Err(Error::InvalidConfig { what: "frame name already registered" });
        }
        self.frames.push((name.to_string(), base_T_frame));
        Ok(self.frames.len() - 1)
    }

    /// Names the base frame (default "base"; e.g. "panda_link0").
    pub fn set_base_frame_name(&mut self, name: &str) {
        self.frames[BASE_FRAME].0 = name.to_string();
    }

    /// The id of the frame registered under `name`, if any.
    pub fn frame_id(&self, name: &str) -> Option<FrameId> {
        self.frames.iter().position(|(n, _)| n == name)
    }

    /// The desired tool pose for the grasp, `frame_T_goal`, perceived at `stamp_s`.
    /// Rejected (the last good target kept) on NaN/Inf, an unknown frame or a stamp
    /// older than the current target's.
    pub fn set_target(&mut self, stamp_s: f64, frame: FrameId, frame_T_goal: &Transform) -> Result<(), Error> {
        check_target_pose(stamp_s, frame_T_goal)?;
        let (_, base_T_frame) = self.frames.get(frame).ok_or(Error::UnknownFrame { id: frame })?;
        let base_T_goal = base_T_frame.compose(frame_T_goal);
        let params = self.config.estimator_params();
        self.estimate.update(&params, stamp_s, &base_T_goal)?;
        Ok(())
    }

    /// [`Self::set_target`] from position + quaternion `(x, y, z, w)`.
    pub fn set_target_pose(
        &mut self,
        stamp_s: f64,
        frame: FrameId,
        position_m: [f64; 3],
        quat_xyzw: [f64; 4],
    ) -> Result<(), Error> {
        let t = Transform::from_position_quaternion(position_m, quat_xyzw)?;
        self.set_target(stamp_s, frame, &t)
    }

    /// Forgets the target, the path, the grasp latch and the pick (e.g. before the next
    /// object). The only call that resets the target's velocity estimate.
    pub fn clear_target(&mut self) {
        self.estimate.clear();
        self.restart_tracking();
        self.grasp_latched = false;
        self.pick.reset();
    }

    /// The caller's report of the gripper (the pick phases' feedback); on error nothing changes.
    pub fn set_gripper_state(&mut self, state: &GripperState) -> Result<(), Error> {
        self.pick.set_gripper_state(state)
    }

    /// The caller's report of the external force on the tool (the pick's compliant
    /// closure); on error nothing changes.
    pub fn set_external_force(&mut self, force: &ExternalForce) -> Result<(), Error> {
        self.pick.set_external_force(force)
    }

    /// The pick phases' state (phase, attempt, last gripper report).
    pub fn pick(&self) -> &Pick {
        &self.pick
    }

    /// Restarts the path and the integrals (the target and its estimate stay).
    fn restart_tracking(&mut self) {
        self.line.clear();
        self.pi.reset();
        self.orientation_integral_rad_s = Vector3::zeros();
        self.in_integral_zone = false;
    }

    /// External speed scale in [0, 1] (e.g. a person near the robot, §4.3).
    pub fn set_speed_scale(&mut self, scale: f64) -> Result<(), Error> {
        if !scale.is_finite() {
            return Err(Error::NonFinite { what: "speed scale", index: 0 });
        }
        if !(0.0..=1.0).contains(&scale) {
            return Err(Error::OutOfRange { what: "speed scale", value: scale });
        }
        self.speed_scale = scale;
        Ok(())
    }

    /// Commands a smooth stop until [`Self::resume`].
    pub fn request_stop(&mut self) {
        self.stop_requested = true;
    }

    /// Ends a [`Self::request_stop`]: tracking resumes (from the stream's current setpoint).
    pub fn resume(&mut self) {
        self.stop_requested = false;
    }

    /// EE⁺, from the current waypoint to the goal.
    pub fn path_plus(&self) -> &[Vector3<f64>] {
        self.line.plus()
    }

    /// EE⁻, oldest first (bounded history).
    pub fn path_minus(&self) -> impl Iterator<Item = &Vector3<f64>> + '_ {
        self.line.minus()
    }

    /// The posture the null-space task pulls toward (default: the first cycle's).
    pub fn set_rest_posture(&mut self, q_rad: &[f64; N]) -> Result<(), Error> {
        self.model.limits.check_positions("q_rad", q_rad)?;
        self.rest_posture_rad = Some(*q_rad);
        Ok(())
    }

    /// The setpoint of the previous cycle (what the interpolator is heading to).
    pub fn previous_setpoint(&self) -> &[f64; N] {
        &self.qd_previous
    }

    /// Re-synchronises with a stream that was stopped or reset outside the planner.
    pub fn set_previous_setpoint(&mut self, qd_rad_s: &[f64; N]) -> Result<(), Error> {
        self.model.limits.check_velocities("qd_rad_s", qd_rad_s)?;
        self.qd_previous = *qd_rad_s;
        Ok(())
    }

    /// One planner cycle. On error `out` is left untouched and no state changes: the
    /// caller keeps the interpolator on its last setpoint (it ramps down by itself if
    /// errors persist). Every input is validated before anything changes; `Ok` implies
    /// every number of `out` is finite, except the documented `+∞` of
    /// `distance_to_target_m` (no target), `distance_to_blocked_m` (not blocked) and
    /// `min_clearance_m` (nothing near). Should the law still produce a non-finite value,
    /// the cycle is refused with [`Error::NonFinite`] (`what` = "planner output") and the
    /// path and integrals restart at the next cycle.
    pub fn update(
        &mut self,
        input: &PlannerInput<N>,
        clearance: &mut dyn ClearanceQuery,
        out: &mut PlannerOutput<N>,
    ) -> Result<(), Error> {
        let last_t_s = self.last_t_s;
        let grasp_latched = self.grasp_latched;
        let pick = self.pick;
        let dt = begin_cycle(input, &self.model.limits, &mut self.last_t_s, self.config.stream.setpoint_period_s)?;
        if self.rest_posture_rad.is_none() {
            self.rest_posture_rad = Some(input.q_rad);
        }

        forward_kinematics(&self.model, &input.q_rad, &mut self.kin);
        let mut o = PlannerOutput::<N> { base_T_tool: self.kin.base_T_tool, ..Default::default() };
        o.target_velocity_m_s = (*self.estimate.velocity_m_s()).into();

        let mut qd_desired = [0.0; N];
        let reason = match self.estimate.estimate().copied() {
            _ if self.stop_requested => StopReason::StopRequested,
            None => StopReason::NoTarget,
            Some(t) if input.t_s - t.stamp_s > self.config.target_timeout_s && self.pick_needs_target() => {
                StopReason::TargetStale
            }
            Some(t) => self.supervise(&t, input, dt, clearance, &mut qd_desired, &mut o),
        };
        if matches!(reason, StopReason::StopRequested | StopReason::TargetStale) {
            // Not tracking: still report how far the (last) target is.
            if let Some(t) = self.estimate.estimate() {
                let p = self.kin.base_T_tool.translation_m;
                o.distance_to_target_m = (t.base_T_goal.translation_m - p).norm();
            }
        }
        o.stop_reason = reason;

        let mut shaped = [0.0; N];
        o.flags |= shape_setpoint_flags(&self.budget, &input.q_rad, &self.qd_previous, &qd_desired, &mut shaped);
        o.qd_setpoint_rad_s = shaped;
        if let Err(e) = check_output_finite(&o) {
            // Not reachable with validated inputs; if it were, nothing of this cycle stays.
            self.last_t_s = last_t_s;
            self.grasp_latched = grasp_latched;
            self.pick = pick;
            self.restart_tracking();
            return Err(e);
        }
        self.qd_previous = shaped;
        o.phase = match reason {
            StopReason::None | StopReason::ObstacleOnPath if self.config.pick_enabled => self.pick.phase(),
            StopReason::None | StopReason::ObstacleOnPath if self.grasp_latched => Phase::GraspReady,
            StopReason::None | StopReason::ObstacleOnPath => Phase::Approaching,
            r if self.config.pick_enabled && self.pick.stop_reason() == Some(r) => self.pick.phase(),
            _ => Phase::Stopping,
        };
        if self.estimate.estimate().is_none() {
            o.phase = Phase::Idle;
        } else if self.config.pick_enabled {
            o.gripper = self.pick.gripper_request(&self.config);
            o.attempt = self.pick.attempt();
        }
        *out = o;
        Ok(())
    }

    /// The supervisor of this cycle: with the pick enabled, the pick chooses the goal the law
    /// tracks (or none: DONE, FAILED) and takes its transition after the law ran; without it,
    /// the law tracks the predicted grasp pose and the paper's grasp trigger latches.
    fn supervise(
        &mut self,
        target: &TargetEstimate,
        input: &PlannerInput<N>,
        dt: f64,
        clearance: &mut dyn ClearanceQuery,
        qd_desired: &mut [f64; N],
        o: &mut PlannerOutput<N>,
    ) -> StopReason {
        let h = self.estimate.prediction_horizon_s(&self.config.estimator_params(), input.t_s);
        let base_T_grasp = Transform::new(
            target.base_T_goal.rotation,
            target.base_T_goal.translation_m + self.estimate.velocity_m_s() * h,
        );
        if !self.config.pick_enabled {
            let tracked = self.track(&TrackGoal::paper(base_T_grasp), input, dt, clearance, qd_desired, o);
            self.grasp_step(input, o.distance_to_target_m, o);
            return tracked.stop_reason;
        }
        let p = self.kin.base_T_tool.translation_m;
        let goal = self.pick.plan(&self.config, &base_T_grasp, &p, self.speed_scale, input.t_s);
        let tracked = match goal {
            Some(goal) => self.track(&goal, input, dt, clearance, qd_desired, o),
            None => Tracked { stop_reason: StopReason::None, unslowed: false },
        };
        let pick_input = PickInput {
            t_s: input.t_s,
            dt_s: dt,
            base_T_tool: self.kin.base_T_tool,
            tool_velocity_m_s: self.tool_velocity(input),
            target_velocity_m_s: *self.estimate.velocity_m_s(),
            base_T_grasp,
            speed_scale: self.speed_scale,
            unslowed: tracked.unslowed,
        };
        let ev = self.pick.step(&self.config, &pick_input);
        // The distance the caller sees is to the grasp pose itself, not to the phase's goal.
        o.distance_to_target_m = (base_T_grasp.translation_m - p).norm();
        o.grasp_event = ev.grasp_event;
        if ev.restart_line {
            self.line.clear();
        }
        if let Some(i) = ev.law_integral_m_s {
            self.pi.preset(&i, self.config.alpha_max_m_s);
        }
        match self.pick.stop_reason() {
            Some(reason) => self.command_zero(qd_desired, reason),
            None => tracked.stop_reason,
        }
    }

    /// The control law toward `goal`: ours (§3, [`Self::track_ours`]) or a §5.1 baseline.
    fn track(
        &mut self,
        goal: &TrackGoal,
        input: &PlannerInput<N>,
        dt: f64,
        clearance: &mut dyn ClearanceQuery,
        qd_desired: &mut [f64; N],
        o: &mut PlannerOutput<N>,
    ) -> Tracked {
        match self.config.law {
            ControlLaw::Ours => self.track_ours(goal, input, dt, clearance, qd_desired, o),
            law => self.track_baseline(law, goal, dt, qd_desired, o),
        }
    }

    /// The tracking law, one step per section of the paper.
    fn track_ours(
        &mut self,
        goal: &TrackGoal,
        input: &PlannerInput<N>,
        dt: f64,
        clearance: &mut dyn ClearanceQuery,
        qd_desired: &mut [f64; N],
        o: &mut PlannerOutput<N>,
    ) -> Tracked {
        let p_goal = goal.base_T_goal.translation_m;
        let eval = self.path_step_3_2(&p_goal, &mut o.flags);
        let Some(r) = self.clearance_step_3_7(clearance, o) else {
            let stop_reason = self.command_zero(qd_desired, StopReason::ClearanceQueryFailed);
            return Tracked { stop_reason, unslowed: false };
        };
        let advance = self.advance_step_3_5(goal, &eval, r, dt, o);
        let omega = self.orientation_step_3_4(goal, &advance, r, dt, o);
        let twist = self.twist_eq20(&eval, &advance, &omega, r, o);
        self.joint_velocity_step_3_5(&twist, input, qd_desired, o);
        let stop_reason = if r == 0.0 { StopReason::ObstacleOnPath } else { StopReason::None };
        Tracked { stop_reason, unslowed: r > 0.999 && self.speed_scale > 0.0 }
    }

    /// Whether the target's age matters (not once the pick holds the object).
    fn pick_needs_target(&self) -> bool {
        !self.config.pick_enabled || self.pick.needs_target()
    }

    /// The tool's linear velocity from the measured joint velocity (the previous setpoint
    /// when none is measured).
    fn tool_velocity(&self, input: &PlannerInput<N>) -> Vector3<f64> {
        let qd_now = input.qd_rad_s.unwrap_or(self.qd_previous);
        (self.kin.jacobian * SVector::<f64, N>::from(qd_now)).fixed_rows::<3>(0).into_owned()
    }

    /// §3.2 (EE⁻ / EE⁺ toward the predicted `goal`) and §3.3 (the local fit around w_ee):
    /// C̄, C̄_p and S at the tool.
    fn path_step_3_2(&mut self, goal: &Vector3<f64>, flags_out: &mut u32) -> TraceEval {
        let p = self.kin.base_T_tool.translation_m;
        if self.line.is_empty() {
            self.line.restart(&p, goal);
        }
        self.line.advance(&p);
        let previous_direction = *self.line.direction();
        if (self.line.plus()[0] - p).norm() > self.config.reanchor_distance_m {
            self.line.restart(&p, goal);
        }
        self.line.regenerate(goal);
        // A target that jumped sideways or behind the tool turns EE⁺ sharply: start a new
        // straight line from the tool (as the human model does) instead of fitting a corner.
        if self.line.direction().dot(&previous_direction) < CORNER_COS {
            self.line.restart(&p, goal);
        }

        // §3.3: local fit around w_ee. If the fitted curve no longer heads toward the
        // goal (the target moved sideways faster than the path could bend), the path
        // restarts as a fresh straight line from the tool.
        let mut eval = self.local_trace(&p, flags_out);
        if eval.s.dot(self.line.direction()) < CORNER_COS && self.line.minus_len() > 0 {
            self.line.restart(&p, goal);
            eval = self.local_trace(&p, flags_out);
        }
        eval
    }

    /// §3.7: clearance of the tool and of EE⁺ up to d_max ahead, and the scale `r` of
    /// Eq. (25) (0 while the latched obstacle stop holds). `None` when the query failed
    /// (treated as blocked at the tool). Sets `o.velocity_scale` (r × the external scale).
    fn clearance_step_3_7(&mut self, clearance: &mut dyn ClearanceQuery, o: &mut PlannerOutput<N>) -> Option<f64> {
        let cfg = &self.config;
        let p = self.kin.base_T_tool.translation_m;
        let mut m = 0;
        let mut arc = 0.0;
        let mut prev = p;
        self.query_points[m] = p.into();
        m += 1;
        for w in self.line.plus().iter().skip(1) {
            if m == MAX_QUERY_POINTS || arc > cfg.d_max_m + cfg.waypoint_spacing_m {
                break;
            }
            arc += (w - prev).norm();
            prev = *w;
            self.query_points[m] = (*w).into();
            m += 1;
        }
        let answered = clearance.clearance(&self.query_points[..m], &mut self.query_clearance[..m]).is_ok()
            // A NaN or -inf clearance says nothing about the path: treated as a failed query
            // (-inf made every later cycle fail its finite-output check, found by tests/fuzz_abi.cpp).
            && !self.query_clearance[..m].iter().any(|c| c.is_nan() || *c == f64::NEG_INFINITY);
        if !answered {
            o.blocked = true;
            o.blocked_waypoint_m = p.into();
            o.distance_to_blocked_m = 0.0;
            o.min_clearance_m = 0.0;
            return None;
        }
        let reg = regulate(
            &self.query_points[..m],
            &self.query_clearance[..m],
            cfg.d_min_m,
            cfg.d_max_m,
            cfg.obstacle_distance,
        );
        o.min_clearance_m = reg.min_clearance_m;
        if let Some(k) = reg.blocked_index {
            o.blocked = true;
            o.blocked_waypoint_m = self.query_points[k];
            o.distance_to_blocked_m = reg.distance_to_blocked_m;
        }
        // Eq. (25) scales the advance; the latched stop zeroes every term, and the motion
        // resumes by itself when the path clears.
        if reg.scale < STOP_SCALE {
            self.obstacle_stop = true;
        } else if reg.scale > RESUME_SCALE {
            self.obstacle_stop = false;
        }
        let r = if self.obstacle_stop { 0.0 } else { reg.scale };
        // The external scale (§4.3) caps every Cartesian speed, the PI's α included.
        o.velocity_scale = r * self.speed_scale;
        Some(r)
    }

    /// Every term is faded out while the latched obstacle stop holds.
    fn fade(&self) -> f64 {
        if self.obstacle_stop { 0.0 } else { 1.0 }
    }

    /// §3.5 / §5: the advancing speed α from the PI on the remaining distance (the
    /// integral preset with the target's velocity on entering the integral zone), with the
    /// object's velocity fed forward, or the supervisor's velocity instead ([`GoalAdvance`]).
    fn advance_step_3_5(
        &mut self,
        goal: &TrackGoal,
        eval: &TraceEval,
        r: f64,
        dt: f64,
        o: &mut PlannerOutput<N>,
    ) -> AdvanceStep {
        let cfg = &self.config;
        let s = self.speed_scale;
        let p_goal = goal.base_T_goal.translation_m;
        let to_goal = p_goal - self.kin.base_T_tool.translation_m;
        let distance = to_goal.norm();
        o.distance_to_target_m = distance;
        if (p_goal - self.model.first_joint_origin_m()).norm() > self.model.reach_bound_m() {
            o.flags |= flags::OUT_OF_REACH;
        }
        if let GoalAdvance::Servo(v) = goal.advance {
            let adv = Advance { velocity_m_s: v, alpha_m_s: v.dot(&eval.s), line_weight: 0.0, saturated: false };
            o.alpha_m_s = adv.alpha_m_s * r * self.fade();
            return AdvanceStep { to_goal, distance_m: distance, adv };
        }
        let mut gains = cfg.advance_gains();
        gains.alpha_max_m_s *= s;
        // Entering the integral zone: preset the integral with the target's velocity.
        if distance < cfg.alpha_integral_zone_m && !self.in_integral_zone {
            self.pi.preset(self.estimate.velocity_m_s(), gains.alpha_max_m_s);
        }
        self.in_integral_zone = distance < cfg.alpha_integral_zone_m;
        let mut adv = self.pi.update(&gains, &to_goal, &eval.s, dt, r > 0.999 && s > 0.0);
        o.alpha_m_s = adv.alpha_m_s * r * self.fade();
        if goal.advance == GoalAdvance::LawWithObjectVelocity {
            // The line law passes only `I·S`: add the integral across S (weighted as the line
            // law) and, outside the integral zone where the integral has not learned the
            // object's motion, the rest of the estimated velocity (continuous at the zone's
            // edge, where the integral is preset with it).
            let i = *self.pi.integral_m_s();
            let learned = (i - eval.s * i.dot(&eval.s)) * adv.line_weight;
            adv.velocity_m_s +=
                if self.in_integral_zone { learned } else { learned + (self.estimate.velocity_m_s() - i) };
        }
        AdvanceStep { to_goal, distance_m: distance, adv }
    }

    /// §3.4: the orientation correction ω toward the grasp orientation, optionally the
    /// virtual one along EE⁺ (§4), and its integral inside the integral zone. Sets
    /// `o.orientation_error_rad` (to the grasp orientation itself).
    fn orientation_step_3_4(
        &mut self,
        goal: &TrackGoal,
        advance: &AdvanceStep,
        r: f64,
        dt: f64,
        o: &mut PlannerOutput<N>,
    ) -> Vector3<f64> {
        let cfg = &self.config;
        let r_ee = self.kin.base_T_tool.rotation;
        let r_grasp = goal.base_T_goal.rotation;
        let r_des = if cfg.virtual_orientation && goal.virtual_orientation {
            virtual_orientation(&r_grasp, &advance.to_goal, advance.distance_m, cfg.virtual_orientation_blend_m)
        } else {
            r_grasp
        };
        let omega = angular_correction_base(&r_ee, &r_des);
        if r > 0.999 && self.speed_scale > 0.0 && advance.distance_m < cfg.alpha_integral_zone_m {
            cfg.integrate_orientation(&mut self.orientation_integral_rad_s, &omega, dt);
        }
        o.orientation_error_rad = log_so3(&(r_grasp.transpose() * r_ee)).norm();
        omega
    }

    /// §3.5, Eq. (20), with the Cartesian caps (scaled by the external scale): α S
    /// replaced by the PI's advance (α S on the line, the terminal servo at the goal) and
    /// the trace term weighted out where the line ends.
    fn twist_eq20(
        &self,
        eval: &TraceEval,
        advance: &AdvanceStep,
        omega: &Vector3<f64>,
        r: f64,
        o: &mut PlannerOutput<N>,
    ) -> SVector<f64, 6> {
        let cfg = &self.config;
        let s = self.speed_scale;
        let trace = TraceEval { c: eval.c * advance.adv.line_weight, ..*eval };
        let mut twist = eq20_twist(&trace, 0.0, cfg.trace_gain_per_s, cfg.orientation_gain_per_s, omega);
        let v_adv = advance.adv.velocity_m_s * r;
        let w_int = self.orientation_integral_rad_s * r;
        for k in 0..3 {
            twist[k] += v_adv[k];
            twist[3 + k] += w_int[k];
        }
        let (v_cap, w_cap) = (cfg.linear_speed_max_m_s * s, cfg.angular_speed_max_rad_s * s);
        let v = twist.fixed_rows::<3>(0).norm();
        if v > v_cap {
            twist.fixed_rows_mut::<3>(0).scale_mut(v_cap / v);
            o.flags |= flags::CARTESIAN_SPEED_CAPPED;
        }
        let w = twist.fixed_rows::<3>(3).norm();
        if w > w_cap {
            twist.fixed_rows_mut::<3>(3).scale_mut(w_cap / w);
            o.flags |= flags::CARTESIAN_SPEED_CAPPED;
        }
        twist * self.fade()
    }

    /// §3.5: the twist through the damped pseudo-inverse, the joint-limit and posture
    /// tasks in the null space, joints braking before a position limit held at their bound
    /// (SNS), then uniform scaling into the velocity limits (keeps the direction of motion).
    fn joint_velocity_step_3_5(
        &mut self,
        twist: &SVector<f64, 6>,
        input: &PlannerInput<N>,
        qd_desired: &mut [f64; N],
        o: &mut PlannerOutput<N>,
    ) {
        let cfg = &self.config;
        let rest = self.rest_posture_rad.unwrap_or(input.q_rad);
        let posture = SVector::<f64, N>::from(rest) - SVector::<f64, N>::from(input.q_rad);
        let secondary: SVector<f64, N> = (joint_limit_gradient(&input.q_rad, &self.model.limits)
            * cfg.nullspace_gain_per_s
            + posture * cfg.posture_gain_per_s)
            * (self.fade() * self.speed_scale);
        let mut lo = [0.0; N];
        let mut hi = [0.0; N];
        for i in 0..N {
            (lo[i], hi[i]) = self.budget.braking_interval(i, input.q_rad[i], cfg.stream.setpoint_period_s);
        }
        let res = resolve_within_bounds(
            &self.kin.jacobian,
            twist,
            &secondary,
            &lo,
            &hi,
            cfg.manipulability_threshold,
            cfg.damping_max,
        );
        let qd = res.qd_rad_s;
        o.manipulability = res.manipulability;
        o.damping = res.damping;
        if res.damping > 0.0 {
            o.flags |= flags::NEAR_SINGULARITY;
        }
        if res.saturated_mask != 0 {
            o.flags |= flags::POSITION_BRAKING;
        }
        self.scale_into_velocity_limits(&qd, qd_desired, &mut o.flags);
    }

    /// `qd` scaled uniformly into the joint velocity limits (keeps the direction of motion).
    fn scale_into_velocity_limits(&self, qd: &SVector<f64, N>, qd_desired: &mut [f64; N], flags_out: &mut u32) {
        let s = self.budget.velocity_limit_scale(qd.as_slice());
        if s < 1.0 {
            *flags_out |= flags::JOINT_VELOCITY_SATURATED;
        }
        for i in 0..N {
            qd_desired[i] = qd[i] * s;
        }
    }

    /// The grasp event: within the tolerances of position, orientation and relative
    /// velocity (the tool moving with the target), latched until [`Self::clear_target`].
    fn grasp_step(&mut self, input: &PlannerInput<N>, distance_m: f64, o: &mut PlannerOutput<N>) {
        let v_rel = (self.tool_velocity(input) - self.estimate.velocity_m_s()).norm();
        if !self.grasp_latched && self.config.grasp_tolerances_met(distance_m, o.orientation_error_rad, v_rel) {
            self.grasp_latched = true;
            o.grasp_event = true;
        }
    }

    /// C̄, C̄_p and S at `p` from the fit around the current waypoint, S oriented toward
    /// the goal along EE⁺; the straight line's direction when the fit is degenerate.
    fn local_trace(&mut self, p: &Vector3<f64>, flags_out: &mut u32) -> TraceEval {
        let n = self.line.window(self.config.window_half_size, &mut self.window);
        let direction = *self.line.direction();
        match TraceFit::fit(&self.window[..n], self.config.polynomial_degree) {
            Some(fit) => {
                let mut e = fit.eval(p);
                if e.s.dot(&direction) < 0.0 {
                    e.s = -e.s;
                }
                e
            }
            None => {
                *flags_out |= flags::FIT_FALLBACK;
                TraceEval { c: Default::default(), c_p: Default::default(), s: direction }
            }
        }
    }

    fn command_zero(&mut self, qd_desired: &mut [f64; N], reason: StopReason) -> StopReason {
        qd_desired.fill(0.0);
        reason
    }
}
