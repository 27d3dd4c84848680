//! Finite but absurd inputs (a joint at ±1e308 rad, a target, frame, tool offset or joint
//! origin at ≥ 1e300 m, a cycle time or a target stamp beyond ±1e10 s) are rejected with an error, and a rejected call never corrupts the
//! next: after each one, a normal cycle is finite and equal, to the last bit, to that of a
//! controller that never saw the bad input. `Ok` implies finite outputs.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use reactive_grasp::controller::{BASE_FRAME, Controller, ControllerConfig, PlannerInput, PlannerOutput};
use reactive_grasp::error::MAX_TIME_S;
use reactive_grasp::interpolation::Interpolator;
use reactive_grasp::kinematics::tool_pose;
use reactive_grasp::model::{
    JointDesc, MEASURED_VELOCITY_FACTOR, PANDA_Q_READY_RAD, Q_RANGE_TOLERANCE, RobotModel, panda, panda_joints,
};
use reactive_grasp::regulation::NoObstacles;
use reactive_grasp::spatial::{MAX_POSITION_M, Transform};

const DOWN: [f64; 4] = [1.0, 0.0, 0.0, 0.0];
const PERIOD_S: f64 = 1.0 / 60.0;

/// The absurd inputs, each applied to a controller that has a target and a camera frame.
#[derive(Debug, Clone, Copy)]
enum Absurd {
    /// `q_rad[joint] = value` in an update.
    JointPosition { joint: usize, value: f64 },
    /// A measured joint velocity of `value`.
    JointVelocity { joint: usize, value: f64 },
    /// A target position coordinate `value` (base frame, or the camera frame).
    TargetPosition { axis: usize, value: f64, in_camera: bool },
    /// A frame registered at `value` along `axis`.
    Frame { axis: usize, value: f64 },
    /// A rest posture with joint `joint` at `value`.
    RestPosture { joint: usize, value: f64 },
    /// A previous setpoint of `value` on joint `joint`.
    PreviousSetpoint { joint: usize, value: f64 },
    /// A cycle at controller time `value`.
    Time { value: f64 },
    /// A good target pose perceived at `value`.
    TargetStamp { value: f64 },
}

fn out_of_range_values() -> Vec<f64> {
    vec![1e308, -1e308, 1e300, -1e300, f64::MAX, -f64::MAX, 1e20]
}

/// Every kind of absurd input at every index, with the given value.
fn all_absurd(value: f64) -> Vec<Absurd> {
    let mut v = Vec::new();
    for j in 0..7 {
        v.push(Absurd::JointPosition { joint: j, value });
        v.push(Absurd::JointVelocity { joint: j, value });
        v.push(Absurd::RestPosture { joint: j, value });
        v.push(Absurd::PreviousSetpoint { joint: j, value });
    }
    for axis in 0..3 {
        v.push(Absurd::TargetPosition { axis, value, in_camera: false });
        v.push(Absurd::TargetPosition { axis, value, in_camera: true });
        v.push(Absurd::Frame { axis, value });
    }
    v.push(Absurd::Time { value });
    v.push(Absurd::TargetStamp { value });
    v
}

/// Applies `a` at time `t_s`; returns whether it was rejected.
fn apply(c: &mut Controller<7>, a: Absurd, t_s: f64, q: &[f64; 7], out: &mut PlannerOutput<7>) -> bool {
    let before = *out;
    let rejected = match a {
        Absurd::JointPosition { joint, value } => {
            let mut q = *q;
            q[joint] = value;
            c.update(&PlannerInput::measured(t_s, q, None), &mut NoObstacles, out).is_err()
        }
        Absurd::JointVelocity { joint, value } => {
            let mut qd = [0.0; 7];
            qd[joint] = value;
            c.update(&PlannerInput::measured(t_s, *q, Some(qd)), &mut NoObstacles, out).is_err()
        }
        Absurd::TargetPosition { axis, value, in_camera } => {
            let mut p = [0.5, 0.1, 0.3];
            p[axis] = value;
            let frame = if in_camera { c.frame_id("camera").unwrap() } else { BASE_FRAME };
            c.set_target(t_s, frame, &Transform::new(nalgebra::Matrix3::identity(), p.into())).is_err()
                && c.set_target_pose(t_s, frame, p, DOWN).is_err()
        }
        Absurd::Frame { axis, value } => {
            let mut p = [0.0; 3];
            p[axis] = value;
            c.add_frame("absurd", Transform::new(nalgebra::Matrix3::identity(), p.into())).is_err()
        }
        Absurd::RestPosture { joint, value } => {
            let mut q = *q;
            q[joint] = value;
            c.set_rest_posture(&q).is_err()
        }
        Absurd::PreviousSetpoint { joint, value } => {
            let mut qd = [0.0; 7];
            qd[joint] = value;
            c.set_previous_setpoint(&qd).is_err()
        }
        Absurd::Time { value } => c.update(&PlannerInput::measured(value, *q, None), &mut NoObstacles, out).is_err(),
        Absurd::TargetStamp { value } => {
            let p = [0.5, 0.1, 0.3];
            c.set_target(value, BASE_FRAME, &Transform::new(nalgebra::Matrix3::identity(), p.into())).is_err()
                && c.set_target_pose(value, BASE_FRAME, p, DOWN).is_err()
        }
    };
    assert_eq!(*out, before, "{a:?}: a rejected update wrote its output");
    rejected
}

fn assert_finite(o: &PlannerOutput<7>, what: &str) {
    let mut v: Vec<f64> = o.qd_setpoint_rad_s.to_vec();
    v.extend([o.alpha_m_s, o.velocity_scale, o.orientation_error_rad, o.manipulability, o.damping]);
    v.extend(o.blocked_waypoint_m);
    v.extend(o.target_velocity_m_s);
    v.extend(o.base_T_tool.translation_m.iter());
    v.extend(o.base_T_tool.rotation.iter());
    assert!(v.iter().all(|x| x.is_finite()), "{what}: non-finite output {o:?}");
    for d in [o.distance_to_target_m, o.distance_to_blocked_m, o.min_clearance_m] {
        assert!(d.is_finite() || d == f64::INFINITY, "{what}: {d}");
    }
}

/// A controller with a camera frame, as both sides of the comparison start.
fn controller() -> Controller<7> {
    let mut c = Controller::new(panda(), ControllerConfig::default()).unwrap();
    c.add_frame("camera", Transform::new(nalgebra::Matrix3::identity(), [0.3, 0.0, 1.2].into())).unwrap();
    c
}

/// The target of cycle `k`: a point moving along y in front of the robot.
fn target(k: usize) -> [f64; 3] {
    let start = tool_pose(&panda(), &PANDA_Q_READY_RAD).translation_m;
    [start.x + 0.1, start.y - 0.2 + 0.002 * k as f64, start.z - 0.1]
}

/// Planner cycle `k` of the normal history: a target, an update; the ideal robot follows the
/// setpoint. Returns the output.
fn normal_cycle(c: &mut Controller<7>, k: usize, q: &mut [f64; 7]) -> PlannerOutput<7> {
    let t = k as f64 * PERIOD_S;
    c.set_target_pose(t, BASE_FRAME, target(k), DOWN).unwrap();
    let mut out = PlannerOutput::default();
    c.update(&PlannerInput::measured(t, *q, None), &mut NoObstacles, &mut out).unwrap();
    assert_finite(&out, "normal cycle");
    for i in 0..7 {
        q[i] += out.qd_setpoint_rad_s[i] * PERIOD_S;
    }
    out
}

#[test]
fn every_absurd_input_is_rejected_and_the_next_cycle_equals_a_fresh_controllers() {
    let mut bad = controller();
    let mut good = controller();
    let (mut q_bad, mut q_good) = (PANDA_Q_READY_RAD, PANDA_Q_READY_RAD);
    let mut k = 0;
    for _ in 0..5 {
        assert_eq!(normal_cycle(&mut bad, k, &mut q_bad), normal_cycle(&mut good, k, &mut q_good));
        k += 1;
    }
    let mut cases = Vec::new();
    for v in out_of_range_values() {
        cases.extend(all_absurd(v));
    }
    // Just beyond the documented bounds.
    let limits = panda().limits;
    cases.push(Absurd::JointPosition { joint: 3, value: limits.q_max_rad[3] + 1.01 * Q_RANGE_TOLERANCE });
    cases.push(Absurd::JointPosition { joint: 5, value: limits.q_min_rad[5] - 1.01 * Q_RANGE_TOLERANCE });
    cases.push(Absurd::JointVelocity { joint: 6, value: -1.01 * MEASURED_VELOCITY_FACTOR * limits.qd_max_rad_s[6] });
    cases.push(Absurd::TargetPosition { axis: 2, value: 1.001 * MAX_POSITION_M, in_camera: false });
    cases.push(Absurd::Frame { axis: 0, value: -1.001 * MAX_POSITION_M });
    cases.push(Absurd::Time { value: 1.001 * MAX_TIME_S });
    cases.push(Absurd::TargetStamp { value: -1.001 * MAX_TIME_S });
    let mut out = PlannerOutput::default();
    for a in cases {
        assert!(apply(&mut bad, a, k as f64 * PERIOD_S, &q_bad, &mut out), "{a:?} was accepted");
        let (b, g) = (normal_cycle(&mut bad, k, &mut q_bad), normal_cycle(&mut good, k, &mut q_good));
        assert_eq!(b, g, "after {a:?}");
        k += 1;
    }
    // Within the documented tolerance, a measured position just past a limit is accepted.
    let mut q = q_good;
    q[3] = limits.q_max_rad[3] + 0.5 * Q_RANGE_TOLERANCE;
    good.update(&PlannerInput::measured(k as f64 * PERIOD_S, q, None), &mut NoObstacles, &mut out).unwrap();
    assert_finite(&out, "just past a limit");
}

#[test]
fn absurd_models_and_tool_offsets_are_rejected() {
    for v in out_of_range_values() {
        for joint in 0..10 {
            for axis in 0..3 {
                let mut joints: [JointDesc; 10] = panda_joints();
                joints[joint].origin_xyz_m[axis] = v;
                assert!(RobotModel::<7>::from_joints(&joints).is_err(), "joint {joint} origin {v}");
            }
        }
        for axis in 0..3 {
            let mut p = [0.0; 3];
            p[axis] = v;
            assert!(Transform::from_position_quaternion(p, DOWN).is_err(), "tool offset {v}");
            // A tool offset that did not come through the checked constructor.
            let model = panda().with_tool(Transform::new(nalgebra::Matrix3::identity(), p.into()));
            assert!(Controller::new(model, ControllerConfig::default()).is_err(), "tool offset {v}");
        }
    }
}

#[test]
fn an_absurd_measured_position_leaves_the_stream_as_it_was() {
    let limits = panda().limits;
    let cfg = ControllerConfig::default().stream;
    let mut bad = Interpolator::new(cfg, &limits, &PANDA_Q_READY_RAD).unwrap();
    let mut good = Interpolator::new(cfg, &limits, &PANDA_Q_READY_RAD).unwrap();
    let mut q = PANDA_Q_READY_RAD;
    q[0] = 1e308;
    assert!(Interpolator::new(cfg, &limits, &q).is_err());
    let (mut yb, mut yg) = ([0.0; 7], [0.0; 7]);
    for k in 0..200 {
        let qd = [0.3 * (k as f64 * 0.05).sin(); 7];
        if k % 3 == 0 {
            assert!(bad.set_setpoint(&[0.1; 7], Some(&q)).is_err());
        }
        bad.set_setpoint(&qd, Some(&PANDA_Q_READY_RAD)).unwrap();
        good.set_setpoint(&qd, Some(&PANDA_Q_READY_RAD)).unwrap();
        for _ in 0..17 {
            assert_eq!(bad.sample(&mut yb), good.sample(&mut yg));
            assert_eq!(yb, yg);
            assert!(yb.iter().all(|v| v.is_finite()));
        }
    }
}

/// Random interleavings of normal cycles and absurd inputs (fixed seed): the controller
/// that saw them produces, every cycle, exactly what a controller that only saw the normal
/// cycles produces.
#[test]
fn random_absurd_inputs_never_change_what_follows() {
    let absurd = prop_oneof![
        (0usize..7, prop::sample::select(out_of_range_values()))
            .prop_map(|(joint, value)| Absurd::JointPosition { joint, value }),
        (0usize..7, prop::sample::select(out_of_range_values()))
            .prop_map(|(joint, value)| Absurd::JointVelocity { joint, value }),
        (0usize..3, prop::sample::select(out_of_range_values()), any::<bool>())
            .prop_map(|(axis, value, in_camera)| Absurd::TargetPosition { axis, value, in_camera }),
        (0usize..3, prop::sample::select(out_of_range_values()))
            .prop_map(|(axis, value)| Absurd::Frame { axis, value }),
        (0usize..7, prop::sample::select(out_of_range_values()))
            .prop_map(|(joint, value)| Absurd::RestPosture { joint, value }),
        (0usize..7, prop::sample::select(out_of_range_values()))
            .prop_map(|(joint, value)| Absurd::PreviousSetpoint { joint, value }),
    ];
    // Each step: 1-3 normal cycles, then maybe an absurd input.
    let steps = prop::collection::vec((1usize..4, prop::option::weighted(0.7, absurd)), 20..60);
    let config = Config { cases: 24, failure_persistence: None, ..Config::default() };
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[11; 32]));
    runner
        .run(&steps, |steps| {
            let (mut bad, mut good) = (controller(), controller());
            let (mut q_bad, mut q_good) = (PANDA_Q_READY_RAD, PANDA_Q_READY_RAD);
            let mut k = 0;
            let mut out = PlannerOutput::default();
            for (normal, a) in steps {
                for _ in 0..normal {
                    prop_assert_eq!(normal_cycle(&mut bad, k, &mut q_bad), normal_cycle(&mut good, k, &mut q_good));
                    k += 1;
                }
                if let Some(a) = a {
                    prop_assert!(apply(&mut bad, a, k as f64 * PERIOD_S, &q_bad, &mut out), "{:?} was accepted", a);
                }
            }
            Ok(())
        })
        .unwrap();
}

/// Whatever a clearance query answers (NaN, ±∞, ±1e308, denormals, negative), the cycle is Ok
/// with finite outputs (+∞ "none" aside), a NaN or -∞ is a failed query, and the next normal
/// cycle works. A -∞ used to fail every cycle on its finite-output check (tests/fuzz_abi.cpp).
#[test]
fn any_clearance_answer_gives_a_finite_cycle_and_the_next_one_works() {
    use reactive_grasp::controller::StopReason;
    use reactive_grasp::regulation::QueryFailed;
    let mut c = controller();
    let mut q = PANDA_Q_READY_RAD;
    let mut k = 0;
    for _ in 0..5 {
        normal_cycle(&mut c, k, &mut q);
        k += 1;
    }
    for v in [f64::NAN, f64::NEG_INFINITY, f64::INFINITY, -1e308, 1e308, 4.9e-324, -1.0, 0.0, 0.05] {
        let t = k as f64 * PERIOD_S;
        c.set_target_pose(t, BASE_FRAME, target(k), DOWN).unwrap();
        let mut out = PlannerOutput::default();
        let mut answer = |_: &[[f64; 3]], clearance_m: &mut [f64]| -> Result<(), QueryFailed> {
            clearance_m.fill(v);
            Ok(())
        };
        c.update(&PlannerInput::measured(t, q, None), &mut answer, &mut out)
            .unwrap_or_else(|e| panic!("clearance {v}: {e}"));
        assert_finite(&out, &format!("clearance {v}"));
        if v.is_nan() || v == f64::NEG_INFINITY {
            assert_eq!(out.stop_reason, StopReason::ClearanceQueryFailed, "clearance {v}");
        }
        k += 1;
        normal_cycle(&mut c, k, &mut q);
        k += 1;
    }
}
