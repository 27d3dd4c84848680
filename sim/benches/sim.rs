//! Simulator speed: wall time of whole closed-loop trials and of each table of the
//! evaluation suite at the paper's trial counts, in parallel on every core (criterion).
//! The real-time factor is simulated seconds / wall seconds. Reproduce with
//! `cargo bench -p rgc --bench sim`; figures in docs/PERFORMANCE.md.

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use rgc::bench::{BenchOptions, TableId, run_table};
use rgc::scenario::{ScenarioKind, ScenarioParams};
use rgc::simulate::{SimOptions, run};

fn trials(c: &mut Criterion) {
    for kind in [ScenarioKind::Conveyor, ScenarioKind::Tabletop] {
        let params = ScenarioParams::new(kind);
        let options = SimOptions::for_scenario(kind);
        let simulated_s = run(&params, &options).time_s;
        eprintln!("{}: one trial simulates {simulated_s:.3} s", kind.name());
        c.bench_function(&format!("sim_trial_{}", kind.name()), |b| {
            b.iter(|| black_box(run(black_box(&params), &options)))
        });
    }
}

fn suite(c: &mut Criterion) {
    let mut g = c.benchmark_group("suite");
    g.sample_size(10);
    let opts = BenchOptions::default();
    for table in TableId::ALL {
        let n = run_table(table, &opts, &|| {}).trials.len();
        eprintln!("{}: {n} trials on {} threads", table.name(), rayon::current_num_threads());
        g.bench_function(table.name(), |b| b.iter(|| black_box(run_table(table, &opts, &|| {}))));
    }
    g.finish();
}

criterion_group!(benches, trials, suite);
criterion_main!(benches);
