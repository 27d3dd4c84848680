//! A long adversarial 1 kHz stream (fixed seed): random setpoints up to 3× the velocity
//! limits, stop requests, silences, and measured positions that disagree with the stream
//! (noise inside the position margin, and jumps of up to 0.3 rad toward the nearest limit).
//! An independent checker, with the limits read from `reference/franka_limits.md` (not
//! from the model), checks every sample as the Franka does (velocity; acceleration and
//! jerk as finite differences over 1 ms) and integrates the commands as an ideal robot
//! would: the true joint position stays inside the robot's position range. Restarts (a controller
//! switch at the robot's velocity, with a measured position that disagrees) are part of it: at the
//! stream's own velocity, and at 0.5–1 × every joint's full velocity limit (the header accepts
//! any velocity up to the limit; above `limit_margin` × it the stream must brake).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use reactive_grasp::interpolation::{Interpolator, InterpolatorConfig};
use reactive_grasp::model::panda;

const LIMITS_MD: &str = include_str!("../../reference/franka_limits.md");
const DT_S: f64 = 1e-3;

/// The joint rows of franka_limits.md: q_min, q_max, qd_max, qdd_max, qddd_max.
fn franka_limits() -> [[f64; 5]; 7] {
    let mut out = [[0.0; 5]; 7];
    let rows: Vec<Vec<f64>> = LIMITS_MD
        .lines()
        .filter_map(|l| l.split('|').map(str::trim).filter(|c| !c.is_empty()).map(|c| c.parse().ok()).collect())
        .filter(|r: &Vec<f64>| r.len() == 7)
        .collect();
    assert_eq!(rows.len(), 7);
    for (i, r) in rows.iter().enumerate() {
        out[i].copy_from_slice(&r[1..6]);
    }
    out
}

/// The robot's check of one joint-velocity stream, and an ideal robot's position.
struct Checker {
    limits: [[f64; 5]; 7],
    y: [[f64; 7]; 2],
    q_true_rad: [f64; 7],
    samples: usize,
}

impl Checker {
    fn push(&mut self, y: &[f64; 7]) -> Result<(), String> {
        for i in 0..7 {
            let [q_min, q_max, v_max, a_max, j_max] = self.limits[i];
            let a = (y[i] - self.y[1][i]) / DT_S;
            let j = (y[i] - 2.0 * self.y[1][i] + self.y[0][i]) / (DT_S * DT_S);
            self.q_true_rad[i] += y[i] * DT_S;
            let q = self.q_true_rad[i];
            if y[i].abs() > v_max || a.abs() > a_max || j.abs() > j_max || q < q_min || q > q_max {
                return Err(format!("sample {} joint {}: q={q} v={} a={a} j={j}", self.samples, i + 1, y[i]));
            }
        }
        self.y = [self.y[1], *y];
        self.samples += 1;
        Ok(())
    }
}

#[derive(Debug, Clone)]
enum Event {
    /// A setpoint (fractions of each joint's velocity limit), after `gap` samples, with the
    /// measured position `error` away from the truth: `toward_limit` moves it toward the
    /// nearest limit by |error| (up to 0.3 rad), otherwise it is noise (±0.015 rad).
    Setpoint {
        gap: u32,
        qd_fraction: [f64; 7],
        error: [f64; 7],
        toward_limit: bool,
    },
    Stop {
        gap: u32,
    },
    Silence {
        gap: u32,
    },
    /// A controller switch: the stream restarts at a measured position `error` away from the
    /// truth and at the robot's velocity, then `gap` samples. `velocity`: `None` is the last
    /// sample's, only where the robot does not accelerate (the restart continues at zero
    /// acceleration, as documented; elsewhere it is a silence); `Some(f)` is a robot that
    /// another controller drove at `f` × each joint's full velocity limit (|f| in [0.5, 1]),
    /// steadily, away from the nearer limit when the other side has too little room to stop in.
    Restart {
        gap: u32,
        error: [f64; 7],
        velocity: Option<[f64; 7]>,
    },
}

fn event() -> impl Strategy<Value = Event> {
    prop_oneof![
        12 => (1u32..40, prop::array::uniform7(-3.0f64..3.0), prop::array::uniform7(-1.0f64..1.0), prop::bool::weighted(0.3))
            .prop_map(|(gap, qd_fraction, e, toward_limit)| {
                let scale = if toward_limit { 0.3 } else { 0.015 };
                Event::Setpoint { gap, qd_fraction, error: e.map(|x| x * scale), toward_limit }
            }),
        1 => (1u32..40).prop_map(|gap| Event::Stop { gap }),
        1 => (30u32..300).prop_map(|gap| Event::Silence { gap }),
        1 => (1u32..40, prop::array::uniform7(-0.015f64..0.015)).prop_map(|(gap, error)| Event::Restart { gap, error, velocity: None }),
        1 => (1u32..40, prop::array::uniform7(-0.015f64..0.015), prop::array::uniform7(0.5f64..=1.0), prop::array::uniform7(any::<bool>()))
            .prop_map(|(gap, error, f, negative)| {
                let velocity = std::array::from_fn(|i| if negative[i] { -f[i] } else { f[i] });
                Event::Restart { gap, error, velocity: Some(velocity) }
            }),
    ]
}

/// Returns the samples checked, the restarts made and how many of them at 0.5–1 × the limits.
fn run(q0: [f64; 7], events: &[Event], config: InterpolatorConfig) -> Result<(usize, usize, usize), String> {
    let limits = franka_limits();
    let model = panda();
    let mut it = Interpolator::new(config, &model.limits, &q0).map_err(|e| e.to_string())?;
    let mut check = Checker { limits, y: [[0.0; 7]; 2], q_true_rad: q0, samples: 0 };
    let mut y = [0.0; 7];
    let (mut restarts, mut fast_restarts) = (0usize, 0usize);
    for e in events {
        let gap = match e {
            Event::Setpoint { gap, qd_fraction, error, toward_limit } => {
                let mut qd = [0.0; 7];
                let mut measured = check.q_true_rad;
                for i in 0..7 {
                    qd[i] = qd_fraction[i] * limits[i][2];
                    let [q_min, q_max, ..] = limits[i];
                    measured[i] += if *toward_limit {
                        // Pessimistic: closer to the nearest limit than the truth.
                        let toward_max = q_max - measured[i] < measured[i] - q_min;
                        if toward_max { error[i].abs() } else { -error[i].abs() }
                    } else {
                        error[i]
                    };
                    // A measurement is never absurd: within the checked tolerance of the range.
                    measured[i] = measured[i].clamp(q_min - 0.09, q_max + 0.09);
                }
                it.set_setpoint(&qd, Some(&measured)).map_err(|e| e.to_string())?;
                *gap
            }
            Event::Stop { gap } => {
                it.request_stop();
                *gap
            }
            Event::Silence { gap } => *gap,
            Event::Restart { gap, error, velocity } => {
                let measured: [f64; 7] = std::array::from_fn(|i| {
                    (check.q_true_rad[i] + error[i]).clamp(limits[i][0] - 0.09, limits[i][1] + 0.09)
                });
                match velocity {
                    None => {
                        let steady = (0..7).all(|i| (check.y[1][i] - check.y[0][i]).abs() < 1e-12);
                        if steady && check.samples >= 2 {
                            it.restart(&measured, &check.y[1]).map_err(|e| e.to_string())?;
                            restarts += 1;
                        }
                    }
                    Some(f) => {
                        let v: [f64; 7] = std::array::from_fn(|i| {
                            let [q_min, q_max, v_max, ..] = limits[i];
                            let q = check.q_true_rad[i];
                            // Half a radian is more than any joint needs to stop from its limit.
                            let room = if f[i] > 0.0 { q_max - q } else { q - q_min };
                            if room < 0.5 { -f[i] * v_max } else { f[i] * v_max }
                        });
                        it.restart(&measured, &v).map_err(|e| e.to_string())?;
                        // The robot has been moving at v: that is the history the checker differences.
                        check.y = [v, v];
                        restarts += 1;
                        fast_restarts += 1;
                    }
                }
                *gap
            }
        };
        for _ in 0..gap {
            it.sample(&mut y);
            check.push(&y)?;
        }
    }
    Ok((check.samples, restarts, fast_restarts))
}

fn runner(seed: u8, cases: u32) -> TestRunner {
    let config = Config { cases, failure_persistence: None, ..Config::default() };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]))
}

/// Anywhere in the range, a third of the joints starting exactly at a limit.
fn start() -> impl Strategy<Value = [f64; 7]> {
    let l = franka_limits();
    (prop::array::uniform7(0.0f64..1.0), prop::array::uniform7(0u8..6)).prop_map(move |(u, at)| {
        let mut q = [0.0; 7];
        for i in 0..7 {
            let (lo, hi) = (l[i][0] + 0.02, l[i][1] - 0.02);
            q[i] = match at[i] {
                0 => lo,
                1 => hi,
                _ => lo + u[i] * (hi - lo),
            };
        }
        q
    })
}

#[test]
fn adversarial_stream_stays_inside_every_limit_and_the_position_range() {
    let total = std::cell::Cell::new(0);
    let restarts = std::cell::Cell::new(0);
    let fast = std::cell::Cell::new(0);
    runner(21, 64)
        .run(&(start(), prop::collection::vec(event(), 200..400)), |(q0, events)| {
            let (n, r, f) = run(q0, &events, InterpolatorConfig::default()).map_err(TestCaseError::fail)?;
            total.set(total.get() + n);
            restarts.set(restarts.get() + r);
            fast.set(fast.get() + f);
            Ok(())
        })
        .unwrap();
    assert!(total.get() > 500_000, "{} samples checked", total.get());
    assert!(restarts.get() > 200, "{} restarts", restarts.get());
    assert!(fast.get() > 100, "{} restarts at 0.5-1 x the velocity limits", fast.get());
}

/// Without a position margin, starting exactly at a limit: still inside, whatever follows
/// (the measured positions are then only noise-free or pessimistic).
#[test]
fn adversarial_stream_without_position_margin_stays_inside() {
    let config = InterpolatorConfig { position_margin_rad: 0.0, ..Default::default() };
    let l = franka_limits();
    let no_noise = |e: &Event| match e {
        Event::Setpoint { gap, qd_fraction, error, toward_limit: false } => {
            Event::Setpoint { gap: *gap, qd_fraction: *qd_fraction, error: error.map(|_| 0.0), toward_limit: false }
        }
        other => other.clone(),
    };
    runner(22, 32)
        .run(&(prop::array::uniform7(any::<bool>()), prop::collection::vec(event(), 100..300)), |(upper, events)| {
            let q0: [f64; 7] = std::array::from_fn(|i| if upper[i] { l[i][1] } else { l[i][0] });
            let events: Vec<Event> = events.iter().map(no_noise).collect();
            run(q0, &events, config).map_err(TestCaseError::fail)?;
            Ok(())
        })
        .unwrap();
}
