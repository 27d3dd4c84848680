//! Franka limits, guaranteed.
//!
//! The robot checks the commanded joint-velocity stream by finite differences over
//! 1 ms (`franka_limits.md`). The quintic sigmoid of Eq. (24), taken from rest over the
//! rise time `T_c`, has peak slope `15/8` and peak curvature `10/√3` (in units of its
//! step per `T_c` and `T_c²`), so one transition of size `Δv` stays inside the
//! acceleration and jerk limits when
//! `Δv ≤ min(a_max · T_c / 1.875, j_max · T_c² / 5.7735)`.
//! The planner shapes its setpoints with that per-step budget (uniformly, so the
//! Cartesian direction of the motion is kept), and brakes before position limits; the
//! interpolator then enforces the exact discrete limits on every sample it emits.

use crate::model::JointLimits;

/// `max σ'(τ)` of the quintic sigmoid (at τ = 1/2).
pub const SIGMOID_PEAK_SLOPE: f64 = 1.875;
/// `max |σ''(τ)|` of the quintic sigmoid (at τ = 1/2 ∓ √3/6).
pub const SIGMOID_PEAK_CURVATURE: f64 = 5.773_502_691_896_258;

/// Per-joint limits scaled by the safety margin, and the per-setpoint velocity step
/// they allow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepBudget<const N: usize> {
    /// Lower position limit raised by `position_margin_rad`.
    pub q_min_rad: [f64; N],
    /// Upper position limit lowered by `position_margin_rad`.
    pub q_max_rad: [f64; N],
    /// Velocity limit × margin.
    pub qd_max_rad_s: [f64; N],
    /// Acceleration limit × margin.
    pub qdd_max_rad_s2: [f64; N],
    /// Jerk limit × margin.
    pub qddd_max_rad_s3: [f64; N],
    /// Largest velocity change of one transition from rest over `rise_time_s`.
    pub step_rad_s: [f64; N],
    /// Nominal time between setpoints.
    pub setpoint_period_s: f64,
    /// Sigmoid rise time `T_c`.
    pub rise_time_s: f64,
    /// Time a velocity may be held before the stream ramps down by itself.
    pub hold_time_s: f64,
}

impl<const N: usize> StepBudget<N> {
    /// `margin` in (0, 1] scales velocity, acceleration and jerk limits;
    /// `position_margin_rad` shrinks the position range on both sides.
    pub fn new(
        limits: &JointLimits<N>,
        margin: f64,
        position_margin_rad: f64,
        setpoint_period_s: f64,
        rise_time_s: f64,
        hold_time_s: f64,
    ) -> Self {
        let mut b = StepBudget {
            q_min_rad: [0.0; N],
            q_max_rad: [0.0; N],
            qd_max_rad_s: [0.0; N],
            qdd_max_rad_s2: [0.0; N],
            qddd_max_rad_s3: [0.0; N],
            step_rad_s: [0.0; N],
            setpoint_period_s,
            rise_time_s,
            hold_time_s,
        };
        for i in 0..N {
            b.q_min_rad[i] = limits.q_min_rad[i] + position_margin_rad;
            b.q_max_rad[i] = limits.q_max_rad[i] - position_margin_rad;
            b.qd_max_rad_s[i] = margin * limits.qd_max_rad_s[i];
            b.qdd_max_rad_s2[i] = margin * limits.qdd_max_rad_s2[i];
            b.qddd_max_rad_s3[i] = margin * limits.qddd_max_rad_s3[i];
            b.step_rad_s[i] = (b.qdd_max_rad_s2[i] * rise_time_s / SIGMOID_PEAK_SLOPE)
                .min(b.qddd_max_rad_s3[i] * rise_time_s * rise_time_s / SIGMOID_PEAK_CURVATURE);
        }
        b
    }

    /// The largest factor in (0, 1] that brings every joint of `qd_rad_s` within its velocity
    /// limit: scaling all joints by it keeps the direction of the motion.
    pub fn velocity_limit_scale(&self, qd_rad_s: &[f64]) -> f64 {
        let mut s: f64 = 1.0;
        for (qd, lim) in qd_rad_s.iter().zip(self.qd_max_rad_s.iter()) {
            if qd.abs() > *lim {
                s = s.min(lim / qd.abs());
            }
        }
        s
    }

    /// Interval of velocities that joint `i` may be commanded for the next
    /// `travel_time_s` (starting at `q_rad`) and still stop inside its position range,
    /// braking one budget step per setpoint period after holding for `hold_time_s`.
    pub fn braking_interval(&self, i: usize, q_rad: f64, travel_time_s: f64) -> (f64, f64) {
        let t_p = self.setpoint_period_s.max(self.rise_time_s);
        // Distance covered at |v|: v·(travel + hold + T_p/2) + v²·T_p / (2·step).
        let a = t_p / (2.0 * self.step_rad_s[i]);
        let b = travel_time_s + self.hold_time_s + 0.5 * t_p;
        let bound = |room: f64| {
            if room <= 0.0 { 0.0 } else { 2.0 * room / (b + (b * b + 4.0 * a * room).sqrt()) }
        };
        let hi = if self.q_max_rad[i].is_finite() { bound(self.q_max_rad[i] - q_rad) } else { f64::INFINITY };
        let lo = if self.q_min_rad[i].is_finite() { -bound(q_rad - self.q_min_rad[i]) } else { f64::NEG_INFINITY };
        (lo.max(-self.qd_max_rad_s[i]), hi.min(self.qd_max_rad_s[i]))
    }

    /// [`Self::braking_interval`] of every joint at `q_rad`: the lower bounds, then the upper.
    pub fn braking_intervals(&self, q_rad: &[f64; N], travel_time_s: f64) -> ([f64; N], [f64; N]) {
        let mut lo = [0.0; N];
        let mut hi = [0.0; N];
        for i in 0..N {
            (lo[i], hi[i]) = self.braking_interval(i, q_rad[i], travel_time_s);
        }
        (lo, hi)
    }
}

/// How the planner's wish was changed to fit the limits.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ShapeReport {
    /// Fraction in [0, 1] of the requested change that was applied to every joint.
    pub step_scale: f64,
    /// True when some joint had to be clamped on its own (braking at a position limit).
    pub clamped: bool,
}

/// Shapes the planner's desired joint velocity `qd_desired` into a setpoint reachable
/// from the previous setpoint `qd_previous` within one transition, inside the velocity
/// limits and braking before position limits. The change is scaled uniformly so that
/// the Cartesian direction of the motion is kept.
pub fn shape_setpoint<const N: usize>(
    budget: &StepBudget<N>,
    q_rad: &[f64; N],
    qd_previous: &[f64; N],
    qd_desired: &[f64; N],
    qd_out: &mut [f64; N],
) -> ShapeReport {
    let (lo, hi) = budget.braking_intervals(q_rad, budget.setpoint_period_s);
    shape_setpoint_within(budget, &lo, &hi, qd_previous, qd_desired, qd_out)
}

/// [`shape_setpoint`] with the braking intervals at `q_rad` over one setpoint period given
/// ([`StepBudget::braking_intervals`], `braking_lo`/`braking_hi`): a planner that computed
/// them for its own resolution does not compute them again.
pub fn shape_setpoint_within<const N: usize>(
    budget: &StepBudget<N>,
    braking_lo: &[f64; N],
    braking_hi: &[f64; N],
    qd_previous: &[f64; N],
    qd_desired: &[f64; N],
    qd_out: &mut [f64; N],
) -> ShapeReport {
    let mut scale: f64 = 1.0;
    let mut intervals = [(0.0, 0.0); N];
    for i in 0..N {
        let (blo, bhi) = (braking_lo[i], braking_hi[i]);
        let lo = blo.max(qd_previous[i] - budget.step_rad_s[i]);
        let hi = bhi.min(qd_previous[i] + budget.step_rad_s[i]);
        intervals[i] = (lo, hi);
        let delta = qd_desired[i] - qd_previous[i];
        // Largest s with qd_previous + s·delta inside [lo, hi]. A joint whose previous
        // setpoint already lies outside (a braking bound shrank) is clamped on its own
        // below and does not hold the other joints back.
        if qd_previous[i] < lo || qd_previous[i] > hi {
            continue;
        }
        if delta > 0.0 {
            scale = scale.min((hi - qd_previous[i]) / delta);
        } else if delta < 0.0 {
            scale = scale.min((lo - qd_previous[i]) / delta);
        }
    }
    let scale = scale.clamp(0.0, 1.0);
    let mut clamped = false;
    for i in 0..N {
        let v = qd_previous[i] + scale * (qd_desired[i] - qd_previous[i]);
        let (lo, hi) = intervals[i];
        // An empty interval means the braking bound moved further than one step: take the
        // full step toward it.
        let c = if lo <= hi {
            v.clamp(lo, hi)
        } else if hi < qd_previous[i] {
            qd_previous[i] - budget.step_rad_s[i]
        } else {
            qd_previous[i] + budget.step_rad_s[i]
        };
        clamped |= c != v;
        qd_out[i] = c;
    }
    ShapeReport { step_scale: scale, clamped }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::panda;

    fn budget() -> StepBudget<7> {
        StepBudget::new(&panda().limits, 0.9, 0.02, 1.0 / 60.0, 0.8 / 60.0, 0.05)
    }

    /// The margined limits of franka_limits.md are 0.9 × (2.175, …, 2.61) rad/s: a command at
    /// twice joint 4's limit (and within the others) is scaled by exactly 1/2.
    #[test]
    fn velocity_limit_scale_is_the_tightest_joint_ratio() {
        let b = budget();
        assert!((b.qd_max_rad_s[3] - 0.9 * 2.175).abs() < 1e-12);
        let mut qd = [0.1; 7];
        assert_eq!(b.velocity_limit_scale(&qd), 1.0);
        qd[3] = -2.0 * b.qd_max_rad_s[3];
        qd[6] = 1.5 * b.qd_max_rad_s[6];
        assert!((b.velocity_limit_scale(&qd) - 0.5).abs() < 1e-15);
    }

    /// The sigmoid constants are the extrema of σ' and σ'' of Eq. (24).
    #[test]
    fn sigmoid_peak_constants_are_the_extrema() {
        let mut s1: f64 = 0.0;
        let mut s2: f64 = 0.0;
        for k in 0..=100_000 {
            let t = k as f64 / 100_000.0;
            s1 = s1.max(30.0 * t * t * (t - 1.0) * (t - 1.0));
            s2 = s2.max((60.0 * t * (2.0 * t * t - 3.0 * t + 1.0)).abs());
        }
        assert!((s1 - SIGMOID_PEAK_SLOPE).abs() < 1e-9);
        assert!((s2 - SIGMOID_PEAK_CURVATURE).abs() < 1e-6);
    }

    #[test]
    fn shaping_keeps_direction_of_change_and_step_budget() {
        let b = budget();
        let q = crate::model::PANDA_Q_READY_RAD;
        let prev = [0.0; 7];
        let desired = [1.0, 0.5, -0.2, 0.0, 0.3, 0.1, -1.0];
        let mut out = [0.0; 7];
        let r = shape_setpoint(&b, &q, &prev, &desired, &mut out);
        assert!(r.step_scale < 1.0 && !r.clamped);
        for i in 0..7 {
            assert!((out[i] - r.step_scale * desired[i]).abs() < 1e-12);
            assert!(out[i].abs() <= b.step_rad_s[i] + 1e-12);
        }
    }

    #[test]
    fn braking_interval_shrinks_to_zero_at_the_limit() {
        let b = budget();
        let (_, hi_far) = b.braking_interval(0, 0.0, 1.0 / 60.0);
        let (_, hi_near) = b.braking_interval(0, b.q_max_rad[0] - 0.01, 1.0 / 60.0);
        let (_, hi_at) = b.braking_interval(0, b.q_max_rad[0], 1.0 / 60.0);
        assert_eq!(hi_far, b.qd_max_rad_s[0]);
        assert!(hi_near > 0.0 && hi_near < 0.2);
        assert_eq!(hi_at, 0.0);
    }
}
