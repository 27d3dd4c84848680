//! The peak acceleration and jerk of a restarted stream, as ratios of the Panda's full limits
//! (finite differences over 1 ms from the restart's velocity on), for restarts at a fraction of
//! every joint's velocity limit (alternating signs) with `limit_margin` 0.9 and 1.0. A measurement,
//! not a test (the tests assert the bound: `restart_above_the_margined_velocity_brakes_inside_the_full_limits`).
//!
//!     cargo run -p reactive_grasp --example restart_ratio
use reactive_grasp::interpolation::{Interpolator, InterpolatorConfig};
use reactive_grasp::model::panda;
fn main() {
    let l = panda().limits;
    let q = [0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0];
    for margin in [0.9, 1.0] {
        for f in [0.5, 0.9, 0.92, 0.95, 0.99, 1.0] {
            let cfg = InterpolatorConfig { limit_margin: margin, ..Default::default() };
            let mut it = Interpolator::new(cfg, &l, &q).unwrap();
            let held: [f64; 7] = core::array::from_fn(|i| if i % 2 == 0 { f } else { -f } * l.qd_max_rad_s[i]);
            it.restart(&q, &held).unwrap();
            let (mut y0, mut y1) = (held, held);
            let (mut ra, mut rj): (f64, f64) = (0.0, 0.0);
            let mut y = [0.0; 7];
            for _ in 0..3000 {
                it.sample(&mut y);
                for i in 0..7 {
                    let a = (y[i] - y1[i]) / 1e-3;
                    let j = (y[i] - 2.0 * y1[i] + y0[i]) / 1e-6;
                    ra = ra.max(a.abs() / l.qdd_max_rad_s2[i]);
                    rj = rj.max(j.abs() / l.qddd_max_rad_s3[i]);
                }
                y0 = y1;
                y1 = y;
            }
            println!("margin {margin} restart at {f} x qd_max: peak accel ratio {ra:.3}, jerk ratio {rj:.3}");
        }
    }
}
