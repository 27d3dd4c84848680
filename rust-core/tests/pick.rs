//! The pick phases in a kinematic closed loop: each transition, the hold during closure, the
//! lift, the retry, the pick under every law, the time bound of every phase, and that no
//! phase resets the target's velocity estimate.

#[path = "support/pick_world.rs"]
mod pick_world;

use nalgebra::{Matrix3, Vector3};
use pick_world::PickWorld;
use reactive_grasp::controller::{ControlLaw, ControllerConfig, Phase, PlannerOutput, StopReason};
use reactive_grasp::error::Error;
use reactive_grasp::estimate::TargetEstimator;
use reactive_grasp::goal::GoalAdvance;
use reactive_grasp::pick::{ExternalForce, GripperCommand, GripperState, Pick, PickInput, PickPhase};
use reactive_grasp::spatial::Transform;

/// 8 m/min.
const BELT_M_S: f64 = 8.0 / 60.0;
/// 2 m/min: the object stays within reach through three attempts.
const SLOW_BELT_M_S: f64 = 2.0 / 60.0;

/// Every cycle's output until `until` holds or `t_max_s` passes.
fn run(w: &mut PickWorld, t_max_s: f64, until: impl Fn(&PlannerOutput<7>) -> bool) -> Vec<PlannerOutput<7>> {
    let mut outs = Vec::new();
    let mut out = PlannerOutput::default();
    while w.t_s < t_max_s {
        w.step(&mut out);
        outs.push(out);
        if until(&out) {
            break;
        }
    }
    outs
}

/// The phases in the order they occurred (repetitions folded).
fn sequence(outs: &[PlannerOutput<7>]) -> Vec<Phase> {
    let mut s: Vec<Phase> = Vec::new();
    for o in outs {
        if s.last() != Some(&o.phase) {
            s.push(o.phase);
        }
    }
    s
}

#[test]
fn a_pick_on_the_belt_goes_through_every_phase_and_lifts() {
    let mut w = PickWorld::new(ControllerConfig::default(), BELT_M_S);
    let z0 = w.object_m.z;
    let outs = run(&mut w, 15.0, |o| o.phase == Phase::Done);
    use Phase::*;
    assert_eq!(sequence(&outs), [Approaching, Descending, Closing, Lifting, Done]);
    let last = outs.last().unwrap();
    assert_eq!(last.stop_reason, StopReason::PickDone);
    assert_eq!(last.gripper.command, GripperCommand::Close);
    assert_eq!(last.attempt, 1);
    assert_eq!(outs.iter().filter(|o| o.grasp_event).count(), 1);
    assert!(w.held);
    // Lifted by the lift height (10 cm, straight up) to within the position tolerance.
    let cfg = ControllerConfig::default();
    assert!((w.object_m.z - z0 - cfg.pick_lift_height_m).abs() < cfg.grasp_position_tolerance_m + 1e-3);
    // The gripper command: open until the grasp event, closed after it.
    let k = outs.iter().position(|o| o.grasp_event).unwrap();
    assert!(outs[..k].iter().all(|o| o.gripper.command == GripperCommand::Open));
    assert!(outs[k..].iter().all(|o| o.gripper.command == GripperCommand::Close));
    assert_eq!(outs[0].gripper.width_m, cfg.gripper_width_m);
}

#[test]
fn the_descent_moves_with_the_object_and_the_event_fires_centred_and_axially_still() {
    let mut w = PickWorld::new(ControllerConfig::default(), BELT_M_S);
    let cfg = *w.controller.config();
    let mut out = PlannerOutput::default();
    let mut descending = false;
    while w.t_s < 10.0 {
        w.step(&mut out);
        // The tool's lateral error (across the vertical approach axis) during the descent.
        let d = w.tool_m() - w.object_m;
        if out.phase == Phase::Descending {
            descending = true;
            assert!(d.xy().norm() < cfg.pick_abort_lateral_m, "lateral error {}", d.xy().norm());
        }
        if out.grasp_event {
            break;
        }
    }
    assert!(descending && out.grasp_event && out.phase == Phase::Closing);
    let d = w.tool_m() - w.object_m;
    assert!(d.norm() <= cfg.grasp_position_tolerance_m + BELT_M_S * pick_world::DT_S, "{d}");
    // Centred along the fingers' closing axis (the tool's y, base −y here: along the belt), so
    // neither finger touches first.
    assert!(d.y.abs() <= cfg.pick_closing_axis_tolerance_m + BELT_M_S * pick_world::DT_S, "{d}");
}

#[test]
fn closure_holds_still_along_the_approach_axis_and_follows_across_it() {
    let mut w = PickWorld::new(ControllerConfig::default(), BELT_M_S);
    // A slow hand: the closure lasts about a second.
    let mut cfg = *w.controller.config();
    cfg.gripper_speed_m_s = 0.02;
    w.controller.set_config(cfg).unwrap();
    run(&mut w, 10.0, |o| o.grasp_event);
    let offset = |w: &PickWorld| w.tool_m() - w.object_m;
    let at_event = offset(&w);
    let closing = run(&mut w, 20.0, |o| o.phase != Phase::Closing);
    assert!(closing.len() > 40, "closure of {} cycles", closing.len());
    let after = offset(&w);
    // Along the approach axis (base z): no motion relative to the object during closure.
    assert!((after.z - at_event.z).abs() < 1e-3, "moved {} m along the approach axis", after.z - at_event.z);
    // Across it the tool kept up with the belt (15 cm of belt travel during a second's closure).
    assert!(after.xy().norm() < 5e-3, "lateral offset {}", after.xy().norm());
}

#[test]
fn an_empty_closure_retries_and_fails_after_the_last_attempt() {
    let mut w = PickWorld::new(ControllerConfig::default(), SLOW_BELT_M_S);
    w.present = false; // every closure closes fully: empty
    let outs = run(&mut w, 60.0, |o| o.phase == Phase::Failed);
    use Phase::*;
    let attempt = [Approaching, Descending, Closing, Retreating];
    let mut expected: Vec<Phase> = attempt.repeat(3);
    *expected.last_mut().unwrap() = Failed;
    assert_eq!(sequence(&outs), expected);
    let last = outs.last().unwrap();
    assert_eq!(last.stop_reason, StopReason::PickFailed);
    assert_eq!(last.gripper.command, GripperCommand::Open);
    assert_eq!(last.attempt as usize, ControllerConfig::default().pick_max_attempts);
    // The attempt counts up at each return to the approach.
    let attempts: Vec<u32> = outs.iter().map(|o| o.attempt).collect();
    assert!(attempts.windows(2).all(|p| p[1] == p[0] || p[1] == p[0] + 1));
    assert_eq!(outs.iter().filter(|o| o.grasp_event).count(), 3);
    // Failed commands a (ramped) stop.
    let mut out = *last;
    for _ in 0..120 {
        w.step(&mut out);
    }
    assert!(out.qd_setpoint_rad_s.iter().all(|v| *v == 0.0) && out.phase == Failed);
}

#[test]
fn a_retry_after_an_empty_closure_lifts_the_object() {
    let mut w = PickWorld::new(ControllerConfig::default(), SLOW_BELT_M_S);
    w.present = false;
    run(&mut w, 20.0, |o| o.phase == Phase::Retreating);
    w.present = true;
    let outs = run(&mut w, 40.0, |o| o.phase == Phase::Done);
    use Phase::*;
    assert_eq!(sequence(&outs), [Retreating, Approaching, Descending, Closing, Lifting, Done]);
    assert_eq!(outs.last().unwrap().attempt, 2);
}

#[test]
fn a_slip_during_the_lift_retreats_with_the_gripper_open() {
    let mut w = PickWorld::new(ControllerConfig::default(), BELT_M_S);
    run(&mut w, 20.0, |o| o.phase == Phase::Lifting);
    // The object drops back onto the belt.
    w.held = false;
    w.present = true;
    w.object_m.z -= 0.02;
    let state = GripperState { stamp_s: w.t_s, width_m: 0.0, moving: false, holding: false };
    w.controller.set_gripper_state(&state).unwrap();
    let mut out = PlannerOutput::default();
    let t = w.t_s;
    w.controller.set_target_pose(t, 0, w.object_m.into(), pick_world::DOWN).unwrap();
    w.step(&mut out);
    assert_eq!(out.phase, Phase::Retreating);
    assert_eq!(out.gripper.command, GripperCommand::Open);
}

#[test]
fn no_phase_transition_resets_the_velocity_estimate() {
    let mut w = PickWorld::new(ControllerConfig::default(), SLOW_BELT_M_S);
    w.present = false;
    let outs = run(&mut w, 30.0, |o| o.attempt == 2 && o.phase == Phase::Descending);
    let belt = Vector3::new(0.0, SLOW_BELT_M_S, 0.0);
    let mut transitions = 0;
    for p in outs.windows(2).skip(120) {
        let (v0, v1) = (Vector3::from(p[0].target_velocity_m_s), Vector3::from(p[1].target_velocity_m_s));
        // One perception per cycle of a constant-velocity object: the estimate stays on it.
        assert!((v1 - belt).norm() < 1e-6 && (v1 - v0).norm() < 1e-6);
        transitions += (p[0].phase != p[1].phase) as usize;
    }
    assert!(transitions >= 3, "{transitions} transitions");
    // Only clear_target resets it (and the pick).
    w.controller.clear_target();
    assert_eq!(w.controller.pick().attempt(), 0);
}

#[test]
fn with_the_pick_disabled_only_the_paper_phases_occur() {
    let cfg = ControllerConfig { pick_enabled: false, ..Default::default() };
    let mut w = PickWorld::new(cfg, BELT_M_S);
    let outs = run(&mut w, 6.0, |_| false);
    assert!(outs.iter().all(|o| (o.phase as i32) <= 3));
    assert!(outs.iter().all(|o| o.gripper.command == GripperCommand::None && o.attempt == 0));
    assert!(outs.iter().any(|o| o.phase == Phase::GraspReady));
}

#[test]
fn bad_gripper_states_are_rejected_and_nothing_changes() {
    let mut w = PickWorld::new(ControllerConfig::default(), BELT_M_S);
    let good = GripperState { stamp_s: 0.0, width_m: 0.08, moving: false, holding: false };
    w.controller.set_gripper_state(&good).unwrap();
    for bad in [
        GripperState { width_m: -0.01, ..good },
        GripperState { width_m: f64::NAN, ..good },
        GripperState { stamp_s: f64::INFINITY, ..good },
        // Finite but absurd: beyond the controller clock's range, a width no hand has.
        GripperState { stamp_s: 1e300, ..good },
        GripperState { width_m: 1e300, ..good },
    ] {
        assert!(matches!(
            w.controller.set_gripper_state(&bad),
            Err(Error::OutOfRange { .. } | Error::NonFinite { .. })
        ));
        assert_eq!(w.controller.pick().gripper_state(), Some(&good));
    }
    let bad = ControllerConfig { pick_lift_direction_z: 0.1, ..Default::default() };
    assert!(bad.validate().is_err());
}

/// A closure in contact with a holder that keeps moving the object (a belt speeding up at
/// `a`): the tool yields to the force and its integral learns the holder's velocity from it,
/// so the force settles where the PI on the force has no more to learn, `f_c + a / k_i` (the
/// dead band plus a ramp's steady error), far under the collision reflex's 20 N.
#[test]
fn a_closure_in_contact_yields_to_the_force_and_learns_the_holder_velocity() {
    let mut w = PickWorld::new(ControllerConfig::default(), BELT_M_S);
    let cfg = *w.controller.config();
    w.contact_k_n_m = 10_000.0;
    w.settle_s = 1.0;
    run(&mut w, 10.0, |o| o.grasp_event);
    let a_m_s2 = 0.05;
    w.belt_accel_m_s2 = Vector3::new(0.0, a_m_s2, 0.0);
    let mut out = PlannerOutput::default();
    let mut forces = Vec::new();
    let mut in_contact = 0;
    while w.t_s < 30.0 {
        w.step(&mut out);
        if out.phase != Phase::Closing {
            break;
        }
        if w.contact.is_some() {
            forces.push(w.force_n);
        }
        in_contact += w.controller.pick().in_contact() as usize;
    }
    assert_eq!(out.phase, Phase::Lifting, "the settled report lifts");
    assert!(in_contact > 50, "{in_contact} cycles in contact");
    assert!(forces.len() > 50, "{} cycles in contact", forces.len());
    let peak_n = forces.iter().map(|f| f.norm()).fold(0.0, f64::max);
    assert!(peak_n < 20.0, "peak {peak_n} N");
    let expected_n = cfg.pick_contact_force_n + a_m_s2 / cfg.pick_closing_force_integral_m_s2_per_n;
    let last = forces.last().unwrap();
    assert!(
        (last.norm() - expected_n).abs() < 0.05 * expected_n,
        "settled at {} N, expected {expected_n} N",
        last.norm()
    );
    // The holder pulls the tool along its motion (+y).
    assert!(last.y > 0.99 * last.norm(), "{last}");
}

/// A force report older than `external_force_timeout_s` is not a contact; bad reports are
/// refused and change nothing.
#[test]
fn stale_or_bad_force_reports_are_not_used() {
    let mut w = PickWorld::new(ControllerConfig::default(), BELT_M_S);
    let cfg = *w.controller.config();
    run(&mut w, 10.0, |o| o.grasp_event);
    let stale = ExternalForce {
        stamp_s: w.t_s - 2.0 * cfg.external_force_timeout_s,
        base_force_n: Vector3::new(0.0, 0.0, 50.0),
    };
    w.controller.set_external_force(&stale).unwrap();
    let mut out = PlannerOutput::default();
    w.step(&mut out);
    assert_eq!(out.phase, Phase::Closing);
    assert!(!w.controller.pick().in_contact());
    for bad in [
        ExternalForce { base_force_n: Vector3::new(f64::NAN, 0.0, 0.0), ..stale },
        ExternalForce { base_force_n: Vector3::new(0.0, 2e4, 0.0), ..stale },
        ExternalForce { stamp_s: 1e300, ..stale },
        ExternalForce { stamp_s: f64::NEG_INFINITY, ..stale },
    ] {
        assert!(matches!(
            w.controller.set_external_force(&bad),
            Err(Error::OutOfRange { .. } | Error::NonFinite { .. })
        ));
        assert_eq!(w.controller.pick().external_force(), Some(&stale));
    }
}

/// The pick runs over every law: the baselines approach the pre-grasp with their own law, then
/// the same descent, closure and lift take the object.
#[test]
fn the_pick_runs_under_every_law() {
    use Phase::*;
    for law in [ControlLaw::Ours, ControlLaw::Pij, ControlLaw::Vs] {
        let mut w = PickWorld::new(ControllerConfig { law, ..Default::default() }, BELT_M_S);
        let outs = run(&mut w, 20.0, |o| o.phase == Done);
        assert_eq!(sequence(&outs), [Approaching, Descending, Closing, Lifting, Done], "{law:?}");
        assert_eq!(outs.last().unwrap().stop_reason, StopReason::PickDone, "{law:?}");
        assert!(w.held, "{law:?}");
    }
}

/// The first cycle of `outs` in `phase`, with its time (one planner period per cycle).
fn entered(outs: &[PlannerOutput<7>], phase: Phase) -> Option<f64> {
    outs.iter().position(|o| o.phase == phase).map(|k| k as f64 * pick_world::DT_S)
}

/// A hand that never reports settled-open, moving forever or closed while OPEN is commanded,
/// fails the pick within `gripper_timeout_s` of the open command, with the stop reason that
/// names it, and the command ramps to zero.
#[test]
fn a_hand_that_never_opens_fails_the_pick_with_a_gripper_timeout() {
    let cfg = ControllerConfig::default();
    for (width_m, moving) in [(cfg.gripper_width_m, true), (0.0, false)] {
        let mut w = PickWorld::new(cfg, SLOW_BELT_M_S);
        (w.width_m, w.stuck) = (width_m, Some(moving));
        let outs = run(&mut w, 30.0, |o| o.phase == Phase::Failed);
        let last = outs.last().unwrap();
        assert_eq!((last.phase, last.stop_reason), (Phase::Failed, StopReason::PickGripperTimeout), "{moving}");
        let t = entered(&outs, Phase::Failed).unwrap();
        assert!(t > cfg.gripper_timeout_s && t <= cfg.gripper_timeout_s + 2.0 * pick_world::DT_S, "failed at {t} s");
        assert!(!outs.iter().any(|o| o.phase == Phase::Descending), "descended with a closed hand");
        let mut out = *last;
        for _ in 0..120 {
            w.step(&mut out);
        }
        assert!(out.qd_setpoint_rad_s.iter().all(|v| *v == 0.0) && out.phase == Phase::Failed);
    }
}

/// A closure without a settled report counts as empty (a retreat); the hand that then never
/// reports open fails the pick with the gripper timeout.
#[test]
fn a_closure_that_never_settles_retreats_and_a_hand_that_never_opens_fails() {
    let cfg = ControllerConfig::default();
    let mut w = PickWorld::new(cfg, SLOW_BELT_M_S);
    run(&mut w, 20.0, |o| o.grasp_event);
    w.stuck = Some(true);
    let outs = run(&mut w, 40.0, |o| o.phase == Phase::Failed);
    use Phase::*;
    assert_eq!(sequence(&outs), [Closing, Retreating, Failed]);
    assert_eq!(outs.last().unwrap().stop_reason, StopReason::PickGripperTimeout);
    let t_retreat = entered(&outs, Retreating).unwrap();
    assert!((t_retreat - cfg.gripper_timeout_s).abs() <= 2.0 * pick_world::DT_S, "retreated at {t_retreat} s");
}

/// Every phase that waits on the world ends within its configured bound, in FAILED with the
/// stop reason naming the phase; a lift that times out keeps the gripper closed.
#[test]
fn every_phase_is_bounded_in_time_and_fails_naming_it() {
    let cases = [
        (Phase::Approaching, "pick_approach_timeout_s", 0.5, StopReason::PickApproachTimeout, true),
        (Phase::Descending, "pick_descent_timeout_s", 0.05, StopReason::PickDescentTimeout, true),
        (Phase::Lifting, "pick_lift_timeout_s", 0.35, StopReason::PickLiftTimeout, true),
        (Phase::Retreating, "pick_retreat_timeout_s", 0.05, StopReason::PickRetreatTimeout, false),
    ];
    for (phase, param, bound_s, reason, present) in cases {
        let mut cfg = ControllerConfig::default();
        cfg.set_param(param, bound_s).unwrap();
        let mut w = PickWorld::new(cfg, SLOW_BELT_M_S);
        w.present = present;
        let outs = run(&mut w, 30.0, |o| o.phase == Phase::Failed);
        let last = outs.last().unwrap();
        assert_eq!((last.phase, last.stop_reason), (Phase::Failed, reason), "{phase:?}");
        let seq = sequence(&outs);
        assert_eq!(seq[seq.len() - 2], phase);
        // Within the bound of entering the phase (the approach: of the attempt's start).
        let since = if phase == Phase::Approaching { 0.0 } else { entered(&outs, phase).unwrap() };
        let t = entered(&outs, Phase::Failed).unwrap();
        assert!(t - since > bound_s && t - since <= bound_s + 2.0 * pick_world::DT_S, "{phase:?}: {} s", t - since);
        let holding = phase == Phase::Lifting;
        let command = if holding { GripperCommand::Close } else { GripperCommand::Open };
        assert_eq!(last.gripper.command, command, "{phase:?}");
    }
}

/// The robot's force estimate carries an offset of several newtons (more than the contact
/// force): the tare taken while approaching removes a constant offset exactly, so the closure
/// is not faked into contact; without the tare the same offset is a contact at once.
#[test]
fn a_constant_force_offset_is_tared_exactly() {
    let offset = Vector3::new(3.5, -4.0, 2.5);
    for tare_s in [0.2, 0.0] {
        let mut w = PickWorld::new(ControllerConfig { pick_force_tare_s: tare_s, ..Default::default() }, BELT_M_S);
        w.force_offset_n = offset;
        run(&mut w, 10.0, |o| o.grasp_event);
        let mut out = PlannerOutput::default();
        let mut in_contact = false;
        while out.phase != Phase::Lifting && w.t_s < 20.0 {
            w.step(&mut out);
            in_contact |= w.controller.pick().in_contact();
        }
        if tare_s > 0.0 {
            assert_eq!(w.controller.pick().force_tare_n(), Some(&offset));
            assert!(!in_contact && out.phase == Phase::Lifting);
        } else {
            assert_eq!(w.controller.pick().force_tare_n(), None);
            assert!(in_contact, "an untared offset above the contact force is a contact");
        }
    }
}

/// An object that stops during the descent: the first perception after the stop (one period,
/// the belt moving on at its old speed in the estimate) disagrees by `Δv·T` and the descent
/// stops at once; the tool backs off along the approach axis (it never goes lower), then
/// approaches again and lifts the object (same attempt).
#[test]
fn the_descent_stops_within_one_perception_period_after_a_velocity_step() {
    let mut w = PickWorld::new(ControllerConfig::default(), BELT_M_S);
    let cfg = *w.controller.config();
    w.perception_every = 6; // 10 Hz
    let period_s = 6.0 * pick_world::DT_S;
    assert!(BELT_M_S * period_s > cfg.pick_disagreement_m);
    // Stop the belt right after a perception.
    let (reaction_s, sank_m) = stop_the_belt_in_the_descent(&mut w, 1);
    assert!(reaction_s <= period_s + 1.5 * pick_world::DT_S, "stopped after {reaction_s} s");
    // After the descent stopped, the tool went no lower than its braking.
    assert!(sank_m <= 2e-3, "went on down {sank_m} m after the stop");
}

/// Descends a while, stops the belt at the cycle where `cycles % perception_every == phase`,
/// runs the pick to its end and checks that the descent stopped, backed off to the
/// pre-grasp's height and lifted the object on the first attempt. Returns the time from the
/// stop until the descent stopped, and how far the tool went on down after that.
fn stop_the_belt_in_the_descent(w: &mut PickWorld, phase: usize) -> (f64, f64) {
    let cfg = *w.controller.config();
    run(w, 10.0, |o| o.phase == Phase::Descending);
    let mut out = PlannerOutput::default();
    for _ in 0..6 {
        w.step(&mut out);
    }
    while w.cycles % w.perception_every != phase {
        w.step(&mut out);
    }
    assert_eq!(out.phase, Phase::Descending);
    w.belt_m_s = Vector3::zeros();
    let stopped_at_s = w.t_s;
    while out.phase == Phase::Descending {
        w.step(&mut out);
    }
    assert_eq!(out.phase, Phase::Approaching);
    let reaction_s = w.t_s - stopped_at_s;
    let z_at_stop = w.tool_m().z;
    let mut lowest = z_at_stop;
    // Backing off: up along the approach axis to the pre-grasp's height, never lower.
    while matches!(w_phase(w), PickPhase::Approaching { backing_off: true, .. }) && w.t_s < 20.0 {
        w.step(&mut out);
        lowest = lowest.min(w.tool_m().z);
    }
    assert!(w.tool_m().z >= w.object_m.z + cfg.pick_standoff_m - cfg.pick_pregrasp_tolerance_m - 1e-3);
    let outs = run(w, 30.0, |o| o.phase == Phase::Done);
    assert_eq!(outs.last().unwrap().phase, Phase::Done);
    assert_eq!(outs.last().unwrap().attempt, 1);
    (reaction_s, z_at_stop - lowest)
}

fn w_phase(w: &PickWorld) -> PickPhase {
    *w.controller.pick().state()
}

/// A gripper report stamped at the close command's instant says what the gripper did before it
/// heard the command; so does an open hand reported after it: neither is a settled closure.
#[test]
fn a_gripper_report_from_before_the_close_command_is_not_a_settled_closure() {
    let mut w = PickWorld::new(ControllerConfig::default(), BELT_M_S);
    let cfg = *w.controller.config();
    run(&mut w, 10.0, |o| o.grasp_event);
    let PickPhase::Closing { since_s, .. } = w_phase(&w) else { panic!("not closing") };
    for stamp_s in [since_s, w.t_s] {
        let open = GripperState { stamp_s, width_m: cfg.gripper_width_m, moving: false, holding: false };
        w.controller.set_gripper_state(&open).unwrap();
        let mut out = PlannerOutput::default();
        let input = reactive_grasp::controller::PlannerInput::measured(w.t_s, w.q, Some(w.qd));
        w.controller.update(&input, &mut reactive_grasp::regulation::NoObstacles, &mut out).unwrap();
        assert_eq!(out.phase, Phase::Closing, "a report stamped {stamp_s} ended the closure");
    }
    let outs = run(&mut w, 20.0, |o| o.phase == Phase::Done);
    assert_eq!(outs.last().unwrap().phase, Phase::Done);
}

/// The hand hides the object from the end of the approach on: the descent moves on the
/// prediction, the closure on the velocity the pick learned, and neither stops as stale.
#[test]
fn a_hidden_object_in_descent_and_closure_is_not_stale_and_the_hold_moves_with_it() {
    let mut w = PickWorld::new(ControllerConfig::default(), BELT_M_S);
    let cfg = *w.controller.config();
    run(&mut w, 10.0, |o| o.phase == Phase::Descending);
    w.hidden = true;
    let descent = run(&mut w, 20.0, |o| o.phase != Phase::Descending);
    assert_eq!(descent.last().unwrap().phase, Phase::Closing);
    let closure = run(&mut w, 20.0, |o| o.phase != Phase::Closing);
    let all: Vec<_> = descent.iter().chain(&closure).collect();
    assert!(all.iter().all(|o| o.stop_reason != StopReason::TargetStale));
    assert!(descent.len() as f64 * pick_world::DT_S > cfg.target_timeout_s.min(0.2));
    assert_eq!(closure.last().unwrap().phase, Phase::Lifting);
    assert!(w.held);
    // The tool held the object across the closing axis (the hand's free play is 15 mm).
    let d = w.tool_m() - w.object_m;
    assert!(d.xy().norm() < 3e-3, "{d}");
}

/// The grasp pose of the supervisor tests below: tool z down, at `p`.
fn down_at(p: Vector3<f64>) -> Transform {
    Transform::new(Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)), p)
}

/// A pick driven into DESCENDING at t = DT (the tool at the pre-grasp, moving with the object,
/// a perception since the approach began),
/// and the input of a later cycle of its descent: the tool `above_m` over the grasp pose,
/// moving with the object, the last perception stamped `stamp_s` without disagreement.
fn descending(cfg: &ControllerConfig, above_m: f64, stamp_s: f64) -> (Pick, PickInput) {
    let v = Vector3::new(0.0, BELT_M_S, 0.0);
    let grasp = down_at(Vector3::new(0.5, 0.0, 0.1));
    let input = PickInput {
        t_s: 0.0,
        dt_s: pick_world::DT_S,
        base_T_tool: down_at(grasp.translation_m + Vector3::z() * cfg.pick_standoff_m),
        tool_velocity_m_s: v,
        target_velocity_m_s: v,
        base_T_grasp: grasp,
        target_stamp_s: -0.01,
        target_position_m: grasp.translation_m,
        target_innovation_m: Vector3::zeros(),
        target_innovation_sigma_m: 0.0,
        target_velocity_sigma_m_s: 0.0,
        target_acceleration_m_s2: Vector3::zeros(),
        speed_scale: 1.0,
        unslowed: true,
    };
    let mut pick = Pick::default();
    pick.step(cfg, &input);
    // At the pre-grasp, but perceived last before the approach began: no descent yet.
    assert!(matches!(pick.state(), PickPhase::Approaching { backing_off: false, .. }));
    pick.step(cfg, &PickInput { t_s: pick_world::DT_S, target_stamp_s: 0.5 * pick_world::DT_S, ..input });
    assert!(matches!(pick.state(), PickPhase::Descending { .. }));
    let later = PickInput {
        t_s: stamp_s + pick_world::DT_S,
        base_T_tool: down_at(grasp.translation_m + Vector3::z() * above_m),
        target_stamp_s: stamp_s,
        ..input
    };
    (pick, later)
}

/// What one cycle of the descent leads to from `input`.
fn after(cfg: &ControllerConfig, pick: &Pick, input: &PickInput) -> (PickPhase, bool) {
    let mut p = *pick;
    let ev = p.step(cfg, input);
    (*p.state(), ev.grasp_event)
}

/// The grasp event's centring counts a perception's disagreement along the closing axis only
/// while the perception is fresh: the same disagreement from a perception older than
/// `target_timeout_s` (the hand hides the object) does not hold the event back, and a
/// perception from before the descent never counts.
#[test]
fn a_stale_perception_never_counts_in_the_grasp_events_centring() {
    let cfg = ControllerConfig::default();
    let off_centre = Vector3::new(0.0, cfg.pick_closing_axis_tolerance_m + 0.5e-3, 0.0);
    assert!(off_centre.norm() < cfg.pick_disagreement_m);
    let (pick, at_grasp) = descending(&cfg, 0.0, 0.1);
    // Centred, no disagreement: the event fires.
    assert!(after(&cfg, &pick, &at_grasp).1);
    // A fresh disagreement along the closing axis beyond the tolerance holds it back.
    let fresh = PickInput { target_innovation_m: off_centre, ..at_grasp };
    let (phase, event) = after(&cfg, &pick, &fresh);
    assert!(!event && matches!(phase, PickPhase::Descending { .. }), "{phase:?}");
    // The same, the perception now stale: the estimate alone decides.
    let stale = PickInput { t_s: 0.1 + cfg.target_timeout_s + 1e-3, ..fresh };
    assert!(after(&cfg, &pick, &stale).1);
    // From before the descent began: never counted.
    let before = PickInput { target_stamp_s: -0.01, t_s: 0.05, ..fresh };
    assert!(after(&cfg, &pick, &before).1);
}

/// The descent's disagreement tests at their limits: a perception's disagreement across the
/// approach axis up to `pick_disagreement_sigmas` standard deviations of its noise (and up to
/// `pick_disagreement_m`) never backs off, one beyond does; along the approach axis it is
/// not a disagreement. The same for the velocity estimate's change since the descent began,
/// against `√2·σ_v` (and `pick_disagreement_m / target_velocity_filter_s`).
#[test]
fn noise_never_backs_the_descent_off_within_its_limits_and_a_change_beyond_does() {
    let cfg = ControllerConfig::default();
    let backs_off = |input: &PickInput, pick: &Pick| {
        matches!(after(&cfg, pick, input).0, PickPhase::Approaching { backing_off: true, .. })
    };
    let (pick, above) = descending(&cfg, 0.03, 0.1);
    assert!(matches!(after(&cfg, &pick, &above).0, PickPhase::Descending { .. }));
    for (sigma_m, sigma_v) in [(0.0, 0.0), (2e-3, 20e-3), (0.5e-3, 5e-3)] {
        let input = PickInput { target_innovation_sigma_m: sigma_m, target_velocity_sigma_m_s: sigma_v, ..above };
        let (limit_m, limit_m_s) = Pick::disagreement_limits(&cfg, &input);
        assert_eq!(limit_m, cfg.pick_disagreement_m.max(cfg.pick_disagreement_sigmas * sigma_m));
        let limit_v = (cfg.pick_disagreement_m / cfg.target_velocity_filter_s)
            .max(cfg.pick_disagreement_sigmas * 2f64.sqrt() * sigma_v);
        assert!((limit_m_s - limit_v).abs() < 1e-15);
        let across = Vector3::new(0.6, 0.8, 0.0);
        for (scale, want) in [(0.999, false), (1.001, true)] {
            let i = PickInput { target_innovation_m: across * (limit_m * scale), ..input };
            assert_eq!(backs_off(&i, &pick), want, "innovation {scale} x {limit_m} m");
            let v =
                PickInput { target_velocity_m_s: input.target_velocity_m_s + across * (limit_m_s * scale), ..input };
            assert_eq!(backs_off(&v, &pick), want, "velocity change {scale} x {limit_m_s} m/s");
        }
        let along = PickInput { target_innovation_m: Vector3::z() * (10.0 * limit_m), ..input };
        assert!(!backs_off(&along, &pick));
        // A perception from before the descent began is no disagreement.
        let old = PickInput { target_stamp_s: -0.01, target_innovation_m: across * (2.0 * limit_m), ..input };
        assert!(!backs_off(&old, &pick));
    }
}

/// A belt that stops during the descent, perceived at 30 Hz: one perception's disagreement
/// (`Δv·T`, 4.4 mm) stays under its limit, but the velocity estimate moves by
/// `Δv·(1 − (1−k)^m)` after `m` perceptions and stops the descent at the first `m` where that
/// exceeds its limit (two periods here); the tool goes no lower than its braking.
#[test]
fn a_belt_stop_seen_at_30_hz_stops_the_descent_within_two_periods() {
    let mut w = PickWorld::new(ControllerConfig::default(), BELT_M_S);
    let cfg = *w.controller.config();
    w.perception_every = 2; // 30 Hz
    let period_s = 2.0 * pick_world::DT_S;
    let p = cfg.estimator_params();
    let sigma_i = TargetEstimator::innovation_sigma_m(&p, cfg.target_position_noise_m, period_s);
    let sigma_v = TargetEstimator::velocity_sigma_m_s(&p, cfg.target_position_noise_m, period_s);
    let limit_m = cfg.pick_disagreement_m.max(cfg.pick_disagreement_sigmas * sigma_i);
    let limit_m_s = (cfg.pick_disagreement_m / cfg.target_velocity_filter_s)
        .max(cfg.pick_disagreement_sigmas * 2f64.sqrt() * sigma_v);
    assert!(BELT_M_S * period_s < limit_m, "one perception's disagreement alone would stop it");
    let k = 1.0 - (-period_s / cfg.target_velocity_filter_s).exp();
    let m = (1.0 - limit_m_s / BELT_M_S).ln() / (1.0 - k).ln();
    let m = m.ceil();
    assert_eq!(m, 2.0);
    // Stop the belt at a perception's instant: each later perception sees it stopped.
    let (reaction_s, sank_m) = stop_the_belt_in_the_descent(&mut w, 0);
    assert!(reaction_s <= m * period_s + 1.5 * pick_world::DT_S, "stopped after {reaction_s} s");
    assert!(sank_m <= 2e-3, "went on down {sank_m} m after the stop");
}

/// A retreat from an empty closure, the tool nearer the object than the pre-grasp's distance:
/// it rises along the approach axis only, moving with the object across it (the servo's
/// advance minus the object's velocity is along `z`), even with the pre-grasp far to the side
/// (the object was not where the hand closed); at the pre-grasp's distance, the servo toward
/// the pre-grasp takes over.
#[test]
fn a_retreat_rises_along_the_approach_axis_before_it_moves_across() {
    let cfg = ControllerConfig::default();
    let (mut pick, at_grasp) = descending(&cfg, 0.0, 0.1);
    pick.step(&cfg, &at_grasp);
    let PickPhase::Closing { since_s, .. } = *pick.state() else { panic!("{:?}", pick.state()) };
    let empty = GripperState { stamp_s: since_s + 0.5, width_m: 0.0, moving: false, holding: false };
    pick.set_gripper_state(&empty).unwrap();
    let t = since_s + 0.6;
    pick.step(&cfg, &PickInput { t_s: t, target_stamp_s: t - 0.01, ..at_grasp });
    assert!(matches!(pick.state(), PickPhase::Retreating { .. }), "{:?}", pick.state());
    // The object is 4 cm to the side of the hand, which is still at the grasp height.
    let z = Vector3::new(0.0, 0.0, -1.0);
    let grasp = down_at(at_grasp.base_T_grasp.translation_m + Vector3::new(0.0, 0.04, 0.0));
    let v = at_grasp.target_velocity_m_s;
    for (height_m, rises) in [(0.0, true), (0.5 * cfg.pick_standoff_m, true), (cfg.pick_standoff_m, false)] {
        let tool = at_grasp.base_T_grasp.translation_m - z * height_m;
        let goal = pick.plan(&cfg, &grasp, &tool, 1.0, t).unwrap();
        let GoalAdvance::Servo(advance) = goal.advance else { panic!("{:?}", goal.advance) };
        let across = (advance - pick.integral_m_s()).cross(&z).norm();
        assert_eq!(across < 1e-12, rises, "{height_m} m up: {across} m/s across");
        assert!((pick.integral_m_s() - v).norm() < 1e-12);
    }
}

/// A finger that meets the object in the descent (the force report, tare removed, above
/// `pick_descent_contact_force_n`) backs the descent off at once; a report under it, or one
/// too old to be used, does not.
#[test]
fn a_contact_force_in_the_descent_backs_it_off() {
    let cfg = ControllerConfig::default();
    let (pick, above) = descending(&cfg, 0.03, 0.1);
    let along = Vector3::new(0.0, 0.6, 0.8);
    for (newtons, age_s, want) in [
        (0.999 * cfg.pick_descent_contact_force_n, 0.0, false),
        (1.001 * cfg.pick_descent_contact_force_n, 0.0, true),
        (1.001 * cfg.pick_descent_contact_force_n, 1.5 * cfg.external_force_timeout_s, false),
    ] {
        let mut p = pick;
        let report = ExternalForce { stamp_s: above.t_s - age_s, base_force_n: along * newtons };
        p.set_external_force(&report).unwrap();
        p.step(&cfg, &above);
        assert_eq!(matches!(p.state(), PickPhase::Approaching { backing_off: true, .. }), want, "{newtons} N");
    }
}

/// A belt stopping just after the descent's eighth perception puts the `k`-th perception after
/// it `Δv·k·T` off the line through the perceptions before the last two (`n = 6 + k` of them
/// up to `k = 2`, all from before the stop up to `k = 3`): the descent backs off at the first
/// `k` where that exceeds `max(pick_disagreement_m, n_σ·σ·√(1 + 1/n + (t − t̄)²/Σ(tⱼ − t̄)²))`
/// and not before (30 Hz, 1 mm of noise: the second perception at 8 m/min, the third at
/// 5 m/min, where the velocity low-pass's test needs the second and the fourth). The low-pass
/// and the innovation are held at no change, so that only the line's test can fire.
#[test]
fn a_belt_stop_leaves_the_descents_line_and_backs_off_at_the_closed_form_perception() {
    let cfg = ControllerConfig::default();
    let period_s = 1.0 / 30.0;
    for (belt_m_s, want_k) in [(8.0 / 60.0, 2u32), (5.0 / 60.0, 3)] {
        let (mut pick, later) = descending(&cfg, 0.03, 0.0);
        let v = Vector3::new(0.0, belt_m_s, 0.0);
        let p0 = later.base_T_grasp.translation_m;
        let at = |j: u32| 2.0 * pick_world::DT_S + f64::from(j) * period_s;
        let input = |stamp_s: f64, p: Vector3<f64>| PickInput {
            t_s: stamp_s + pick_world::DT_S,
            target_stamp_s: stamp_s,
            target_position_m: p,
            ..later
        };
        let n0 = 8u32;
        for j in 0..n0 {
            pick.step(&cfg, &input(at(j), p0 + v * at(j)));
            assert!(matches!(pick.state(), PickPhase::Descending { .. }), "{j}: {:?}", pick.state());
        }
        let stop = p0 + v * at(n0 - 1);
        // The closed form: the line through the first n0 + k − 3 stamps (before the stop for k ≤ 3).
        let limit = |k: u32| {
            let times: Vec<f64> = (0..n0 + k - 3).map(at).collect();
            let n = times.len() as f64;
            let mean = times.iter().sum::<f64>() / n;
            let spread: f64 = times.iter().map(|t| (t - mean).powi(2)).sum();
            let t = at(n0 - 1 + k);
            let sigma_r = cfg.target_position_noise_m * (1.0 + 1.0 / n + (t - mean).powi(2) / spread).sqrt();
            cfg.pick_disagreement_m.max(cfg.pick_disagreement_sigmas * sigma_r)
        };
        let k_back = (1u32..=3).find(|&k| belt_m_s * f64::from(k) * period_s > limit(k)).unwrap();
        assert_eq!(k_back, want_k);
        for k in 1..=k_back {
            pick.step(&cfg, &input(at(n0 - 1 + k), stop));
            let backed = matches!(pick.state(), PickPhase::Approaching { backing_off: true, .. });
            assert_eq!(backed, k == k_back, "{belt_m_s}: perception {k} of {k_back}");
        }
    }
}

/// The tool's closing axis (its y) at the current joint state.
fn closing_axis_of_tool(w: &PickWorld) -> Vector3<f64> {
    reactive_grasp::kinematics::tool_pose(w.controller.model(), &w.q).rotation.column(1).into_owned()
}

/// A cube on the belt (grasp symmetry of order 4), reported as the grasp whose fingers close
/// along the belt, the equivalent nearest the tool at the ready pose: with grasp_across_motion
/// the hand turns before the descent so that at the grasp event its fingers close across the
/// motion (the grasp's closing axis exactly across it, the tool's within the orientation
/// tolerance), and lifts; without it, and for a cube at rest, they close along the reported
/// grasp's axis, the one nearest the tool.
#[test]
fn a_moving_cube_is_grasped_with_the_fingers_closing_across_its_motion() {
    let belt = Vector3::y();
    for (across, speed_m_s) in [(true, BELT_M_S), (false, BELT_M_S), (true, 0.0)] {
        let cfg = ControllerConfig { grasp_symmetry_order: 4, grasp_across_motion: across, ..Default::default() };
        let mut w = PickWorld::new(cfg, speed_m_s);
        let outs = run(&mut w, 15.0, |o| o.grasp_event);
        assert!(outs.last().unwrap().grasp_event, "across {across}, {speed_m_s} m/s: no grasp event");
        let along = closing_axis_of_tool(&w).dot(&belt).abs();
        if across && speed_m_s > 0.0 {
            assert!(along <= cfg.grasp_orientation_tolerance_rad.sin(), "closing axis · motion {along}");
        } else {
            assert!(along >= cfg.grasp_orientation_tolerance_rad.cos(), "closing axis · belt {along}");
        }
        let outs = run(&mut w, 20.0, |o| o.phase == Phase::Done);
        assert_eq!(outs.last().unwrap().phase, Phase::Done, "across {across}, {speed_m_s} m/s");
        assert!(w.held);
    }
}

/// The descent's proportional part: along the approach axis `pick_descent_kp_per_s · e`, across
/// it `alpha_kp_per_s · e`, plus the integral; far from the grasp pose its norm is capped at
/// `pick_descent_speed_m_s`.
#[test]
fn the_descent_servoes_along_the_approach_axis_at_its_own_gain() {
    for kp in [4.0, 10.0, 25.0] {
        let cfg = ControllerConfig { pick_descent_kp_per_s: kp, ..Default::default() };
        let (pick, later) = descending(&cfg, 0.003, 0.1);
        assert!(matches!(pick.state(), PickPhase::Descending { .. }));
        let z = Vector3::new(0.0, 0.0, -1.0);
        let grasp = later.base_T_grasp.translation_m;
        for (above_m, across_m) in [(0.003, 0.001), (0.001, 0.0), (0.0, 0.002), (0.04, 0.001)] {
            let tool = grasp - z * above_m + Vector3::new(across_m, 0.0, 0.0);
            let goal = pick.plan(&cfg, &later.base_T_grasp, &tool, 1.0, later.t_s).unwrap();
            let GoalAdvance::Servo(advance) = goal.advance else { panic!("{:?}", goal.advance) };
            let e = grasp - tool;
            let along = z * z.dot(&e);
            let mut proportional = along * kp + (e - along) * cfg.alpha_kp_per_s;
            if proportional.norm() > cfg.pick_descent_speed_m_s {
                proportional *= cfg.pick_descent_speed_m_s / proportional.norm();
            }
            let expected = proportional + pick.integral_m_s();
            assert!((advance - expected).norm() < 1e-12, "kp {kp}, {above_m} m: {advance} vs {expected}");
        }
    }
}
