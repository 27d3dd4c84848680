//! A model's limits are bounded to physical magnitudes (`MAX_JOINT_VELOCITY`,
//! `MAX_JOINT_ACCELERATION`, `MAX_JOINT_JERK`, `MIN_JOINT_LIMIT`, `MAX_JOINT_RANGE_RAD`): a limit
//! near `f64::MAX` is refused, naming it, and no model that is accepted yields a non-finite
//! output. A fixed-seed proptest draws models whose limits span the whole accepted range
//! (log-uniform, the bounds themselves included) and drives the interpolator (restarts at up to
//! the full velocity limit, setpoints up to 1e300, stops, silences) and the planner (measured
//! velocities up to the accepted 2 × the limit) on each: every sample, position estimate and
//! planner output is finite.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use reactive_grasp::controller::{BASE_FRAME, Controller, ControllerConfig, PlannerInput, PlannerOutput};
use reactive_grasp::error::Error;
use reactive_grasp::interpolation::{Interpolator, InterpolatorConfig};
use reactive_grasp::model::{
    JointDesc, JointKind, MAX_JOINT_ACCELERATION, MAX_JOINT_JERK, MAX_JOINT_RANGE_RAD, MAX_JOINT_VELOCITY,
    MEASURED_VELOCITY_FACTOR, MIN_JOINT_LIMIT, RobotModel, panda_joints,
};
use reactive_grasp::regulation::NoObstacles;

fn refused(joints: &[JointDesc]) -> Option<&'static str> {
    match RobotModel::<7>::from_joints(joints) {
        Err(Error::InvalidModel { what, joint: 3 }) => Some(what),
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => None,
    }
}

/// A velocity limit of 1e308 (whose restart at half of it once gave NaN) and every
/// other limit just beyond its bound, each refused with a message naming the limit; the bounds
/// themselves are accepted.
#[test]
fn limits_beyond_their_bounds_are_refused_naming_them() {
    type Set = fn(&mut JointDesc, f64);
    let cases: [(Set, f64, f64, &str); 3] = [
        (|j, v| j.qd_max = v, MAX_JOINT_VELOCITY, MIN_JOINT_LIMIT, "qd_max"),
        (|j, v| j.qdd_max = v, MAX_JOINT_ACCELERATION, MIN_JOINT_LIMIT, "qdd_max"),
        (|j, v| j.qddd_max = v, MAX_JOINT_JERK, MIN_JOINT_LIMIT, "qddd_max"),
    ];
    for (set, max, min, name) in cases {
        for bad in [1e308, f64::MAX, max * (1.0 + 1e-12), min * (1.0 - 1e-12), 0.0, -1.0, f64::NAN, f64::INFINITY] {
            let mut joints = panda_joints();
            set(&mut joints[3], bad);
            let what = refused(&joints).unwrap_or_else(|| panic!("{name} = {bad} accepted"));
            assert!(what.starts_with(name), "{name} = {bad}: {what}");
        }
        for good in [max, min] {
            let mut joints = panda_joints();
            set(&mut joints[3], good);
            assert_eq!(refused(&joints), None, "{name} = {good} refused");
        }
    }
    for bad in [MAX_JOINT_RANGE_RAD * (1.0 + 1e-12), 1e308] {
        let mut joints = panda_joints();
        joints[3].q_max = bad;
        assert!(refused(&joints).unwrap().contains("MAX_JOINT_RANGE_RAD"));
        joints[3].q_max = 0.0;
        joints[3].q_min = -bad;
        assert!(refused(&joints).unwrap().contains("MAX_JOINT_RANGE_RAD"));
    }
}

/// A limit in [lo, hi], log-uniform, the bounds themselves one time in five each.
fn limit(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => (lo.ln()..=hi.ln()).prop_map(f64::exp).prop_map(move |v| v.clamp(lo, hi)),
        1 => Just(lo),
        1 => Just(hi),
    ]
}

#[derive(Debug, Clone)]
struct Limits {
    qd: [f64; 7],
    qdd: [f64; 7],
    qddd: [f64; 7],
    /// Position range: half-width and centre (fractions of the accepted range) of each joint.
    half: [f64; 7],
    centre: [f64; 7],
}

fn limits() -> impl Strategy<Value = Limits> {
    (
        prop::array::uniform7(limit(MIN_JOINT_LIMIT, MAX_JOINT_VELOCITY)),
        prop::array::uniform7(limit(MIN_JOINT_LIMIT, MAX_JOINT_ACCELERATION)),
        prop::array::uniform7(limit(MIN_JOINT_LIMIT, MAX_JOINT_JERK)),
        prop::array::uniform7(limit(1e-3, 0.5 * MAX_JOINT_RANGE_RAD)),
        prop::array::uniform7(-1.0f64..=1.0),
    )
        .prop_map(|(qd, qdd, qddd, half, centre)| Limits { qd, qdd, qddd, half, centre })
}

fn model(l: &Limits) -> RobotModel<7> {
    let mut joints = panda_joints();
    for i in 0..7 {
        let j = &mut joints[i];
        assert_eq!(j.kind, JointKind::Revolute);
        let c = l.centre[i] * (MAX_JOINT_RANGE_RAD - l.half[i]);
        (j.q_min, j.q_max) = (c - l.half[i], c + l.half[i]);
        (j.qd_max, j.qdd_max, j.qddd_max) = (l.qd[i], l.qdd[i], l.qddd[i]);
    }
    RobotModel::from_joints(&joints).expect("limits inside the bounds are accepted")
}

#[derive(Debug, Clone)]
enum Step {
    /// A restart at `fraction` × each joint's velocity limit (signed), at a position `at` in the range.
    Restart {
        fraction: [f64; 7],
        at: [f64; 7],
    },
    /// A setpoint of `scale` × `direction` rad/s (up to 1e300).
    Setpoint {
        direction: [f64; 7],
        scale: f64,
    },
    Stop,
    /// `n` samples with no command.
    Silence {
        n: u32,
    },
}

fn step() -> impl Strategy<Value = Step> {
    prop_oneof![
        2 => (prop::array::uniform7(-1.0f64..=1.0), prop::array::uniform7(0.0f64..=1.0))
            .prop_map(|(fraction, at)| Step::Restart { fraction, at }),
        4 => (prop::array::uniform7(-1.0f64..=1.0), prop_oneof![Just(1.0), Just(1e3), Just(1e300), 0.0f64..10.0])
            .prop_map(|(direction, scale)| Step::Setpoint { direction, scale }),
        1 => Just(Step::Stop),
        1 => (1u32..400).prop_map(|n| Step::Silence { n }),
    ]
}

fn at(m: &RobotModel<7>, u: &[f64; 7]) -> [f64; 7] {
    core::array::from_fn(|i| m.limits.q_min_rad[i] + u[i] * (m.limits.q_max_rad[i] - m.limits.q_min_rad[i]))
}

fn stream_is_finite(m: &RobotModel<7>, steps: &[Step]) -> Result<usize, String> {
    let mut it =
        Interpolator::new(InterpolatorConfig::default(), &m.limits, &at(m, &[0.5; 7])).map_err(|e| e.to_string())?;
    let mut y = [0.0; 7];
    let mut samples = 0;
    for s in steps {
        let n = match s {
            Step::Restart { fraction, at: u } => {
                let qd: [f64; 7] = core::array::from_fn(|i| fraction[i] * m.limits.qd_max_rad_s[i]);
                it.restart(&at(m, u), &qd).map_err(|e| format!("restart refused: {e}"))?;
                17
            }
            Step::Setpoint { direction, scale } => {
                let qd = direction.map(|d| d * scale);
                it.set_setpoint(&qd, None).map_err(|e| format!("setpoint refused: {e}"))?;
                17
            }
            Step::Stop => {
                it.request_stop();
                17
            }
            Step::Silence { n } => *n,
        };
        for _ in 0..n {
            it.sample(&mut y);
            samples += 1;
            if !y.iter().chain(it.position_estimate()).all(|v| v.is_finite()) {
                return Err(format!("sample {samples}: {y:?}, position estimate {:?}", it.position_estimate()));
            }
        }
    }
    Ok(samples)
}

fn planner_output_is_finite(o: &PlannerOutput<7>) -> bool {
    let none_or_finite = |v: f64| v.is_finite() || v == f64::INFINITY;
    o.qd_setpoint_rad_s.iter().all(|v| v.is_finite())
        && [o.alpha_m_s, o.velocity_scale, o.orientation_error_rad, o.manipulability, o.damping]
            .iter()
            .all(|v| v.is_finite())
        && [o.distance_to_target_m, o.distance_to_blocked_m, o.min_clearance_m].iter().all(|v| none_or_finite(*v))
        && o.target_velocity_m_s.iter().chain(o.blocked_waypoint_m.iter()).all(|v| v.is_finite())
        && [o.gripper.width_m, o.gripper.speed_m_s, o.gripper.force_n].iter().all(|v| v.is_finite())
}

fn planner_is_finite(m: &RobotModel<7>, measured: &[(f64, [f64; 7])]) -> Result<(), String> {
    let mut c = Controller::new(m.clone(), ControllerConfig::default()).map_err(|e| e.to_string())?;
    let mut out = PlannerOutput::default();
    for (k, (speed, u)) in measured.iter().enumerate() {
        let t_s = k as f64 / 60.0;
        c.set_target_pose(t_s, BASE_FRAME, [0.4, 0.1 * (k % 3) as f64, 0.3], [1.0, 0.0, 0.0, 0.0])
            .map_err(|e| e.to_string())?;
        let q = at(m, u);
        // Up to the accepted bound on measured velocities.
        let qd: [f64; 7] = core::array::from_fn(|i| speed * MEASURED_VELOCITY_FACTOR * m.limits.qd_max_rad_s[i]);
        c.update(&PlannerInput::measured(t_s, q, Some(qd)), &mut NoObstacles, &mut out)
            .map_err(|e| format!("cycle {k}: {e}"))?;
        if !planner_output_is_finite(&out) {
            return Err(format!("cycle {k}: {out:?}"));
        }
    }
    Ok(())
}

#[test]
fn no_accepted_model_yields_a_non_finite_output() {
    let config = Config { cases: 48, failure_persistence: None, ..Config::default() };
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[44; 32]));
    let samples = std::cell::Cell::new(0usize);
    let measured = prop::collection::vec((-1.0f64..=1.0, prop::array::uniform7(0.0f64..=1.0)), 8..16);
    runner
        .run(&(limits(), prop::collection::vec(step(), 20..60), measured), |(l, steps, measured)| {
            let m = model(&l);
            samples.set(samples.get() + stream_is_finite(&m, &steps).map_err(TestCaseError::fail)?);
            planner_is_finite(&m, &measured).map_err(TestCaseError::fail)?;
            Ok(())
        })
        .unwrap();
    assert!(samples.get() > 20_000, "{} samples", samples.get());
}
