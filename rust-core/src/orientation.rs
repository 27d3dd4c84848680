//! Orientation control (§3.4, Eqs. 13–14) and the virtual orientation of §4 (tasks 2–3):
//! the tool's approach axis turned toward the goal along EE⁺, blended into the grasp
//! orientation by SLERP with a weight proportional to the distance to the target.

use nalgebra::{Matrix3, Vector3};

/// `log(R)^∨` ∈ ℝ³ (axis × angle, angle in [0, π]), accurate near 0 and near π.
pub fn log_so3(r: &Matrix3<f64>) -> Vector3<f64> {
    let cos = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let w = Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]);
    let sin = 0.5 * w.norm();
    let angle = sin.atan2(cos);
    if angle < 1e-6 {
        // θ/(2 sin θ) → 1/2 + θ²/12
        return w * (0.5 + angle * angle / 12.0);
    }
    if angle < core::f64::consts::PI - 1e-4 {
        return w * (angle / (2.0 * sin));
    }
    // Near π the antisymmetric part vanishes: read the axis from R + Rᵀ = 2(I cos θ + (1−cos θ) n nᵀ).
    let b = (r + r.transpose()) * 0.5 - Matrix3::identity() * cos;
    let k = (0..3).max_by(|&a, &c| b[(a, a)].total_cmp(&b[(c, c)])).unwrap_or(0);
    let mut n = b.column(k).into_owned() / (b[(k, k)].max(1e-300)).sqrt();
    n.normalize_mut();
    if n.dot(&w) < 0.0 {
        n = -n;
    }
    n * angle
}

/// `exp([v]×)` (Rodrigues).
pub fn exp_so3(v: &Vector3<f64>) -> Matrix3<f64> {
    let angle = v.norm();
    if angle < 1e-12 {
        return Matrix3::identity() + skew(v);
    }
    let axis = v / angle;
    crate::spatial::axis_angle_matrix(&axis, angle.sin(), angle.cos())
}

/// The cross-product matrix `[v]×` (`skew(v) · w = v × w`).
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Eq. (13): `e_R = log(R_goalᵀ R_ee)^∨`, in the goal frame.
pub fn orientation_error(base_R_ee: &Matrix3<f64>, base_R_goal: &Matrix3<f64>) -> Vector3<f64> {
    log_so3(&(base_R_goal.transpose() * base_R_ee))
}

/// The angular velocity in the base frame that rejects Eq. (13)'s error at unit gain:
/// `ω = log(R_goal R_eeᵀ)^∨ = −R_goal e_R`. Driving `Ṙ_ee = [ω]× R_ee` with `K_R ω`
/// gives `d/dt ½‖e_R‖² = −K_R ‖e_R‖²`, the orientation half of Eq. (22).
pub fn angular_correction_base(base_R_ee: &Matrix3<f64>, base_R_goal: &Matrix3<f64>) -> Vector3<f64> {
    log_so3(&(base_R_goal * base_R_ee.transpose()))
}

/// Geodesic interpolation: `R_a exp(w log(R_aᵀ R_b))`, `w` in [0, 1].
pub fn slerp(r_a: &Matrix3<f64>, r_b: &Matrix3<f64>, w: f64) -> Matrix3<f64> {
    r_a * exp_so3(&(log_so3(&(r_a.transpose() * r_b)) * w.clamp(0.0, 1.0)))
}

/// The smallest rotation taking unit vector `from` onto unit vector `to`.
pub fn align(from: &Vector3<f64>, to: &Vector3<f64>) -> Matrix3<f64> {
    let axis = from.cross(to);
    let s = axis.norm();
    let c = from.dot(to);
    if s < 1e-12 {
        if c > 0.0 {
            return Matrix3::identity();
        }
        // Antiparallel: half a turn about any axis perpendicular to `from`.
        let helper = if from.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let perp = from.cross(&helper).normalize();
        return crate::spatial::axis_angle_matrix(&perp, 0.0, -1.0);
    }
    crate::spatial::axis_angle_matrix(&(axis / s), s, c)
}

/// Virtual orientation (§4): the grasp orientation turned so that its approach axis
/// (tool z) points along `direction`, then blended back into the grasp orientation by
/// SLERP with weight `clamp(distance / blend_distance, 0, 1)`: far away the tool looks
/// along the path, at the target it has the grasp orientation.
pub fn virtual_orientation(
    base_R_grasp: &Matrix3<f64>,
    direction: &Vector3<f64>,
    distance_m: f64,
    blend_distance_m: f64,
) -> Matrix3<f64> {
    let n = direction.norm();
    if n < 1e-9 || blend_distance_m <= 0.0 {
        return *base_R_grasp;
    }
    let approach = base_R_grasp.column(2).into_owned();
    let r_virtual = align(&approach, &(direction / n)) * base_R_grasp;
    slerp(base_R_grasp, &r_virtual, distance_m / blend_distance_m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    #[test]
    fn log_inverts_exp_over_the_whole_range() {
        for (k, angle) in
            [0.0, 1e-9, 1e-4, 0.3, 1.5, 3.0, core::f64::consts::PI - 1e-6, core::f64::consts::PI].iter().enumerate()
        {
            let axis = Vector3::new(0.3, -0.5 + k as f64 * 0.1, 0.8).normalize();
            let r = Rotation3::from_axis_angle(&Unit::new_normalize(axis), *angle);
            let v = log_so3(r.matrix());
            assert!((v.norm() - angle).abs() < 1e-8, "angle {angle}");
            assert!((exp_so3(&v) - r.matrix()).norm() < 1e-8, "angle {angle}");
        }
    }

    /// Finite-difference check of ω = log(R_goal R_eeᵀ)^∨: one small step along it reduces
    /// ‖e_R‖ at unit rate.
    #[test]
    fn angular_correction_reduces_eq13_error_at_unit_rate() {
        let r_goal = Rotation3::from_euler_angles(0.2, -0.4, 1.0).into_inner();
        let r_ee = Rotation3::from_euler_angles(-0.3, 0.5, 0.2).into_inner();
        let e0 = orientation_error(&r_ee, &r_goal).norm();
        let w = angular_correction_base(&r_ee, &r_goal);
        let h = 1e-6;
        let r1 = exp_so3(&(w * h)) * r_ee;
        let e1 = orientation_error(&r1, &r_goal).norm();
        // d‖e‖/dt = −‖e‖ along ω with ‖ω‖ = ‖e‖: dV/dt = −‖e‖².
        assert!(((e1 - e0) / h + w.norm() * (e0 / w.norm())).abs() < 1e-4);
        assert!((w.norm() - e0).abs() < 1e-12);
    }

    #[test]
    fn slerp_endpoints_and_midpoint() {
        let a = Rotation3::from_euler_angles(0.1, 0.2, 0.3).into_inner();
        let b = Rotation3::from_euler_angles(-0.5, 0.7, 1.3).into_inner();
        assert!((slerp(&a, &b, 0.0) - a).norm() < 1e-12);
        assert!((slerp(&a, &b, 1.0) - b).norm() < 1e-10);
        let m = slerp(&a, &b, 0.5);
        let da = log_so3(&(a.transpose() * m)).norm();
        let db = log_so3(&(m.transpose() * b)).norm();
        assert!((da - db).abs() < 1e-10);
    }

    #[test]
    fn virtual_orientation_points_the_approach_axis_along_the_path_far_away() {
        let grasp = Rotation3::from_euler_angles(core::f64::consts::PI, 0.0, 0.4).into_inner(); // tool z down
        let dir = Vector3::new(1.0, 1.0, -0.5);
        let far = virtual_orientation(&grasp, &dir, 1.0, 0.3);
        assert!((far.column(2).into_owned() - dir.normalize()).norm() < 1e-10);
        let near = virtual_orientation(&grasp, &dir, 0.0, 0.3);
        assert!((near - grasp).norm() < 1e-12);
        let anti = align(&Vector3::z(), &-Vector3::z());
        assert!((anti * Vector3::z() + Vector3::z()).norm() < 1e-12);
    }
}
