//! The target's acceleration, fed forward into the integrals that learn its velocity.
//!
//! The PI of §5 (and the pick's servo, `sat(k_p e) + I`) is a type-2 loop: a target at
//! constant velocity leaves no steady error. A target that accelerates (an object carried
//! on a curve: the centripetal `v²/r`; a belt speeding up) does: the integral can only follow
//! `İ = k_i e`, so it lags by `e = a / k_i` (8 mm for `v²/r = 0.033 m/s²` at `k_i = 4`).
//! Adding the target's acceleration to the integral's rate, `İ = k_i e + â`, removes it:
//! with `â = a` the steady state is `e = 0` (this module's tests prove it in closed form).
//!
//! `â` is a first-order low-pass (`target_acceleration_filter_s`) of the change of the
//! velocity estimate between perceptions. For a target at constant acceleration the
//! velocity estimate (itself a first-order lag of the finite differences) settles to the
//! true velocity minus a constant lag, so its change per perception is exactly `a·Δt` and
//! `â` converges to `a` exactly. The velocity estimate's own start (from zero) would read as
//! an acceleration: `â` starts once the velocity estimate is [`SETTLE_TIME_CONSTANTS`] of its
//! time constants old (its initial error then below 1 %).
//!
//! The controller caps the acceleration it feeds forward at `target_acceleration_max_m_s2`:
//! the integrals follow smooth motions; an abrupt change (a belt that stops), which the
//! filters report late and which would then overshoot, is left to the PI and the pick's checks.
//!
//! The feed-forward is applied only until the next perception is due (1.5 of the last
//! perception period after the current one arrived, [`FEEDFORWARD_PERIODS`]): a target the
//! hand hides is predicted at constant velocity, so a noisy `â` held over a hidden stretch
//! cannot wind the integral up. Integrated over a perception period it adds the velocity
//! estimate's low-passed change, so camera noise reaches the integral bounded, not as a drift.

use nalgebra::Vector3;

/// Age of the velocity estimate, in its time constants, from which `â` is estimated.
pub const SETTLE_TIME_CONSTANTS: f64 = 5.0;
/// The feed-forward holds for this many perception periods after a perception arrived.
pub const FEEDFORWARD_PERIODS: f64 = 1.5;

/// Flat parameters of [`AccelerationEstimate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelerationParams {
    /// Time constant of the low-pass on the change of the velocity estimate (> 0).
    pub filter_s: f64,
    /// Time constant of the velocity estimate (> 0).
    pub velocity_filter_s: f64,
}

/// The target's estimated acceleration and when it may be fed forward.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AccelerationEstimate {
    acceleration_m_s2: Vector3<f64>,
    /// Stamp and velocity estimate of the last perception.
    last: Option<(f64, Vector3<f64>)>,
    /// Stamp of the first velocity estimate (the second perception).
    velocity_since_s: Option<f64>,
    /// Gap between the last two perceptions.
    period_s: f64,
    /// Controller time of the first cycle that saw the last perception.
    arrived_t_s: Option<f64>,
}

impl AccelerationEstimate {
    /// Takes the velocity estimate `velocity_m_s` just updated by a perception stamped
    /// `stamp_s` (at least the previous stamp; a perception within 0.1 ms of the previous one,
    /// which the velocity estimate ignores too, changes nothing).
    pub fn update(&mut self, params: &AccelerationParams, stamp_s: f64, velocity_m_s: &Vector3<f64>) {
        let Some((last_s, last_v)) = self.last else {
            self.last = Some((stamp_s, *velocity_m_s));
            return;
        };
        let dt = stamp_s - last_s;
        if dt <= 1e-4 {
            return;
        }
        match self.velocity_since_s {
            None => self.velocity_since_s = Some(stamp_s),
            Some(since) if stamp_s - since >= SETTLE_TIME_CONSTANTS * params.velocity_filter_s => {
                let a = (velocity_m_s - last_v) / dt;
                let k = 1.0 - (-dt / params.filter_s).exp();
                self.acceleration_m_s2 += (a - self.acceleration_m_s2) * k;
            }
            Some(_) => {}
        }
        self.last = Some((stamp_s, *velocity_m_s));
        self.period_s = dt;
        self.arrived_t_s = None;
    }

    /// Notes the controller time of a cycle: the first cycle after a perception marks its
    /// arrival (its stamp is the perception time, earlier by the latency).
    pub fn note_cycle(&mut self, t_s: f64) {
        if self.last.is_some() && self.arrived_t_s.is_none() {
            self.arrived_t_s = Some(t_s);
        }
    }

    /// The estimated acceleration (zero until the velocity estimate settled).
    pub fn acceleration_m_s2(&self) -> &Vector3<f64> {
        &self.acceleration_m_s2
    }

    /// The acceleration to feed forward at `t_s`: the estimate until the next perception is
    /// due ([`FEEDFORWARD_PERIODS`] of the last period after the last one arrived), then zero.
    pub fn feedforward_m_s2(&self, t_s: f64) -> Vector3<f64> {
        match self.arrived_t_s {
            Some(arrived) if t_s - arrived <= FEEDFORWARD_PERIODS * self.period_s => self.acceleration_m_s2,
            _ => Vector3::zeros(),
        }
    }

    /// Forgets the target.
    pub fn clear(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::advance::{AdvanceGains, AdvancePi};
    use crate::estimate::{EstimatorParams, TargetEstimator};
    use crate::spatial::Transform;

    const E: EstimatorParams = EstimatorParams { velocity_filter_s: 0.1, pose_filter_s: 0.0, prediction_max_s: 0.3 };
    const A: AccelerationParams = AccelerationParams { filter_s: 0.2, velocity_filter_s: 0.1 };

    fn at(p: Vector3<f64>) -> Transform {
        Transform::new(nalgebra::Matrix3::identity(), p)
    }

    /// A target at constant acceleration: the velocity estimate settles to a constant lag,
    /// its change per perception is `a·Δt`, and the estimate converges to `a` exactly.
    #[test]
    fn constant_acceleration_is_learned_exactly() {
        let (p0, v0, a) = (Vector3::new(0.5, -0.2, 0.1), Vector3::new(0.08, 0.0, 0.0), Vector3::new(0.0, 0.033, -0.01));
        let mut e = TargetEstimator::default();
        let mut acc = AccelerationEstimate::default();
        let dt = 1.0 / 30.0;
        for k in 0..300 {
            let t = k as f64 * dt;
            e.update(&E, t, &at(p0 + v0 * t + a * (0.5 * t * t))).unwrap();
            acc.update(&A, t, e.velocity_m_s());
            if k < 16 {
                // Within 5 velocity time constants of the first velocity estimate: nothing yet.
                assert_eq!(*acc.acceleration_m_s2(), Vector3::zeros(), "{k}");
            }
        }
        assert!((acc.acceleration_m_s2() - a).norm() < 1e-9, "{}", acc.acceleration_m_s2());
    }

    /// The feed-forward holds from the first cycle after a perception for 1.5 periods.
    #[test]
    fn feedforward_stops_when_the_next_perception_is_overdue() {
        let mut acc = AccelerationEstimate::default();
        let params = AccelerationParams { filter_s: 1e-9, velocity_filter_s: 1e-3 };
        let v = |t: f64| Vector3::new(0.0, 0.5 * t, 0.0);
        for k in 0..10 {
            let t = k as f64 * 0.1;
            acc.update(&params, t, &v(t));
        }
        assert!((acc.acceleration_m_s2() - Vector3::new(0.0, 0.5, 0.0)).norm() < 1e-12);
        // Perceived at 0.9 s, arriving 0.1 s later.
        acc.note_cycle(1.0);
        acc.note_cycle(1.1);
        assert_eq!(acc.feedforward_m_s2(1.0), *acc.acceleration_m_s2());
        assert_eq!(acc.feedforward_m_s2(1.14), *acc.acceleration_m_s2());
        assert_eq!(acc.feedforward_m_s2(1.16), Vector3::zeros());
        acc.clear();
        assert_eq!(acc.feedforward_m_s2(0.0), Vector3::zeros());
    }

    /// The closed loop `ṗ = k_p e + I` (the PI's direct servo), `İ = k_i e + a` toward a target at constant
    /// acceleration `a`: the error obeys `ë + k_p ė + k_i e = 0` and vanishes, where without
    /// the feed-forward it settles at `a / k_i`.
    #[test]
    fn feedforward_removes_the_steady_lag_of_an_accelerating_target() {
        let g = AdvanceGains {
            alpha_max_m_s: 10.0,
            kp_per_s: 4.0,
            ki_per_s2: 4.0,
            integral_zone_m: 1.0,
            terminal_m: f64::MAX,
        };
        let a = Vector3::new(0.0, 0.033, 0.0);
        let dt = 1e-3;
        for feedforward in [false, true] {
            let (mut p, mut goal, mut v_goal) =
                (Vector3::zeros(), Vector3::new(0.01, 0.0, 0.0), Vector3::new(0.1, 0.0, 0.0));
            let mut pi = AdvancePi::default();
            pi.preset(&v_goal, g.alpha_max_m_s);
            for _ in 0..20_000 {
                let e = goal - p;
                let s = if e.norm() > 1e-12 { e.normalize() } else { Vector3::x() };
                let adv = pi.update(&g, &e, &s, dt, true);
                if feedforward {
                    pi.accelerate(&a, dt, g.alpha_max_m_s);
                }
                p += adv.velocity_m_s * dt;
                goal += v_goal * dt + a * (0.5 * dt * dt);
                v_goal += a * dt;
            }
            let lag = (goal - p).dot(&a.normalize());
            if feedforward {
                assert!(lag.abs() < 1e-5, "lag {lag}");
            } else {
                // e = a / k_i (8 mm), to the discretisation.
                assert!((lag - a.norm() / g.ki_per_s2).abs() < 2e-4, "lag {lag}");
            }
        }
    }
}
