//! Rigid transforms stored as a rotation matrix and a translation: composing two of
//! them is 36 multiply-adds, cheaper than quaternions for the forward kinematics.

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

use crate::error::{Error, check_finite};

/// `a_T_b`: maps coordinates in frame `b` to frame `a`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    pub rotation: Matrix3<f64>,
    pub translation_m: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    pub fn identity() -> Self {
        Self { rotation: Matrix3::identity(), translation_m: Vector3::zeros() }
    }

    pub fn new(rotation: Matrix3<f64>, translation_m: Vector3<f64>) -> Self {
        Self { rotation, translation_m }
    }

    /// URDF `<origin xyz rpy>`: fixed-axis roll about x, then pitch about y, then yaw about z.
    pub fn from_xyz_rpy(xyz_m: [f64; 3], rpy_rad: [f64; 3]) -> Self {
        Self { rotation: rpy_to_matrix(rpy_rad), translation_m: Vector3::from(xyz_m) }
    }

    /// Position + quaternion `(x, y, z, w)`. The quaternion must be unit within 1e-3;
    /// it is renormalised so that downstream maths sees an exact rotation.
    pub fn from_position_quaternion(position_m: [f64; 3], quat_xyzw: [f64; 4]) -> Result<Self, Error> {
        check_finite("position_m", &position_m)?;
        check_finite("quaternion_xyzw", &quat_xyzw)?;
        let q = Quaternion::new(quat_xyzw[3], quat_xyzw[0], quat_xyzw[1], quat_xyzw[2]);
        let norm = q.norm();
        if (norm - 1.0).abs() > 1e-3 {
            return Err(Error::NonUnitQuaternion { norm });
        }
        let uq = UnitQuaternion::from_quaternion(q);
        Ok(Self { rotation: *uq.to_rotation_matrix().matrix(), translation_m: Vector3::from(position_m) })
    }

    /// Quaternion `(x, y, z, w)` of the rotation part, with w >= 0.
    pub fn quaternion_xyzw(&self) -> [f64; 4] {
        let uq = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.rotation));
        let q = uq.quaternion();
        let s = if q.w < 0.0 { -1.0 } else { 1.0 };
        [s * q.i, s * q.j, s * q.k, s * q.w]
    }

    #[inline]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * other.rotation,
            translation_m: self.rotation * other.translation_m + self.translation_m,
        }
    }

    #[inline]
    pub fn inverse(&self) -> Transform {
        let rt = self.rotation.transpose();
        Transform { rotation: rt, translation_m: -(rt * self.translation_m) }
    }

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
