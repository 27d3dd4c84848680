//! Advancing speed α on the trace (§3.5, §3.7, §5).
//!
//! α comes from a PI on the signed remaining distance along the line, so that it does
//! not tail-chase a moving target ("it is important to select an advancing speed for
//! the robot greater than the conveyor belt's nominal speed", §5): the integral supplies
//! the steady-state speed a moving target needs, the proportional part closes the gap.
//! The integral only runs inside `integral_zone_m` and while the motion is not slowed by
//! an external scale (conditional anti-windup), and its contribution is clamped to α_max.

/// Flat parameters of the PI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdvanceGains {
    pub alpha_max_m_s: f64,
    pub kp_per_s: f64,
    pub ki_per_s2: f64,
    pub integral_zone_m: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AdvancePi {
    integral_m_s: f64,
}

impl AdvancePi {
    pub fn reset(&mut self) {
        self.integral_m_s = 0.0;
    }

    /// The integral's contribution, `k_i ∫ e dt`.
    pub fn integral_m_s(&self) -> f64 {
        self.integral_m_s
    }

    /// α for the signed remaining distance `error_m` (positive when the goal is ahead).
    /// `integrate` is false while an external scale or an obstacle slows the motion.
    pub fn update(&mut self, gains: &AdvanceGains, error_m: f64, dt_s: f64, integrate: bool) -> f64 {
        let p = gains.kp_per_s * error_m;
        if integrate && error_m.abs() < gains.integral_zone_m {
            let candidate = self.integral_m_s + gains.ki_per_s2 * error_m * dt_s;
            // Do not integrate further into saturation.
            let saturated_same_side = (p + candidate).abs() > gains.alpha_max_m_s && candidate.abs() > self.integral_m_s.abs();
            if !saturated_same_side {
                self.integral_m_s = candidate.clamp(-gains.alpha_max_m_s, gains.alpha_max_m_s);
            }
        }
        (p + self.integral_m_s).clamp(-gains.alpha_max_m_s, gains.alpha_max_m_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: AdvanceGains = AdvanceGains { alpha_max_m_s: 0.3, kp_per_s: 2.0, ki_per_s2: 1.0, integral_zone_m: 0.15 };

    /// Closed loop ṡ = α with a target moving at constant speed v: the integral drives the
    /// remaining distance to zero (type-2 loop), where a P law would lag by v/k_p.
    #[test]
    fn no_tail_chase_for_a_constant_speed_target() {
        let (mut s, mut target, v, dt) = (0.0, 0.5, 0.1, 1.0 / 60.0);
        let mut pi = AdvancePi::default();
        for _ in 0..(60 * 30) {
            let a = pi.update(&G, target - s, dt, true);
            s += a * dt;
            target += v * dt;
        }
        assert!((target - s).abs() < 1e-3, "lag {}", target - s);
        assert!((pi.integral_m_s() - v).abs() < 1e-3);
    }

    #[test]
    fn static_target_is_reached_without_runaway() {
        let (mut s, dt) = (0.0, 1.0 / 60.0);
        let mut pi = AdvancePi::default();
        let mut overshoot: f64 = 0.0;
        for _ in 0..(60 * 20) {
            let a = pi.update(&G, 0.6 - s, dt, true);
            assert!(a.abs() <= G.alpha_max_m_s);
            s += a * dt;
            overshoot = overshoot.max(s - 0.6);
        }
        assert!((s - 0.6).abs() < 1e-4);
        assert!(overshoot < 0.03, "overshoot {overshoot}");
    }
}
