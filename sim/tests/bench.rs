//! The evaluation suite at a fixed seed: the orderings the paper's tables argue (§5),
//! which a regression in the controller or in a baseline would break, and the safety
//! invariants every row must keep.

use rgc::bench::{BenchOptions, Row, TableId, run_table};
use rgc::method::Method;
use rgc::simulate::default_config_for;

fn rows(table: TableId, trials: usize) -> Vec<Row> {
    run_table(table, &BenchOptions { trials: Some(trials), seed: 1, paper_law: false }, &|| {}).rows
}

fn all_row(rows: &[Row], m: Method) -> &Row {
    rows.iter().find(|r| r.conditions.method == m && r.conditions.condition == Some("all")).unwrap()
}

/// Table 2: ours succeeds at least as often as either baseline, and the VS baseline's
/// per-axis caps (α_max/√3) cannot follow the 11 m/min path (0.18 m/s > 0.17 m/s along
/// one axis); no method's stream ever breaks a Franka limit (the shaping is shared).
#[test]
fn table2_ours_is_not_beaten_on_success_and_no_method_breaks_a_limit() {
    let rows = rows(TableId::Table2, 3);
    let (ours, pij, vs) = (all_row(&rows, Method::Ours), all_row(&rows, Method::Pij), all_row(&rows, Method::Vs));
    assert_eq!(ours.trials, 15);
    assert!(ours.success_pct >= pij.success_pct && ours.success_pct >= vs.success_pct, "{ours:?}\n{pij:?}\n{vs:?}");
    assert!(ours.success_pct >= 90.0, "ours {}", ours.success_pct);
    let vs_fast = rows
        .iter()
        .find(|r| {
            r.conditions.method == Method::Vs
                && r.conditions.condition == Some("linear")
                && r.conditions.target_speed_m_min == Some(11.0)
        })
        .unwrap();
    assert!(vs_fast.success_pct < 100.0, "{vs_fast:?}");
    for r in &rows {
        assert_eq!(r.limit_violations, 0, "{r:?}");
    }
}

/// Table 1: every task succeeds in most trials, and with the obstacle the tool never
/// comes closer to it than d_min (§3.7).
#[test]
fn table1_tasks_succeed_and_keep_clear_of_the_obstacle() {
    let rows = rows(TableId::Table1, 2);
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
/// it: no method's stream ever breaks a Franka limit, the tool never comes within d_min
/// of an obstacle, ours reproduces or beats every success rate the paper gives, and no
/// baseline succeeds more often than ours in Table 2.
#[test]
fn full_suite_reproduces_or_beats_the_paper_and_keeps_the_invariants() {
    let opts = BenchOptions::default();
    let d_min = default_config_for(rgc::scenario::ScenarioKind::Conveyor).d_min_m;
    let mut checked = 0;
    for table in TableId::ALL {
        let rows = run_table(table, &opts, &|| {}).rows;
        for r in &rows {
            assert_eq!(r.limit_violations, 0, "{r:?}");
            if let Some(c) = r.min_clearance_m {
                assert!(c >= d_min, "clearance {c} < d_min: {r:?}");
            }
            if let (Method::Ours, Some(p)) = (r.conditions.method, r.paper.success_pct) {
                assert!(r.success_pct >= p, "ours below the paper: {r:?}");
                checked += 1;
            }
        }
        if table == TableId::Table2 {
            let ours = all_row(&rows, Method::Ours).success_pct;
            assert!(ours >= all_row(&rows, Method::Pij).success_pct && ours >= all_row(&rows, Method::Vs).success_pct);
        }
    }
    // Table 1's 8 rows, Table 2's ours row, Table 3's 12 cells.
    assert_eq!(checked, 8 + 1 + 12);
}
