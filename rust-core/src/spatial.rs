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
        return Err(Error::OutOfRange { what, value: norm });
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
