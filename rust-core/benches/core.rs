//! Speed of the real-time pieces (criterion). Reproduce with
//! `cargo bench -p reactive_grasp --bench core`; figures in docs/PERFORMANCE.md.

use criterion::{BatchSize, Criterion, black_box, criterion_group, criterion_main};
use reactive_grasp::controller::{BASE_FRAME, Controller, ControllerConfig, PlannerInput, PlannerOutput};
use reactive_grasp::interpolation::{Interpolator, InterpolatorConfig};
use reactive_grasp::kinematics::{KinematicsData, forward_kinematics};
use reactive_grasp::model::{PANDA_Q_READY_RAD, panda};
use reactive_grasp::regulation::NoObstacles;

fn kinematics(c: &mut Criterion) {
    let model = panda();
    let mut data = KinematicsData::<7>::new();
    let q = [0.3, -0.4, 0.2, -2.0, 0.5, 1.9, -0.6];
    c.bench_function("fk_and_jacobian_6x7", |b| {
        b.iter(|| {
            forward_kinematics(&model, black_box(&q), &mut data);
            black_box(&data.jacobian);
        })
    });
}

/// One planner cycle mid-approach (line, fit, law, SNS pseudo-inverse, shaping), with
/// the clearance query answering "free" (its cost is the caller's): `planner_step` in the
/// default configuration (the pick supervisor on), `planner_step_pick_off` the paper's
/// tracker alone (`pick_enabled = false`).
fn planner_step(c: &mut Criterion) {
    planner_step_with(c, "planner_step", ControllerConfig::default());
    planner_step_with(c, "planner_step_pick_off", ControllerConfig { pick_enabled: false, ..Default::default() });
}

fn planner_step_with(c: &mut Criterion, id: &str, cfg: ControllerConfig) {
    let model = panda();
    let mut controller = Controller::new(model.clone(), cfg).unwrap();
    let mut out = PlannerOutput::<7>::default();
    let mut q = PANDA_Q_READY_RAD;
    let mut t = 0.0;
    // Warm up into the approach phase.
    for _ in 0..20 {
        controller.set_target_pose(t, BASE_FRAME, [0.55, -0.3 + 0.05 * t, 0.1], [1.0, 0.0, 0.0, 0.0]).unwrap();
        controller.update(&PlannerInput::measured(t, q, None), &mut NoObstacles, &mut out).unwrap();
        for i in 0..7 {
            q[i] += out.qd_setpoint_rad_s[i] / 60.0;
        }
        t += 1.0 / 60.0;
    }
    // Each iteration runs the same cycle on its own copy of the warmed-up controller, made
    // outside the timing and used in place (a by-value routine would also time moving the
    // controller, about 14 KB, in and out of criterion's buffers).
    c.bench_function(id, |b| {
        b.iter_batched_ref(
            || controller.clone(),
            |ctl| {
                ctl.set_target_pose(t, BASE_FRAME, [0.55, -0.3 + 0.05 * t, 0.1], [1.0, 0.0, 0.0, 0.0]).unwrap();
                ctl.update(&PlannerInput::measured(t + 1.0 / 60.0, black_box(q), None), &mut NoObstacles, &mut out)
                    .unwrap();
                black_box(out.qd_setpoint_rad_s);
            },
            BatchSize::SmallInput,
        )
    });
}

fn interpolator_sample(c: &mut Criterion) {
    let model = panda();
    let mut it = Interpolator::new(InterpolatorConfig::default(), &model.limits, &PANDA_Q_READY_RAD).unwrap();
    let mut y = [0.0; 7];
    let mut k = 0u32;
    c.bench_function("interpolator_sample", |b| {
        b.iter(|| {
            // A new setpoint every 17 samples, as at 60 Hz; the shaping cost is part of
            // the tick it lands on.
            if k % 17 == 0 {
                let s = if (k / 340) % 2 == 0 { 0.5 } else { -0.5 };
                it.set_setpoint(&[s; 7], None).unwrap();
            }
            k = k.wrapping_add(1);
            black_box(it.sample(&mut y));
        })
    });
    let mut it2 = Interpolator::new(InterpolatorConfig::default(), &model.limits, &PANDA_Q_READY_RAD).unwrap();
    it2.set_setpoint(&[0.1; 7], None).unwrap();
    c.bench_function("interpolator_sample_only", |b| b.iter(|| black_box(it2.sample(&mut y))));
    c.bench_function("interpolator_set_setpoint", |b| {
        let mut s = 0.1;
        b.iter(|| {
            s = -s;
            black_box(it2.set_setpoint(&[s; 7], None).unwrap());
        })
    });
}

/// The most expensive shaping the configuration allows: setpoint_period_s at
/// MAX_SAMPLES_PER_SETPOINT (200) sample periods with rise_fraction 1 (a 200-sample
/// transition), every joint reversing from near its velocity limit mid-transition (the
/// shaping clamps and may stretch the segment). The cost grows with the ratio; validate()
/// refuses larger ones.
fn interpolator_worst_allowed(c: &mut Criterion) {
    let model = panda();
    let cfg = InterpolatorConfig {
        setpoint_period_s: 200.0e-3,
        sample_period_s: 1e-3,
        rise_fraction: 1.0,
        stale_after_s: 0.6,
        ..Default::default()
    };
    let mut it = Interpolator::new(cfg, &model.limits, &[0.0, 0.0, 0.0, -1.5, 0.0, 1.8, 0.0]).unwrap();
    let mut y = [0.0; 7];
    for _ in 0..3 {
        it.set_setpoint(&[100.0; 7], None).unwrap();
        for _ in 0..200 {
            it.sample(&mut y);
        }
    }
    it.set_setpoint(&[-100.0; 7], None).unwrap();
    for _ in 0..37 {
        it.sample(&mut y);
    }
    c.bench_function("interpolator_set_setpoint_worst_allowed", |b| {
        b.iter_batched_ref(
            || it.clone(),
            |it| black_box(it.set_setpoint(&[100.0; 7], None).unwrap()),
            BatchSize::SmallInput,
        )
    });
    c.bench_function("interpolator_request_stop_worst_allowed", |b| {
        b.iter_batched_ref(|| it.clone(), |it| it.request_stop(), BatchSize::SmallInput)
    });
}

criterion_group!(benches, kinematics, planner_step, interpolator_sample, interpolator_worst_allowed);
criterion_main!(benches);
