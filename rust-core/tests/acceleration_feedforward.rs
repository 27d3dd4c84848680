//! The target's acceleration fed forward into the integrals, in the kinematic closed loop of
//! the pick: an object that accelerates across the approach axis leaves the PI's steady lag
//! `a / k_i` without the feed-forward and none with it.

#[path = "support/pick_world.rs"]
mod pick_world;

use nalgebra::Vector3;
use pick_world::PickWorld;
use reactive_grasp::controller::{ControllerConfig, Phase, PlannerOutput};

/// The tool's lateral offset (across the approach axis, base z) from the pre-grasp while it
/// approaches an object speeding up along +y at `a_m_s2`, perceived every cycle, after
/// `settle_s` of the approach, until `t_max_s` (or the phase changes).
fn approach_lateral_lag_m(feedforward: bool, a_m_s2: f64, settle_s: f64, t_max_s: f64) -> (Vec<f64>, Phase) {
    // Without the pose low-pass the goal is the perceived pose itself (no prediction either:
    // perceived every cycle, the target is never older than the cycle), so the loop is the
    // PI's alone.
    // The hand never reports open: the pick stays on the approach, at the pre-grasp.
    let cfg = ControllerConfig {
        acceleration_feedforward: feedforward,
        target_filter_s: 0.0,
        gripper_timeout_s: 100.0,
        ..Default::default()
    };
    let mut w = PickWorld::new(cfg, 1.0 / 60.0);
    w.stuck = Some(true);
    w.belt_accel_m_s2 = Vector3::new(0.0, a_m_s2, 0.0);
    let mut out = PlannerOutput::default();
    let mut lags = Vec::new();
    while w.t_s < t_max_s {
        w.step(&mut out);
        if out.phase != Phase::Approaching {
            break;
        }
        if w.t_s > settle_s {
            // The pre-grasp is the standoff above the object: its lateral offset is the object's.
            lags.push(w.object_m.y - w.tool_m().y);
        }
    }
    (lags, out.phase)
}

/// Without the feed-forward the lateral lag settles at `a / k_i` (the PI's integral can only
/// follow a ramp with a steady error), beyond the pre-grasp's lateral tolerance; with it the
/// lag vanishes (the error obeys `ë + k_p ė + k_i e = 0`).
#[test]
fn an_accelerating_object_leaves_no_steady_lag_with_the_feedforward() {
    let cfg = ControllerConfig::default();
    let a = 0.025;
    let lag_pi_m = a / cfg.alpha_ki_per_s2;
    assert!(lag_pi_m > cfg.pick_lateral_tolerance_m);
    for feedforward in [false, true] {
        let (lags, phase) = approach_lateral_lag_m(feedforward, a, 3.0, 7.0);
        assert_eq!(phase, Phase::Approaching);
        assert!(lags.len() > 200);
        let last = *lags.last().unwrap();
        if feedforward {
            assert!(last.abs() < 0.05 * lag_pi_m, "lag {last} m with the feed-forward");
        } else {
            assert!((last - lag_pi_m).abs() < 0.05 * lag_pi_m, "lag {last} m, a / k_i = {lag_pi_m} m");
        }
    }
}
