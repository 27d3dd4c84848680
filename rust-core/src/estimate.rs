//! The perceived target as the planner uses it: a first-order low-pass of the perceived
//! pose, a velocity estimate from successive perceptions and the prediction of the
//! position to the planner's time.
//!
//! The paper's law uses the last perceived pose as it is ("no velocity model has been
//! used", §5); the low-pass and the prediction are this project's additions (both can be
//! switched off: `pose_filter_s = 0`, `prediction_max_s = 0`). The velocity estimate is
//! what the grasp event and the PI preset need either way. The estimator is its own type
//! so that every control law of the simulator's comparison (§5.1) sees the same target.

use nalgebra::Vector3;

use crate::error::{Error, check_finite, check_time};
use crate::orientation::slerp;
use crate::spatial::{Transform, check_position};

/// Checks a perceived pose before it is used: a finite stamp, a finite position within
/// [`crate::spatial::MAX_POSITION_M`] of its frame's origin and a rotation matrix
/// (orthonormal, det +1).
pub fn check_target_pose(stamp_s: f64, pose: &Transform) -> Result<(), Error> {
    check_time("stamp_s", "stamp_s beyond ±MAX_TIME_S (1e10 s)", stamp_s)?;
    check_position("target position_m", pose.translation_m.as_slice())?;
    check_finite("target rotation", pose.rotation.as_slice())?;
    let r = &pose.rotation;
    if (r.transpose() * r - nalgebra::Matrix3::identity()).norm() > 1e-6 || r.determinant() < 0.0 {
        return Err(Error::InvalidConfig { what: "target rotation is not orthonormal with det +1" });
    }
    Ok(())
}

/// Flat parameters of [`TargetEstimator`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorParams {
    /// Time constant of the velocity estimate's low-pass (> 0).
    pub velocity_filter_s: f64,
    /// Time constant of the low-pass on the perceived pose (0: none).
    pub pose_filter_s: f64,
    /// Longest prediction horizon (0: no prediction).
    pub prediction_max_s: f64,
}

/// The current estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetEstimate {
    /// The filtered grasp pose, in the base frame, at `stamp_s`.
    pub base_T_goal: Transform,
    /// The last perceived position (unfiltered), for the velocity estimate.
    pub raw_position_m: Vector3<f64>,
    /// Perception time of the pose (controller clock).
    pub stamp_s: f64,
}

/// The filtered and predicted target: pose low-pass, velocity estimate, prediction.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TargetEstimator {
    estimate: Option<TargetEstimate>,
    velocity_m_s: Vector3<f64>,
    innovation_m: Vector3<f64>,
    /// The time between the last two perceptions (0 until two arrived).
    gap_s: f64,
}

impl TargetEstimator {
    /// Takes a perception `base_T_goal` stamped `stamp_s`; the caller has validated the
    /// pose (finite, a rotation). Rejected if older than the current estimate.
    pub fn update(&mut self, params: &EstimatorParams, stamp_s: f64, base_T_goal: &Transform) -> Result<(), Error> {
        let raw = *base_T_goal;
        let mut filtered = raw;
        if let Some(prev) = self.estimate {
            if stamp_s < prev.stamp_s {
                return Err(Error::OutOfRange { what: "target stamp_s older than the current target", value: stamp_s });
            }
            let dt = stamp_s - prev.stamp_s;
            self.gap_s = dt;
            // Where the last perception said the object would be, moving on at the estimated
            // velocity: zero for an object that keeps its motion, `Δv·dt` one perception
            // after its velocity changed by `Δv`.
            self.innovation_m = raw.translation_m - (prev.raw_position_m + self.velocity_m_s * dt);
            if dt > 1e-4 {
                let v = (raw.translation_m - prev.raw_position_m) / dt;
                let k = 1.0 - (-dt / params.velocity_filter_s).exp();
                self.velocity_m_s += (v - self.velocity_m_s) * k;
            }
            // Detector noise would otherwise reach the joints through the gains (the PI's
            // integral absorbs the lag this adds).
            let k = if params.pose_filter_s > 0.0 { 1.0 - (-dt / params.pose_filter_s).exp() } else { 1.0 };
            let p = prev.base_T_goal.translation_m + (raw.translation_m - prev.base_T_goal.translation_m) * k;
            filtered = Transform::new(slerp(&prev.base_T_goal.rotation, &raw.rotation, k), p);
        } else {
            self.velocity_m_s = Vector3::zeros();
            self.innovation_m = Vector3::zeros();
            self.gap_s = 0.0;
        }
        self.estimate = Some(TargetEstimate { base_T_goal: filtered, raw_position_m: raw.translation_m, stamp_s });
        Ok(())
    }

    /// The current estimate, if a target was given.
    pub fn estimate(&self) -> Option<&TargetEstimate> {
        self.estimate.as_ref()
    }

    /// The estimated target velocity (zero until two perceptions arrived).
    pub fn velocity_m_s(&self) -> &Vector3<f64> {
        &self.velocity_m_s
    }

    /// The last perception's disagreement with the estimate: its position minus the previous
    /// perception's moved on at the velocity estimated then (zero until two perceptions
    /// arrived). An object that changes its motion shows here one perception later.
    pub fn innovation_m(&self) -> &Vector3<f64> {
        &self.innovation_m
    }

    /// The time between the last two perceptions (0 until two arrived): the period the
    /// innovation and the last velocity update span (a dropped frame doubles it).
    pub fn gap_s(&self) -> f64 {
        self.gap_s
    }

    /// The velocity low-pass's gain over a perception gap `gap_s`: `k = 1 − e^(−gap/τ)`.
    fn gain(params: &EstimatorParams, gap_s: f64) -> f64 {
        1.0 - (-gap_s / params.velocity_filter_s).exp()
    }

    /// The standard deviation, per axis, of the innovation of an object that keeps its motion,
    /// perceived with white position noise of `position_noise_m` per axis every `gap_s`: the
    /// innovation is `n_k − (1+k)·n_{k−1} + k²·Σ_{j≥1} (1−k)^{j−1}·n_{k−1−j}` (the new noise,
    /// the previous one and the velocity estimate's memory of older ones), whose variance is
    /// `σ²·(1 + (1+k)² + k³/(2−k))` (`k` the velocity low-pass's gain over the gap).
    pub fn innovation_sigma_m(params: &EstimatorParams, position_noise_m: f64, gap_s: f64) -> f64 {
        let k = Self::gain(params, gap_s);
        position_noise_m * (1.0 + (1.0 + k) * (1.0 + k) + k * k * k / (2.0 - k)).sqrt()
    }

    /// The standard deviation, per axis, of the velocity estimate of an object that keeps its
    /// motion, perceived as in [`Self::innovation_sigma_m`]: `σ·(k/gap)·√(2/(2−k))` (the
    /// low-pass of the position differences).
    pub fn velocity_sigma_m_s(params: &EstimatorParams, position_noise_m: f64, gap_s: f64) -> f64 {
        if gap_s <= 0.0 {
            return 0.0;
        }
        let k = Self::gain(params, gap_s);
        position_noise_m * (k / gap_s) * (2.0 / (2.0 - k)).sqrt()
    }

    /// How far ahead of the estimate the goal is predicted at `t_s`: the filtered pose is
    /// `t − stamp` old and the low-pass lags by its time constant, so it is extrapolated
    /// with the estimated velocity over that horizon, at most `prediction_max_s`.
    pub fn prediction_horizon_s(&self, params: &EstimatorParams, t_s: f64) -> f64 {
        match self.estimate {
            Some(e) => (t_s - e.stamp_s + params.pose_filter_s).clamp(0.0, params.prediction_max_s),
            None => 0.0,
        }
    }

    /// The goal position predicted to `t_s` (see [`Self::prediction_horizon_s`]).
    pub fn predicted_position_m(&self, params: &EstimatorParams, t_s: f64) -> Option<Vector3<f64>> {
        let h = self.prediction_horizon_s(params, t_s);
        self.estimate.map(|e| e.base_T_goal.translation_m + self.velocity_m_s * h)
    }

    /// Forgets the target.
    pub fn clear(&mut self) {
        *self = Self::default();
    }
}

/// A least-squares line through perceived positions (running sums, no allocation): over a
/// stretch where the object keeps its motion, its slope estimates the velocity with a standard
/// deviation `σ/√Σ(tⱼ − t̄)²` per axis under white position noise `σ`
/// ([`Self::velocity_sigma_m_s`]), which falls as the stretch grows (`≈ σ·√(12/n³)/T` for
/// `n` perceptions every `T`), where the low-pass's stays at
/// [`TargetEstimator::velocity_sigma_m_s`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VelocityFit {
    n: u32,
    /// The first stamp (the sums are over `t − t0` for their precision).
    t0_s: f64,
    /// The last stamp taken.
    last_s: f64,
    st: f64,
    stt: f64,
    sp: Vector3<f64>,
    stp: Vector3<f64>,
}

impl VelocityFit {
    /// Takes the position `p_m` perceived at `stamp_s` if newer than the last one taken.
    pub fn add(&mut self, stamp_s: f64, p_m: &Vector3<f64>) {
        if self.n == 0 {
            self.t0_s = stamp_s;
        } else if stamp_s <= self.last_s {
            return;
        }
        let t = stamp_s - self.t0_s;
        self.n += 1;
        self.last_s = stamp_s;
        self.st += t;
        self.stt += t * t;
        self.sp += p_m;
        self.stp += p_m * t;
    }

    /// The number of perceptions taken.
    pub fn len(&self) -> u32 {
        self.n
    }

    /// The last stamp taken (`None` before the first).
    pub fn last_stamp_s(&self) -> Option<f64> {
        (self.n > 0).then_some(self.last_s)
    }

    /// No perception taken.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// `Σ(tⱼ − t̄)²` of the stamps taken.
    fn spread_s2(&self) -> f64 {
        if self.n == 0 { 0.0 } else { self.stt - self.st * self.st / f64::from(self.n) }
    }

    /// The slope of the line (`None` before two perceptions at different stamps).
    pub fn velocity_m_s(&self) -> Option<Vector3<f64>> {
        let spread = self.spread_s2();
        (self.n >= 2 && spread > 0.0).then(|| (self.stp - self.sp * (self.st / f64::from(self.n))) / spread)
    }

    /// The line's position at `t_s` (`None` before two perceptions at different stamps).
    pub fn position_m(&self, t_s: f64) -> Option<Vector3<f64>> {
        let n = f64::from(self.n);
        self.velocity_m_s().map(|v| self.sp / n + v * (t_s - self.t0_s - self.st / n))
    }

    /// The standard deviation per axis of a new perception at `t_s` from the line, for an
    /// object that keeps its motion: `σ·√(1 + 1/n + (t − t̄)²/Σ(tⱼ − t̄)²)` (its own noise,
    /// the line's mean and slope; infinite before two perceptions).
    pub fn residual_sigma_m(&self, position_noise_m: f64, t_s: f64) -> f64 {
        let spread = self.spread_s2();
        if self.n < 2 || spread <= 0.0 {
            return f64::INFINITY;
        }
        let n = f64::from(self.n);
        let dt = t_s - self.t0_s - self.st / n;
        position_noise_m * (1.0 + 1.0 / n + dt * dt / spread).sqrt()
    }

    /// The slope's standard deviation per axis under white position noise `position_noise_m`
    /// (infinite before two perceptions).
    pub fn velocity_sigma_m_s(&self, position_noise_m: f64) -> f64 {
        let spread = self.spread_s2();
        if self.n >= 2 && spread > 0.0 { position_noise_m / spread.sqrt() } else { f64::INFINITY }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: EstimatorParams = EstimatorParams { velocity_filter_s: 0.1, pose_filter_s: 0.0, prediction_max_s: 0.3 };

    fn at(p: Vector3<f64>) -> Transform {
        Transform::new(nalgebra::Matrix3::identity(), p)
    }

    /// Standard normal samples: Box-Muller on a xorshift64* stream of a fixed seed.
    fn normals() -> impl FnMut() -> f64 {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        move || {
            let mut uniform = || {
                state ^= state >> 12;
                state ^= state << 25;
                state ^= state >> 27;
                ((state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
            };
            let (u1, u2) = (uniform(), uniform());
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        }
    }

    /// The line fit recovers a constant velocity and position exactly (irregular gaps, a
    /// repeated stamp ignored), and under white noise its slope's spread is its closed form
    /// `σ/√Σ(t − t̄)²` (for `n` perceptions every `T`: `σ·√(12/(n(n²−1)))/T`) and a next
    /// perception's residual from it `σ·√(1 + 1/n + (t − t̄)²/Σ(tⱼ − t̄)²)`.
    #[test]
    fn the_line_fit_is_exact_on_a_line_and_its_noise_matches_its_closed_form() {
        let v = Vector3::new(0.02, 0.133, -0.004);
        let p0 = Vector3::new(0.4, -0.2, 0.1);
        let mut fit = VelocityFit::default();
        assert!(fit.velocity_m_s().is_none() && fit.velocity_sigma_m_s(1e-3).is_infinite());
        for t in [10.0, 10.03, 10.07, 10.07, 10.1, 10.2] {
            fit.add(t, &(p0 + v * t));
        }
        assert_eq!(fit.len(), 5);
        assert!((fit.velocity_m_s().unwrap() - v).norm() < 1e-9);
        assert!((fit.position_m(10.5).unwrap() - (p0 + v * 10.5)).norm() < 1e-9);
        let (sigma, dt) = (1e-3, 1.0 / 30.0);
        let mut normal = normals();
        for n in [3u32, 8, 15] {
            let (mut s2, mut want, mut r2, mut want_last_r) = (0.0, 0.0, 0.0, 0.0);
            let runs = 20_000;
            for _ in 0..runs {
                let mut fit = VelocityFit::default();
                for j in 0..n {
                    let t = f64::from(j) * dt;
                    fit.add(t, &(p0 + v * t + Vector3::new(normal(), normal(), normal()) * sigma));
                }
                s2 += (fit.velocity_m_s().unwrap().y - v.y).powi(2);
                want = fit.velocity_sigma_m_s(sigma);
                // The next perception, one period after the last, from the line.
                let t = f64::from(n) * dt;
                let next = p0 + v * t + Vector3::new(normal(), normal(), normal()) * sigma;
                r2 += (next.y - fit.position_m(t).unwrap().y).powi(2);
                want_last_r = fit.residual_sigma_m(sigma, t);
            }
            let closed = sigma * (12.0 / f64::from(n * (n * n - 1))).sqrt() / dt;
            let (got_r, want_r) = (
                (r2 / f64::from(runs)).sqrt(),
                sigma
                    * (1.0
                        + 1.0 / f64::from(n)
                        + (f64::from(n + 1) * 0.5).powi(2) * dt * dt * 12.0 / (f64::from(n * (n * n - 1)) * dt * dt))
                        .sqrt(),
            );
            assert!((got_r / want_r - 1.0).abs() < 0.03, "{n}: residual {got_r} vs {want_r}");
            assert!((want_r / want_last_r - 1.0).abs() < 1e-9);
            assert!((want / closed - 1.0).abs() < 1e-9, "{want} vs {closed}");
            let got = (s2 / f64::from(runs)).sqrt();
            assert!((got / closed - 1.0).abs() < 0.03, "{n}: {got} vs {closed}");
        }
    }

    /// A target at constant velocity: the estimate converges to it (first-order filter,
    /// error × e^(−t/τ)) and the prediction to `t` is exact once it has.
    #[test]
    fn constant_velocity_is_learned_and_predicted() {
        let v = Vector3::new(0.0, 5.0 / 60.0, 0.01);
        let mut e = TargetEstimator::default();
        let dt = 1.0 / 30.0;
        for k in 0..60 {
            let t = k as f64 * dt;
            e.update(&P, t, &at(Vector3::new(0.5, -0.4, 0.05) + v * t)).unwrap();
        }
        // 59 steps of 1/30 s through τ = 0.1 s: the error is e^{-19.7} of v.
        assert!((e.velocity_m_s() - v).norm() < 1e-9);
        let t_last = 59.0 * dt;
        let p = e.predicted_position_m(&P, t_last + 0.2).unwrap();
        let truth = Vector3::new(0.5, -0.4, 0.05) + v * (t_last + 0.2);
        assert!((p - truth).norm() < 1e-9);
        // The horizon is capped.
        let far = e.predicted_position_m(&P, t_last + 2.0).unwrap();
        assert!((far - (Vector3::new(0.5, -0.4, 0.05) + v * (t_last + 0.3))).norm() < 1e-9);
    }

    #[test]
    fn an_older_stamp_is_rejected_and_nothing_changes() {
        let mut e = TargetEstimator::default();
        e.update(&P, 1.0, &at(Vector3::new(0.1, 0.2, 0.3))).unwrap();
        let before = e;
        assert!(e.update(&P, 0.5, &at(Vector3::zeros())).is_err());
        assert_eq!(e, before);
        e.clear();
        assert!(e.estimate().is_none() && e.predicted_position_m(&P, 1.0).is_none());
    }

    /// The innovation is the velocity error times the gap: it vanishes for an object that
    /// keeps its velocity (whatever the gaps between perceptions, dropped frames doubling
    /// them) and is `Δv·dt` at the first perception after a velocity step `Δv`.
    #[test]
    fn innovation_is_the_velocity_step_times_the_period() {
        let v = Vector3::new(0.0, 0.1, 0.0);
        let p0 = Vector3::new(0.4, 0.0, 0.1);
        let mut e = TargetEstimator::default();
        let (mut t, dt) = (0.0, 0.1);
        for k in 0..60 {
            t += if k % 7 == 3 { 2.0 * dt } else { dt };
            e.update(&P, t, &at(p0 + v * t)).unwrap();
        }
        assert!(e.innovation_m().norm() < 1e-12, "{}", e.innovation_m());
        let dv = Vector3::new(0.02, -0.1, 0.0);
        let p_step = p0 + v * t;
        e.update(&P, t + dt, &at(p_step + (v + dv) * dt)).unwrap();
        assert!((e.innovation_m() - dv * dt).norm() < 1e-12, "{}", e.innovation_m());
        e.clear();
        e.update(&P, 0.0, &at(p0)).unwrap();
        assert_eq!(*e.innovation_m(), Vector3::zeros());
    }

    /// The closed forms of the innovation's and the velocity estimate's noise against the
    /// sample variance of a long run of a still object under white noise (fixed seed; the
    /// sample variance of 200 000 draws is within 2 % of the true one with overwhelming
    /// probability), at the gains of 30, 10 and 5 Hz.
    #[test]
    fn innovation_and_velocity_noise_match_their_closed_forms() {
        let sigma = 1e-3;
        let mut normal = normals();
        for dt in [1.0 / 30.0, 0.1, 0.2] {
            let mut e = TargetEstimator::default();
            let (mut si, mut sv, mut n) = (0.0, 0.0, 0.0);
            for k in 0..200_100 {
                let p = Vector3::new(0.4, 0.1, 0.2) + Vector3::new(normal(), normal(), normal()) * sigma;
                e.update(&P, k as f64 * dt, &at(p)).unwrap();
                if k >= 100 {
                    si += e.innovation_m().x * e.innovation_m().x;
                    sv += e.velocity_m_s().x * e.velocity_m_s().x;
                    n += 1.0;
                }
            }
            assert!((e.gap_s() - dt).abs() < 1e-9);
            let want_i = TargetEstimator::innovation_sigma_m(&P, sigma, dt);
            let want_v = TargetEstimator::velocity_sigma_m_s(&P, sigma, dt);
            assert!(((si / n).sqrt() / want_i - 1.0).abs() < 0.02, "{dt}: {} vs {want_i}", (si / n).sqrt());
            assert!(((sv / n).sqrt() / want_v - 1.0).abs() < 0.02, "{dt}: {} vs {want_v}", (sv / n).sqrt());
        }
    }

    /// The pose low-pass is the exact discretisation of a first-order lag: a step of size
    /// 1 is followed by 1 − e^(−dt/τ) after one perception.
    #[test]
    fn pose_filter_is_a_first_order_lag() {
        let p = EstimatorParams { pose_filter_s: 0.05, ..P };
        let mut e = TargetEstimator::default();
        e.update(&p, 0.0, &at(Vector3::zeros())).unwrap();
        e.update(&p, 0.02, &at(Vector3::new(1.0, 0.0, 0.0))).unwrap();
        let x = e.estimate().unwrap().base_T_goal.translation_m.x;
        assert!((x - (1.0 - (-0.02f64 / 0.05).exp())).abs() < 1e-15);
    }
}
