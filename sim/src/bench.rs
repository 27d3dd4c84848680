//! `rgc bench`: the paper's experiments (§4–5) as simulated trials, summarised as its
//! Tables 1–3 with the paper's numbers beside ours.
//!
//! - Table 2 (§5.1): ours against the PIJ and VS baselines on linear target paths at 2, 5,
//!   8 and 11 m/min and curved paths at 5 m/min, perfect sensing, success = the grasp
//!   trigger fires with the tool within 2.5 cm and 0.3 rad (gripper closure not
//!   simulated, as in the paper). Path length, effort and time are averaged over all
//!   trials "considering the actual value for successful executions, and the worst value
//!   among all methods for failures".
//! - Table 3 (§5.1): the conveyor at 3, 5 and 8 m/min with perception at 30, 15, 10 and
//!   5 Hz. A detector that runs at f Hz delivers each result 1/f after its image (the
//!   grasp synthesis takes its period), so the latency is 1/f.
//! - Table 1 (§5): the three tasks in their conditions, and each with an obstacle (§4.4).
//!
//! A trial is a pure function of its parameters and seed, and trials run in parallel
//! (rayon) but are collected in plan order: the results do not depend on the number of
//! threads.

use std::fmt::Write as _;

use rayon::prelude::*;
use reactive_grasp::controller::ControllerConfig;
use serde::Serialize;

use crate::bar_plot::{BarChart, BarSeries};
use crate::method::Method;
use crate::rng::Rng;
use crate::scenario::{ScenarioKind, ScenarioParams};
use crate::simulate::{RunResult, SimOptions, default_config_for, run};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TableId {
    Table1,
    Table2,
    Table3,
}

impl TableId {
    pub const ALL: [TableId; 3] = [TableId::Table1, TableId::Table2, TableId::Table3];

    pub fn name(self) -> &'static str {
        match self {
            TableId::Table1 => "table1",
            TableId::Table2 => "table2",
            TableId::Table3 => "table3",
        }
    }

    fn number(self) -> u64 {
        match self {
            TableId::Table1 => 1,
            TableId::Table2 => 2,
            TableId::Table3 => 3,
        }
    }
}

/// What a table row is about. `None` fields do not apply to the row's table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Conditions {
    pub table: TableId,
    pub method: Method,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub task: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub condition: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_speed_m_min: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub perception_hz: Option<f64>,
}

/// The paper's numbers for a row, where it gives them.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PaperValues {
    pub success_pct: Option<f64>,
    pub path_length_m: Option<f64>,
    pub effort_rad: Option<f64>,
    pub time_s: Option<f64>,
}

/// One planned trial.
#[derive(Debug, Clone)]
pub struct Trial {
    /// Index of its cell (a row of trials) in [`Plan::cells`].
    pub cell: usize,
    /// Index within the cell; trials of different methods with the same `group` and
    /// `index` run the same scenario.
    pub index: usize,
    pub params: ScenarioParams,
    pub options: SimOptions,
    /// What varies between the trials of the cell (pauses, offsets, yaw, speeds).
    pub detail: String,
}

/// A row of trials: one method in one condition.
#[derive(Debug, Clone)]
pub struct Cell {
    pub conditions: Conditions,
    pub paper: PaperValues,
    /// Cells of different methods with the same group run the same scenarios.
    pub group: usize,
}

#[derive(Debug, Clone)]
pub struct Plan {
    pub table: TableId,
    pub cells: Vec<Cell>,
    pub trials: Vec<Trial>,
}

/// The outcome of one trial, one line of the CSV.
#[derive(Debug, Clone, Serialize)]
pub struct TrialOutcome {
    #[serde(flatten)]
    pub conditions: Conditions,
    pub trial: usize,
    pub seed: u64,
    pub detail: String,
    pub success: bool,
    pub time_s: f64,
    pub path_length_m: f64,
    pub effort_rad: f64,
    pub final_position_error_m: f64,
    pub final_orientation_error_rad: f64,
    /// Smallest tool–obstacle clearance (None without an obstacle).
    pub min_clearance_m: Option<f64>,
    pub limit_violations: u64,
    pub failure: Option<&'static str>,
    #[serde(skip)]
    cell: usize,
    #[serde(skip)]
    group: usize,
}

/// A row of a table, as `--json` prints it.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    #[serde(flatten)]
    pub conditions: Conditions,
    pub trials: usize,
    pub successes: usize,
    pub success_pct: f64,
    pub fail_pct: f64,
    /// Averages (Table 2's rule there, over the successes elsewhere; None without any).
    pub path_length_m: Option<f64>,
    pub effort_rad: Option<f64>,
    pub time_s: Option<f64>,
    /// Samples over a Franka limit, summed over the trials (must be 0).
    pub limit_violations: u64,
    /// Smallest tool–obstacle clearance over the trials (None without an obstacle).
    pub min_clearance_m: Option<f64>,
    pub paper: PaperValues,
}

/// The result of one table.
#[derive(Debug, Clone)]
pub struct TableRun {
    pub table: TableId,
    pub rows: Vec<Row>,
    pub trials: Vec<TrialOutcome>,
}

/// Trial counts: the paper's per row unless `trials` overrides them all.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchOptions {
    pub trials: Option<usize>,
    pub seed: u64,
    /// The paper's law: no target prediction and no acceleration feed-forward
    /// (`target_prediction_max_s = 0`, `acceleration_feedforward = false`), for every method.
    pub paper_law: bool,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self { trials: None, seed: 1, paper_law: false }
    }
}

const TABLE2_PAPER: [(Method, PaperValues); 3] = [
    (
        Method::Ours,
        PaperValues {
            success_pct: Some(72.727),
            path_length_m: Some(1.446),
            effort_rad: Some(6.450),
            time_s: Some(7.339),
        },
    ),
    (
        Method::Pij,
        PaperValues {
            success_pct: Some(45.455),
            path_length_m: Some(1.599),
            effort_rad: Some(7.131),
            time_s: Some(9.321),
        },
    ),
    (
        Method::Vs,
        PaperValues {
            success_pct: Some(45.455),
            path_length_m: Some(1.595),
            effort_rad: Some(7.100),
            time_s: Some(8.800),
        },
    ),
];

/// Table 2's conditions: (kind, condition name, speed).
const TABLE2_CONDITIONS: [(ScenarioKind, &str, f64); 5] = [
    (ScenarioKind::Linear, "linear", 2.0),
    (ScenarioKind::Linear, "linear", 5.0),
    (ScenarioKind::Linear, "linear", 8.0),
    (ScenarioKind::Linear, "linear", 11.0),
    (ScenarioKind::Curve, "curve", 5.0),
];

pub const TABLE3_SPEEDS_M_MIN: [f64; 3] = [3.0, 5.0, 8.0];
pub const TABLE3_RATES_HZ: [f64; 4] = [30.0, 15.0, 10.0, 5.0];
const TABLE3_PAPER_PCT: [[f64; 4]; 3] =
    [[100.0, 100.0, 100.0, 70.0], [100.0, 100.0, 30.0, 0.0], [100.0, 100.0, 0.0, 0.0]];

/// Object yaws of Task 1's perturbations (§5), relative to the nominal pose.
pub const TABLE1_YAWS_DEG: [f64; 5] = [-45.0, 30.0, 60.0, 90.0, 135.0];

/// The seed of trial `index` of condition `group` of `table`: shared by the methods.
fn trial_seed(base: u64, table: TableId, group: usize, index: usize) -> u64 {
    base.wrapping_mul(1_000_003).wrapping_add(table.number() * 100_000 + group as u64 * 1_000 + index as u64)
}

fn options_for(kind: ScenarioKind, method: Method, opts: &BenchOptions) -> SimOptions {
    let mut config: ControllerConfig = default_config_for(kind);
    if opts.paper_law {
        config.target_prediction_max_s = 0.0;
        config.acceleration_feedforward = false;
    }
    SimOptions { record_trace: false, config, method }
}

/// The trials of `table`.
pub fn plan(table: TableId, opts: &BenchOptions) -> Plan {
    match table {
        TableId::Table1 => plan_table1(opts),
        TableId::Table2 => plan_table2(opts),
        TableId::Table3 => plan_table3(opts),
    }
}

fn plan_table2(opts: &BenchOptions) -> Plan {
    let n = opts.trials.unwrap_or(10);
    let mut p = Plan { table: TableId::Table2, cells: Vec::new(), trials: Vec::new() };
    for method in Method::ALL {
        for (group, &(kind, name, speed)) in TABLE2_CONDITIONS.iter().enumerate() {
            let cell = p.cells.len();
            p.cells.push(Cell {
                conditions: Conditions {
                    table: TableId::Table2,
                    method,
                    task: None,
                    condition: Some(name),
                    target_speed_m_min: Some(speed),
                    perception_hz: None,
                },
                paper: PaperValues::default(),
                group,
            });
            for index in 0..n {
                let mut params = ScenarioParams::new(kind);
                params.draw_grasp_yaw = true;
                params.seed = trial_seed(opts.seed, TableId::Table2, group, index);
                params.target_speed_m_min = speed;
                params.path_variation = true;
                params.start_posture_jitter_rad = 0.25;
                // Perfect sensing: the true pose at every planner cycle, no latency.
                params.perception_hz = 1000.0;
                params.latency_ms = 0.0;
                params.position_noise_m = 0.0;
                params.orientation_noise_rad = 0.0;
                // "The closing of the gripper has not been considered".
                params.gripper_close_s = 0.0;
                let options = options_for(kind, method, opts);
                p.trials.push(Trial { cell, index, params, options, detail: String::new() });
            }
        }
    }
    p
}

fn plan_table3(opts: &BenchOptions) -> Plan {
    let n = opts.trials.unwrap_or(10);
    let mut p = Plan { table: TableId::Table3, cells: Vec::new(), trials: Vec::new() };
    for method in Method::ALL {
        for (si, &speed) in TABLE3_SPEEDS_M_MIN.iter().enumerate() {
            for (ri, &rate) in TABLE3_RATES_HZ.iter().enumerate() {
                let group = si * TABLE3_RATES_HZ.len() + ri;
                let cell = p.cells.len();
                let paper = if method == Method::Ours {
                    PaperValues { success_pct: Some(TABLE3_PAPER_PCT[si][ri]), ..Default::default() }
                } else {
                    PaperValues::default()
                };
                p.cells.push(Cell {
                    conditions: Conditions {
                        table: TableId::Table3,
                        method,
                        task: Some("task1"),
                        condition: None,
                        target_speed_m_min: Some(speed),
                        perception_hz: Some(rate),
                    },
                    paper,
                    group,
                });
                for index in 0..n {
                    let mut params = ScenarioParams::new(ScenarioKind::Conveyor);
                    params.draw_grasp_yaw = true;
                    // The same object and noise at every rate of a speed.
                    params.seed = trial_seed(opts.seed, TableId::Table3, si, index);
                    params.target_speed_m_min = speed;
                    params.perception_hz = rate;
                    params.latency_ms = 1000.0 / rate;
                    let options = options_for(ScenarioKind::Conveyor, method, opts);
                    p.trials.push(Trial { cell, index, params, options, detail: String::new() });
                }
            }
        }
    }
    p
}

/// Table 1's rows: (task, condition, kind, default trials, paper).
const TABLE1_ROWS: [(&str, &str, ScenarioKind, usize, PaperValues); 8] = [
    ("task1", "nominal", ScenarioKind::Conveyor, 15, paper1(93.33, 4.65, 1.57)),
    ("task1", "perturbations", ScenarioKind::Conveyor, 30, paper1(90.00, 5.31, 2.01)),
    ("task1", "velocities", ScenarioKind::Conveyor, 15, paper1(93.33, 3.42, 2.25)),
    ("task2", "nominal", ScenarioKind::Tabletop, 30, paper1(93.33, 8.35, 1.30)),
    ("task3", "nominal", ScenarioKind::Handover, 35, paper1(94.28, 12.24, 0.13)),
    // §5: "the experiments have been repeated 10 times per task. Only one failure has
    // been registered with the conveyor experiments" (no times or efforts given).
    ("task1", "obstacle", ScenarioKind::Conveyor, 10, paper_success(90.0)),
    ("task2", "obstacle", ScenarioKind::Tabletop, 10, paper_success(100.0)),
    ("task3", "obstacle", ScenarioKind::Handover, 10, paper_success(100.0)),
];

const fn paper1(success_pct: f64, time_s: f64, effort_rad: f64) -> PaperValues {
    PaperValues {
        success_pct: Some(success_pct),
        path_length_m: None,
        effort_rad: Some(effort_rad),
        time_s: Some(time_s),
    }
}

const fn paper_success(success_pct: f64) -> PaperValues {
    PaperValues { success_pct: Some(success_pct), path_length_m: None, effort_rad: None, time_s: None }
}

fn plan_table1(opts: &BenchOptions) -> Plan {
    let mut p = Plan { table: TableId::Table1, cells: Vec::new(), trials: Vec::new() };
    for (group, &(task, condition, kind, default_n, paper)) in TABLE1_ROWS.iter().enumerate() {
        let cell = p.cells.len();
        let speed = (kind == ScenarioKind::Conveyor && condition != "velocities").then_some(5.0);
        p.cells.push(Cell {
            conditions: Conditions {
                table: TableId::Table1,
                method: Method::Ours,
                task: Some(task),
                condition: Some(condition),
                target_speed_m_min: speed,
                perception_hz: None,
            },
            paper,
            group,
        });
        for index in 0..opts.trials.unwrap_or(default_n) {
            let mut params = ScenarioParams::new(kind);
            params.draw_grasp_yaw = true;
            params.seed = trial_seed(opts.seed, TableId::Table1, group, index);
            params.obstacle = condition == "obstacle";
            let detail = match condition {
                "perturbations" => perturb(&mut params, index),
                "velocities" => vary_speed(&mut params, index),
                _ => String::new(),
            };
            let options = options_for(kind, Method::Ours, opts);
            p.trials.push(Trial { cell, index, params, options, detail });
        }
    }
    p
}

/// Task 1's perturbations (§5 (ii)): a third of the trials pause and restart the belt,
/// a third start the object within 30 cm of the nominal position, a third turn it by the
/// paper's yaws.
fn perturb(params: &mut ScenarioParams, index: usize) -> String {
    let mut rng = Rng::new(params.seed ^ 0x9E37_79B9_7F4A_7C15);
    match index % 3 {
        0 => {
            let n = 1 + (rng.uniform() * 3.0) as usize;
            let mut t = rng.range(0.3, 1.0);
            for _ in 0..n.min(3) {
                let d = rng.range(0.5, 2.0);
                params.pauses.push((t, d));
                t += d + rng.range(0.3, 1.0);
            }
            let list: Vec<String> = params.pauses.iter().map(|(s, d)| format!("{s:.2}+{d:.2}s")).collect();
            format!("pauses {}", list.join(" "))
        }
        1 => {
            params.start_offset_m = rng.range(-0.3, 0.3);
            format!("start offset {:+.3} m", params.start_offset_m)
        }
        _ => {
            let yaw = TABLE1_YAWS_DEG[(index / 3) % TABLE1_YAWS_DEG.len()];
            params.object_yaw_rad = yaw.to_radians();
            format!("yaw {yaw:+.0} deg")
        }
    }
}

/// Task 1 on conveyor b (§5 (iii)): other constant speeds and speeds changed on the fly,
/// with the object placed across the belt and along it.
fn vary_speed(params: &mut ScenarioParams, index: usize) -> String {
    const CONSTANT_M_MIN: [f64; 5] = [2.0, 3.0, 8.0, 10.0, 12.0];
    let mut rng = Rng::new(params.seed ^ 0xD1B5_4A32_D192_ED03);
    params.lateral_offset_m = rng.range(-0.1, 0.1);
    params.start_offset_m = rng.range(-0.1, 0.1);
    let place = format!("across {:+.3} m, along {:+.3} m", params.lateral_offset_m, params.start_offset_m);
    if index % 3 == 1 {
        // Dynamic: the speed is changed twice, each over a 0.5 s ramp.
        let v0 = rng.range(2.0, 6.0);
        let (t1, v1) = (rng.range(0.8, 1.5), rng.range(2.0, 10.0));
        let (t2, v2) = (t1 + rng.range(0.8, 1.5), rng.range(2.0, 10.0));
        params.target_speed_m_min = v0;
        params.speed_profile = vec![(0.0, v0), (t1, v0), (t1 + 0.5, v1), (t2, v1), (t2 + 0.5, v2)];
        format!("speed {v0:.1} -> {v1:.1} at {t1:.2} s -> {v2:.1} m/min at {t2:.2} s, {place}")
    } else {
        let v = CONSTANT_M_MIN[(index / 3) % CONSTANT_M_MIN.len()];
        params.target_speed_m_min = v;
        format!("speed {v:.0} m/min, {place}")
    }
}

/// Runs the trials in parallel, calling `done` after each; results in plan order.
pub fn run_plan(plan: &Plan, done: &(dyn Fn() + Sync)) -> Vec<TrialOutcome> {
    plan.trials
        .par_iter()
        .map(|t| {
            let r = run(&t.params, &t.options);
            done();
            outcome(plan, t, &r)
        })
        .collect()
}

fn outcome(plan: &Plan, t: &Trial, r: &RunResult) -> TrialOutcome {
    let cell = &plan.cells[t.cell];
    TrialOutcome {
        conditions: cell.conditions.clone(),
        trial: t.index,
        seed: t.params.seed,
        detail: t.detail.clone(),
        success: r.success,
        time_s: r.time_s,
        path_length_m: r.path_length_m,
        effort_rad: r.effort_rad,
        final_position_error_m: r.final_position_error_m,
        final_orientation_error_rad: r.final_orientation_error_rad,
        min_clearance_m: r.min_clearance_m.is_finite().then_some(r.min_clearance_m),
        limit_violations: r.limit_violations.total(),
        failure: r.failure,
        cell: t.cell,
        group: cell.group,
    }
}

/// Runs `table` and summarises it.
pub fn run_table(table: TableId, opts: &BenchOptions, done: &(dyn Fn() + Sync)) -> TableRun {
    let plan = plan(table, opts);
    let trials = run_plan(&plan, done);
    let rows = summarize(&plan, &trials);
    TableRun { table, rows, trials }
}

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0usize);
    for v in values {
        sum += v;
        n += 1;
    }
    (n > 0).then(|| sum / n as f64)
}

/// The rows of a table from its trials. Table 2 also gets one row per method over all
/// its conditions (the paper's rows), first.
pub fn summarize(plan: &Plan, trials: &[TrialOutcome]) -> Vec<Row> {
    let table2 = plan.table == TableId::Table2;
    let mut rows = Vec::new();
    if table2 {
        for (method, paper) in TABLE2_PAPER {
            let members: Vec<&TrialOutcome> = trials.iter().filter(|t| t.conditions.method == method).collect();
            let conditions = Conditions {
                table: TableId::Table2,
                method,
                task: None,
                condition: Some("all"),
                target_speed_m_min: None,
                perception_hz: None,
            };
            rows.push(row(conditions, paper, &members, Some(trials)));
        }
    }
    for (i, cell) in plan.cells.iter().enumerate() {
        let members: Vec<&TrialOutcome> = trials.iter().filter(|t| t.cell == i).collect();
        rows.push(row(cell.conditions.clone(), cell.paper, &members, table2.then_some(trials)));
    }
    rows
}

/// One row over `members`. With `worst_of` (Table 2), a failed trial counts with the
/// worst value among all methods' runs of the same scenario; otherwise the averages are
/// over the successes.
fn row(
    conditions: Conditions,
    paper: PaperValues,
    members: &[&TrialOutcome],
    worst_of: Option<&[TrialOutcome]>,
) -> Row {
    let n = members.len();
    let successes = members.iter().filter(|t| t.success).count();
    let metric = |f: fn(&TrialOutcome) -> f64| -> Option<f64> {
        match worst_of {
            Some(all) => mean(members.iter().map(|t| {
                if t.success {
                    f(t)
                } else {
                    all.iter().filter(|o| o.group == t.group && o.trial == t.trial).map(f).fold(f(t), f64::max)
                }
            })),
            None => mean(members.iter().filter(|t| t.success).map(|t| f(t))),
        }
    };
    let pct = |k: usize| if n == 0 { 0.0 } else { 100.0 * k as f64 / n as f64 };
    Row {
        conditions,
        trials: n,
        successes,
        success_pct: pct(successes),
        fail_pct: pct(n - successes),
        path_length_m: metric(|t| t.path_length_m),
        effort_rad: metric(|t| t.effort_rad),
        time_s: metric(|t| t.time_s),
        limit_violations: members.iter().map(|t| t.limit_violations).sum(),
        min_clearance_m: members.iter().filter_map(|t| t.min_clearance_m).reduce(f64::min),
        paper,
    }
}

fn num(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) => format!("{x:.digits$}"),
        None => "–".to_string(),
    }
}

/// "ours (paper)" in one cell.
fn beside(ours: Option<f64>, paper: Option<f64>, digits: usize) -> String {
    match paper {
        Some(p) => format!("{} ({})", num(ours, digits), num(Some(p), digits)),
        None => num(ours, digits),
    }
}

fn speed_label(v: Option<f64>) -> String {
    v.map_or("varied".to_string(), |s| format!("{s} m/min"))
}

/// The table as Markdown: ours, with the paper's value in brackets where it gives one.
pub fn markdown(run: &TableRun, opts: &BenchOptions) -> String {
    let mut s = String::new();
    let trials = opts.trials.map_or("the paper's counts".to_string(), |n| n.to_string());
    let law = if opts.paper_law { " --paper-law" } else { "" };
    let cmd = format!(
        "rgc bench {}{law} --seed {}{}",
        run.table.name(),
        opts.seed,
        opts.trials.map_or(String::new(), |n| format!(" --trials {n}"))
    );
    match run.table {
        TableId::Table2 => {
            let _ = writeln!(s, "## Table 2 — controller comparison (simulation, perfect sensing)\n");
            let _ = writeln!(
                s,
                "Values: this simulation (the paper's in brackets). Trials per condition: {trials}. `{cmd}`\n"
            );
            let _ = writeln!(
                s,
                "| Method | Condition | Trials | Succ. [%] | Fails [%] | Cart. path [m] | Effort [rad] | Time [s] | Limit violations |"
            );
            let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|---:|");
            for r in &run.rows {
                let cond = match r.conditions.condition {
                    Some("all") => "all".to_string(),
                    Some(c) => format!("{c} {}", speed_label(r.conditions.target_speed_m_min)),
                    None => String::new(),
                };
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    r.conditions.method.label(),
                    cond,
                    r.trials,
                    beside(Some(r.success_pct), r.paper.success_pct, 1),
                    beside(Some(r.fail_pct), r.paper.success_pct.map(|p| 100.0 - p), 1),
                    beside(r.path_length_m, r.paper.path_length_m, 3),
                    beside(r.effort_rad, r.paper.effort_rad, 3),
                    beside(r.time_s, r.paper.time_s, 3),
                    r.limit_violations
                );
            }
        }
        TableId::Table3 => {
            let _ = writeln!(s, "## Table 3 — perception rate (success %, conveyor)\n");
            let _ = writeln!(
                s,
                "Values: this simulation (the paper's in brackets, ours only). Trials per cell: {trials}; latency = 1/rate. `{cmd}`\n"
            );
            let _ = writeln!(s, "| Method | Speed | 30 Hz | 15 Hz | 10 Hz | 5 Hz | Limit violations |");
            let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|");
            for method in Method::ALL {
                for &speed in &TABLE3_SPEEDS_M_MIN {
                    let cells: Vec<&Row> = run
                        .rows
                        .iter()
                        .filter(|r| r.conditions.method == method && r.conditions.target_speed_m_min == Some(speed))
                        .collect();
                    if cells.is_empty() {
                        continue;
                    }
                    let mut line = format!("| {} | {speed} m/min |", method.label());
                    for &rate in &TABLE3_RATES_HZ {
                        let c = cells.iter().find(|r| r.conditions.perception_hz == Some(rate));
                        let v = c.map_or("–".to_string(), |r| beside(Some(r.success_pct), r.paper.success_pct, 0));
                        let _ = write!(line, " {v} |");
                    }
                    let _ = writeln!(s, "{line} {} |", cells.iter().map(|r| r.limit_violations).sum::<u64>());
                }
            }
        }
        TableId::Table1 => {
            let _ = writeln!(s, "## Table 1 — the three tasks (ours)\n");
            let _ = writeln!(s, "Values: this simulation (the paper's in brackets). Trials: {trials}. `{cmd}`\n");
            let _ = writeln!(
                s,
                "| Task | Condition | Trials | Succ. [%] | Avg time [s] | Effort [rad] | Cart. path [m] | Min clearance [m] | Limit violations |"
            );
            let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|---:|");
            for r in &run.rows {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    task_label(r.conditions.task),
                    r.conditions.condition.unwrap_or(""),
                    r.trials,
                    beside(Some(r.success_pct), r.paper.success_pct, 2),
                    beside(r.time_s, r.paper.time_s, 2),
                    beside(r.effort_rad, r.paper.effort_rad, 2),
                    num(r.path_length_m, 3),
                    num(r.min_clearance_m, 3),
                    r.limit_violations
                );
            }
        }
    }
    s
}

fn task_label(task: Option<&str>) -> &'static str {
    match task {
        Some("task1") => "1 conveyor",
        Some("task2") => "2 tabletop",
        Some("task3") => "3 handover",
        _ => "",
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

/// Every trial, one line each.
pub fn csv(run: &TableRun) -> String {
    let mut s = String::from(
        "table,method,task,condition,target_speed_m_min,perception_hz,trial,seed,detail,success,time_s,\
         path_length_m,effort_rad,final_position_error_m,final_orientation_error_rad,min_clearance_m,\
         limit_violations,failure\n",
    );
    for t in &run.trials {
        let c = &t.conditions;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            c.table.name(),
            c.method.name(),
            c.task.unwrap_or(""),
            c.condition.unwrap_or(""),
            opt(c.target_speed_m_min),
            opt(c.perception_hz),
            t.trial,
            t.seed,
            csv_field(&t.detail),
            t.success,
            t.time_s,
            t.path_length_m,
            t.effort_rad,
            t.final_position_error_m,
            t.final_orientation_error_rad,
            opt(t.min_clearance_m),
            t.limit_violations,
            csv_field(t.failure.unwrap_or(""))
        );
    }
    s
}

/// A row's conditions apart from the method: (task, condition, speed, rate).
type GroupKey<'a> = (Option<&'a str>, Option<&'a str>, Option<f64>, Option<f64>);

/// The figures of a table: (file stem, chart).
pub fn charts(run: &TableRun) -> Vec<(String, BarChart)> {
    let series_by_method = |groups: &[GroupKey<'_>], value: &dyn Fn(&Row) -> Option<f64>| -> Vec<BarSeries> {
        let mut out = Vec::new();
        for method in Method::ALL {
            let values: Vec<Option<f64>> = groups
                .iter()
                .map(|g| {
                    run.rows
                        .iter()
                        .find(|r| {
                            r.conditions.method == method
                                && (
                                    r.conditions.task,
                                    r.conditions.condition,
                                    r.conditions.target_speed_m_min,
                                    r.conditions.perception_hz,
                                ) == *g
                        })
                        .and_then(value)
                })
                .collect();
            if values.iter().any(Option::is_some) {
                out.push(BarSeries { name: method.label().to_string(), values });
            }
        }
        out
    };
    let key = |r: &Row| {
        (r.conditions.task, r.conditions.condition, r.conditions.target_speed_m_min, r.conditions.perception_hz)
    };
    // The paper's value for ours beside the simulated ones, where it gives one.
    let with_paper =
        |mut series: Vec<BarSeries>, groups: &[GroupKey<'_>], value: &dyn Fn(&PaperValues) -> Option<f64>| {
            let values: Vec<Option<f64>> = groups
                .iter()
                .map(|g| {
                    run.rows
                        .iter()
                        .find(|r| r.conditions.method == Method::Ours && key(r) == *g)
                        .and_then(|r| value(&r.paper))
                })
                .collect();
            if values.iter().any(Option::is_some) {
                series.push(BarSeries { name: "paper (ours)".to_string(), values });
            }
            series
        };
    let mut groups = Vec::new();
    for r in &run.rows {
        if !groups.contains(&key(r)) {
            groups.push(key(r));
        }
    }
    let label = |g: &GroupKey<'_>| -> String {
        match run.table {
            TableId::Table2 => match g.1 {
                Some("all") => "all".to_string(),
                Some(c) => format!("{c} {}", speed_label(g.2)),
                None => String::new(),
            },
            TableId::Table3 => format!("{} m/min {} Hz", g.2.unwrap_or(0.0), g.3.unwrap_or(0.0)),
            TableId::Table1 => format!("{} {}", task_label(g.0), g.1.unwrap_or("")),
        }
    };
    let names: Vec<String> = groups.iter().map(label).collect();
    let name = run.table.name();
    let mut charts = vec![(
        format!("{name}_success"),
        BarChart {
            title: format!("{} — success", name.replace("table", "Table ")),
            y_label: "success [%]".to_string(),
            y_max: Some(110.0),
            groups: names.clone(),
            series: with_paper(series_by_method(&groups, &|r| Some(r.success_pct)), &groups, &|p| p.success_pct),
        },
    )];
    if run.table != TableId::Table3 {
        charts.push((
            format!("{name}_time"),
            BarChart {
                title: format!("{} — time", name.replace("table", "Table ")),
                y_label: "time [s]".to_string(),
                y_max: None,
                groups: names,
                series: with_paper(series_by_method(&groups, &|r| r.time_s), &groups, &|p| p.time_s),
            },
        ));
    }
    charts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plans_have_the_paper_trial_counts_and_shared_scenarios() {
        let o = BenchOptions::default();
        let t1 = plan(TableId::Table1, &o);
        let counts: Vec<usize> =
            (0..t1.cells.len()).map(|c| t1.trials.iter().filter(|t| t.cell == c).count()).collect();
        assert_eq!(counts, [15, 30, 15, 30, 35, 10, 10, 10]);
        let t2 = plan(TableId::Table2, &o);
        assert_eq!(t2.cells.len(), 15);
        assert_eq!(t2.trials.len(), 150);
        let t3 = plan(TableId::Table3, &o);
        assert_eq!(t3.trials.len(), 3 * 12 * 10);
        // Every method runs the same scenario for the same (group, index).
        for p in [&t2, &t3] {
            for a in &p.trials {
                for b in
                    p.trials.iter().filter(|b| p.cells[b.cell].group == p.cells[a.cell].group && b.index == a.index)
                {
                    assert_eq!(a.params, b.params);
                }
            }
        }
        // Table 3: the rates of one speed share the object and noise (seed).
        let seeds: Vec<u64> = t3.trials.iter().filter(|t| t.cell < 4 && t.index == 0).map(|t| t.params.seed).collect();
        assert!(seeds.windows(2).all(|w| w[0] == w[1]) && seeds.len() == 4);
        // Distinct scenarios otherwise.
        let mut all: Vec<u64> = t1.trials.iter().map(|t| t.params.seed).collect();
        all.sort();
        all.dedup();
        assert_eq!(all.len(), t1.trials.len());
    }

    #[test]
    fn task1_perturbations_split_into_pauses_offsets_and_the_paper_yaws() {
        let t1 = plan(TableId::Table1, &BenchOptions::default());
        let pert: Vec<&Trial> = t1.trials.iter().filter(|t| t.cell == 1).collect();
        assert_eq!(pert.iter().filter(|t| !t.params.pauses.is_empty()).count(), 10);
        assert_eq!(pert.iter().filter(|t| t.params.start_offset_m != 0.0).count(), 10);
        assert!(pert.iter().all(|t| t.params.start_offset_m.abs() <= 0.3));
        let mut yaws: Vec<f64> = pert
            .iter()
            .filter(|t| t.params.object_yaw_rad != 0.0)
            .map(|t| t.params.object_yaw_rad.to_degrees())
            .collect();
        yaws.sort_by(f64::total_cmp);
        yaws.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        assert_eq!(yaws.len(), 5);
        for (y, p) in yaws.iter().zip([-45.0, 30.0, 60.0, 90.0, 135.0]) {
            assert!((y - p).abs() < 1e-9);
        }
        // Pauses never overlap.
        for t in &pert {
            for w in t.params.pauses.windows(2) {
                assert!(w[0].0 + w[0].1 < w[1].0);
            }
        }
    }

    fn fake(plan: &Plan, cell: usize, index: usize, success: bool, time_s: f64) -> TrialOutcome {
        TrialOutcome {
            conditions: plan.cells[cell].conditions.clone(),
            trial: index,
            seed: 0,
            detail: String::new(),
            success,
            time_s,
            path_length_m: time_s / 10.0,
            effort_rad: time_s * 2.0,
            final_position_error_m: 0.0,
            final_orientation_error_rad: 0.0,
            min_clearance_m: None,
            limit_violations: 0,
            failure: None,
            cell,
            group: plan.cells[cell].group,
        }
    }

    /// §5.1: "the actual value for successful executions, and the worst value among all
    /// methods for failures", checked by hand on one condition with two trials.
    #[test]
    fn table2_failures_count_with_the_worst_value_among_methods() {
        let o = BenchOptions { trials: Some(2), ..Default::default() };
        let p = plan(TableId::Table2, &o);
        // Cells 0, 5, 10 are ours, PIJ, VS on the first condition.
        let (ours, pij, vs) = (0, 5, 10);
        let trials = vec![
            fake(&p, ours, 0, true, 3.0),
            fake(&p, ours, 1, false, 4.0),
            fake(&p, pij, 0, false, 10.0),
            fake(&p, pij, 1, true, 5.0),
            fake(&p, vs, 0, false, 12.0),
            fake(&p, vs, 1, true, 6.0),
        ];
        let rows = summarize(&p, &trials);
        let find = |m: Method, cond: &str| {
            rows.iter().find(|r| r.conditions.method == m && r.conditions.condition == Some(cond)).unwrap()
        };
        // Ours: 3 (own) and max(4, 5, 6) = 6 for the failure.
        let r = find(Method::Ours, "linear");
        assert_eq!((r.trials, r.successes), (2, 1));
        assert!((r.time_s.unwrap() - 4.5).abs() < 1e-12);
        assert!((r.effort_rad.unwrap() - 9.0).abs() < 1e-12);
        // PIJ: max(10, 3, 12) = 12 and 5.
        assert!((find(Method::Pij, "linear").time_s.unwrap() - 8.5).abs() < 1e-12);
        // VS: 12 (its own is the worst) and 6.
        assert!((find(Method::Vs, "linear").time_s.unwrap() - 9.0).abs() < 1e-12);
        // The per-method rows come first and carry the paper's numbers.
        assert_eq!(rows[0].conditions.condition, Some("all"));
        assert_eq!(rows[0].paper.success_pct, Some(72.727));
        assert_eq!(rows[0].trials, 2);
        assert!((rows[0].success_pct - 50.0).abs() < 1e-12);
    }

    #[test]
    fn other_tables_average_over_the_successes() {
        let o = BenchOptions { trials: Some(3), ..Default::default() };
        let p = plan(TableId::Table3, &o);
        let trials = vec![fake(&p, 0, 0, true, 2.0), fake(&p, 0, 1, true, 4.0), fake(&p, 0, 2, false, 60.0)];
        let rows = summarize(&p, &trials);
        assert_eq!(rows.len(), p.cells.len());
        assert!((rows[0].time_s.unwrap() - 3.0).abs() < 1e-12);
        assert!((rows[0].success_pct - 200.0 / 3.0).abs() < 1e-12);
        assert_eq!(rows[0].paper.success_pct, Some(100.0));
        assert_eq!(rows[1].trials, 0);
        assert_eq!(rows[1].time_s, None);
    }

    /// The same results on one thread as on several: trials are pure and collected in
    /// plan order.
    #[test]
    fn results_do_not_depend_on_the_number_of_threads() {
        let o = BenchOptions { trials: Some(1), ..Default::default() };
        let p = plan(TableId::Table2, &o);
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let trials = pool.install(|| run_plan(&p, &|| {}));
            serde_json::to_string(&summarize(&p, &trials)).unwrap()
                + &csv(&TableRun { table: p.table, rows: vec![], trials })
        };
        assert_eq!(on(1), on(2));
    }

    #[test]
    fn markdown_and_csv_carry_every_row_and_trial() {
        let o = BenchOptions { trials: Some(1), ..Default::default() };
        let p = plan(TableId::Table1, &o);
        let trials: Vec<TrialOutcome> = (0..p.cells.len()).map(|c| fake(&p, c, 0, c % 2 == 0, 5.0)).collect();
        let run = TableRun { table: p.table, rows: summarize(&p, &trials), trials };
        let md = markdown(&run, &o);
        assert_eq!(md.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| Task")).count(), 8);
        assert!(md.contains("(93.33)") && md.contains("(12.24)") && md.contains("(0.13)"));
        assert!(md.contains("rgc bench table1 --seed 1 --trials 1"));
        let csv = csv(&run);
        let header = csv.lines().next().unwrap().split(',').count();
        assert_eq!(csv.lines().count(), 1 + 8);
        assert!(csv.lines().all(|l| l.split(',').count() == header));
        let charts = charts(&run);
        assert_eq!(charts.len(), 2);
        assert_eq!(charts[0].1.groups.len(), 8);
        // Ours, then the paper's values for ours.
        assert_eq!(charts[0].1.series.len(), 2);
        assert_eq!(charts[0].1.series[0].values[1], Some(0.0));
        assert_eq!(charts[0].1.series[1].name, "paper (ours)");
        assert_eq!(charts[0].1.series[1].values[0], Some(93.33));
        assert_eq!(charts[1].1.series[1].values[7], None);
    }
}
