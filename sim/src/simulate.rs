//! The closed loop: perception → planner (60 Hz) → interpolator (1 kHz) → robot
//! (first-order velocity tracking) → joint state, with the metrics of §5.

use std::collections::VecDeque;

use nalgebra::Vector3;
use reactive_grasp::controller::{BASE_FRAME, ControllerConfig, Phase, PlannerInput, PlannerOutput, StopReason};
use reactive_grasp::interpolation::Interpolator;
use reactive_grasp::kinematics::{KinematicsData, forward_kinematics};
use reactive_grasp::model::{JointLimits, PANDA_Q_READY_RAD, RobotModel, panda};
use reactive_grasp::orientation::{exp_so3, log_so3};
use reactive_grasp::pick::GripperState;
use reactive_grasp::regulation::{ClearanceQuery, QueryFailed};
use reactive_grasp::spatial::Transform;
use serde::Serialize;

use crate::method::Method;
use crate::metrics::{LimitMonitor, LimitViolations, PeakFractions};
use crate::rng::Rng;
use crate::scenario::{Obstacle, ScenarioKind, ScenarioParams, TargetMotion};

/// Handover (§4.3): full speed beyond this distance from the operator's area, falling
/// linearly to the minimum scale at its boundary.
pub const HANDOVER_SLOW_DISTANCE_M: f64 = 0.3;
pub const HANDOVER_MIN_SCALE: f64 = 0.5;

/// Radius of the simulated obstacle (a box of a few cm moved into the path by a person).
pub const OBSTACLE_RADIUS_M: f64 = 0.06;
/// The obstacle appears at this time, or earlier when the tool comes within
/// [`OBSTACLE_TRIGGER_DISTANCE_M`] of the target, and stays for [`OBSTACLE_DURATION_S`].
pub const OBSTACLE_APPEAR_S: f64 = 0.8;
pub const OBSTACLE_TRIGGER_DISTANCE_M: f64 = 0.3;
pub const OBSTACLE_DURATION_S: f64 = 3.0;

/// Samples kept for plotting (every tick when recording).
#[derive(Debug, Clone, Default, Serialize)]
pub struct Trace {
    pub t_s: Vec<f64>,
    pub tool_m: Vec<[f64; 3]>,
    pub target_m: Vec<[f64; 3]>,
    pub qd_cmd_rad_s: Vec<[f64; 7]>,
    pub qdd_cmd_rad_s2: Vec<[f64; 7]>,
    pub velocity_scale: Vec<f64>,
}

/// The outcome of one trial.
#[derive(Debug, Clone, Serialize)]
pub struct RunResult {
    pub scenario: &'static str,
    pub success: bool,
    /// Time until the gripper closed on the object (or the deadline, on failure).
    pub time_s: f64,
    /// Time of the grasp event (the close-gripper request), if any.
    pub grasp_event_s: Option<f64>,
    pub path_length_m: f64,
    /// Arc length of the joint trajectory, Σ‖Δq‖₂ (§5.1's effort).
    pub effort_rad: f64,
    /// Σ|Δq_i| over the joints.
    pub joint_travel_rad: f64,
    pub final_position_error_m: f64,
    pub final_orientation_error_rad: f64,
    /// Smallest distance from the tool to the obstacle's surface (infinite without one).
    pub min_clearance_m: f64,
    /// The tool came to rest (< 5 mm/s) while the obstacle blocked the path.
    pub stopped_for_obstacle: bool,
    pub limit_violations: LimitViolations,
    pub peak_fraction_of_limit: PeakFractions,
    pub deadline_s: f64,
    pub failure: Option<&'static str>,
    /// Perceived targets the controller rejected (corrupted measurements).
    pub rejected_targets: u64,
    /// Longest time the commanded stream was at rest after starting to move.
    pub longest_rest_s: f64,
    #[serde(skip)]
    pub trace: Option<Trace>,
    #[serde(skip)]
    pub obstacle: Option<Obstacle>,
}

/// Options of the loop that are not part of the scenario.
#[derive(Debug, Clone, Copy)]
pub struct SimOptions {
    pub record_trace: bool,
    pub config: ControllerConfig,
    /// The control law (§5.1); the rest of the loop is the same for all.
    pub method: Method,
}

impl SimOptions {
    /// Ours with the task's configuration, no trace.
    pub fn for_scenario(kind: ScenarioKind) -> Self {
        Self { record_trace: false, config: default_config_for(kind), method: Method::Ours }
    }
}

impl Default for SimOptions {
    fn default() -> Self {
        Self { record_trace: false, config: default_config_for(ScenarioKind::Conveyor), method: Method::Ours }
    }
}

/// The controller parameters used for each task (§4: "a different advancing speed on
/// trace has been selected for each experiment"; tasks 2–3 use the virtual orientation).
pub fn default_config_for(kind: ScenarioKind) -> ControllerConfig {
    // The kinematic world has no hand yet: the paper's grasp event ends the trial.
    let mut c = ControllerConfig { pick_enabled: false, ..ControllerConfig::default() };
    match kind {
        ScenarioKind::Conveyor | ScenarioKind::Curve | ScenarioKind::Linear => {}
        // The task's speed is every law's end-effector speed cap too (§5.1's fairness).
        ScenarioKind::Tabletop | ScenarioKind::Handover => {
            c.virtual_orientation = true;
            c.alpha_max_m_s = 0.25;
            c.linear_speed_max_m_s = 0.25;
        }
    }
    c
}

struct ObstacleQuery<'a> {
    obstacle: Option<&'a Obstacle>,
    t_s: f64,
}

impl ClearanceQuery for ObstacleQuery<'_> {
    fn clearance(&mut self, points_m: &[[f64; 3]], clearance_m: &mut [f64]) -> Result<(), QueryFailed> {
        for (p, c) in points_m.iter().zip(clearance_m.iter_mut()) {
            *c = match self.obstacle {
                Some(o) if o.present(self.t_s) => o.clearance_m(&Vector3::from(*p)),
                _ => f64::INFINITY,
            };
        }
        Ok(())
    }
}

/// Perturbs a pose with Gaussian position and orientation noise.
fn perceive(pose: &Transform, params: &ScenarioParams, rng: &mut Rng) -> Transform {
    let dp = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * params.position_noise_m;
    let dr = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * params.orientation_noise_rad;
    Transform::new(exp_so3(&dr) * pose.rotation, pose.translation_m + dp)
}

/// Runs one trial of `params` with the Panda from its ready pose (offset by
/// `start_posture_jitter_rad`).
pub fn run(params: &ScenarioParams, options: &SimOptions) -> RunResult {
    let model = panda();
    let q0 = start_configuration(params, &model.limits);
    run_with_model(params, options, model, q0)
}

/// The ready pose with each joint offset by a seeded uniform draw in
/// ±`start_posture_jitter_rad`, kept 10 % of the range inside the joint limits.
pub fn start_configuration(params: &ScenarioParams, limits: &JointLimits<7>) -> [f64; 7] {
    let mut q = PANDA_Q_READY_RAD;
    if params.start_posture_jitter_rad > 0.0 {
        let mut rng = Rng::new(params.seed ^ 0xA076_1D64_78BD_642F);
        for i in 0..7 {
            let margin = 0.1 * (limits.q_max_rad[i] - limits.q_min_rad[i]);
            let j = params.start_posture_jitter_rad;
            q[i] = (q[i] + rng.range(-j, j)).clamp(limits.q_min_rad[i] + margin, limits.q_max_rad[i] - margin);
        }
    }
    q
}

pub fn run_with_model(params: &ScenarioParams, options: &SimOptions, model: RobotModel<7>, q0: [f64; 7]) -> RunResult {
    let dt = options.config.stream.sample_period_s;
    let limits: JointLimits<7> = model.limits;
    let mut controller = options.method.planner(model.clone(), options.config).expect("valid controller configuration");
    let mut interp = Interpolator::new(options.config.stream, &limits, &q0).expect("valid stream configuration");
    let motion = TargetMotion::new(params);
    let deadline = motion.deadline_s();
    let mut rng = Rng::new(params.seed);

    let mut kin = KinematicsData::<7>::new();
    let mut q = q0;
    let mut qd = [0.0; 7];
    forward_kinematics(&model, &q, &mut kin);
    let mut tool_prev = kin.base_T_tool.translation_m;

    // The obstacle: a sphere placed on the straight line from the tool to the target,
    // 0.3 m ahead of the tool (or midway when closer), present for 3 s. It appears at
    // 0.8 s, or earlier when the tool comes within 0.3 m of the target: an obstacle that
    // appears closer than the tool's stopping distance cannot be avoided by any law, and
    // one put in midway on a short approach would be.
    let mut obstacle: Option<Obstacle> = None;

    let mut perception: VecDeque<(f64, f64, Transform)> = VecDeque::new();
    let mut next_measurement_s = 0.0;
    let latency_s = params.latency_ms * 1e-3;
    let planner_period = options.config.stream.setpoint_period_s;
    let mut next_planner_s = 0.0;
    let mut out = PlannerOutput::<7>::default();
    let mut monitor = LimitMonitor::new(&limits, dt);
    let mut trace = options.record_trace.then(Trace::default);

    let mut path_length = 0.0;
    let mut effort = 0.0;
    let mut joint_travel = 0.0;
    let mut min_clearance = f64::INFINITY;
    let mut stopped_for_obstacle = false;
    let mut grasp_event_s: Option<f64> = None;
    let mut rejected_targets = 0u64;
    let mut rest_since: Option<f64> = None;
    let mut longest_rest_s: f64 = 0.0;
    let mut has_moved = false;
    let mut failure: Option<&'static str> = None;
    let mut success = false;
    let mut end_s = deadline;
    let mut cmd = [0.0; 7];
    let mut prev_cmd = [0.0; 7];
    let lag = if params.robot_lag_s > 0.0 { 1.0 - (-dt / params.robot_lag_s).exp() } else { 1.0 };
    let pick = options.config.pick_enabled;
    let mut hand = Hand { width_m: options.config.gripper_width_m, held: false };

    // The pick (grasp, lift, retries) may run past the deadline, which only bounds the grasp event.
    let total_ticks = ((deadline + if options.config.pick_enabled { 10.0 } else { 1.0 }) / dt).ceil() as u64;
    for k in 0..total_ticks {
        let t = k as f64 * dt;
        if t > deadline + 1e-9 && grasp_event_s.is_none() {
            failure = Some("deadline reached before the grasp");
            end_s = deadline;
            break;
        }
        let truth = motion.pose(t);

        // Perception: measured at its rate, delivered after the latency.
        while next_measurement_s <= t + 1e-12 {
            let mut measured = perceive(&motion.pose(next_measurement_s), params, &mut rng);
            if params.corrupt_probability > 0.0 && rng.uniform() < params.corrupt_probability {
                measured.translation_m.x = f64::NAN;
            }
            let dropped =
                params.perception_dropout.is_some_and(|(a, b)| next_measurement_s >= a && next_measurement_s < b);
            if !dropped {
                perception.push_back((next_measurement_s + latency_s, next_measurement_s, measured));
            }
            next_measurement_s += 1.0 / params.perception_hz;
        }
        while perception.front().is_some_and(|m| m.0 <= t + 1e-12) {
            let (_, stamp, pose) = perception.pop_front().expect("checked non-empty");
            // A corrupted measurement is rejected; the controller keeps the last good one.
            if controller.set_target(stamp, BASE_FRAME, &pose).is_err() {
                rejected_targets += 1;
            }
        }

        let near = (truth.translation_m - tool_prev).norm() <= OBSTACLE_TRIGGER_DISTANCE_M;
        if params.obstacle && obstacle.is_none() && (t >= OBSTACLE_APPEAR_S || near) {
            let to_target = truth.translation_m - tool_prev;
            // On the target already: put it just beyond, along the approach axis.
            let to_target = if to_target.norm() < 1e-6 { Vector3::new(0.0, 0.0, -1e-3) } else { to_target };
            let ahead = (0.3f64).min(0.5 * to_target.norm());
            obstacle = Some(Obstacle {
                center_m: tool_prev + to_target.normalize() * (ahead + OBSTACLE_RADIUS_M),
                radius_m: OBSTACLE_RADIUS_M,
                appear_s: t,
                leave_s: t + OBSTACLE_DURATION_S,
            });
        }

        // Planner at its own rate (fractional schedule: 16/17 ms intervals at 60 Hz).
        if t + 1e-12 >= next_planner_s {
            next_planner_s += planner_period;
            if let Some(area) = motion.interaction_area {
                let p: [f64; 3] = kin.base_T_tool.translation_m.into();
                controller
                    .set_speed_scale(area.speed_scale(&p, HANDOVER_SLOW_DISTANCE_M, HANDOVER_MIN_SCALE))
                    .expect("scale in [0, 1]");
            }
            let input = PlannerInput::measured(t, q, Some(qd));
            let mut query = ObstacleQuery { obstacle: obstacle.as_ref(), t_s: t };
            controller.update(&input, &mut query, &mut out).expect("simulated joint states are valid");
            interp.set_setpoint(&out.qd_setpoint_rad_s, Some(&q)).expect("planner setpoints are finite");
            if out.grasp_event && grasp_event_s.is_none() {
                grasp_event_s = Some(t);
            }
            if pick {
                let open = options.config.gripper_width_m;
                let report = hand.step(&out, &kin.base_T_tool, &truth, open, t, planner_period);
                controller.set_gripper_state(&report).expect("the hand's reports are valid");
            }
            if let Some(o) = &obstacle {
                if o.present(t) && out.stop_reason == StopReason::ObstacleOnPath {
                    let v = (kin.jacobian * nalgebra::SVector::<f64, 7>::from(qd)).fixed_rows::<3>(0).norm();
                    stopped_for_obstacle |= v < 0.005;
                }
            }
        }

        // 1 kHz stream, robot, metrics.
        interp.sample(&mut cmd);
        monitor.push(&cmd, &q);
        if cmd.iter().all(|v| *v == 0.0) {
            if has_moved {
                let since = *rest_since.get_or_insert(t);
                longest_rest_s = longest_rest_s.max(t - since);
            }
        } else {
            has_moved = true;
            rest_since = None;
        }
        let mut step_sq = 0.0;
        for i in 0..7 {
            qd[i] += (cmd[i] - qd[i]) * lag;
            let dq = qd[i] * dt;
            q[i] += dq;
            joint_travel += dq.abs();
            step_sq += dq * dq;
        }
        effort += step_sq.sqrt();
        forward_kinematics(&model, &q, &mut kin);
        let tool = kin.base_T_tool.translation_m;
        path_length += (tool - tool_prev).norm();
        tool_prev = tool;
        if let Some(o) = &obstacle {
            if o.present(t) {
                min_clearance = min_clearance.min(o.clearance_m(&tool));
            }
        }
        if let Some(tr) = trace.as_mut() {
            tr.t_s.push(t);
            tr.tool_m.push(tool.into());
            tr.target_m.push(truth.translation_m.into());
            tr.qd_cmd_rad_s.push(cmd);
            let mut acc = [0.0; 7];
            for i in 0..7 {
                acc[i] = (cmd[i] - prev_cmd[i]) / dt;
            }
            tr.qdd_cmd_rad_s2.push(acc);
            tr.velocity_scale.push(out.velocity_scale);
        }
        prev_cmd = cmd;

        // With the pick phases the library decides: lifted and holding, or attempts exhausted.
        if pick {
            match out.phase {
                Phase::Done => {
                    success = true;
                    end_s = t;
                    break;
                }
                Phase::Failed => {
                    failure = Some("the pick failed: attempts exhausted");
                    end_s = t;
                    break;
                }
                _ => continue,
            }
        }
        // Gripper closure: the tool must stay on the object for `gripper_close_s`.
        if let Some(te) = grasp_event_s {
            let (pe, oe) = errors(&kin.base_T_tool, &truth);
            if pe > params.success_position_m || oe > params.success_orientation_rad {
                failure = Some("object slipped out of tolerance while the gripper closed");
                end_s = t;
                break;
            }
            if t >= te + params.gripper_close_s {
                success = true;
                end_s = t;
                break;
            }
        }
    }
    let (pe, oe) = errors(&kin.base_T_tool, &motion.pose(end_s));
    let (limit_violations, peak_fraction_of_limit) = monitor.finish();
    RunResult {
        scenario: params.kind.name(),
        success,
        time_s: end_s,
        grasp_event_s,
        path_length_m: path_length,
        effort_rad: effort,
        joint_travel_rad: joint_travel,
        final_position_error_m: pe,
        final_orientation_error_rad: oe,
        min_clearance_m: min_clearance,
        stopped_for_obstacle,
        limit_violations,
        peak_fraction_of_limit,
        deadline_s: deadline,
        failure: if success { None } else { failure.or(Some("deadline reached before the grasp")) },
        rejected_targets,
        longest_rest_s,
        trace,
        obstacle,
    }
}

/// The kinematic world's two-finger hand for the pick phases (`pick_enabled`): the opening
/// moves toward the command at the commanded speed (the opening's rate); closing stops on the object when
/// its centre lies within the opening's free play (the object's width `HAND_OBJECT_WIDTH_M`),
/// and the hand then holds it; otherwise the fingers close fully (empty).
#[derive(Debug, Clone, Copy)]
struct Hand {
    width_m: f64,
    held: bool,
}

/// The grasped object's width between the fingers (the conveyor's 5 cm cube).
const HAND_OBJECT_WIDTH_M: f64 = 0.05;

impl Hand {
    /// One planner period `dt_s` under `out`'s gripper command; the report the hand gives.
    fn step(
        &mut self,
        out: &PlannerOutput<7>,
        tool: &Transform,
        truth: &Transform,
        open_m: f64,
        t_s: f64,
        dt_s: f64,
    ) -> GripperState {
        use reactive_grasp::pick::GripperCommand;
        let g = out.gripper;
        let centred = (tool.translation_m - truth.translation_m).norm() < 0.5 * (open_m - HAND_OBJECT_WIDTH_M);
        let target = match g.command {
            GripperCommand::Close if centred || self.held => HAND_OBJECT_WIDTH_M,
            GripperCommand::Close => 0.0,
            GripperCommand::Open => open_m,
            GripperCommand::None => self.width_m,
        };
        let step = g.speed_m_s * dt_s;
        self.width_m += (target - self.width_m).clamp(-step, step);
        let arrived = (self.width_m - target).abs() < 1e-12;
        match g.command {
            GripperCommand::Open => self.held = false,
            GripperCommand::Close if arrived && target > 0.0 => self.held = true,
            _ => {}
        }
        GripperState { stamp_s: t_s, width_m: self.width_m, moving: !arrived, holding: self.held }
    }
}

/// Position and orientation error of the tool against the true grasp pose.
pub fn errors(tool: &Transform, target: &Transform) -> (f64, f64) {
    let pe = (tool.translation_m - target.translation_m).norm();
    let oe = log_so3(&(target.rotation.transpose() * tool.rotation)).norm();
    (pe, oe)
}
