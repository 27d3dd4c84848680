//! The combined control law (§3.5, Eq. 20) and its resolution to joint velocities.
//!
//! Eq. (20) is `q̇ = −J⁺ Aᵀ K e + J⁺ B α` with `e = [C̄(p); e_R]` (Eq. 15),
//! `A = blkdiag(C̄_p, −I)` (Eq. 18) and `B = [S; 0]` (Eq. 19). Its Cartesian part is the
//! twist `[−ξ C̄_pᵀ C̄ + α S; K_R ω_R]`, with `ω_R` the base-frame angular correction of
//! Eq. (13)'s error. The pseudo-inverse is damped (Nakamura–Hanafusa: the damping grows
//! as the manipulability `√det(J Jᵀ)` falls below a threshold) so that the command
//! stays bounded near singularities instead of halting or jumping, and the seventh
//! (redundant) degree of freedom works in the null space on the distance to the joint
//! limits.

use nalgebra::{SMatrix, SVector, Vector3, Vector6};

use crate::model::JointLimits;
use crate::trace::TraceEval;

/// Eq. (20)'s Cartesian twist `[v; ω]` in the base frame.
pub fn eq20_twist(
    trace: &TraceEval,
    alpha_m_s: f64,
    xi_per_s: f64,
    kr_per_s: f64,
    omega_correction: &Vector3<f64>,
) -> Vector6<f64> {
    let v = -(trace.c_p.transpose() * trace.c) * xi_per_s + trace.s * alpha_m_s;
    let w = omega_correction * kr_per_s;
    Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

/// Eq. (12)/(22): `V̇ = −ξ C̄ᵀ C̄_p C̄_pᵀ C̄ − K_R ‖e_R‖²`, the rate of the Lyapunov
/// function for a tool that follows the twist exactly with α = 0.
pub fn eq22_vdot(trace: &TraceEval, xi_per_s: f64, kr_per_s: f64, e_r: &Vector3<f64>) -> f64 {
    let g = trace.c_p.transpose() * trace.c;
    -xi_per_s * g.norm_squared() - kr_per_s * e_r.norm_squared()
}

/// Damped least squares `J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹` and the damping used.
#[derive(Debug, Clone, Copy)]
pub struct DampedPseudoInverse<const N: usize> {
    /// `J⁺`, N × 6.
    pub pinv: SMatrix<f64, N, 6>,
    /// λ, the damping used.
    pub damping: f64,
    /// `√det(J Jᵀ)`.
    pub manipulability: f64,
}

/// `λ² = λ_max² (1 − w/w₀)²` when the manipulability `w = √det(J Jᵀ)` is below `w₀`.
pub fn damped_pseudo_inverse<const N: usize>(
    j: &SMatrix<f64, 6, N>,
    w0: f64,
    lambda_max: f64,
) -> DampedPseudoInverse<N> {
    let d = DampedSystem::new(j, w0, lambda_max);
    let mut inv = SMatrix::<f64, 6, 6>::zeros();
    for k in 0..6 {
        inv.set_column(k, &d.solve(&Vector6::ith(k, 1.0)));
    }
    DampedPseudoInverse { pinv: j.transpose() * inv, damping: d.damping, manipulability: d.manipulability }
}

/// `J Jᵀ + λ² I` factorised, with the damping λ and the manipulability of
/// [`damped_pseudo_inverse`]: `J⁺ x = Jᵀ (J Jᵀ + λ² I)⁻¹ x` by one solve, without forming `J⁺`.
struct DampedSystem {
    /// The Cholesky factor of `J Jᵀ + λ² I`, if `factored` (false if rounding made it
    /// indefinite).
    factor: Lower6,
    factored: bool,
    /// Without a factor the inverse is taken as this multiple of the identity.
    fallback_inverse_scale: f64,
    damping: f64,
    manipulability: f64,
}

/// A symmetric 6 × 6 matrix or its Cholesky factor, by its lower triangle (`m[i][j]`, `i ≥ j`;
/// the upper entries are never read).
type Lower6 = [[f64; 6]; 6];

impl DampedSystem {
    fn new<const N: usize>(j: &SMatrix<f64, 6, N>, w0: f64, lambda_max: f64) -> Self {
        // J Jᵀ is symmetric: only its lower triangle, each entry the sum in the order of
        // nalgebra's product (k ascending), so the result is the same to the bit.
        let mut jjt: Lower6 = [[0.0; 6]; 6];
        for r in 0..6 {
            for c in 0..=r {
                let mut s = j[(r, 0)] * j[(c, 0)];
                for k in 1..N {
                    s += j[(r, k)] * j[(c, k)];
                }
                jjt[r][c] = s;
            }
        }
        // det(J Jᵀ) from its Cholesky factor (singular or indefinite by rounding: w = 0).
        let mut l = jjt;
        let w = if cholesky6(&mut l) { (0..6).map(|k| l[k][k]).product::<f64>().abs() } else { 0.0 };
        let lambda = if w < w0 { lambda_max * (1.0 - w / w0) } else { 0.0 };
        // A tiny floor keeps the factorisation defined exactly at a singularity.
        for (k, row) in jjt.iter_mut().enumerate() {
            row[k] += lambda * lambda + 1e-12;
        }
        let factored = cholesky6(&mut jjt);
        Self {
            factor: jjt,
            factored,
            fallback_inverse_scale: 1.0 / (lambda_max * lambda_max + 1e-12),
            damping: lambda,
            manipulability: w,
        }
    }

    /// `(J Jᵀ + λ² I)⁻¹ v`: `L y = v`, then `Lᵀ x = y` (nalgebra's `Cholesky::solve`, the same
    /// operations in the same order).
    fn solve(&self, v: &Vector6<f64>) -> Vector6<f64> {
        if !self.factored {
            return v * self.fallback_inverse_scale;
        }
        let l = &self.factor;
        let mut b = *v;
        for i in 0..6 {
            let c = b[i] / l[i][i];
            b[i] = c;
            for r in i + 1..6 {
                b[r] -= c * l[r][i];
            }
        }
        for i in (0..6).rev() {
            let mut dot = 0.0;
            for r in i + 1..6 {
                dot += l[r][i] * b[r];
            }
            b[i] = (b[i] - dot) / l[i][i];
        }
        b
    }
}

/// Replaces the symmetric positive-definite `l` (its lower triangle) by its lower Cholesky
/// factor; false when a pivot is not positive (`l` is then partly overwritten). Column by
/// column, each column updated by the ones before it in order: the operations of nalgebra's
/// `Matrix::cholesky`, on the lower triangle only.
fn cholesky6(l: &mut Lower6) -> bool {
    for j in 0..6 {
        for k in 0..j {
            let f = l[j][k];
            for i in j..6 {
                l[i][j] -= f * l[i][k];
            }
        }
        let d = l[j][j];
        // Zero, negative or NaN: not positive definite (as nalgebra's `is_zero`/`try_sqrt`).
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let s = d.sqrt();
        l[j][j] = s;
        for row in l.iter_mut().skip(j + 1) {
            row[j] /= s;
        }
    }
    true
}

/// Fraction of each joint's range, at either end, in which the joint-limit task acts.
pub const JOINT_LIMIT_ZONE: f64 = 0.15;

/// Gradient step away from the joint limits, `−∂H/∂q` of
/// `H = Σ ½ (penetration / zone)²`, where a joint's penetration is how far it is inside
/// the outer [`JOINT_LIMIT_ZONE`] of its range. Zero in the middle of the range, so the
/// redundancy is left alone (and effort low) until a joint nears a limit.
pub fn joint_limit_gradient<const N: usize>(q_rad: &[f64; N], limits: &JointLimits<N>) -> SVector<f64, N> {
    JointLimitZones::new(limits).gradient(q_rad)
}

/// The constants of [`joint_limit_gradient`] for one set of limits (a planner computes them
/// once, not every cycle): each limited joint's zone and the zone's inner edges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimitZones<const N: usize> {
    limited: [bool; N],
    zone: [f64; N],
    /// `q_min + zone` and `q_max − zone`.
    inner_lo: [f64; N],
    inner_hi: [f64; N],
}

impl<const N: usize> JointLimitZones<N> {
    /// The zones of `limits` (a joint without both limits finite has none).
    pub fn new(limits: &JointLimits<N>) -> Self {
        let mut z = Self { limited: [false; N], zone: [0.0; N], inner_lo: [0.0; N], inner_hi: [0.0; N] };
        for i in 0..N {
            let (lo, hi) = (limits.q_min_rad[i], limits.q_max_rad[i]);
            if lo.is_finite() && hi.is_finite() {
                let zone = JOINT_LIMIT_ZONE * (hi - lo);
                z.limited[i] = true;
                z.zone[i] = zone;
                z.inner_lo[i] = lo + zone;
                z.inner_hi[i] = hi - zone;
            }
        }
        z
    }

    /// [`joint_limit_gradient`] at `q_rad`.
    pub fn gradient(&self, q_rad: &[f64; N]) -> SVector<f64, N> {
        let mut g = SVector::<f64, N>::zeros();
        for i in 0..N {
            if self.limited[i] {
                let below = (self.inner_lo[i] - q_rad[i]).max(0.0);
                let above = (q_rad[i] - self.inner_hi[i]).max(0.0);
                g[i] = (below - above) / self.zone[i];
            }
        }
        g
    }
}

/// `q̇ = J⁺ twist + (I − J⁺ J) q̇₀`.
pub fn resolve<const N: usize>(
    j: &SMatrix<f64, 6, N>,
    dpi: &DampedPseudoInverse<N>,
    twist: &Vector6<f64>,
    qd_secondary: &SVector<f64, N>,
) -> SVector<f64, N> {
    let primary = dpi.pinv * twist;
    let projected = qd_secondary - dpi.pinv * (j * qd_secondary);
    primary + projected
}

/// Result of [`resolve_within_bounds`].
#[derive(Debug, Clone, Copy)]
pub struct Resolution<const N: usize> {
    /// The joint velocity.
    pub qd_rad_s: SVector<f64, N>,
    /// Joints held at a bound (bit i = joint i).
    pub saturated_mask: u32,
    /// λ, the damping used.
    pub damping: f64,
    /// `√det(J Jᵀ)`.
    pub manipulability: f64,
}

/// Eq. (20) resolved with joint bounds, in the spirit of Saturation in the Null Space
/// (Flacco, De Luca, Khatib 2012): when the solution drives a joint outside
/// `[qd_lo, qd_hi]` (its braking interval before a position limit), that joint is held
/// at the bound and the twist is re-solved with the remaining joints, so the tool keeps
/// its Cartesian direction instead of being dragged off the line by the saturated joint.
/// At most N re-solves, each a 6×6 factorisation; no allocation.
pub fn resolve_within_bounds<const N: usize>(
    j: &SMatrix<f64, 6, N>,
    twist: &Vector6<f64>,
    qd_secondary: &SVector<f64, N>,
    qd_lo: &[f64; N],
    qd_hi: &[f64; N],
    w0: f64,
    lambda_max: f64,
) -> Resolution<N> {
    let mut active = 0u32;
    let mut fixed = SVector::<f64, N>::zeros();
    let mut last = None;
    for _ in 0..=N {
        // The first pass (usually the only one) has no joint held: J itself, and nothing to
        // take off the twist.
        let mut masked: SMatrix<f64, 6, N>;
        let mut sec = *qd_secondary;
        let (ja, rest) = if active == 0 {
            (j, *twist)
        } else {
            masked = *j;
            for i in 0..N {
                if active & (1 << i) != 0 {
                    masked.set_column(i, &nalgebra::Vector6::zeros());
                    sec[i] = 0.0;
                }
            }
            (&masked, twist - j * fixed)
        };
        let dpi = DampedSystem::new(ja, w0, lambda_max);
        // `J⁺ rest + (I − J⁺ J) sec` as `sec + J⁺ (rest − J sec)`: one solve with the factor
        // instead of forming J⁺ (equal in exact arithmetic; rounding differs in the last bits).
        let mut qd = sec + ja.tr_mul(&dpi.solve(&(rest - ja * sec)));
        for i in 0..N {
            if active & (1 << i) != 0 {
                qd[i] = fixed[i];
            }
        }
        // The joint that leaves its bounds the most (relative to its interval).
        let mut worst: Option<(usize, f64)> = None;
        for i in 0..N {
            if active & (1 << i) != 0 {
                continue;
            }
            let excess = (qd[i] - qd_hi[i]).max(qd_lo[i] - qd[i]);
            if excess > 1e-12 && worst.is_none_or(|(_, e)| excess > e) {
                worst = Some((i, excess));
            }
        }
        last = Some(Resolution {
            qd_rad_s: qd,
            saturated_mask: active,
            damping: dpi.damping,
            manipulability: dpi.manipulability,
        });
        match worst {
            None => break,
            Some((i, _)) => {
                active |= 1 << i;
                fixed[i] = qd[i].clamp(qd_lo[i].min(qd_hi[i]), qd_hi[i].max(qd_lo[i]));
            }
        }
    }
    let mut r = last.expect("the loop runs at least once");
    // Bounds are hard: clamp whatever the last solve left (all joints fixed at worst).
    for i in 0..N {
        r.qd_rad_s[i] = r.qd_rad_s[i].clamp(qd_lo[i].min(qd_hi[i]), qd_hi[i].max(qd_lo[i]));
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{KinematicsData, forward_kinematics};
    use crate::model::{PANDA_Q_READY_RAD, panda};

    #[test]
    fn undamped_pseudo_inverse_reproduces_the_twist_and_nullspace_is_invisible() {
        let model = panda();
        let mut data = KinematicsData::<7>::new();
        forward_kinematics(&model, &PANDA_Q_READY_RAD, &mut data);
        let dpi = damped_pseudo_inverse(&data.jacobian, 1e-6, 0.05);
        assert_eq!(dpi.damping, 0.0);
        let twist = Vector6::new(0.1, -0.2, 0.05, 0.3, 0.0, -0.1);
        let sec = joint_limit_gradient(&[2.8, 1.7, -2.8, -0.2, 1.0, 3.7, 2.5], &model.limits);
        let qd = resolve(&data.jacobian, &dpi, &twist, &sec);
        assert!((data.jacobian * qd - twist).norm() < 1e-9);
        assert!(sec.norm() > 0.1);
        // Mid-range joints are left alone; a joint near q_max is pushed down.
        let mid = joint_limit_gradient(&[0.0, 0.0, 0.0, -1.57, 0.0, 1.87, 0.0], &model.limits);
        assert_eq!(mid.norm(), 0.0);
        assert!(sec[0] < 0.0 && sec[2] > 0.0);
    }

    /// With joint 1 blocked, the remaining six joints still produce the twist exactly
    /// (the Panda is redundant), where a plain clamp would distort it.
    #[test]
    fn saturated_joint_is_held_and_the_twist_kept() {
        let model = panda();
        let mut data = KinematicsData::<7>::new();
        forward_kinematics(&model, &[0.2, -0.5, 0.3, -2.0, 0.4, 1.8, 0.5], &mut data);
        let twist = Vector6::new(0.0, 0.3, 0.0, 0.0, 0.0, 0.0);
        let free =
            resolve(&data.jacobian, &damped_pseudo_inverse(&data.jacobian, 1e-6, 0.05), &twist, &SVector::zeros());
        assert!(free[0].abs() > 0.05);
        let mut lo = [-10.0; 7];
        let mut hi = [10.0; 7];
        lo[0] = 0.0;
        hi[0] = 0.0;
        let r = resolve_within_bounds(&data.jacobian, &twist, &SVector::zeros(), &lo, &hi, 1e-6, 0.05);
        assert_eq!(r.saturated_mask, 1);
        assert_eq!(r.qd_rad_s[0], 0.0);
        assert!((data.jacobian * r.qd_rad_s - twist).norm() < 1e-9);
    }

    /// Without a bound reached, the resolution's one solve equals the explicit formula
    /// `J⁺ twist + (I − J⁺ J) q̇₀` with `J⁺` formed, damped or not.
    #[test]
    fn unbounded_resolution_equals_the_explicit_pseudo_inverse() {
        let model = panda();
        let mut data = KinematicsData::<7>::new();
        let twist = Vector6::new(0.1, -0.2, 0.05, 0.3, 0.0, -0.1);
        let sec = SVector::<f64, 7>::from([0.2, -0.1, 0.3, 0.05, -0.2, 0.1, 0.4]);
        let (lo, hi) = ([-1e3; 7], [1e3; 7]);
        let mut damped = false;
        for (q, w0) in [
            (PANDA_Q_READY_RAD, 1e-6),
            ([0.3, -0.4, 0.2, -2.0, 0.5, 1.9, -0.6], 1e-6),
            // Near the stretched elbow with a large threshold: damped.
            ([0.0, 0.0, 0.0, -0.08, 0.0, 0.0, 0.0], 0.05),
        ] {
            forward_kinematics(&model, &q, &mut data);
            let dpi = damped_pseudo_inverse(&data.jacobian, w0, 0.1);
            let want = resolve(&data.jacobian, &dpi, &twist, &sec);
            let r = resolve_within_bounds(&data.jacobian, &twist, &sec, &lo, &hi, w0, 0.1);
            assert_eq!(r.saturated_mask, 0);
            assert_eq!((r.damping, r.manipulability), (dpi.damping, dpi.manipulability));
            damped |= r.damping > 0.0;
            assert!(
                (r.qd_rad_s - want).norm() <= 1e-12 * (1.0 + want.norm()),
                "at {q:?}: {}",
                (r.qd_rad_s - want).norm()
            );
        }
        assert!(damped, "one case must be damped");
    }

    /// The lower-triangle factorisation and solve are nalgebra's Cholesky, bit for bit.
    #[test]
    fn damped_system_matches_nalgebra_cholesky() {
        let model = panda();
        let mut data = KinematicsData::<7>::new();
        for q in [PANDA_Q_READY_RAD, [0.3, -0.4, 0.2, -2.0, 0.5, 1.9, -0.6], [0.0, 0.0, 0.0, -0.08, 0.0, 0.0, 0.0]] {
            forward_kinematics(&model, &q, &mut data);
            let j = data.jacobian;
            let jjt = j * j.transpose();
            let d = DampedSystem::new(&j, 0.05, 0.1);
            let want_w = jjt.cholesky().map_or(0.0, |c| c.l_dirty().diagonal().iter().product::<f64>().abs());
            assert_eq!(d.manipulability, want_w);
            let reg = jjt + SMatrix::<f64, 6, 6>::identity() * (d.damping * d.damping + 1e-12);
            let chol = reg.cholesky().unwrap();
            assert!(d.factored);
            let l = d.factor;
            for r in 0..6 {
                for c in 0..=r {
                    assert_eq!(l[r][c], chol.l_dirty()[(r, c)]);
                }
            }
            let v = Vector6::new(0.1, -0.2, 0.05, 0.3, 0.0, -0.1);
            assert_eq!(d.solve(&v), chol.solve(&v));
            assert_eq!(damped_pseudo_inverse(&j, 0.05, 0.1).pinv, j.transpose() * chol.inverse());
        }
        // Not positive definite: no factor, as nalgebra.
        let mut singular: Lower6 = [[0.0; 6]; 6];
        singular[0][0] = 1.0;
        assert!(!cholesky6(&mut singular));
        assert!(SMatrix::<f64, 6, 6>::from_diagonal_element(0.0).cholesky().is_none());
    }

    #[test]
    fn command_stays_bounded_through_a_singularity() {
        let model = panda();
        let mut data = KinematicsData::<7>::new();
        // Elbow almost stretched (joint 4 near 0) and wrist aligned: a boundary singularity.
        let twist = Vector6::new(0.3, 0.0, 0.0, 0.0, 0.0, 0.0);
        let mut worst: f64 = 0.0;
        for k in 0..=50 {
            let q = [0.0, 0.0, 0.0, -0.0698 - 0.002 * k as f64, 0.0, 0.0, 0.0];
            forward_kinematics(&model, &q, &mut data);
            let dpi = damped_pseudo_inverse(&data.jacobian, 0.02, 0.1);
            let qd = resolve(&data.jacobian, &dpi, &twist, &SVector::zeros());
            worst = worst.max(qd.norm());
            assert!(qd.iter().all(|v| v.is_finite()));
        }
        // ‖J⁺‖ ≤ 1/(2λ) bounds the command: 0.3 m/s / (2 · ~0.1) with margin.
        assert!(worst < 5.0, "worst {worst}");
    }
}
