//! Runs every scenario over a range of seeds and prints one line per trial: a quick way
//! to see the spread of outcomes (`cargo run --release -p rgc --example sweep -- 20`).
use rgc::scenario::{ScenarioKind, ScenarioParams};
use rgc::simulate::{SimOptions, run};

fn main() {
    let seeds: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let only: Option<String> = std::env::args().nth(2);
    for kind in [ScenarioKind::Conveyor, ScenarioKind::Tabletop, ScenarioKind::Handover, ScenarioKind::Curve] {
        if only.as_deref().is_some_and(|o| o != kind.name()) {
            continue;
        }
        for obstacle in [false, true] {
            let mut ok = 0;
            let mut times = 0.0;
            let one: Option<u64> = std::env::args().nth(3).and_then(|s| s.parse().ok());
            for seed in 0..seeds {
                if one.is_some_and(|o| o != seed) {
                    continue;
                }
                let mut p = ScenarioParams::new(kind);
                p.seed = seed;
                p.obstacle = obstacle;
                let r = run(&p, &SimOptions::for_scenario(kind));
                if r.success {
                    ok += 1;
                    times += r.time_s;
                } else {
                    println!(
                        "  FAIL {} obstacle={} seed={} t={:.2} pe={:.3} oe={:.3} {:?}",
                        kind.name(),
                        obstacle,
                        seed,
                        r.time_s,
                        r.final_position_error_m,
                        r.final_orientation_error_rad,
                        r.failure
                    );
                }
                if r.limit_violations.total() > 0 {
                    println!("  LIMITS {} seed={} {:?}", kind.name(), seed, r.limit_violations);
                }
            }
            println!(
                "{} obstacle={}: {}/{} mean time {:.2}",
                kind.name(),
                obstacle,
                ok,
                seeds,
                times / ok.max(1) as f64
            );
        }
    }
}
