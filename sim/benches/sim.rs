//! Simulator speed: wall time of whole closed-loop trials (criterion). The real-time
//! factor is simulated seconds / wall seconds. Reproduce with
//! `cargo bench -p rgc --bench sim`; figures in docs/PERFORMANCE.md.

use criterion::{Criterion, black_box, criterion_group, criterion_main};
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

criterion_group!(benches, trials);
criterion_main!(benches);
