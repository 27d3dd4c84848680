//! `rgc`: simulates one grasp trial of the reactive grasp controller on a Franka Panda
//! and reports the metrics of the paper's §5, as text or JSON, optionally with a figure.

use std::io::{self, IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use reactive_grasp::model::panda;
use rgc::bench::{self, BenchOptions, TableId};
use rgc::method::Method;
use rgc::scenario::{ScenarioKind, ScenarioParams};
use rgc::simulate::{RunResult, SimOptions, run};
use serde::Serialize;

const RUN_AFTER_HELP: &str = "\
Options not given keep the scenario's defaults (shown in brackets).

Exit status: 0 when the trial ran to its end, whether or not the grasp succeeded
(see `success` / the report); 2 for invalid arguments; 1 when the report or the
plot could not be written.

--json prints one JSON object: the metrics (scenario, success, time_s, grasp_event_s,
path_length_m, effort_rad (joint-space arc length), joint_travel_rad,
final_position_error_m, final_orientation_error_rad, min_clearance_m, stopped_for_obstacle, limit_violations{position,velocity,acceleration,
jerk}, peak_fraction_of_limit{velocity,acceleration,jerk}, deadline_s, failure, ...)
and `params`, the scenario parameters used. min_clearance_m is null without an obstacle
(it is infinite); grasp_event_s and failure are null when they do not apply.";

#[derive(Debug, Parser)]
#[command(name = "rgc", version, about = "Closed-loop simulator of the reactive_grasp controller on a Franka Panda")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate one grasp trial and report its metrics.
    #[command(after_help = RUN_AFTER_HELP)]
    Run(RunArgs),
    /// Run the paper's experiments (Tables 1–3) and the baselines, in parallel.
    #[command(after_help = BENCH_AFTER_HELP)]
    Bench(BenchArgs),
}

const BENCH_AFTER_HELP: &str = "\
Prints each table as Markdown (ours, the paper's value in brackets) and writes to DIR:
<table>.md, <table>_trials.csv (every trial), <table>_success.svg and (tables 1-2)
<table>_time.svg. --json prints {\"rows\": [...]} instead, one object per table row with
table, method (ours, pij, vs), the row's conditions (task, condition, target_speed_m_min,
perception_hz as they apply), trials, successes, success_pct, fail_pct, path_length_m,
effort_rad, time_s (null without a success), limit_violations, min_clearance_m (null
without an obstacle) and paper {success_pct, path_length_m, effort_rad, time_s}.

A progress bar is drawn on stderr when it is a terminal. The results do not depend on the
number of threads (RAYON_NUM_THREADS). Exit status: 0 when the tables were produced, 1
when a file could not be written, 2 for invalid arguments.";

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum TableChoice {
    Table1,
    Table2,
    Table3,
    All,
}

#[derive(Debug, Args)]
struct BenchArgs {
    /// Which table to reproduce.
    #[arg(value_enum)]
    table: TableChoice,

    /// Trials per row (default: the paper's counts; Table 2: 10 per condition).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=100_000))]
    trials: Option<u64>,

    /// Base seed of every trial's scenario and perception noise.
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,

    /// Directory for the Markdown tables, the CSVs and the plots (created if missing; the
    /// default is rgc-bench in the current directory; the run says where it wrote).
    #[arg(long, value_name = "DIR", default_value = "rgc-bench")]
    out: PathBuf,

    /// Print {"rows": [...]} instead of the Markdown tables.
    #[arg(long)]
    json: bool,

    /// Run with the paper's law: no target prediction and no acceleration feed-forward (target_prediction_max_s = 0, acceleration_feedforward = false).
    #[arg(long)]
    paper_law: bool,
}

/// The defaults the options fall back to (the same for every scenario kind).
fn defaults() -> ScenarioParams {
    ScenarioParams::new(ScenarioKind::Conveyor)
}

#[derive(Debug, Args)]
struct RunArgs {
    /// The scenario to simulate.
    #[arg(value_enum)]
    scenario: ScenarioKind,

    #[arg(long, value_name = "M_PER_MIN", value_parser = parse_non_negative, allow_negative_numbers = true,
          help = format!("Belt / path speed in m/min (conveyor, curve) [default: {}]", defaults().target_speed_m_min))]
    target_speed_m_min: Option<f64>,

    #[arg(long, value_name = "HZ", value_parser = parse_perception_rate, allow_negative_numbers = true,
          help = format!("Perception rate in Hz, in (0, 1000] [default: {}]", defaults().perception_hz))]
    perception_hz: Option<f64>,

    #[arg(long, value_name = "MS", value_parser = parse_non_negative, allow_negative_numbers = true,
          help = format!("Perception latency in ms [default: {}]", defaults().latency_ms))]
    latency_ms: Option<f64>,

    #[arg(long, value_name = "M", value_parser = parse_non_negative, allow_negative_numbers = true,
          help = format!("Standard deviation of the perceived position per axis, in m (the orientation noise keeps its default) [default: {}]", defaults().position_noise_m))]
    noise_m: Option<f64>,

    #[arg(long, value_name = "RAD", value_parser = parse_non_negative, allow_negative_numbers = true,
          help = format!("Standard deviation of the perceived orientation per axis, in rad [default: {}]", defaults().orientation_noise_rad))]
    orientation_noise_rad: Option<f64>,

    /// Perfect sensing (§5.1): no noise and no latency (overrides --noise-m, --orientation-noise-rad and --latency-ms).
    #[arg(long)]
    perfect_sensing: bool,

    #[arg(long, value_name = "SEED", allow_negative_numbers = true, help = format!("Seed of the perception noise and of the scenario's random motion [default: {}]", defaults().seed))]
    seed: Option<u64>,

    /// The pick phases with the kinematic hand: pre-grasp, descent, closure, lift, retry (the
    /// trial succeeds when the library reports the pick done).
    #[arg(long)]
    pick: bool,

    /// An obstacle (a sphere) appears on the path and later leaves.
    #[arg(long)]
    obstacle: bool,

    /// The control law: ours, or a baseline of §5.1 (pij, vs).
    #[arg(long, value_enum, default_value = "ours")]
    method: Method,

    #[arg(long, value_name = "MS", value_parser = parse_non_negative, allow_negative_numbers = true,
          help = format!("Time constant of the robot's joint-velocity tracking, in ms [default: {}]", defaults().robot_lag_s * 1e3))]
    robot_lag_ms: Option<f64>,

    /// Write a figure of the run (path from above, joint velocities and accelerations);
    /// the format follows the extension: .svg, or .png (needs a TrueType font: $RGC_FONT
    /// or the Debian package fonts-dejavu-core).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,

    /// Print one JSON object (the metrics and `params`) instead of the report;
    /// min_clearance_m is null without an obstacle.
    #[arg(long)]
    json: bool,
}

fn parse_number(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() { Ok(v) } else { Err(format!("`{s}` is not a finite number")) }
}

fn parse_non_negative(s: &str) -> Result<f64, String> {
    let v = parse_number(s)?;
    if v >= 0.0 { Ok(v) } else { Err(format!("must be >= 0 (got {v})")) }
}

fn parse_perception_rate(s: &str) -> Result<f64, String> {
    let v = parse_number(s)?;
    if v > 0.0 && v <= 1000.0 { Ok(v) } else { Err(format!("must be > 0 and <= 1000 Hz (got {v})")) }
}

impl RunArgs {
    /// The scenario: `ScenarioParams::new(kind)` with the given options applied.
    fn params(&self) -> ScenarioParams {
        let mut p = ScenarioParams::new(self.scenario);
        if let Some(v) = self.target_speed_m_min {
            p.target_speed_m_min = v;
        }
        if let Some(v) = self.perception_hz {
            p.perception_hz = v;
        }
        if let Some(v) = self.latency_ms {
            p.latency_ms = v;
        }
        if let Some(v) = self.noise_m {
            p.position_noise_m = v;
        }
        if let Some(v) = self.orientation_noise_rad {
            p.orientation_noise_rad = v;
        }
        if self.perfect_sensing {
            p.position_noise_m = 0.0;
            p.orientation_noise_rad = 0.0;
            p.latency_ms = 0.0;
        }
        if let Some(v) = self.seed {
            p.seed = v;
        }
        if let Some(v) = self.robot_lag_ms {
            p.robot_lag_s = v * 1e-3;
        }
        p.obstacle |= self.obstacle;
        p
    }
}

/// The `--json` object: the metrics, then the parameters.
#[derive(Serialize)]
struct JsonReport<'a> {
    #[serde(flatten)]
    result: &'a RunResult,
    params: &'a ScenarioParams,
}

fn json_report(result: &RunResult, params: &ScenarioParams) -> serde_json::Result<String> {
    serde_json::to_string_pretty(&JsonReport { result, params })
}

fn percent(fraction: f64) -> String {
    format!("{:.1} %", fraction * 100.0)
}

/// The human-readable report.
fn write_report(out: &mut impl Write, p: &ScenarioParams, r: &RunResult) -> io::Result<()> {
    let speed = match p.kind {
        ScenarioKind::Conveyor | ScenarioKind::Curve | ScenarioKind::Linear => {
            format!("speed {} m/min, ", p.target_speed_m_min)
        }
        ScenarioKind::Tabletop | ScenarioKind::Handover => String::new(),
    };
    writeln!(
        out,
        "rgc run {}: {speed}perception {} Hz, latency {} ms, noise {} mm, seed {}, robot lag {} ms{}",
        r.scenario,
        p.perception_hz,
        p.latency_ms,
        p.position_noise_m * 1e3,
        p.seed,
        p.robot_lag_s * 1e3,
        if p.obstacle { ", with obstacle" } else { "" }
    )?;
    match (r.success, r.failure) {
        (true, _) => writeln!(out, "  result             success")?,
        (false, reason) => writeln!(out, "  result             FAILURE: {}", reason.unwrap_or("unknown"))?,
    }
    if r.success {
        writeln!(out, "  time to grasp      {:.3} s (gripper closed; deadline {:.3} s)", r.time_s, r.deadline_s)?;
    } else {
        writeln!(out, "  trial ended at     {:.3} s (deadline {:.3} s)", r.time_s, r.deadline_s)?;
    }
    match r.grasp_event_s {
        Some(t) => writeln!(out, "  grasp event        {t:.3} s")?,
        None => writeln!(out, "  grasp event        none")?,
    }
    writeln!(out, "  path length        {:.3} m", r.path_length_m)?;
    writeln!(
        out,
        "  effort             {:.3} rad (joint-space arc length; joint travel {:.3} rad)",
        r.effort_rad, r.joint_travel_rad
    )?;
    writeln!(
        out,
        "  final error        {:.1} mm, {:.3} rad ({:.1} deg)",
        r.final_position_error_m * 1e3,
        r.final_orientation_error_rad,
        r.final_orientation_error_rad.to_degrees()
    )?;
    if r.min_clearance_m.is_finite() {
        writeln!(
            out,
            "  obstacle           min clearance {:.1} mm, stopped for it: {}",
            r.min_clearance_m * 1e3,
            if r.stopped_for_obstacle { "yes" } else { "no" }
        )?;
    } else if r.obstacle.is_some() {
        writeln!(out, "  obstacle           never close to the tool while present")?;
    } else {
        writeln!(out, "  obstacle           no obstacle")?;
    }
    let v = &r.limit_violations;
    writeln!(
        out,
        "  limit violations   position {}, velocity {}, acceleration {}, jerk {}",
        v.position, v.velocity, v.acceleration, v.jerk
    )?;
    let f = &r.peak_fraction_of_limit;
    writeln!(
        out,
        "  peak / limit       velocity {}, acceleration {}, jerk {}",
        percent(f.velocity),
        percent(f.acceleration),
        percent(f.jerk)
    )?;
    Ok(())
}

fn run_command(args: &RunArgs) -> ExitCode {
    let params = args.params();
    if let Some(path) = &args.plot {
        // Fail before simulating when the figure cannot be drawn at all.
        if let Err(e) = rgc::plot::check_output(path) {
            eprintln!("rgc: {e}");
            return ExitCode::FAILURE;
        }
    }
    let mut options =
        SimOptions { record_trace: args.plot.is_some(), method: args.method, ..SimOptions::for_scenario(params.kind) };
    options.config.pick_enabled = args.pick;
    let result = run(&params, &options);

    let mut code = ExitCode::SUCCESS;
    let stdout = io::stdout();
    let mut out = stdout.lock();
    let written = if args.json {
        match json_report(&result, &params) {
            Ok(s) => writeln!(out, "{s}"),
            Err(e) => Err(io::Error::other(e)),
        }
    } else {
        write_report(&mut out, &params, &result)
    };
    if let Err(e) = written.and_then(|()| out.flush()) {
        // A closed pipe (`rgc run … | head`) is the reader's choice: no message.
        if e.kind() != io::ErrorKind::BrokenPipe {
            eprintln!("rgc: cannot write the report: {e}");
        }
        code = ExitCode::FAILURE;
    }

    if let Some(path) = &args.plot {
        match rgc::plot::plot_run(&result, &panda().limits, path) {
            Ok(()) if !args.json => {
                if writeln!(out, "  plot               {}", path.display()).is_err() {
                    code = ExitCode::FAILURE;
                }
            }
            Ok(()) => {}
            Err(e) => {
                eprintln!("rgc: {e}");
                code = ExitCode::FAILURE;
            }
        }
    }
    code
}

fn bench_command(args: &BenchArgs) -> ExitCode {
    let opts = BenchOptions { trials: args.trials.map(|n| n as usize), seed: args.seed, paper_law: args.paper_law };
    let tables: Vec<TableId> = match args.table {
        TableChoice::Table1 => vec![TableId::Table1],
        TableChoice::Table2 => vec![TableId::Table2],
        TableChoice::Table3 => vec![TableId::Table3],
        TableChoice::All => TableId::ALL.to_vec(),
    };
    if let Err(e) = std::fs::create_dir_all(&args.out) {
        eprintln!("rgc: cannot create {}: {e}", args.out.display());
        return ExitCode::FAILURE;
    }
    let plans: Vec<_> = tables.iter().map(|&t| bench::plan(t, &opts)).collect();
    let total: usize = plans.iter().map(|p| p.trials.len()).sum();
    let bar = if io::stderr().is_terminal() {
        let bar = ProgressBar::new(total as u64);
        if let Ok(style) = ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} trials, {elapsed} (eta {eta})")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    } else {
        ProgressBar::hidden()
    };
    let started = std::time::Instant::now();
    let mut runs = Vec::new();
    for plan in &plans {
        bar.set_prefix(plan.table.name());
        let trials = bench::run_plan(plan, &|| bar.inc(1));
        let rows = bench::summarize(plan, &trials);
        runs.push(bench::TableRun { table: plan.table, rows, trials });
    }
    bar.finish_and_clear();
    eprintln!(
        "rgc bench: {total} trials in {:.1} s on {} threads",
        started.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );

    let mut code = ExitCode::SUCCESS;
    for run in &runs {
        let name = run.table.name();
        let mut write = |file: String, contents: &str| {
            let path = args.out.join(file);
            if let Err(e) = std::fs::write(&path, contents) {
                eprintln!("rgc: cannot write {}: {e}", path.display());
                code = ExitCode::FAILURE;
            }
        };
        write(format!("{name}.md"), &bench::markdown(run, &opts));
        write(format!("{name}_trials.csv"), &bench::csv(run));
        for (stem, chart) in bench::charts(run) {
            let path = args.out.join(format!("{stem}.svg"));
            if let Err(e) = rgc::bar_plot::plot_bars(&chart, &path) {
                eprintln!("rgc: {e}");
                code = ExitCode::FAILURE;
            }
        }
    }
    let stdout = io::stdout();
    let mut out = stdout.lock();
    let written = if args.json {
        #[derive(Serialize)]
        struct Rows<'a> {
            rows: Vec<&'a bench::Row>,
        }
        let rows = Rows { rows: runs.iter().flat_map(|r| r.rows.iter()).collect() };
        match serde_json::to_string_pretty(&rows) {
            Ok(s) => writeln!(out, "{s}"),
            Err(e) => Err(io::Error::other(e)),
        }
    } else {
        runs.iter().try_for_each(|r| writeln!(out, "{}", bench::markdown(r, &opts)))
    };
    if let Err(e) = written.and_then(|()| out.flush()) {
        if e.kind() != io::ErrorKind::BrokenPipe {
            eprintln!("rgc: cannot write the tables: {e}");
        }
        code = ExitCode::FAILURE;
    }
    if code == ExitCode::SUCCESS {
        let dir = std::path::absolute(&args.out).unwrap_or_else(|_| args.out.clone());
        eprintln!("rgc bench: tables, CSVs and plots written to {} (--out DIR to choose)", dir.display());
    }
    code
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match &cli.command {
        Command::Run(args) => run_command(args),
        Command::Bench(args) => bench_command(args),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::error::ErrorKind;

    fn run_args(argv: &[&str]) -> Result<RunArgs, clap::Error> {
        let cli = Cli::try_parse_from(std::iter::once("rgc").chain(argv.iter().copied()))?;
        match cli.command {
            Command::Run(args) => Ok(args),
            Command::Bench(_) => panic!("not a run"),
        }
    }

    fn bench_args(argv: &[&str]) -> Result<BenchArgs, clap::Error> {
        let cli = Cli::try_parse_from(std::iter::once("rgc").chain(argv.iter().copied()))?;
        match cli.command {
            Command::Bench(args) => Ok(args),
            Command::Run(_) => panic!("not a bench"),
        }
    }

    #[test]
    fn bench_arguments() {
        let a = bench_args(&["bench", "all"]).unwrap();
        assert_eq!((a.table, a.trials, a.seed, a.json, a.paper_law), (TableChoice::All, None, 1, false, false));
        assert_eq!(a.out, PathBuf::from("rgc-bench"));
        let a = bench_args(&["bench", "table3", "--trials", "4", "--seed", "9", "--out", "/tmp/x", "--json"]).unwrap();
        assert_eq!((a.table, a.trials, a.seed, a.json), (TableChoice::Table3, Some(4), 9, true));
        assert_eq!(a.out, PathBuf::from("/tmp/x"));
        assert_eq!(bench_args(&["bench", "table4"]).unwrap_err().kind(), ErrorKind::InvalidValue);
        assert_eq!(bench_args(&["bench", "all", "--trials", "0"]).unwrap_err().kind(), ErrorKind::ValueValidation);
        assert_eq!(bench_args(&["bench", "all", "--trials", "-3"]).unwrap_err().kind(), ErrorKind::UnknownArgument);
        assert_eq!(bench_args(&["bench"]).unwrap_err().kind(), ErrorKind::MissingRequiredArgument);
    }

    #[test]
    fn cli_is_well_formed() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }

    #[test]
    fn defaults_are_the_scenario_defaults() {
        let a = run_args(&["run", "conveyor"]).unwrap();
        assert_eq!(a.scenario, ScenarioKind::Conveyor);
        assert_eq!(
            (a.target_speed_m_min, a.perception_hz, a.latency_ms, a.noise_m, a.seed, a.robot_lag_ms),
            (None, None, None, None, None, None)
        );
        assert!(!a.obstacle && !a.json && a.plot.is_none());
        assert_eq!(a.params(), ScenarioParams::new(ScenarioKind::Conveyor));
        for (name, kind) in
            [("tabletop", ScenarioKind::Tabletop), ("handover", ScenarioKind::Handover), ("curve", ScenarioKind::Curve)]
        {
            assert_eq!(run_args(&["run", name]).unwrap().params(), ScenarioParams::new(kind));
        }
    }

    #[test]
    fn all_options() {
        let a = run_args(&[
            "run",
            "curve",
            "--target-speed-m-min",
            "7.5",
            "--perception-hz",
            "30",
            "--latency-ms",
            "45",
            "--noise-m",
            "0.002",
            "--seed",
            "42",
            "--obstacle",
            "--robot-lag-ms=12",
            "--plot",
            "out.svg",
            "--json",
        ])
        .unwrap();
        assert!(a.obstacle && a.json);
        assert_eq!(a.plot.as_deref(), Some(std::path::Path::new("out.svg")));
        let p = a.params();
        let mut expected = ScenarioParams::new(ScenarioKind::Curve);
        expected.target_speed_m_min = 7.5;
        expected.perception_hz = 30.0;
        expected.latency_ms = 45.0;
        expected.position_noise_m = 0.002;
        expected.seed = 42;
        expected.obstacle = true;
        expected.robot_lag_s = 0.012;
        assert_eq!(p, expected);
        // Zero is a valid speed, latency, noise and lag.
        let a = run_args(&[
            "run",
            "conveyor",
            "--target-speed-m-min",
            "0",
            "--latency-ms",
            "0",
            "--noise-m",
            "0",
            "--robot-lag-ms",
            "0",
        ])
        .unwrap();
        assert_eq!((a.params().target_speed_m_min, a.params().robot_lag_s), (0.0, 0.0));
        assert_eq!(run_args(&["run", "tabletop", "--perception-hz", "1000"]).unwrap().perception_hz, Some(1000.0));
    }

    #[test]
    fn rejects_invalid_values_with_usage_errors() {
        let e = run_args(&["run", "conveyor", "--perception-hz", "0"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::ValueValidation);
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("must be > 0 and <= 1000"), "{e}");
        for argv in [
            &["run", "conveyor", "--perception-hz", "1000.5"][..],
            &["run", "conveyor", "--perception-hz", "-60"],
            &["run", "conveyor", "--latency-ms", "-1"],
            &["run", "conveyor", "--noise-m", "-0.001"],
            &["run", "conveyor", "--target-speed-m-min", "-5"],
            &["run", "conveyor", "--robot-lag-ms", "-5"],
            &["run", "conveyor", "--latency-ms", "NaN"],
            &["run", "conveyor", "--noise-m", "inf"],
            &["run", "conveyor", "--target-speed-m-min", "fast"],
            &["run", "conveyor", "--seed", "-1"],
        ] {
            let e = run_args(argv).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::ValueValidation, "{argv:?}: {e}");
            assert_eq!(e.exit_code(), 2);
        }
        assert_eq!(run_args(&["run", "belt"]).unwrap_err().kind(), ErrorKind::InvalidValue);
        assert_eq!(run_args(&["run"]).unwrap_err().kind(), ErrorKind::MissingRequiredArgument);
        assert_eq!(run_args(&["run", "conveyor", "--speed", "3"]).unwrap_err().kind(), ErrorKind::UnknownArgument);
    }

    #[test]
    fn reports_of_a_real_run() {
        let mut p = ScenarioParams::new(ScenarioKind::Tabletop);
        p.obstacle = true;
        let r = run(&p, &SimOptions::for_scenario(p.kind));
        let v: serde_json::Value = serde_json::from_str(&json_report(&r, &p).unwrap()).unwrap();
        for key in [
            "scenario",
            "success",
            "time_s",
            "path_length_m",
            "effort_rad",
            "final_position_error_m",
            "min_clearance_m",
            "limit_violations",
            "peak_fraction_of_limit",
        ] {
            assert!(v.get(key).is_some(), "missing {key}");
        }
        assert_eq!(v["params"]["kind"], "tabletop");
        assert_eq!(v["params"]["obstacle"], true);
        assert!(v["limit_violations"]["jerk"].is_u64());
        let mut text = Vec::new();
        write_report(&mut text, &p, &r).unwrap();
        let text = String::from_utf8(text).unwrap();
        assert!(text.starts_with("rgc run tabletop"));
        assert!(text.contains("limit violations") && text.contains("peak / limit"));
    }
}
