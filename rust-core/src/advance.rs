//! Advancing speed α on the trace (§3.5, §3.7, §5).
//!
//! α comes from a PI on the remaining distance, so that the tool does not tail-chase a
//! moving target ("it is important to select an advancing speed for the robot greater
//! than the conveyor belt's nominal speed", §5). The proportional part acts on the
//! signed distance along the line; the integral accumulates the 3-D position error, so
//! that it learns the velocity the target needs whatever its direction, and only its
//! component along `S(p)` enters α:
//!
//! `α = k_p · (p_goal − p)·S + I·S`,  `I = k_i ∫ (p_goal − p) dt`.
//!
//! Within `terminal_m` of the goal the line is too short to define `S` (its last
//! waypoints coincide with the goal), so the advance blends into the direct servo
//! `k_p (p_goal − p) + I`, continuous with the line law on the line. The integral runs
//! only within `integral_zone_m`, while the advance is not saturated and not slowed by
//! an obstacle (conditional anti-windup), and its norm is capped at α_max.

use nalgebra::Vector3;

/// Flat parameters of the PI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdvanceGains {
    /// Cap of the advancing speed α.
    pub alpha_max_m_s: f64,
    /// Proportional gain of the PI.
    pub kp_per_s: f64,
    /// Integral gain of the PI.
    pub ki_per_s2: f64,
    /// The PI integrates only within this remaining distance.
    pub integral_zone_m: f64,
    /// Below this distance the advance blends into the direct servo.
    pub terminal_m: f64,
}

/// The advance of one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Advance {
    /// Cartesian advancing velocity (α S on the line), capped at α_max.
    pub velocity_m_s: Vector3<f64>,
    /// Signed α: the advancing velocity's component along S.
    pub alpha_m_s: f64,
    /// Weight in [0, 1] of the line law (1) against the terminal servo (0); the trace
    /// term is weighted by it too.
    pub line_weight: f64,
    /// α is at its cap.
    pub saturated: bool,
}

/// The PI of §5 that sets the advancing speed α from the remaining distance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AdvancePi {
    integral_m_s: Vector3<f64>,
}

impl AdvancePi {
    /// Forgets the integral.
    pub fn reset(&mut self) {
        self.integral_m_s = Vector3::zeros();
    }

    /// Presets the integral (bumpless start): with the target's estimated velocity, the
    /// PI starts at the steady state a moving target needs instead of building it up.
    pub fn preset(&mut self, integral_m_s: &Vector3<f64>, alpha_max_m_s: f64) {
        let n = integral_m_s.norm();
        self.integral_m_s = if n > alpha_max_m_s { integral_m_s * (alpha_max_m_s / n) } else { *integral_m_s };
    }

    /// Sets the integral's component along the unit vector `axis` to `value` (the pick's
    /// closure: nothing integrated along the approach axis pushes into the support).
    pub fn set_component(&mut self, axis: &Vector3<f64>, value: f64) {
        self.integral_m_s += axis * (value - self.integral_m_s.dot(axis));
    }

    /// Feeds the target's acceleration `a` forward into the integral (`İ = k_i e + a`, see
    /// [`crate::acceleration`]): one step of `a·dt`, the norm capped at `alpha_max_m_s`.
    pub fn accelerate(&mut self, a_m_s2: &Vector3<f64>, dt_s: f64, alpha_max_m_s: f64) {
        self.integral_m_s += a_m_s2 * dt_s;
        let n = self.integral_m_s.norm();
        if n > alpha_max_m_s {
            self.integral_m_s *= alpha_max_m_s / n;
        }
    }

    /// The integral's contribution `k_i ∫ e dt`: at steady state, the target's velocity.
    pub fn integral_m_s(&self) -> &Vector3<f64> {
        &self.integral_m_s
    }

    /// The advance for position error `e = p_goal − p` and unit path direction `s`
    /// (pointing toward the goal), then one integration step if `integrate`.
    pub fn update(
        &mut self,
        gains: &AdvanceGains,
        e: &Vector3<f64>,
        s: &Vector3<f64>,
        dt_s: f64,
        integrate: bool,
    ) -> Advance {
        let adv = self.advance(gains, e, s);
        if integrate && !adv.saturated && e.norm() < gains.integral_zone_m {
            self.integral_m_s += e * (gains.ki_per_s2 * dt_s);
            let n = self.integral_m_s.norm();
            if n > gains.alpha_max_m_s {
                self.integral_m_s *= gains.alpha_max_m_s / n;
            }
        }
        adv
    }

    fn advance(&self, gains: &AdvanceGains, e: &Vector3<f64>, s: &Vector3<f64>) -> Advance {
        let d = e.norm();
        let w = if gains.terminal_m > 0.0 { ((d - gains.terminal_m) / gains.terminal_m).clamp(0.0, 1.0) } else { 1.0 };
        let alpha_line = gains.kp_per_s * e.dot(s) + self.integral_m_s.dot(s);
        let v_line = s * alpha_line;
        let v_terminal = e * gains.kp_per_s + self.integral_m_s;
        let mut v = v_line * w + v_terminal * (1.0 - w);
        let n = v.norm();
        let saturated = n > gains.alpha_max_m_s;
        if saturated {
            v *= gains.alpha_max_m_s / n;
        }
        Advance { velocity_m_s: v, alpha_m_s: v.dot(s), line_weight: w, saturated }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: AdvanceGains =
        AdvanceGains { alpha_max_m_s: 0.3, kp_per_s: 3.0, ki_per_s2: 3.0, integral_zone_m: 0.15, terminal_m: 0.015 };

    /// Closed loop ṗ = v toward a target moving at constant velocity: the integral learns
    /// the target velocity and the remaining distance goes to zero (type-2 loop), where a
    /// P law would lag by v/k_p.
    #[test]
    fn no_tail_chase_for_a_constant_velocity_target() {
        let dt = 1.0 / 60.0;
        let v_t = Vector3::new(0.02, 0.15, 0.0);
        let mut p = Vector3::zeros();
        let mut goal = Vector3::new(0.5, -0.2, 0.1);
        let mut pi = AdvancePi::default();
        for _ in 0..(60 * 20) {
            let e = goal - p;
            let s = e.normalize();
            let a = pi.update(&G, &e, &s, dt, true);
            assert!(a.velocity_m_s.norm() <= G.alpha_max_m_s + 1e-12);
            p += a.velocity_m_s * dt;
            goal += v_t * dt;
        }
        assert!((goal - p).norm() < 1e-3, "lag {}", (goal - p).norm());
        assert!((pi.integral_m_s() - v_t).norm() < 1e-3);
        // P alone would lag by |v|/k_p = 5 cm.
        assert!(v_t.norm() / G.kp_per_s > 0.05);
    }

    #[test]
    fn static_target_is_reached_without_runaway() {
        let dt = 1.0 / 60.0;
        let goal = Vector3::new(0.6, 0.0, 0.0);
        let mut p = Vector3::zeros();
        let mut pi = AdvancePi::default();
        let mut overshoot: f64 = 0.0;
        for _ in 0..(60 * 20) {
            let e = goal - p;
            let s = Vector3::x();
            let a = pi.update(&G, &e, &s, dt, true);
            p += a.velocity_m_s * dt;
            overshoot = overshoot.max(p.x - 0.6);
        }
        assert!((p - goal).norm() < 1e-4);
        assert!(pi.integral_m_s().norm() < 1e-4);
        assert!(overshoot < 0.03, "overshoot {overshoot}");
    }

    /// On the line (e ∥ S) the terminal servo equals the line law: the blend is seamless.
    #[test]
    fn line_and_terminal_laws_agree_on_the_line() {
        let mut pi = AdvancePi { integral_m_s: Vector3::new(0.05, 0.0, 0.0) };
        let s = Vector3::x();
        let far = pi.update(&G, &Vector3::new(0.1, 0.0, 0.0), &s, 0.0, false);
        assert_eq!(far.line_weight, 1.0);
        let near = pi.update(&G, &Vector3::new(0.005, 0.0, 0.0), &s, 0.0, false);
        assert_eq!(near.line_weight, 0.0);
        assert!((near.velocity_m_s - Vector3::new(3.0 * 0.005 + 0.05, 0.0, 0.0)).norm() < 1e-12);
        pi.reset();
        assert_eq!(pi.integral_m_s().norm(), 0.0);
    }
}
