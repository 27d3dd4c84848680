//! Rigid transforms stored as a rotation matrix and a translation: composing two of
//! them is 36 multiply-adds, cheaper than quaternions for the forward kinematics.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

use crate::error::{Error, check_finite};

/// Farthest a position may be from the origin of its frame: targets, frames, tool offsets,
/// joint origins and prismatic ranges. A Panda reaches 0.855 m; a coordinate beyond a few
/// metres is a unit or sensor error, and the bound keeps every product of the kinematics
/// and of the planner finite (a finite 1e300 would overflow to ∞ and then NaN).
pub const MAX_POSITION_M: f64 = 10.0;

/// Checks that `position_m` is finite and at most [`MAX_POSITION_M`] from the origin.
pub fn check_position(what: &'static str, position_m: &[f64]) -> Result<(), Error> {
    check_finite(what, position_m)?;
    let norm = position_m.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm > MAX_POSITION_M {
        return Err(Error::OutsideRange {
            what,
            index: None,
            value: norm,
            min: 0.0,
            max: MAX_POSITION_M,
            note: "m (MAX_POSITION_M, the farthest a position may be from its frame's origin)",
        });
    }
    Ok(())
}

/// `a_T_b`: maps coordinates in frame `b` to frame `a`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// `a_R_b`.
    pub rotation: Matrix3<f64>,
    /// Origin of `b` in `a`.
    pub translation_m: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity (`a = b`).
    pub fn identity() -> Self {
        Self { rotation: Matrix3::identity(), translation_m: Vector3::zeros() }
    }

    /// From a rotation (orthonormal) and a translation.
    pub fn new(rotation: Matrix3<f64>, translation_m: Vector3<f64>) -> Self {
        Self { rotation, translation_m }
    }

    /// URDF `<origin xyz rpy>`: fixed-axis roll about x, then pitch about y, then yaw about z.
    pub fn from_xyz_rpy(xyz_m: [f64; 3], rpy_rad: [f64; 3]) -> Self {
        Self { rotation: rpy_to_matrix(rpy_rad), translation_m: Vector3::from(xyz_m) }
    }

    /// Position + quaternion `(x, y, z, w)`. The position must be within [`MAX_POSITION_M`]
    /// of the origin; the quaternion must be unit within 1e-3 and is renormalised so that
    /// downstream maths sees an exact rotation.
    pub fn from_position_quaternion(position_m: [f64; 3], quat_xyzw: [f64; 4]) -> Result<Self, Error> {
        check_position("position_m", &position_m)?;
        check_finite("quaternion_xyzw", &quat_xyzw)?;
        let q = Quaternion::new(quat_xyzw[3], quat_xyzw[0], quat_xyzw[1], quat_xyzw[2]);
        let norm = q.norm();
        if (norm - 1.0).abs() > 1e-3 {
            return Err(Error::NonUnitQuaternion { norm });
        }
        let uq = UnitQuaternion::from_quaternion(q);
        Ok(Self { rotation: *uq.to_rotation_matrix().matrix(), translation_m: Vector3::from(position_m) })
    }

    /// Quaternion `(x, y, z, w)` of the rotation part, with w >= 0 (Shepperd's method:
    /// the square root is taken of the largest of the four candidates, so it is accurate
    /// for every rotation and costs one `sqrt`).
    pub fn quaternion_xyzw(&self) -> [f64; 4] {
        let m = &self.rotation;
        let (m00, m11, m22) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
        let trace = m00 + m11 + m22;
        let q = if trace >= m00.max(m11).max(m22) {
            let s = 2.0 * (1.0 + trace).sqrt();
            [(m[(2, 1)] - m[(1, 2)]) / s, (m[(0, 2)] - m[(2, 0)]) / s, (m[(1, 0)] - m[(0, 1)]) / s, 0.25 * s]
        } else if m00 >= m11 && m00 >= m22 {
            let s = 2.0 * (1.0 + m00 - m11 - m22).sqrt();
            [0.25 * s, (m[(0, 1)] + m[(1, 0)]) / s, (m[(0, 2)] + m[(2, 0)]) / s, (m[(2, 1)] - m[(1, 2)]) / s]
        } else if m11 >= m22 {
            let s = 2.0 * (1.0 + m11 - m00 - m22).sqrt();
            [(m[(0, 1)] + m[(1, 0)]) / s, 0.25 * s, (m[(1, 2)] + m[(2, 1)]) / s, (m[(0, 2)] - m[(2, 0)]) / s]
        } else {
            let s = 2.0 * (1.0 + m22 - m00 - m11).sqrt();
            [(m[(0, 2)] + m[(2, 0)]) / s, (m[(1, 2)] + m[(2, 1)]) / s, 0.25 * s, (m[(1, 0)] - m[(0, 1)]) / s]
        };
        let sign = if q[3] < 0.0 { -1.0 } else { 1.0 };
        [sign * q[0], sign * q[1], sign * q[2], sign * q[3]]
    }

    /// `a_T_c = a_T_b · b_T_c` (`self` is `a_T_b`, `other` is `b_T_c`).
    #[inline]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * other.rotation,
            translation_m: self.rotation * other.translation_m + self.translation_m,
        }
    }

    /// `b_T_a` for `self` = `a_T_b`.
    #[inline]
    pub fn inverse(&self) -> Transform {
        let rt = self.rotation.transpose();
        Transform { rotation: rt, translation_m: -(rt * self.translation_m) }
    }

    /// A point given in `b`, in `a`.
    #[inline]
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation_m
    }
}

/// `R = Rz(yaw) Ry(pitch) Rx(roll)` (URDF convention).
pub fn rpy_to_matrix(rpy_rad: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = rpy_rad[0].sin_cos();
    let (sp, cp) = rpy_rad[1].sin_cos();
    let (sy, cy) = rpy_rad[2].sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Largest |x| for which [`sin_cos`] uses its own reduction (beyond, the standard library's):
/// a joint angle the model accepts is at most 1000 rad.
const SIN_COS_REDUCED_MAX: f64 = 1.0e5;

/// `(sin x, cos x)` within about one ulp, computed the same way on every CPU (no libm, whose
/// rounding differs between builds) and in a fifth of libm's instructions: the forward
/// kinematics takes one per joint, and libm's `sincos` was half of its cost.
///
/// Cody-Waite reduction `x = k·π/2 + r`, `|r| ≤ π/4`, with π/2 split in three 33-bit parts (each
/// product with `k < 2^20` exact), then the minimax polynomials of fdlibm's `__kernel_sin` /
/// `__kernel_cos` (Sun Microsystems, freely redistributable), chosen by the quadrant `k mod 4`.
// fdlibm's constants as it prints them (their double values are what matter).
#[allow(clippy::excessive_precision)]
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    use std::f64::consts::FRAC_2_PI;
    const PIO2_1: f64 = 1.57079632673412561417e+00;
    const PIO2_2: f64 = 6.07710050630396597660e-11;
    const PIO2_3: f64 = 2.02226624871116645580e-21;
    // Adding and subtracting 1.5·2^52 rounds to the nearest integer (ties to even).
    const ROUND: f64 = 6755399441055744.0;
    const S: [f64; 6] = [
        -1.66666666666666324348e-01,
        8.33333333332248946124e-03,
        -1.98412698298579493134e-04,
        2.75573137070700676789e-06,
        -2.50507602534068634195e-08,
        1.58969099521155010221e-10,
    ];
    const C: [f64; 6] = [
        4.16666666666666019037e-02,
        -1.38888888888741095749e-03,
        2.48015872894767294178e-05,
        -2.75573143513906633035e-07,
        2.08757232129817482790e-09,
        -1.13596475577881948265e-11,
    ];
    // NaN and infinities go there too (they compare false).
    if x.is_nan() || x.abs() > SIN_COS_REDUCED_MAX {
        return x.sin_cos();
    }
    let k = (x * FRAC_2_PI + ROUND) - ROUND;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let z = r * r;
    let sin_r = r + r * z * (S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5])))));
    let tail = z * z * (C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5])))));
    let half_z = 0.5 * z;
    let w = 1.0 - half_z;
    let cos_r = w + (((1.0 - w) - half_z) + tail);
    match (k as i64) & 3 {
        0 => (sin_r, cos_r),
        1 => (cos_r, -sin_r),
        2 => (-sin_r, -cos_r),
        _ => (-cos_r, sin_r),
    }
}

/// Rotation by `angle` about the unit `axis` (Rodrigues), given `sin`/`cos` already computed.
#[inline]
pub fn axis_angle_matrix(axis: &Vector3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let (x, y, z) = (axis.x, axis.y, axis.z);
    let v = 1.0 - c;
    Matrix3::new(
        c + x * x * v,
        x * y * v - z * s,
        x * z * v + y * s,
        y * x * v + z * s,
        c + y * y * v,
        y * z * v - x * s,
        z * x * v - y * s,
        z * y * v + x * s,
        c + z * z * v,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    /// Against the standard library's sin/cos (itself within half an ulp): a dense sweep of
    /// [-1000, 1000] rad (the joint range the model accepts) and the quadrant boundaries, where
    /// the reduction is hardest.
    #[test]
    fn sin_cos_agrees_with_libm() {
        let mut worst: f64 = 0.0;
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
            assert!((s * s + c * c - 1.0).abs() <= 4.5e-16, "sin² + cos² at {x}");
        };
        let n = 2_000_000;
        for i in 0..=n {
            check(-1000.0 + 2000.0 * f64::from(i) / f64::from(n) + 1e-7 * f64::from(i % 7));
        }
        for k in -1300..=1300 {
            let b = f64::from(k) * std::f64::consts::FRAC_PI_4;
            for x in [b, b * (1.0 + f64::EPSILON), b * (1.0 - f64::EPSILON), b + 1e-9, b - 1e-9] {
                check(x);
            }
        }
        assert!(worst <= 3.4e-16, "largest difference from libm {worst:e}");
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(1e6), 1e6f64.sin_cos());
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }

    #[test]
    fn rpy_matches_nalgebra_euler() {
        let rpy = [0.3, -0.7, 1.9];
        let r = rpy_to_matrix(rpy);
        let expected = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        assert!((r - expected.matrix()).norm() < 1e-14);
    }

    #[test]
    fn axis_angle_matches_nalgebra() {
        let axis = Vector3::new(1.0, -2.0, 0.5).normalize();
        let angle: f64 = 0.83;
        let r = axis_angle_matrix(&axis, angle.sin(), angle.cos());
        let expected = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle);
        assert!((r - expected.matrix()).norm() < 1e-14);
    }

    /// Shepperd's method against nalgebra's conversion, over rotations that exercise each
    /// branch (small angles, half turns about each axis, random).
    #[test]
    fn quaternion_of_every_branch_matches_nalgebra() {
        let mut cases = vec![Matrix3::identity()];
        for axis in [Vector3::x(), Vector3::y(), Vector3::z(), Vector3::new(1.0, -2.0, 0.5)] {
            for angle in [1e-9, 0.3, 2.0, 3.0, std::f64::consts::PI] {
                cases.push(*Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle).matrix());
            }
        }
        for r in cases {
            let t = Transform::new(r, Vector3::zeros());
            let q = t.quaternion_xyzw();
            let uq = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]));
            assert!((uq.to_rotation_matrix().matrix() - r).norm() < 1e-12);
            assert!(q[3] >= 0.0);
            assert!(((q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn quaternion_round_trip_and_rejection() {
        let t = Transform::from_position_quaternion([0.1, 0.2, 0.3], [0.0, 0.0, 0.38268343, 0.92387953]).unwrap();
        let q = t.quaternion_xyzw();
        assert!((q[2] - 0.38268343).abs() < 1e-7 && (q[3] - 0.92387953).abs() < 1e-7);
        assert!(matches!(
            Transform::from_position_quaternion([0.0; 3], [0.0, 0.0, 0.0, 1.1]),
            Err(Error::NonUnitQuaternion { .. })
        ));
        assert!(matches!(
            Transform::from_position_quaternion([f64::NAN, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]),
            Err(Error::NonFinite { .. })
        ));
        let inv = t.inverse().compose(&t);
        assert!((inv.rotation - Matrix3::identity()).norm() < 1e-12 && inv.translation_m.norm() < 1e-12);
    }
}
