//! The evaluation suite at a fixed seed: the safety invariants every row of every table
//! must keep, whichever method it runs. Which method succeeds more often is a result,
//! reported in docs/RESULTS.md, never asserted here.

use rgc::bench::{BenchOptions, Row, TableId, plan, run_table};
use rgc::method::Method;
use rgc::simulate::default_config_for;

fn rows(table: TableId, trials: usize, methods: &[Method]) -> Vec<Row> {
    let opts = BenchOptions { trials: Some(trials), methods: methods.to_vec(), ..Default::default() };
    run_table(table, &opts, &|| {}).rows
}

fn all_row(rows: &[Row], m: Method) -> &Row {
    rows.iter().find(|r| r.conditions.method == m && r.conditions.condition == Some("all")).unwrap()
}

/// Table 2: every method runs the planned trials, and no method's stream ever breaks a
/// Franka limit (the shaping is shared).
#[test]
fn table2_runs_every_trial_and_no_method_breaks_a_limit() {
    let rows = rows(TableId::Table2, 3, &Method::ALL);
    for m in Method::ALL {
        assert_eq!(all_row(&rows, m).trials, 15, "{m:?}");
    }
    for r in &rows {
        assert_eq!(r.limit_violations, 0, "{r:?}");
    }
}

/// Table 1: every task succeeds in most trials, and with the obstacle the tool never
/// comes closer to it than d_min (§3.7).
#[test]
fn table1_tasks_succeed_and_keep_clear_of_the_obstacle() {
    let rows = rows(TableId::Table1, 2, &Method::BENCH_DEFAULT);
    let d_min = default_config_for(rgc::scenario::ScenarioKind::Conveyor).d_min_m;
    for r in &rows {
        assert_eq!(r.limit_violations, 0, "{r:?}");
        assert!(r.success_pct >= 50.0, "{r:?}");
        if r.conditions.condition == Some("obstacle") {
            let c = r.min_clearance_m.expect("the obstacle came near the tool");
            assert!(c >= d_min, "clearance {c} below d_min {d_min}: {r:?}");
        } else {
            assert!(r.min_clearance_m.is_none());
        }
    }
}

/// The whole suite at the paper's trial counts and seed 1, as docs/RESULTS.md reports
/// it: no method's stream ever breaks a Franka limit and the tool never comes within
/// d_min of an obstacle. How the rates compare with the paper's is in docs/RESULTS.md.
#[test]
fn full_suite_keeps_the_invariants() {
    let opts = BenchOptions::default();
    let d_min = default_config_for(rgc::scenario::ScenarioKind::Conveyor).d_min_m;
    for table in TableId::ALL {
        let rows = run_table(table, &opts, &|| {}).rows;
        assert!(!rows.is_empty(), "{table:?}");
        for r in &rows {
            assert_eq!(r.limit_violations, 0, "{r:?}");
            if let Some(c) = r.min_clearance_m {
                assert!(c >= d_min, "clearance {c} < d_min: {r:?}");
            }
            assert!(r.trials > 0 && (0.0..=100.0).contains(&r.success_pct), "{r:?}");
        }
    }
}

/// A method run alone meets the same scenarios as in the default run: every trial's scenario
/// (seed and conditions) depends on the table, the condition and the trial, never on the method.
#[test]
fn a_method_run_alone_gets_the_same_trials_as_in_the_default_run() {
    for table in [TableId::Table2, TableId::Table3] {
        let alone = BenchOptions { trials: Some(2), methods: vec![Method::PijOpenLoop], ..Default::default() };
        let default = BenchOptions { trials: Some(2), ..Default::default() };
        let (a, d) = (plan(table, &alone), plan(table, &default));
        assert_eq!(a.methods(), [Method::PijOpenLoop]);
        assert_eq!(d.methods(), Method::BENCH_DEFAULT);
        let ours: Vec<_> = d.trials.iter().filter(|t| d.cells[t.cell].conditions.method == Method::Ours).collect();
        assert_eq!(a.trials.len(), ours.len(), "{table:?}");
        for (x, y) in a.trials.iter().zip(ours) {
            assert_eq!(
                (x.index, x.params.seed, x.params.target_speed_m_min),
                (y.index, y.params.seed, y.params.target_speed_m_min)
            );
            assert_eq!(x.params.perception_hz, y.params.perception_hz);
            assert_eq!(x.options.method, Method::PijOpenLoop);
            assert_eq!(x.options.method.law(), reactive_grasp::config::ControlLaw::PijOpenLoop);
        }
    }
}
