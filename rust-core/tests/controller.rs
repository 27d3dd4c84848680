//! The planner's contract: bad input is rejected with a clear error and nothing is
//! lost; stale targets, failing clearance queries and unreachable targets bring the arm
//! to a smooth stop or a saturated, reported motion — never a panic or a jump.

use nalgebra::Vector3;
use reactive_grasp::controller::{
    BASE_FRAME, Controller, ControllerConfig, Phase, PlannerInput, PlannerOutput, StopReason, TargetInput, flags,
};
use reactive_grasp::error::Error;
use reactive_grasp::interpolation::Interpolator;
use reactive_grasp::kinematics::tool_pose;
use reactive_grasp::model::{PANDA_Q_READY_RAD, panda};
use reactive_grasp::pick::{ExternalForce, GripperState};
use reactive_grasp::regulation::{ClearanceQuery, NoObstacles, QueryFailed};
use reactive_grasp::spatial::Transform;

const DOWN: [f64; 4] = [1.0, 0.0, 0.0, 0.0];

fn controller() -> Controller<7> {
    Controller::new(panda(), ControllerConfig { pick_enabled: false, ..Default::default() }).unwrap()
}

fn input(t: f64, q: [f64; 7]) -> PlannerInput<7> {
    PlannerInput::measured(t, q, None)
}

/// Planner + interpolator + an ideal robot, run in stretches that share one stream.
struct Loop {
    c: Controller<7>,
    it: Interpolator<7>,
    q: [f64; 7],
    t: f64,
    stream: Vec<[f64; 7]>,
    grasp_events: usize,
}

impl Loop {
    fn new() -> Self {
        let c = controller();
        let it = Interpolator::new(c.config().stream, &c.model().limits, &PANDA_Q_READY_RAD).unwrap();
        Loop { c, it, q: PANDA_Q_READY_RAD, t: 0.0, stream: vec![[0.0; 7]; 2], grasp_events: 0 }
    }

    /// Runs `seconds` of planner cycles at 60 Hz; `target` gives the target at time t.
    fn run(
        &mut self,
        seconds: f64,
        query: &mut dyn ClearanceQuery,
        target: impl Fn(f64) -> Option<[f64; 3]>,
    ) -> PlannerOutput<7> {
        let mut out = PlannerOutput::default();
        let mut y = [0.0; 7];
        for _ in 0..(seconds * 60.0).round() as usize {
            if let Some(p) = target(self.t) {
                self.c.set_target_pose(self.t, BASE_FRAME, p, DOWN).unwrap();
            }
            self.c.update(&input(self.t, self.q), query, &mut out).unwrap();
            self.grasp_events += out.grasp_event as usize;
            self.it.set_setpoint(&out.qd_setpoint_rad_s, Some(&self.q)).unwrap();
            for _ in 0..17 {
                self.it.sample(&mut y);
                self.stream.push(y);
                for i in 0..7 {
                    self.q[i] += y[i] * 1e-3;
                }
            }
            self.t += 1.0 / 60.0;
        }
        out
    }
}

fn assert_within_limits(stream: &[[f64; 7]]) {
    let l = panda().limits;
    for w in stream.windows(3) {
        for i in 0..7 {
            let a = (w[2][i] - w[1][i]) / 1e-3;
            let j = (w[2][i] - 2.0 * w[1][i] + w[0][i]) / 1e-6;
            assert!(
                w[2][i].abs() <= l.qd_max_rad_s[i] && a.abs() <= l.qdd_max_rad_s2[i] && j.abs() <= l.qddd_max_rad_s3[i]
            );
        }
    }
}

#[test]
fn bad_targets_are_rejected_and_the_last_good_one_kept() {
    let mut c = controller();
    c.set_target_pose(0.0, BASE_FRAME, [0.5, 0.0, 0.2], DOWN).unwrap();
    assert!(matches!(c.set_target_pose(0.1, BASE_FRAME, [f64::NAN, 0.0, 0.2], DOWN), Err(Error::NonFinite { .. })));
    assert!(matches!(
        c.set_target_pose(0.1, BASE_FRAME, [0.5, 0.0, 0.2], [0.0, 0.0, 0.0, 2.0]),
        Err(Error::NonUnitQuaternion { .. })
    ));
    assert!(matches!(c.set_target_pose(0.1, 42, [0.5, 0.0, 0.2], DOWN), Err(Error::UnknownFrame { id: 42 })));
    assert!(matches!(c.set_target_pose(-1.0, BASE_FRAME, [0.5, 0.0, 0.2], DOWN), Err(Error::OutOfRange { .. })));
    assert!(matches!(
        c.set_target_pose(f64::INFINITY, BASE_FRAME, [0.5, 0.0, 0.2], DOWN),
        Err(Error::NonFinite { .. })
    ));
    // The first target is still the one tracked.
    let mut out = PlannerOutput::default();
    c.update(&input(0.05, PANDA_Q_READY_RAD), &mut NoObstacles, &mut out).unwrap();
    let p = tool_pose(&panda(), &PANDA_Q_READY_RAD).translation_m;
    assert!((out.distance_to_target_m - (Vector3::new(0.5, 0.0, 0.2) - p).norm()).abs() < 1e-12);
    assert_eq!(out.phase, Phase::Approaching);
}

#[test]
fn bad_joint_state_is_rejected_and_output_untouched() {
    let mut c = controller();
    c.set_target_pose(0.0, BASE_FRAME, [0.5, 0.0, 0.2], DOWN).unwrap();
    let mut out = PlannerOutput::<7> { alpha_m_s: 123.0, ..Default::default() };
    let mut q = PANDA_Q_READY_RAD;
    q[3] = f64::NAN;
    assert!(matches!(
        c.update(&input(0.0, q), &mut NoObstacles, &mut out),
        Err(Error::NonFinite { what: "q_rad", index: 3 })
    ));
    let bad_qd = PlannerInput::measured(0.0, PANDA_Q_READY_RAD, Some([f64::INFINITY; 7]));
    assert!(c.update(&bad_qd, &mut NoObstacles, &mut out).is_err());
    assert_eq!(out.alpha_m_s, 123.0);
    c.update(&input(1.0, PANDA_Q_READY_RAD), &mut NoObstacles, &mut out).unwrap();
    assert!(matches!(
        c.update(&input(0.5, PANDA_Q_READY_RAD), &mut NoObstacles, &mut out),
        Err(Error::OutOfRange { .. })
    ));
}

#[test]
fn configuration_and_scale_are_validated() {
    let bad = ControllerConfig { d_min_m: 0.3, d_max_m: 0.2, ..Default::default() };
    assert!(matches!(Controller::new(panda(), bad), Err(Error::InvalidConfig { .. })));
    let bad = ControllerConfig { polynomial_degree: 9, ..Default::default() };
    assert!(Controller::new(panda(), bad).is_err());
    let bad = ControllerConfig { alpha_max_m_s: f64::NAN, ..Default::default() };
    assert!(Controller::new(panda(), bad).is_err());
    let mut c = controller();
    assert!(c.set_speed_scale(1.5).is_err());
    assert!(c.set_speed_scale(f64::NAN).is_err());
    c.set_speed_scale(0.4).unwrap();
    let mut tuned = *c.config();
    tuned.alpha_max_m_s = 0.2;
    c.set_config(tuned).unwrap();
    tuned.stream.setpoint_period_s = 0.01;
    assert!(c.set_config(tuned).is_err());
}

#[test]
fn targets_in_a_registered_frame_are_transformed_to_the_base() {
    let mut c = controller();
    c.set_base_frame_name("panda_link0");
    assert_eq!(c.frame_id("panda_link0"), Some(BASE_FRAME));
    let camera = Transform::from_xyz_rpy([0.5, 0.2, 0.8], [std::f64::consts::PI, 0.0, 0.0]);
    let id = c.add_frame("camera", camera).unwrap();
    assert!(c.add_frame("camera", camera).is_err());
    assert_eq!(c.frame_id("camera"), Some(id));
    assert_eq!(c.frame_id("nope"), None);
    // 0.6 m in front of the camera (its z looks down): base z = 0.2.
    c.set_target_pose(0.0, id, [0.0, 0.0, 0.6], [0.0, 0.0, 0.0, 1.0]).unwrap();
    let mut out = PlannerOutput::default();
    c.update(&input(0.0, PANDA_Q_READY_RAD), &mut NoObstacles, &mut out).unwrap();
    let goal = Vector3::new(0.5, 0.2, 0.2);
    let p = tool_pose(&panda(), &PANDA_Q_READY_RAD).translation_m;
    assert!((out.distance_to_target_m - (goal - p).norm()).abs() < 1e-12);
    // Tool z down at ready, target orientation = camera orientation (z down): no error.
    assert!(out.orientation_error_rad < 1e-6);
}

#[test]
fn static_target_is_reached_and_the_grasp_event_fires_once() {
    let mut l = Loop::new();
    let goal = [0.45, 0.15, 0.25];
    let out = l.run(4.0, &mut NoObstacles, |_| Some(goal));
    let p = tool_pose(&panda(), &l.q).translation_m;
    assert!((p - Vector3::from(goal)).norm() < 0.005, "final error {}", (p - Vector3::from(goal)).norm());
    assert_eq!(out.phase, Phase::GraspReady);
    assert_eq!(l.grasp_events, 1);
    assert_within_limits(&l.stream);
}

#[test]
fn stale_target_brings_the_arm_to_a_smooth_stop() {
    let mut l = Loop::new();
    // Targets only during the first second, moving, so the arm is in motion.
    let out = l.run(3.0, &mut NoObstacles, |t| (t < 1.0).then_some([0.5, -0.3 + 0.1 * t, 0.15]));
    assert_eq!(out.stop_reason, StopReason::TargetStale);
    assert_eq!(out.phase, Phase::Stopping);
    let moving_at_1s = l.stream[1000].iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(moving_at_1s > 0.1, "the arm was moving when perception stopped ({moving_at_1s})");
    assert!(l.stream.last().unwrap().iter().all(|v| *v == 0.0));
    assert_within_limits(&l.stream);
}

struct Failing;
impl ClearanceQuery for Failing {
    fn clearance(&mut self, _: &[[f64; 3]], _: &mut [f64]) -> Result<(), QueryFailed> {
        Err(QueryFailed { code: -3 })
    }
}

#[test]
fn failing_clearance_query_stops_the_robot_smoothly() {
    let mut l = Loop::new();
    let target = |_| Some([0.5, -0.3, 0.15]);
    l.run(0.8, &mut NoObstacles, target);
    let moving = l.stream.last().unwrap().iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(moving > 0.1);
    let out = l.run(1.5, &mut Failing, target);
    assert_eq!(out.stop_reason, StopReason::ClearanceQueryFailed);
    assert!(out.blocked);
    assert!(l.stream.last().unwrap().iter().all(|v| *v == 0.0));
    assert_within_limits(&l.stream);
}

#[test]
fn unreachable_target_saturates_is_reported_and_stays_inside_the_limits() {
    let mut l = Loop::new();
    let out = l.run(6.0, &mut NoObstacles, |_| Some([1.6, 0.4, 0.5]));
    assert!(out.flags & flags::OUT_OF_REACH != 0);
    assert_ne!(out.phase, Phase::GraspReady);
    assert_within_limits(&l.stream);
    let lim = panda().limits;
    for i in 0..7 {
        assert!(l.q[i].is_finite() && l.q[i] >= lim.q_min_rad[i] && l.q[i] <= lim.q_max_rad[i]);
    }
    // As close as the arm allows: stretched toward the target.
    let p = tool_pose(&panda(), &l.q).translation_m;
    assert!(p.x > 0.6, "tool at {p:?}");
}

#[test]
fn request_stop_and_resume() {
    let mut l = Loop::new();
    let target = |_| Some([0.5, -0.3, 0.15]);
    l.run(0.5, &mut NoObstacles, target);
    l.c.request_stop();
    let out = l.run(1.0, &mut NoObstacles, target);
    assert_eq!(out.stop_reason, StopReason::StopRequested);
    assert!(l.stream.last().unwrap().iter().all(|v| *v == 0.0));
    l.c.resume();
    let out = l.run(3.0, &mut NoObstacles, target);
    assert_eq!(out.phase, Phase::GraspReady);
    assert_within_limits(&l.stream);
}

fn target_at(stamp_s: f64, position_m: [f64; 3]) -> Option<TargetInput> {
    let pose = Transform::from_position_quaternion(position_m, DOWN).unwrap();
    Some(TargetInput { stamp_s, frame: BASE_FRAME, frame_T_goal: pose })
}

#[test]
fn a_refused_cycle_applies_none_of_its_inputs() {
    let mut c = Controller::new(panda(), ControllerConfig::default()).unwrap();
    let mut out = PlannerOutput::<7> { alpha_m_s: 123.0, ..Default::default() };
    let gripper = GripperState { stamp_s: 0.0, width_m: 0.08, moving: false, holding: false };
    let bad_force = ExternalForce { stamp_s: 0.0, base_force_n: Vector3::new(0.0, f64::NAN, 0.0) };
    let refused = [
        // A valid target, gripper report and scale with an invalid force.
        PlannerInput {
            target: target_at(0.0, [0.5, 0.0, 0.2]),
            gripper: Some(gripper),
            external_force: Some(bad_force),
            speed_scale: Some(0.5),
            ..PlannerInput::measured(1.0, PANDA_Q_READY_RAD, None)
        },
        // A valid target with an invalid speed scale.
        PlannerInput {
            target: target_at(0.0, [0.5, 0.0, 0.2]),
            speed_scale: Some(1.5),
            ..PlannerInput::measured(1.0, PANDA_Q_READY_RAD, None)
        },
        // A target in an unknown frame with a valid gripper report.
        PlannerInput {
            target: Some(TargetInput { frame: 9, ..target_at(0.0, [0.5, 0.0, 0.2]).unwrap() }),
            gripper: Some(gripper),
            ..PlannerInput::measured(1.0, PANDA_Q_READY_RAD, None)
        },
        // Valid optional inputs with an invalid joint state.
        PlannerInput {
            target: target_at(0.0, [0.5, 0.0, 0.2]),
            gripper: Some(gripper),
            ..PlannerInput::measured(1.0, [f64::NAN; 7], None)
        },
    ];
    for input in &refused {
        assert!(c.update(input, &mut NoObstacles, &mut out).is_err());
        assert_eq!(out.alpha_m_s, 123.0, "a refused cycle wrote its output");
        assert!(c.pick().gripper_state().is_none(), "a refused cycle applied its gripper report");
        assert!(c.pick().external_force().is_none());
    }
    assert!(matches!(
        c.update(&refused[1], &mut NoObstacles, &mut out),
        Err(Error::OutOfRange { what: "speed scale", .. })
    ));
    assert!(matches!(c.update(&refused[2], &mut NoObstacles, &mut out), Err(Error::UnknownFrame { id: 9 })));
    // No target was applied and the clock did not advance: an earlier cycle is accepted, idle.
    c.update(&input(0.5, PANDA_Q_READY_RAD), &mut NoObstacles, &mut out).unwrap();
    assert_eq!(out.phase, Phase::Idle);
    assert_eq!(out.stop_reason, StopReason::NoTarget);
}

/// The one call and the setters followed by a measured-only cycle are the same controller:
/// bit-identical outputs over a pick with a moving target, gripper reports, forces and scales.
#[test]
fn one_call_per_cycle_equals_the_setters_then_the_cycle() {
    let cfg = ControllerConfig::default();
    let (mut step, mut set) = (Controller::new(panda(), cfg).unwrap(), Controller::new(panda(), cfg).unwrap());
    let (mut out_step, mut out_set) = (PlannerOutput::<7>::default(), PlannerOutput::<7>::default());
    let mut q = PANDA_Q_READY_RAD;
    for k in 0..240 {
        let t = k as f64 / 60.0;
        let mut input = PlannerInput::measured(t, q, None);
        if k % 2 == 0 {
            input.target = target_at(t, [0.5, -0.2 + 0.05 * t, 0.15]);
        }
        if k % 3 == 0 {
            input.gripper = Some(GripperState { stamp_s: t, width_m: 0.08, moving: k < 30, holding: false });
        }
        if k % 5 == 0 {
            input.external_force = Some(ExternalForce { stamp_s: t, base_force_n: Vector3::new(0.0, 0.0, -0.5) });
        }
        if k % 7 == 0 {
            input.speed_scale = Some(0.5 + 0.5 * ((k / 7) % 2) as f64);
        }
        step.update(&input, &mut NoObstacles, &mut out_step).unwrap();
        if let Some(tg) = &input.target {
            set.set_target(tg.stamp_s, tg.frame, &tg.frame_T_goal).unwrap();
        }
        if let Some(g) = &input.gripper {
            set.set_gripper_state(g).unwrap();
        }
        if let Some(f) = &input.external_force {
            set.set_external_force(f).unwrap();
        }
        if let Some(s) = input.speed_scale {
            set.set_speed_scale(s).unwrap();
        }
        set.update(&PlannerInput::measured(t, q, None), &mut NoObstacles, &mut out_set).unwrap();
        assert_eq!(out_step, out_set, "cycle {k}");
        for (qi, qdi) in q.iter_mut().zip(out_step.qd_setpoint_rad_s) {
            *qi += qdi / 60.0;
        }
    }
    assert_ne!(out_step.phase, Phase::Idle);
}
