//! How often one planner cycle asks the clearance query, as the header states it: the paper's
//! law exactly once per cycle that tracks a target, with at most `MAX_QUERY_POINTS` points, the
//! tool first; never without a target, with a stop requested or in a refused cycle; the
//! baselines (PIJ, VS: no obstacle regulation) never.

use reactive_grasp::config::ControlLaw;
use reactive_grasp::controller::{
    BASE_FRAME, Controller, ControllerConfig, MAX_QUERY_POINTS, PlannerInput, PlannerOutput,
};
use reactive_grasp::model::{PANDA_Q_READY_RAD, panda};
use reactive_grasp::regulation::{ClearanceQuery, QueryFailed};

#[derive(Default)]
struct Counting {
    calls: usize,
    most_points: usize,
}

impl ClearanceQuery for Counting {
    fn clearance(&mut self, points_m: &[[f64; 3]], clearance_m: &mut [f64]) -> Result<(), QueryFailed> {
        self.calls += 1;
        self.most_points = self.most_points.max(points_m.len());
        clearance_m.fill(f64::INFINITY);
        Ok(())
    }
}

/// The calls of each of `n` cycles (a target from cycle `with_target_from`, a stop requested in
/// cycle `stop_at`, and a refused cycle, time going back, in cycle `refused_at`).
fn calls_per_cycle(
    law: ControlLaw,
    n: usize,
    with_target_from: usize,
    stop_at: usize,
    refused_at: usize,
) -> Vec<usize> {
    let config = ControllerConfig { law, pick_enabled: law == ControlLaw::Ours, ..Default::default() };
    let mut c = Controller::new(panda(), config).unwrap();
    let mut query = Counting::default();
    let mut out = PlannerOutput::default();
    let mut calls = Vec::new();
    for k in 0..n {
        let t_s = k as f64 / 60.0;
        if k >= with_target_from {
            c.set_target_pose(t_s, BASE_FRAME, [0.5, 0.1, 0.3], [1.0, 0.0, 0.0, 0.0]).unwrap();
        }
        if k == stop_at {
            c.request_stop();
        } else {
            c.resume();
        }
        let before = query.calls;
        let t = if k == refused_at { t_s - 1.0 } else { t_s };
        let r = c.update(&PlannerInput::measured(t, PANDA_Q_READY_RAD, None), &mut query, &mut out);
        assert_eq!(r.is_err(), k == refused_at, "cycle {k}: {r:?}");
        calls.push(query.calls - before);
    }
    assert!(query.most_points <= MAX_QUERY_POINTS);
    calls
}

#[test]
fn the_papers_law_asks_once_per_tracking_cycle() {
    let calls = calls_per_cycle(ControlLaw::Ours, 12, 3, 7, 9);
    let expected: Vec<usize> = (0..12).map(|k| usize::from(k >= 3 && k != 7 && k != 9)).collect();
    assert_eq!(calls, expected);
}

#[test]
fn the_baselines_never_ask() {
    for law in [ControlLaw::Pij, ControlLaw::Vs] {
        assert_eq!(calls_per_cycle(law, 12, 3, 7, 9), vec![0; 12], "{law:?}");
    }
}
