//! Trace control geometry (§3.3, Eqs. 2–11).
//!
//! Around the waypoint closest to the end-effector, the 2L+1 waypoints are fitted by
//! least squares with two univariate polynomials of degree D in one basis variable ζ
//! (Eqs. 2–3), the curve being their intersection `C(p) = 0` (Eq. 5). ζ is the axis
//! whose power matrix (Eq. 4) has the lowest condition number. From the fit come
//! `C(p)` (Eq. 5), its Jacobian `C_p(p)` (Eq. 9) and the null-space direction `S(p)`
//! (Eq. 11), normalised and oriented along the path toward the goal.
//!
//! Two numerical choices the paper leaves open: the power matrix is built from the
//! centred basis variable (so that the criterion does not depend on where the robot's
//! base is), and the fit itself is solved in the centred *and scaled* variable, which
//! spans the same polynomials and so gives the same curve with a well-conditioned
//! normal matrix. Everything is on fixed-size arrays: no allocation.

use nalgebra::{Matrix2x3, Vector2, Vector3};

/// Largest half window `L` (the window has up to `2L+1` waypoints).
pub const MAX_HALF_WINDOW: usize = 16;
/// Largest window length.
pub const MAX_WINDOW: usize = 2 * MAX_HALF_WINDOW + 1;
/// Largest polynomial degree `D`.
pub const MAX_DEGREE: usize = 4;
const M: usize = MAX_DEGREE + 1;

/// The local polynomial approximation `C̄(p)|_ζ` of the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceFit {
    /// Basis variable ζ: 0 = x, 1 = y, 2 = z.
    pub axis: usize,
    /// Degree actually used (reduced when the window has fewer than D+1 points).
    pub degree: usize,
    /// Condition number of the power matrix of the chosen axis (Eq. 4, centred; see
    /// `condition_of_hankel`).
    pub condition_number: f64,
    center: f64,
    scale: f64,
    /// Coefficients Γ of the two dependent coordinates, in the scaled variable.
    gamma: [[f64; M]; 2],
    /// Direction of travel along the window (first → last waypoint).
    forward: Vector3<f64>,
}

/// `C̄(p)`, `C̄_p(p)` and the unit advancing direction at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceEval {
    /// Eq. (5): residual of the two dependent coordinates.
    pub c: Vector2<f64>,
    /// Eq. (9).
    pub c_p: Matrix2x3<f64>,
    /// Eq. (11), normalised, with `S · forward > 0`.
    pub s: Vector3<f64>,
}

impl TraceFit {
    /// Fits `points` (ordered along the path, 2..=MAX_WINDOW of them) with degree
    /// `degree` (1..=MAX_DEGREE). Returns `None` when the points do not span a curve
    /// (all coincident) or the sizes are out of range.
    pub fn fit(points: &[Vector3<f64>], degree: usize) -> Option<TraceFit> {
        let n = points.len();
        if !(2..=MAX_WINDOW).contains(&n) || !(1..=MAX_DEGREE).contains(&degree) {
            return None;
        }
        // Fixed sizes (K = D+1) let the compiler unroll the power sums and the small
        // factorisations.
        match degree.min(n - 1) {
            1 => Self::fit_k::<2>(points),
            2 => Self::fit_k::<3>(points),
            3 => Self::fit_k::<4>(points),
            _ => Self::fit_k::<5>(points),
        }
    }

    /// [`Self::fit`] with `K = D + 1` coefficients per dependent coordinate.
    fn fit_k<const K: usize>(points: &[Vector3<f64>]) -> Option<TraceFit> {
        let n = points.len();
        let d = K - 1;
        let forward = points[n - 1] - points[0];
        if forward.norm() < 1e-12 {
            return None;
        }
        // Eq. (4) criterion: choose ζ with the best-conditioned power matrix (the three
        // axes' power sums in one pass over the window).
        let mut mean = [0.0; 3];
        for (axis, m) in mean.iter_mut().enumerate() {
            *m = points.iter().map(|p| p[axis]).sum::<f64>() / n as f64;
        }
        let mut moments = [[0.0; 2 * MAX_DEGREE + 1]; 3];
        for p in points {
            for axis in 0..3 {
                accumulate_powers::<K>(&mut moments[axis], p[axis] - mean[axis]);
            }
        }
        for mo in &mut moments {
            mo[0] = n as f64;
        }
        let (condition_number, axis) = best_axis::<K>(&moments);
        if !condition_number.is_finite() {
            return None;
        }
        let (b, c) = dependents(axis);
        let lo = points.iter().map(|p| p[axis]).fold(f64::INFINITY, f64::min);
        let hi = points.iter().map(|p| p[axis]).fold(f64::NEG_INFINITY, f64::max);
        let center = 0.5 * (lo + hi);
        let scale = 0.5 * (hi - lo);
        if scale < 1e-12 {
            return None;
        }
        // Normal equations (Xᵀ X) Γᵀ = Xᵀ Ỹ in the scaled variable (Eq. 3). XᵀX is the
        // Hankel matrix of the power sums Σ u^(r+k).
        let mut moments = [0.0; 2 * MAX_DEGREE + 1];
        let mut atb = [[0.0; M]; 2];
        for p in points {
            let u = (p[axis] - center) / scale;
            atb[0][0] += p[b];
            atb[1][0] += p[c];
            let mut pw = u;
            for j in 1..2 * K - 1 {
                moments[j] += pw;
                if j < K {
                    atb[0][j] += pw * p[b];
                    atb[1][j] += pw * p[c];
                }
                pw *= u;
            }
        }
        // Σ u⁰: the count, exactly (as adding n ones gives).
        moments[0] = n as f64;
        let gamma = solve_normal_equations::<K>(&moments, &atb)?;
        Some(TraceFit { axis, degree: d, condition_number, center, scale, gamma, forward })
    }

    /// Polynomial value and derivative (with respect to the unscaled ζ) of dependent `dep`.
    fn poly(&self, dep: usize, zeta: f64) -> (f64, f64) {
        let u = (zeta - self.center) / self.scale;
        let g = &self.gamma[dep];
        let mut v = 0.0;
        let mut dv = 0.0;
        for k in (0..=self.degree).rev() {
            dv = dv * u + v;
            v = v * u + g[k];
        }
        (v, dv / self.scale)
    }

    /// The curve point at basis coordinate `zeta`.
    pub fn point_at(&self, zeta: f64) -> Vector3<f64> {
        let (b, c) = dependents(self.axis);
        let mut p = Vector3::zeros();
        p[self.axis] = zeta;
        p[b] = self.poly(0, zeta).0;
        p[c] = self.poly(1, zeta).0;
        p
    }

    /// Eqs. (5), (9), (11) at `p`.
    pub fn eval(&self, p: &Vector3<f64>) -> TraceEval {
        let (a, b, c) = (self.axis, dependents(self.axis).0, dependents(self.axis).1);
        let (fb, dfb) = self.poly(0, p[a]);
        let (fc, dfc) = self.poly(1, p[a]);
        let mut c_p = Matrix2x3::zeros();
        c_p[(0, a)] = -dfb;
        c_p[(0, b)] = 1.0;
        c_p[(1, a)] = -dfc;
        c_p[(1, c)] = 1.0;
        let mut s = Vector3::zeros();
        s[a] = 1.0;
        s[b] = dfb;
        s[c] = dfc;
        let mut s = s.normalize();
        if s.dot(&self.forward) < 0.0 {
            s = -s;
        }
        TraceEval { c: Vector2::new(p[b] - fb, p[c] - fc), c_p, s }
    }
}

/// The axis of the lowest criterion ([`condition_of_hankel`]) and its value, the first axis
/// on a tie (`(∞, 0)` when none is finite). The most promising axis (lowest
/// [`condition_lower_bound`]) is evaluated first, and an axis whose bound already loses to
/// the best so far is not evaluated: the result is the plain scan's, to the bit.
#[inline(always)]
fn best_axis<const K: usize>(moments: &[[f64; 2 * MAX_DEGREE + 1]; 3]) -> (f64, usize) {
    let bound: [f64; 3] = core::array::from_fn(|a| condition_lower_bound::<K>(&moments[a]));
    let mut order = [0, 1, 2];
    // Three elements: a fixed sorting network (NaN bounds compare false and stay put).
    for (i, j) in [(0, 1), (1, 2), (0, 1)] {
        if bound[order[j]] < bound[order[i]] {
            order.swap(i, j);
        }
    }
    let mut best = (f64::INFINITY, 0usize);
    for axis in order {
        // The criterion is at least its bound: this axis cannot be the first lowest.
        if bound[axis] > best.0 || (bound[axis] == best.0 && axis > best.1) {
            continue;
        }
        let cond = condition_of_hankel::<K>(&moments[axis]);
        if cond < best.0 || (cond == best.0 && axis < best.1) {
            best = (cond, axis);
        }
    }
    best
}

/// A lower bound of [`condition_of_hankel`] as computed (not only in exact arithmetic):
/// `n · (1/√A_dd)²` with `A_00 = n` and `A_dd = Σ u^(2d)` (`d = K − 1`). The computed 1-norm of
/// `A` is at least `A_00`, the last pivot of the factor at most `√A_dd`, so the last diagonal
/// entry of the computed `A⁻¹`, and with it its 1-norm, at least `(1/√A_dd)²`: each step
/// rounds monotonically and every term added is non-negative.
#[inline(always)]
fn condition_lower_bound<const K: usize>(moments: &[f64; 2 * MAX_DEGREE + 1]) -> f64 {
    let q = 1.0 / moments[2 * K - 2].sqrt();
    moments[0] * (q * q)
}

fn dependents(axis: usize) -> (usize, usize) {
    match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// `XᵀX` as the Hankel matrix of the power sums `Σ u^(r+k)`.
fn hankel<const K: usize>(moments: &[f64; 2 * MAX_DEGREE + 1]) -> [[f64; K]; K] {
    let mut a = [[0.0; K]; K];
    for (r, row) in a.iter_mut().enumerate() {
        for (k, v) in row.iter_mut().enumerate() {
            *v = moments[r + k];
        }
    }
    a
}

/// Solves the normal equations of both dependent coordinates (fixed size K = D+1).
fn solve_normal_equations<const K: usize>(
    moments: &[f64; 2 * MAX_DEGREE + 1],
    atb: &[[f64; M]; 2],
) -> Option<[[f64; M]; 2]> {
    let l = cholesky_k(&hankel::<K>(moments))?;
    let mut gamma = [[0.0; M]; 2];
    for dep in 0..2 {
        // L y = b, then Lᵀ x = y.
        let mut y = [0.0; K];
        for i in 0..K {
            let mut v = atb[dep][i];
            for k in 0..i {
                v -= l[i][k] * y[k];
            }
            y[i] = v / l[i][i];
        }
        for i in (0..K).rev() {
            let mut v = y[i];
            for k in i + 1..K {
                v -= l[k][i] * gamma[dep][k];
            }
            gamma[dep][i] = v / l[i][i];
        }
    }
    Some(gamma)
}

/// Adds `u^1, …, u^(2K−2)` to the power sums (the entries of the `K × K` Hankel matrix);
/// the caller sets `Σ u⁰`, the count.
#[inline(always)]
fn accumulate_powers<const K: usize>(moments: &mut [f64; 2 * MAX_DEGREE + 1], u: f64) {
    let mut pw = u;
    for mo in moments.iter_mut().take(2 * K - 1).skip(1) {
        *mo += pw;
        pw *= u;
    }
}

/// Condition number of the power matrix whose rows are `[1, u, …, u^d]` (`d = K − 1`, the
/// power sums of the `u` given), measured as the 1-norm condition number `‖A‖₁ ‖A⁻¹‖₁` of
/// its normal matrix `A = XᵀX` (exact, from a Cholesky factorisation: O(d³) instead of an
/// eigen-decomposition). It ranks the candidate axes as the 2-norm `κ(X)² = κ₂(A)` does,
/// within a factor d+1.
#[inline(always)]
fn condition_of_hankel<const K: usize>(moments: &[f64; 2 * MAX_DEGREE + 1]) -> f64 {
    let a = hankel::<K>(moments);
    let Some(l) = cholesky_k(&a) else {
        return f64::INFINITY;
    };
    // A⁻¹ = L⁻ᵀ L⁻¹, with L⁻¹ by forward substitution.
    let mut li = [[0.0; K]; K];
    for k in 0..K {
        for i in k..K {
            let mut s = if i == k { 1.0 } else { 0.0 };
            for j in k..i {
                s -= l[i][j] * li[j][k];
            }
            li[i][k] = s / l[i][i];
        }
    }
    let mut norm_a: f64 = 0.0;
    let mut norm_inv: f64 = 0.0;
    for k in 0..K {
        let mut col_a = 0.0;
        let mut col_inv = 0.0;
        for r in 0..K {
            col_a += a[r][k].abs();
            let mut v = 0.0;
            for j in r.max(k)..K {
                v += li[j][r] * li[j][k];
            }
            col_inv += v.abs();
        }
        norm_a = norm_a.max(col_a);
        norm_inv = norm_inv.max(col_inv);
    }
    norm_a * norm_inv
}

#[inline(always)]
fn cholesky_k<const K: usize>(a: &[[f64; K]; K]) -> Option<[[f64; K]; K]> {
    let mut l = [[0.0; K]; K];
    for i in 0..K {
        for j in 0..=i {
            let mut s = a[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            if i == j {
                if s <= a[i][i] * 1e-15 || s <= 1e-300 {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    Some(l)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The criterion of one axis, from its (centred) values.
    fn power_matrix_condition(values: impl Iterator<Item = f64>, d: usize) -> f64 {
        fn with_k<const K: usize>(values: impl Iterator<Item = f64>) -> f64 {
            let mut moments = [0.0; 2 * MAX_DEGREE + 1];
            for u in values {
                accumulate_powers::<K>(&mut moments, u);
                moments[0] += 1.0;
            }
            condition_of_hankel::<K>(&moments)
        }
        match d {
            1 => with_k::<2>(values),
            2 => with_k::<3>(values),
            3 => with_k::<4>(values),
            _ => with_k::<5>(values),
        }
    }

    /// Points exactly on y = 2x² − x + 0.3, z = 0.5: the degree-2 fit recovers the curve,
    /// so C, C_p and S equal their hand-computed values.
    #[test]
    fn parabola_is_recovered_with_hand_computed_c_cp_and_s() {
        let pts: Vec<_> = (0..9)
            .map(|k| {
                let x = 0.3 + 0.02 * k as f64;
                Vector3::new(x, 2.0 * x * x - x + 0.3, 0.5)
            })
            .collect();
        let fit = TraceFit::fit(&pts, 2).unwrap();
        assert_eq!(fit.axis, 0);
        let p = Vector3::new(0.37, 0.2, 0.55);
        let e = fit.eval(&p);
        let f = 2.0 * 0.37 * 0.37 - 0.37 + 0.3;
        let df = 4.0 * 0.37 - 1.0;
        assert!((e.c - Vector2::new(0.2 - f, 0.05)).norm() < 1e-12);
        let cp = Matrix2x3::new(-df, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert!((e.c_p - cp).norm() < 1e-10);
        let s = Vector3::new(1.0, df, 0.0).normalize();
        assert!((e.s - s).norm() < 1e-10);
        // Eq. (11) spans the null space of Eq. (9).
        assert!((e.c_p * e.s).norm() < 1e-12);
    }

    /// A straight line along y (x and z constant): the criterion picks ζ = y, C is the
    /// offset from the line and S is the line direction toward the last waypoint.
    #[test]
    fn straight_line_picks_the_spanning_axis() {
        let pts: Vec<_> = (0..11).map(|k| Vector3::new(0.5, 0.2 - 0.01 * k as f64, 0.1)).collect();
        let fit = TraceFit::fit(&pts, 3).unwrap();
        assert_eq!(fit.axis, 1);
        let e = fit.eval(&Vector3::new(0.53, 0.15, 0.08));
        assert!((e.c - Vector2::new(0.03, -0.02)).norm() < 1e-12);
        assert!((e.s - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
    }

    /// Waypoints on a circle arc of radius 0.3 in a tilted plane: the curve passes through
    /// the arc and S is the analytic tangent.
    #[test]
    fn circle_arc_tangent_and_residual() {
        let r = 0.3;
        let n = Vector3::new(0.0, 0.3, 1.0).normalize();
        let u = Vector3::new(1.0, 0.0, 0.0);
        let v = n.cross(&u);
        let c0 = Vector3::new(0.4, 0.0, 0.3);
        let arc = |t: f64| c0 + r * (t.cos() * u + t.sin() * v);
        let tangent = |t: f64| (-t.sin() * u + t.cos() * v).normalize();
        let pts: Vec<_> = (0..11).map(|k| arc(0.4 + 0.02 * k as f64)).collect();
        let fit = TraceFit::fit(&pts, 3).unwrap();
        let t = 0.5;
        let e = fit.eval(&arc(t));
        assert!(e.c.norm() < 5e-6, "residual {}", e.c.norm());
        assert!((e.s - tangent(t)).norm() < 1e-4, "tangent error {}", (e.s - tangent(t)).norm());
    }

    /// The cheap criterion against the paper's ‖X‖·‖X⁺‖ (2-norm, by SVD): within the
    /// equivalence factor of norms, so the axis ranking agrees up to near-ties.
    #[test]
    fn condition_number_matches_the_svd_definition() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for d in 1..=MAX_DEGREE {
            for _ in 0..50 {
                let spread = 0.01 + 0.3 * rnd();
                let us: Vec<f64> = (0..11).map(|_| spread * (rnd() - 0.5)).collect();
                let x = nalgebra::DMatrix::from_fn(us.len(), d + 1, |r, k| us[r].powi(k as i32));
                let sv = x.singular_values();
                let k2 = (sv.max() / sv.min()).powi(2);
                let k1 = power_matrix_condition(us.iter().copied(), d);
                let m = (d + 1) as f64;
                assert!(k1 >= k2 / m * (1.0 - 1e-6) && k1 <= k2 * m * (1.0 + 1e-6), "d={d}: κ1={k1} κ2²={k2}");
            }
        }
    }

    /// The plain scan of the criterion over the three axes (the first lowest).
    fn scan<const K: usize>(moments: &[[f64; 2 * MAX_DEGREE + 1]; 3]) -> (f64, usize) {
        let mut best = (f64::INFINITY, 0usize);
        for (axis, mo) in moments.iter().enumerate() {
            let cond = condition_of_hankel::<K>(mo);
            if cond < best.0 {
                best = (cond, axis);
            }
        }
        best
    }

    /// The bound never exceeds the computed criterion, and the pruned choice equals the
    /// plain scan bit for bit: windows of every spread and direction, ties included.
    #[test]
    fn pruned_axis_choice_is_the_plain_scan() {
        fn check<const K: usize>(rnd: &mut impl FnMut() -> f64) {
            for case in 0..400 {
                let n = 2 + (rnd() * 31.0) as usize;
                // Spreads from 1e-7 to 1 per axis, some axes exactly equal (ties), some constant.
                let spread: [f64; 3] = core::array::from_fn(|_| 10f64.powf(-7.0 * rnd()));
                let mut us = [[0.0; MAX_WINDOW]; 3];
                for (a, u) in us.iter_mut().enumerate() {
                    for v in u.iter_mut().take(n) {
                        *v = spread[a] * (rnd() - 0.5);
                    }
                }
                match case % 4 {
                    1 => us[2] = us[0],
                    2 => us[1] = [0.0; MAX_WINDOW],
                    _ => {}
                }
                let mut moments = [[0.0; 2 * MAX_DEGREE + 1]; 3];
                for (mo, u) in moments.iter_mut().zip(&us) {
                    for &v in u.iter().take(n) {
                        accumulate_powers::<K>(mo, v);
                    }
                    mo[0] = n as f64;
                    let cond = condition_of_hankel::<K>(mo);
                    let bound = condition_lower_bound::<K>(mo);
                    assert!(bound <= cond || cond.is_nan(), "K={K}: bound {bound} > criterion {cond}");
                }
                let (a, b) = (best_axis::<K>(&moments), scan::<K>(&moments));
                assert_eq!((a.0.to_bits(), a.1), (b.0.to_bits(), b.1), "K={K} case {case}");
            }
        }
        let mut seed = 777u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        check::<2>(&mut rnd);
        check::<3>(&mut rnd);
        check::<4>(&mut rnd);
        check::<5>(&mut rnd);
    }

    #[test]
    fn degenerate_windows_are_refused() {
        let p = Vector3::new(0.1, 0.2, 0.3);
        assert!(TraceFit::fit(&[p, p, p], 2).is_none());
        assert!(TraceFit::fit(&[p], 2).is_none());
        assert!(TraceFit::fit(&[p, p + Vector3::x()], 0).is_none());
        // Two points: the degree drops to 1 (a line).
        let f = TraceFit::fit(&[p, p + Vector3::new(0.0, 0.0, 0.1)], 3).unwrap();
        assert_eq!((f.axis, f.degree), (2, 1));
    }
}
