//! Closed-loop runs of the simulated Panda on the paper's scenarios (§4, §5.1): each
//! must grasp before its deadline with zero violations of the Franka limits as the
//! robot measures them (finite differences of the 1 kHz command stream).

use rgc::scenario::{ScenarioKind, ScenarioParams};
use rgc::simulate::{RunResult, SimOptions, default_config_for, run};

fn trial(kind: ScenarioKind, edit: impl FnOnce(&mut ScenarioParams)) -> RunResult {
    let mut p = ScenarioParams::new(kind);
    edit(&mut p);
    run(&p, &SimOptions::for_scenario(kind))
}

fn assert_clean(r: &RunResult) {
    assert_eq!(r.limit_violations.total(), 0, "{}: limit violations {:?}", r.scenario, r.limit_violations);
    let peaks = r.peak_fraction_of_limit;
    assert!(peaks.velocity <= 1.0 && peaks.acceleration <= 1.0 && peaks.jerk <= 1.0);
}

#[test]
fn conveyor_is_grasped_at_2_5_8_and_11_m_min() {
    for speed in [2.0, 5.0, 8.0, 11.0] {
        let r = trial(ScenarioKind::Conveyor, |p| p.target_speed_m_min = speed);
        assert!(r.success, "conveyor at {speed} m/min: {:?} after {:.2} s", r.failure, r.time_s);
        assert!(r.time_s < r.deadline_s);
        assert!(r.final_position_error_m < 0.025);
        assert_clean(&r);
    }
}

/// A belt faster than the robot's advancing speed cannot be caught (§5, reason iii).
#[test]
fn conveyor_faster_than_alpha_max_is_missed_without_faults() {
    let r = trial(ScenarioKind::Conveyor, |p| p.target_speed_m_min = 20.0);
    assert!(!r.success);
    assert_clean(&r);
}

#[test]
fn conveyor_with_pauses_offsets_and_yaw() {
    let r = trial(ScenarioKind::Conveyor, |p| {
        p.pauses = vec![(0.5, 1.0), (2.5, 0.8)];
        p.start_offset_m = 0.2;
        p.object_yaw_rad = 60f64.to_radians();
    });
    assert!(r.success, "{:?}", r.failure);
    assert_clean(&r);
}

#[test]
fn tabletop_pushes_are_followed() {
    // Pushes land at random times; one landing during gripper closure is a genuine
    // failure (the paper's task-2 failure mode), so judge a batch of seeds.
    let results: Vec<RunResult> = (0..10).map(|seed| trial(ScenarioKind::Tabletop, |p| p.seed = seed)).collect();
    let ok = results.iter().filter(|r| r.success).count();
    assert!(ok >= 8, "tabletop: {ok}/10");
    for r in &results {
        assert_clean(r);
        if !r.success {
            assert_eq!(r.failure, Some("object slipped out of tolerance while the gripper closed"));
        }
    }
}

#[test]
fn handover_with_operator_area_slowdown() {
    for seed in 0..3 {
        let r = trial(ScenarioKind::Handover, |p| p.seed = seed);
        assert!(r.success, "seed {seed}: {:?}", r.failure);
        assert_clean(&r);
    }
}

#[test]
fn curved_path_at_5_m_min() {
    let r = trial(ScenarioKind::Curve, |_| {});
    assert!(r.success, "{:?}", r.failure);
    assert_clean(&r);
}

/// §3.7 / §4.4: the arm comes to rest before d_min from the obstacle, and resumes by
/// itself when the obstacle leaves.
#[test]
fn obstacle_stops_the_arm_before_d_min_and_it_resumes() {
    let d_min = default_config_for(ScenarioKind::Conveyor).d_min_m;
    for kind in [ScenarioKind::Conveyor, ScenarioKind::Tabletop, ScenarioKind::Handover, ScenarioKind::Curve] {
        let r = trial(kind, |p| p.obstacle = true);
        assert!(r.stopped_for_obstacle, "{}: never came to rest", r.scenario);
        assert!(r.min_clearance_m >= d_min, "{}: clearance {} < d_min {}", r.scenario, r.min_clearance_m, d_min);
        assert!(r.success, "{}: did not resume and grasp ({:?})", r.scenario, r.failure);
        assert!(r.longest_rest_s > 0.3, "{}: the stream did rest ({} s)", r.scenario, r.longest_rest_s);
        assert_clean(&r);
    }
}

/// Perception stops for 1.5 s mid-approach: the target goes stale, the arm stops
/// smoothly (the stream rests at zero), then resumes when perception returns.
#[test]
fn stale_target_stops_smoothly_and_recovers() {
    let r = trial(ScenarioKind::Conveyor, |p| p.perception_dropout = Some((0.8, 2.3)));
    assert!(r.longest_rest_s > 0.2, "rest {}", r.longest_rest_s);
    assert!(r.success, "{:?}", r.failure);
    assert_clean(&r);
    // And for good: no target after 1 s means no grasp, and no fault.
    let r = trial(ScenarioKind::Conveyor, |p| p.perception_dropout = Some((1.0, 1e9)));
    assert!(!r.success);
    assert!(r.longest_rest_s > 1.0);
    assert_clean(&r);
}

/// A detector that returns NaN a fifth of the time: those targets are rejected and the
/// last good one kept; the grasp still succeeds.
#[test]
fn corrupted_measurements_are_rejected() {
    let r = trial(ScenarioKind::Conveyor, |p| p.corrupt_probability = 0.2);
    assert!(r.rejected_targets > 20, "rejected {}", r.rejected_targets);
    assert!(r.success, "{:?}", r.failure);
    assert_clean(&r);
}

#[test]
fn runs_are_deterministic_for_a_seed() {
    let a = trial(ScenarioKind::Tabletop, |p| p.seed = 5);
    let b = trial(ScenarioKind::Tabletop, |p| p.seed = 5);
    let c = trial(ScenarioKind::Tabletop, |p| p.seed = 6);
    assert_eq!(a.time_s, b.time_s);
    assert_eq!(a.effort_rad, b.effort_rad);
    assert_ne!(a.effort_rad, c.effort_rad);
}

/// The pick phases with the kinematic hand: the library reports the pick done
/// (approach, descent, closure on the hand's report, lift) within the limits.
#[test]
fn the_pick_phases_lift_the_conveyor_object_with_the_kinematic_hand() {
    for speed in [2.0, 8.0, 11.0] {
        let mut p = ScenarioParams::new(ScenarioKind::Conveyor);
        p.target_speed_m_min = speed;
        let mut o = SimOptions::for_scenario(ScenarioKind::Conveyor);
        o.config.pick_enabled = true;
        let r = run(&p, &o);
        assert!(r.success, "pick at {speed} m/min: {:?} after {:.2} s", r.failure, r.time_s);
        assert!(r.grasp_event_s.is_some_and(|te| te < r.time_s));
        assert_clean(&r);
    }
}
