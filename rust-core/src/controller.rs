//! The planner: one [`Controller::update`] per planner period (60 Hz by default) turns
//! the measured joint state and the latest target into a joint-velocity setpoint for
//! the [`crate::interpolation::Interpolator`].
//!
//! Per cycle, shared by every law: the input checks and forward kinematics; the supervisor's
//! goal ([`crate::goal::TrackGoal`]): the predicted grasp pose (the paper's behaviour, with its
//! latched grasp trigger) or, with `pick_enabled`, the pick's ([`crate::pick`]); the law's
//! twist, the strategy of the parameter `law` ([`crate::strategy`]: ours, §3,
//! [`crate::tracker`]; the §5.1 baselines, [`crate::baseline`]); the resolution into joint
//! velocities (§3.5: the damped pseudo-inverse with the joint-limit and posture tasks in the
//! null space, joints braking before a position limit held at their bound, the scaling into
//! the velocity limits); the limit shaping of the setpoint. After construction nothing here
//! allocates.

use nalgebra::{SVector, Vector3};

use crate::acceleration::{AccelerationEstimate, AccelerationParams};
use crate::advance::AdvanceGains;
pub use crate::config::{ControlLaw, ControllerConfig};
pub use crate::cycle::{FrameId, PlannerInput, PlannerOutput, TargetInput, check_output_finite};
pub use crate::cycle::{Phase, StopReason, flags};
use crate::error::{Error, check_finite, check_time};
use crate::estimate::{EstimatorParams, TargetEstimate, TargetEstimator, check_target_pose};
use crate::goal::{TrackGoal, Tracked};
use crate::grasp_symmetry::{across_motion_reference, choose_grasp_rotation};
use crate::kinematics::{KinematicsData, forward_kinematics};
use crate::law::{JointLimitZones, resolve_within_bounds};
use crate::limits::{ShapeReport, StepBudget, shape_setpoint_within};
use crate::model::{JointLimits, RobotModel};
use crate::pick::{ExternalForce, GripperState, Pick, PickInput};
use crate::regulation::ClearanceQuery;
use crate::spatial::{Transform, check_position};
use crate::strategy::{LawInput, LawState, LawStep};
use crate::tracker::Tracker;
pub use crate::tracker::{MAX_PATH_POINTS, MAX_QUERY_POINTS};

impl ControllerConfig {
    /// The parameters of the target estimate.
    pub fn estimator_params(&self) -> EstimatorParams {
        EstimatorParams {
            velocity_filter_s: self.target_velocity_filter_s,
            pose_filter_s: self.target_filter_s,
            prediction_max_s: self.target_prediction_max_s,
        }
    }

    /// The parameters of the target's acceleration estimate.
    pub fn acceleration_params(&self) -> AccelerationParams {
        AccelerationParams {
            filter_s: self.target_acceleration_filter_s,
            velocity_filter_s: self.target_velocity_filter_s,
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

/// The robot's base frame, always registered.
pub const BASE_FRAME: FrameId = 0;

/// The optional parts of a cycle's input, as [`Controller::update`] and the setters hand them
/// to the one function that validates and applies them.
struct CycleNews {
    target: Option<TargetInput>,
    gripper: Option<GripperState>,
    external_force: Option<ExternalForce>,
    speed_scale: Option<f64>,
}

impl CycleNews {
    const NONE: Self = Self { target: None, gripper: None, external_force: None, speed_scale: None };

    fn of<const N: usize>(input: &PlannerInput<N>) -> Self {
        Self {
            target: input.target,
            gripper: input.gripper,
            external_force: input.external_force,
            speed_scale: input.speed_scale,
        }
    }
}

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

/// The [`flags`] that report what [`shape_setpoint_within`] changed.
pub fn shape_flags(report: &ShapeReport) -> u32 {
    let mut f = 0;
    if report.step_scale < 1.0 {
        f |= flags::STEP_LIMITED;
    }
    if report.clamped {
        f |= flags::POSITION_BRAKING;
    }
    f
}

/// The reactive grasp planner for an `N`-joint arm.
#[derive(Debug, Clone)]
pub struct Controller<const N: usize> {
    model: RobotModel<N>,
    config: ControllerConfig,
    budget: StepBudget<N>,
    /// The joint-limit task's constants of `model.limits`.
    limit_zones: JointLimitZones<N>,
    kin: KinematicsData<N>,
    /// This cycle's braking intervals of the measured joints over one setpoint period
    /// ([`StepBudget::braking_intervals`]), lower and upper bounds.
    braking_lo_rad_s: [f64; N],
    braking_hi_rad_s: [f64; N],
    frames: Vec<(String, Transform)>,
    estimate: TargetEstimator,
    /// The target's acceleration (fed forward into the integrals).
    acceleration: AccelerationEstimate,
    /// The integrals every law keeps.
    law_state: LawState<N>,
    /// Ours' own state (the line, the obstacle latch).
    tracker: Tracker,
    speed_scale: f64,
    stop_requested: bool,
    grasp_latched: bool,
    pick: Pick,
    qd_previous: [f64; N],
    rest_posture_rad: Option<[f64; N]>,
    last_t_s: Option<f64>,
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
            limit_zones: JointLimitZones::new(&model.limits),
            model,
            config,
            kin: KinematicsData::new(),
            braking_lo_rad_s: [0.0; N],
            braking_hi_rad_s: [0.0; N],
            frames: vec![("base".to_string(), Transform::identity())],
            estimate: TargetEstimator::default(),
            acceleration: AccelerationEstimate::default(),
            law_state: LawState::default(),
            tracker: Tracker::new(config.waypoint_spacing_m),
            speed_scale: 1.0,
            stop_requested: false,
            grasp_latched: false,
            pick: Pick::default(),
            qd_previous: [0.0; N],
            rest_posture_rad: None,
            last_t_s: None,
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
        let target = TargetInput { stamp_s, frame, frame_T_goal: *frame_T_goal };
        self.apply_inputs(&CycleNews { target: Some(target), ..CycleNews::NONE })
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
        self.acceleration.clear();
        self.restart_tracking();
        self.grasp_latched = false;
        self.pick.reset();
    }

    /// The caller's report of the gripper (the pick phases' feedback); on error nothing changes.
    pub fn set_gripper_state(&mut self, state: &GripperState) -> Result<(), Error> {
        self.apply_inputs(&CycleNews { gripper: Some(*state), ..CycleNews::NONE })
    }

    /// The caller's report of the external force on the tool (the pick's compliant
    /// closure); on error nothing changes.
    pub fn set_external_force(&mut self, force: &ExternalForce) -> Result<(), Error> {
        self.apply_inputs(&CycleNews { external_force: Some(*force), ..CycleNews::NONE })
    }

    /// The pick phases' state (phase, attempt, last gripper report).
    pub fn pick(&self) -> &Pick {
        &self.pick
    }

    /// Restarts the path and the integrals (the target and its estimate stay).
    fn restart_tracking(&mut self) {
        self.tracker.clear_line();
        self.law_state.reset();
    }

    /// External speed scale in [0, 1] (e.g. a person near the robot, §4.3).
    pub fn set_speed_scale(&mut self, scale: f64) -> Result<(), Error> {
        self.apply_inputs(&CycleNews { speed_scale: Some(scale), ..CycleNews::NONE })
    }

    /// Validates every optional input of a cycle on copies of the state they change, then
    /// applies them all, or, if any is refused, none (the one place of their rules; the
    /// setters are this with one input).
    fn apply_inputs(&mut self, news: &CycleNews) -> Result<(), Error> {
        // Copies only of what this cycle changes (a cycle with nothing new copies nothing).
        let estimate = match &news.target {
            Some(t) => {
                check_target_pose(t.stamp_s, &t.frame_T_goal)?;
                let (_, base_T_frame) = self.frames.get(t.frame).ok_or(Error::UnknownFrame { id: t.frame })?;
                let base_T_goal = self.symmetric_grasp(&base_T_frame.compose(&t.frame_T_goal));
                let mut estimate = self.estimate;
                estimate.update(&self.config.estimator_params(), t.stamp_s, &base_T_goal)?;
                let mut acceleration = self.acceleration;
                acceleration.update(&self.config.acceleration_params(), t.stamp_s, estimate.velocity_m_s());
                Some((estimate, acceleration))
            }
            None => None,
        };
        let pick = match (&news.gripper, &news.external_force) {
            (None, None) => None,
            (gripper, force) => {
                let mut pick = self.pick;
                if let Some(g) = gripper {
                    pick.set_gripper_state(g)?;
                }
                if let Some(f) = force {
                    pick.set_external_force(f)?;
                }
                Some(pick)
            }
        };
        if let Some(scale) = news.speed_scale {
            if !scale.is_finite() {
                return Err(Error::NonFinite { what: "speed scale", index: 0 });
            }
            if !(0.0..=1.0).contains(&scale) {
                return Err(Error::OutOfRange { what: "speed scale", value: scale });
            }
            self.speed_scale = scale;
        }
        if let Some((e, a)) = estimate {
            self.estimate = e;
            self.acceleration = a;
        }
        if let Some(p) = pick {
            self.pick = p;
        }
        Ok(())
    }

    /// Of a symmetric object's equivalent grasp poses ([`crate::grasp_symmetry`],
    /// `grasp_symmetry_order`), the one the tool goes to: the current estimate's continued,
    /// or before the descent the one nearest the tool beyond the hysteresis.
    fn symmetric_grasp(&self, base_T_goal: &Transform) -> Transform {
        let cfg = &self.config;
        if cfg.grasp_symmetry_order <= 1 {
            return *base_T_goal;
        }
        let kept = self.estimate.estimate().map(|e| &e.base_T_goal.rotation);
        let mut may_switch = if cfg.pick_enabled { self.pick.may_change_grasp() } else { !self.grasp_latched };
        let tool = &self.kin.base_T_tool.rotation;
        // A moving object: the fingers closing across its motion (grasp_symmetry's module
        // documentation); one at rest keeps the grasp chosen (no direction to prefer).
        let across = cfg.grasp_across_motion.then(|| {
            across_motion_reference(
                &base_T_goal.rotation,
                kept.unwrap_or(tool),
                self.estimate.velocity_m_s(),
                cfg.grasp_across_motion_speed_m_s,
            )
        });
        let reference = match across {
            Some(Some(r)) => r,
            Some(None) => {
                may_switch &= kept.is_none();
                *tool
            }
            None => *tool,
        };
        let rotation = choose_grasp_rotation(
            &base_T_goal.rotation,
            cfg.grasp_symmetry_order,
            kept,
            &reference,
            cfg.grasp_symmetry_hysteresis_rad,
            may_switch,
        );
        Transform::new(rotation, base_T_goal.translation_m)
    }

    /// The target acceleration fed forward this cycle (zero with `acceleration_feedforward`
    /// off, or once the next perception is overdue).
    fn acceleration_feedforward_m_s2(&self, t_s: f64) -> Vector3<f64> {
        if !self.config.acceleration_feedforward {
            return Vector3::zeros();
        }
        let a = self.acceleration.feedforward_m_s2(t_s);
        let (n, cap) = (a.norm(), self.config.target_acceleration_max_m_s2);
        if n > cap { a * (cap / n) } else { a }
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
    pub fn path_plus(&self) -> impl ExactSizeIterator<Item = Vector3<f64>> + Clone + '_ {
        self.tracker.path_plus()
    }

    /// EE⁻, oldest first (bounded history).
    pub fn path_minus(&self) -> impl Iterator<Item = &Vector3<f64>> + '_ {
        self.tracker.path_minus()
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
    /// errors persist). Every input is validated before anything changes: the optional
    /// ones (target, gripper state, external force, speed scale; the setters' rules) are
    /// applied, and the cycle runs on them, only if the joint state and all of them are
    /// valid. `Ok` implies every number of `out` is finite, except the documented `+∞` of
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
        let (last_t_s, grasp_latched, pick) = (self.last_t_s, self.grasp_latched, self.pick);
        let (estimate, acceleration, speed_scale) = (self.estimate, self.acceleration, self.speed_scale);
        let mut t_s = last_t_s;
        let dt = begin_cycle(input, &self.model.limits, &mut t_s, self.config.stream.setpoint_period_s)?;
        self.apply_inputs(&CycleNews::of(input))?;
        self.acceleration.note_cycle(input.t_s);
        self.last_t_s = t_s;
        if self.rest_posture_rad.is_none() {
            self.rest_posture_rad = Some(input.q_rad);
        }

        forward_kinematics(&self.model, &input.q_rad, &mut self.kin);
        // Once per cycle: the resolution and the shaping both brake within them.
        (self.braking_lo_rad_s, self.braking_hi_rad_s) =
            self.budget.braking_intervals(&input.q_rad, self.budget.setpoint_period_s);
        let mut o = PlannerOutput::<N> { base_T_tool: self.kin.base_T_tool, ..Default::default() };
        o.target_velocity_m_s = (*self.estimate.velocity_m_s()).into();

        let mut qd_desired = [0.0; N];
        let reason = match self.estimate.estimate().copied() {
            _ if self.stop_requested => StopReason::StopRequested,
            None => StopReason::NoTarget,
            Some(t) if self.target_timeout_s().is_some_and(|timeout| input.t_s - t.stamp_s > timeout) => {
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
        let (lo, hi) = (&self.braking_lo_rad_s, &self.braking_hi_rad_s);
        o.flags |=
            shape_flags(&shape_setpoint_within(&self.budget, lo, hi, &self.qd_previous, &qd_desired, &mut shaped));
        o.qd_setpoint_rad_s = shaped;
        if let Err(e) = check_output_finite(&o) {
            // Not reachable with validated inputs; if it were, nothing of this cycle stays.
            self.last_t_s = last_t_s;
            self.grasp_latched = grasp_latched;
            self.pick = pick;
            self.estimate = estimate;
            self.acceleration = acceleration;
            self.speed_scale = speed_scale;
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
        let mut params = self.config.estimator_params();
        if self.config.pick_enabled {
            params.prediction_max_s = self.pick.prediction_max_s(&self.config);
        }
        let h = self.estimate.prediction_horizon_s(&params, input.t_s);
        let velocity_sigma_m_s = TargetEstimator::velocity_sigma_m_s(
            &self.config.estimator_params(),
            self.config.target_position_noise_m,
            self.estimate.gap_s(),
        );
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
            target_stamp_s: target.stamp_s,
            target_position_m: target.raw_position_m,
            target_innovation_m: *self.estimate.innovation_m(),
            target_innovation_sigma_m: TargetEstimator::innovation_sigma_m(
                &self.config.estimator_params(),
                self.config.target_position_noise_m,
                self.estimate.gap_s(),
            ),
            target_velocity_sigma_m_s: velocity_sigma_m_s,
            target_acceleration_m_s2: self.acceleration_feedforward_m_s2(input.t_s),
            speed_scale: self.speed_scale,
            unslowed: tracked.unslowed,
        };
        let ev = self.pick.step(&self.config, &pick_input);
        // The distance the caller sees is to the grasp pose itself, not to the phase's goal.
        o.distance_to_target_m = (base_T_grasp.translation_m - p).norm();
        o.grasp_event = ev.grasp_event;
        if ev.restart_line {
            self.tracker.clear_line();
        }
        if let Some(i) = ev.law_integral_m_s {
            self.law_state.pi.preset(&i, self.config.alpha_max_m_s);
        }
        match self.pick.stop_reason() {
            Some(reason) => self.command_zero(qd_desired, reason),
            None => tracked.stop_reason,
        }
    }

    /// The control law toward `goal` (ours, §3, or a §5.1 baseline: the strategy of the
    /// parameter `law`), then the shared resolution into joint velocities.
    fn track(
        &mut self,
        goal: &TrackGoal,
        input: &PlannerInput<N>,
        dt: f64,
        clearance: &mut dyn ClearanceQuery,
        qd_desired: &mut [f64; N],
        o: &mut PlannerOutput<N>,
    ) -> Tracked {
        let x = LawInput {
            cfg: &self.config,
            model: &self.model,
            kin: &self.kin,
            estimate: &self.estimate,
            acceleration_m_s2: self.acceleration_feedforward_m_s2(input.t_s),
            goal,
            speed_scale: self.speed_scale,
            dt_s: dt,
        };
        let step = match self.config.law {
            ControlLaw::Ours => self.tracker.step(&x, &mut self.law_state, clearance, o),
            law => crate::baseline::step(law, &x, &mut self.law_state, o),
        };
        if step.command_zero {
            qd_desired.fill(0.0);
        } else {
            self.joint_velocity_step_3_5(&step, input, qd_desired, o);
        }
        Tracked { stop_reason: step.stop_reason, unslowed: step.unslowed }
    }

    /// How old the target may be before the arm stops (`None`: any age, once the pick's
    /// fingers close around the object).
    fn target_timeout_s(&self) -> Option<f64> {
        if self.config.pick_enabled {
            self.pick.target_timeout_s(&self.config)
        } else {
            Some(self.config.target_timeout_s)
        }
    }

    /// The tool's linear velocity from the measured joint velocity (the previous setpoint
    /// when none is measured).
    fn tool_velocity(&self, input: &PlannerInput<N>) -> Vector3<f64> {
        let qd_now = input.qd_rad_s.unwrap_or(self.qd_previous);
        (self.kin.jacobian * SVector::<f64, N>::from(qd_now)).fixed_rows::<3>(0).into_owned()
    }

    /// §3.5: the twist through the damped pseudo-inverse, the joint-limit and posture
    /// tasks in the null space, joints braking before a position limit held at their bound
    /// (SNS), then uniform scaling into the velocity limits (keeps the direction of motion).
    fn joint_velocity_step_3_5(
        &mut self,
        step: &LawStep,
        input: &PlannerInput<N>,
        qd_desired: &mut [f64; N],
        o: &mut PlannerOutput<N>,
    ) {
        let cfg = &self.config;
        let rest = self.rest_posture_rad.unwrap_or(input.q_rad);
        let posture = SVector::<f64, N>::from(rest) - SVector::<f64, N>::from(input.q_rad);
        let secondary: SVector<f64, N> = (self.limit_zones.gradient(&input.q_rad) * cfg.nullspace_gain_per_s
            + posture * cfg.posture_gain_per_s)
            * (step.secondary_scale * self.speed_scale);
        let res = resolve_within_bounds(
            &self.kin.jacobian,
            &step.twist,
            &secondary,
            &self.braking_lo_rad_s,
            &self.braking_hi_rad_s,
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

    fn command_zero(&mut self, qd_desired: &mut [f64; N], reason: StopReason) -> StopReason {
        qd_desired.fill(0.0);
        reason
    }
}
