//! A value outside a range that depends on the model names the element and gives the range it
//! had to lie in: a joint position outside the joint's limits (`q_rad[3] = 5 is out of range
//! [-3.0718, -0.0698] rad ...`), a measured or restart velocity beyond its bound, a position
//! farther than `MAX_POSITION_M` from its frame's origin. The expected text is built from the
//! model's own limits, so each message is checked against the numbers the caller can look up.

use reactive_grasp::controller::{BASE_FRAME, Controller, ControllerConfig, PlannerInput, PlannerOutput};
use reactive_grasp::error::Error;
use reactive_grasp::interpolation::Interpolator;
use reactive_grasp::model::{
    JointKind, MAX_UNLIMITED_Q_RAD, MEASURED_VELOCITY_FACTOR, PANDA_Q_READY_RAD, Q_RANGE_TOLERANCE, RobotModel, panda,
    panda_joints,
};
use reactive_grasp::regulation::NoObstacles;
use reactive_grasp::spatial::{MAX_POSITION_M, Transform};

const DOWN: [f64; 4] = [1.0, 0.0, 0.0, 0.0];

fn controller() -> Controller<7> {
    Controller::new(panda(), ControllerConfig { pick_enabled: false, ..Default::default() }).unwrap()
}

#[test]
fn a_joint_position_out_of_range_names_the_joint_and_its_limits() {
    let limits = panda().limits;
    let mut c = controller();
    let mut out = PlannerOutput::default();
    // Just beyond the tolerance on either side of each joint, and far away (5 rad, the issue's
    // example): the first offending joint and its own limits.
    for i in 0..7 {
        for value in
            [limits.q_max_rad[i] + Q_RANGE_TOLERANCE + 1e-6, limits.q_min_rad[i] - Q_RANGE_TOLERANCE - 1e-6, 5.0]
        {
            if (limits.q_min_rad[i] - Q_RANGE_TOLERANCE..=limits.q_max_rad[i] + Q_RANGE_TOLERANCE).contains(&value) {
                continue; // 5 rad is inside no Panda joint's range, but say why a case is skipped
            }
            let mut q = PANDA_Q_READY_RAD;
            q[i] = value;
            let e = c.update(&PlannerInput::measured(0.0, q, None), &mut NoObstacles, &mut out).unwrap_err();
            assert!(matches!(e, Error::OutsideRange { what: "q_rad", index: Some(j), .. } if j == i), "{e:?}");
            assert_eq!(
                e.to_string(),
                format!(
                    "q_rad[{i}] = {value} is out of range [{}, {}] rad (the joint's limits; accepted up to \
                     Q_RANGE_TOLERANCE = 0.1 beyond them)",
                    limits.q_min_rad[i], limits.q_max_rad[i]
                )
            );
            // The same check where the stream starts.
            let e = Interpolator::new(c.config().stream, &limits, &q).unwrap_err();
            assert!(e.to_string().starts_with(&format!("q_rad[{i}] = {value} is out of range [")), "{e}");
        }
    }
    // Within the tolerance: accepted.
    let mut q = PANDA_Q_READY_RAD;
    q[3] = limits.q_max_rad[3] + 0.5 * Q_RANGE_TOLERANCE;
    c.update(&PlannerInput::measured(0.0, q, None), &mut NoObstacles, &mut out).unwrap();
}

#[test]
fn a_joint_without_limits_gives_the_unlimited_bound() {
    let mut joints = panda_joints();
    let k = joints.iter().position(|j| j.kind == JointKind::Revolute).unwrap();
    joints[k].kind = JointKind::Continuous;
    let model = RobotModel::<7>::from_joints(&joints).unwrap();
    let mut q = PANDA_Q_READY_RAD;
    q[0] = 2.0 * MAX_UNLIMITED_Q_RAD;
    let e = model.limits.check_positions("q_rad", &q).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "q_rad[0] = {} is out of range [{}, {}] rad (MAX_UNLIMITED_Q_RAD, a joint without limits)",
            2.0 * MAX_UNLIMITED_Q_RAD,
            -MAX_UNLIMITED_Q_RAD,
            MAX_UNLIMITED_Q_RAD
        )
    );
}

#[test]
fn a_velocity_beyond_its_bound_names_the_joint_and_the_bound() {
    let limits = panda().limits;
    let mut c = controller();
    let mut out = PlannerOutput::default();
    for i in 0..7 {
        let bound = MEASURED_VELOCITY_FACTOR * limits.qd_max_rad_s[i];
        let mut qd = [0.0; 7];
        qd[i] = -1.01 * bound;
        let e = c
            .update(&PlannerInput::measured(0.0, PANDA_Q_READY_RAD, Some(qd)), &mut NoObstacles, &mut out)
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "qd_rad_s[{i}] = {} is out of range [{}, {bound}] rad/s (MEASURED_VELOCITY_FACTOR = 2 times the \
                 joint's velocity limit)",
                qd[i], -bound
            )
        );
        // A restart takes the robot's velocity, at most the limit itself.
        let mut it = Interpolator::new(c.config().stream, &limits, &PANDA_Q_READY_RAD).unwrap();
        qd[i] = 1.5 * limits.qd_max_rad_s[i];
        let e = it.restart(&PANDA_Q_READY_RAD, &qd).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "qd_rad_s[{i}] = {} is out of range [{}, {}] rad/s (the joint's velocity limit)",
                qd[i], -limits.qd_max_rad_s[i], limits.qd_max_rad_s[i]
            )
        );
    }
}

#[test]
fn a_position_too_far_gives_its_norm_and_the_bound() {
    let e = Transform::from_position_quaternion([20.0, 0.0, 0.0], DOWN).unwrap_err();
    assert!(matches!(e, Error::OutsideRange { index: None, value, max, .. } if value == 20.0 && max == MAX_POSITION_M));
    assert_eq!(
        e.to_string(),
        "position_m has norm 20, out of range [0, 10] m (MAX_POSITION_M, the farthest a position may be from its \
         frame's origin)"
    );
    let mut c = controller();
    // 6, 8, 0: norm 10 is accepted, 6, 8.1, 0 is not (norm sqrt(101.61)).
    c.set_target_pose(0.0, BASE_FRAME, [6.0, 8.0, 0.0], DOWN).unwrap();
    let e = c.set_target_pose(0.1, BASE_FRAME, [6.0, 8.1, 0.0], DOWN).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "position_m has norm {}, out of range [0, 10] m (MAX_POSITION_M, the farthest a position may be \
             from its frame's origin)",
            (36.0f64 + 8.1 * 8.1).sqrt()
        )
    );
}
