//! Property tests (fixed seeds) of the 1 kHz stream: whatever setpoints arrive, at
//! whatever times, the stream the robot sees stays inside every joint's velocity,
//! acceleration and jerk limits (finite differences over 1 ms, as the Franka checks
//! them, `franka_limits.md`) and the integrated position inside the position limits.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use reactive_grasp::interpolation::{Interpolator, InterpolatorConfig, StreamState};
use reactive_grasp::model::{JointLimits, PANDA_Q_READY_RAD, panda};

#[derive(Debug, Clone)]
enum Event {
    /// A setpoint (in units of each joint's velocity limit) after `gap` samples.
    Setpoint { gap: u32, qd_fraction: [f64; 7] },
    /// A stop request after `gap` samples.
    Stop { gap: u32 },
    /// No setpoint for `gap` samples (the stream must ramp down by itself).
    Silence { gap: u32 },
}

fn event() -> impl Strategy<Value = Event> {
    prop_oneof![
        8 => (1u32..40, prop::array::uniform7(-3.0f64..3.0)).prop_map(|(gap, qd_fraction)| Event::Setpoint { gap, qd_fraction }),
        1 => (1u32..40).prop_map(|gap| Event::Stop { gap }),
        1 => (50u32..400).prop_map(|gap| Event::Silence { gap }),
    ]
}

fn start_configuration() -> impl Strategy<Value = [f64; 7]> {
    // Anywhere inside the limits, including right next to them.
    let l = panda().limits;
    prop::array::uniform7(0.0f64..1.0).prop_map(move |u| {
        let mut q = [0.0; 7];
        for i in 0..7 {
            let (lo, hi) = (l.q_min_rad[i] + 0.02, l.q_max_rad[i] - 0.02);
            q[i] = lo + (hi - lo) * u[i];
        }
        q
    })
}

struct Check {
    limits: JointLimits<7>,
    prev: [[f64; 7]; 2],
    worst: [f64; 3],
}

impl Check {
    fn push(&mut self, y: &[f64; 7]) -> Result<(), TestCaseError> {
        let dt = 1e-3;
        let l = &self.limits;
        for i in 0..7 {
            prop_assert!(y[i].is_finite());
            let v = y[i].abs() / l.qd_max_rad_s[i];
            let a = ((y[i] - self.prev[1][i]) / dt).abs() / l.qdd_max_rad_s2[i];
            let j = ((y[i] - 2.0 * self.prev[1][i] + self.prev[0][i]) / (dt * dt)).abs() / l.qddd_max_rad_s3[i];
            self.worst = [self.worst[0].max(v), self.worst[1].max(a), self.worst[2].max(j)];
            prop_assert!(
                v <= 1.0 && a <= 1.0 && j <= 1.0,
                "joint {} v={} a={} j={} (fractions of the limits)",
                i,
                v,
                a,
                j
            );
        }
        self.prev[0] = self.prev[1];
        self.prev[1] = *y;
        Ok(())
    }
}

fn run_case(q0: [f64; 7], events: &[Event], config: InterpolatorConfig) -> Result<[f64; 3], TestCaseError> {
    let limits = panda().limits;
    let mut it = Interpolator::new(config, &limits, &q0).unwrap();
    let mut check = Check { limits, prev: [[0.0; 7]; 2], worst: [0.0; 3] };
    let mut out = [0.0; 7];
    let mut q = q0;
    let mut sample = |it: &mut Interpolator<7>, q: &mut [f64; 7], check: &mut Check| -> Result<(), TestCaseError> {
        it.sample(&mut out);
        check.push(&out)?;
        for i in 0..7 {
            q[i] += out[i] * 1e-3;
            prop_assert!(
                q[i] >= limits.q_min_rad[i] && q[i] <= limits.q_max_rad[i],
                "joint {} left its range: {}",
                i,
                q[i]
            );
        }
        Ok(())
    };
    for e in events {
        match e {
            Event::Setpoint { gap, qd_fraction } => {
                for _ in 0..*gap {
                    sample(&mut it, &mut q, &mut check)?;
                }
                let mut qd = [0.0; 7];
                for i in 0..7 {
                    qd[i] = qd_fraction[i] * limits.qd_max_rad_s[i];
                }
                it.set_setpoint(&qd, Some(&q)).unwrap();
            }
            Event::Stop { gap } => {
                for _ in 0..*gap {
                    sample(&mut it, &mut q, &mut check)?;
                }
                it.request_stop();
            }
            Event::Silence { gap } => {
                for _ in 0..*gap {
                    sample(&mut it, &mut q, &mut check)?;
                }
            }
        }
    }
    // Then silence: the stream ramps down to zero by itself, inside the limits.
    let mut state = StreamState::Tracking;
    for _ in 0..5000 {
        state = it.sample(&mut out);
        check.push(&out)?;
    }
    prop_assert_eq!(state, StreamState::Stopped);
    Ok(check.worst)
}

fn runner(seed: u8, cases: u32) -> TestRunner {
    let config = Config { cases, failure_persistence: None, ..Config::default() };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]))
}

#[test]
fn random_setpoint_sequences_never_exceed_the_limits() {
    let mut r = runner(7, 256);
    r.run(&(start_configuration(), prop::collection::vec(event(), 1..120)), |(q0, events)| {
        run_case(q0, &events, InterpolatorConfig::default()).map(|_| ())
    })
    .unwrap();
}

/// Other planner rates and rise times (the rate is configurable).
#[test]
fn limits_hold_for_other_planner_rates() {
    for (seed, hz, rise) in [(11u8, 30.0, 0.8), (12, 100.0, 0.5), (13, 15.0, 1.0)] {
        let config = InterpolatorConfig {
            setpoint_period_s: 1.0 / hz,
            rise_fraction: rise,
            stale_after_s: 3.0 / hz,
            ..Default::default()
        };
        let mut r = runner(seed, 64);
        r.run(&(start_configuration(), prop::collection::vec(event(), 1..60)), |(q0, events)| {
            run_case(q0, &events, config).map(|_| ())
        })
        .unwrap();
    }
}

/// The limits are used, not just respected: a step toward the velocity limit reaches
/// the acceleration margin (90 % by default).
#[test]
fn aggressive_sequences_use_the_acceleration_margin() {
    let events: Vec<Event> = (0..200)
        .map(|k| Event::Setpoint { gap: 17, qd_fraction: if (k / 30) % 2 == 0 { [1.0; 7] } else { [-1.0; 7] } })
        .collect();
    let worst = run_case(PANDA_Q_READY_RAD, &events, InterpolatorConfig::default()).unwrap();
    assert!(worst[1] > 0.85 && worst[1] <= 0.9 + 1e-9, "peak acceleration fraction {}", worst[1]);
    assert!(worst[0] > 0.5);
}
