//! Forward kinematics and the 6×N geometric Jacobian in the base frame (linear rows
//! first, reference point at the tool origin), allocation-free: the model is const and
//! the scratch lives in a reusable [`KinematicsData`].

use nalgebra::{Matrix3, SMatrix, Vector3};

use crate::model::{OriginRotation, RobotModel};
use crate::spatial::{Transform, sin_cos};

/// Reusable workspace of the kinematics (Pinocchio's `Data`).
#[derive(Debug, Clone)]
pub struct KinematicsData<const N: usize> {
    /// `base_T_tool` of the last [`forward_kinematics`] call.
    pub base_T_tool: Transform,
    /// 6×N Jacobian `[v; ω] = J q̇` of the tool origin, in the base frame.
    pub jacobian: SMatrix<f64, 6, N>,
}

impl<const N: usize> Default for KinematicsData<N> {
    fn default() -> Self {
        Self { base_T_tool: Transform::identity(), jacobian: SMatrix::zeros() }
    }
}

impl<const N: usize> KinematicsData<N> {
    /// An empty workspace (filled by `forward_kinematics`).
    pub fn new() -> Self {
        Self::default()
    }
}

/// Computes `data.base_T_tool` and `data.jacobian` at `q_rad`. The caller guarantees
/// `q_rad` is finite (public entry points validate before calling).
pub fn forward_kinematics<const N: usize>(model: &RobotModel<N>, q_rad: &[f64; N], data: &mut KinematicsData<N>) {
    let mut rot = Matrix3::identity();
    let mut pos = Vector3::zeros();
    for (i, joint) in model.joints.iter().enumerate() {
        // base_T_joint(i) = base_T_moving(i-1) · origin(i); every joint moves about its local z
        // (the model turned the frames so), so its axis in the base is the third column.
        pos += rot * joint.origin.translation_m;
        match joint.rotation {
            OriginRotation::Identity => {}
            OriginRotation::AboutX => {
                // rot · Rx: the first column stays; the others' terms in the exact zeros drop
                // out (the same sums as the full product's).
                let r = &joint.origin.rotation;
                let y: Vector3<f64> = rot.column(1).into_owned();
                let z: Vector3<f64> = rot.column(2).into_owned();
                rot.set_column(1, &(y * r[(1, 1)] + z * r[(2, 1)]));
                rot.set_column(2, &(y * r[(1, 2)] + z * r[(2, 2)]));
            }
            OriginRotation::General => rot *= joint.origin.rotation,
        }
        let z: Vector3<f64> = rot.column(2).into_owned();
        // Column i holds the joint's origin (rows 0-2, until the tool position is known) and
        // its axis (rows 3-5) in the base.
        data.jacobian.fixed_view_mut::<3, 1>(0, i).copy_from(&pos);
        data.jacobian.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
        if joint.prismatic {
            pos += z * q_rad[i];
        } else {
            // rot · Rz(q): only the first two columns change.
            let (s, c) = sin_cos(q_rad[i]);
            let x: Vector3<f64> = rot.column(0).into_owned();
            let y: Vector3<f64> = rot.column(1).into_owned();
            rot.set_column(0, &(x * c + y * s));
            rot.set_column(1, &(y * c - x * s));
        }
    }
    pos += rot * model.last_T_tool.translation_m;
    rot *= model.last_T_tool.rotation;
    data.base_T_tool = Transform::new(rot, pos);
    for i in 0..N {
        let origin: Vector3<f64> = data.jacobian.fixed_view::<3, 1>(0, i).into_owned();
        let z: Vector3<f64> = data.jacobian.fixed_view::<3, 1>(3, i).into_owned();
        if model.joints[i].prismatic {
            data.jacobian.fixed_view_mut::<3, 1>(0, i).copy_from(&z);
            data.jacobian.fixed_view_mut::<3, 1>(3, i).fill(0.0);
        } else {
            data.jacobian.fixed_view_mut::<3, 1>(0, i).copy_from(&z.cross(&(pos - origin)));
        }
    }
}

/// Forward kinematics only, for callers that do not need the Jacobian.
pub fn tool_pose<const N: usize>(model: &RobotModel<N>, q_rad: &[f64; N]) -> Transform {
    let mut data = KinematicsData::<N>::new();
    forward_kinematics(model, q_rad, &mut data);
    data.base_T_tool
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{JointDesc, JointKind, panda, panda_flange};

    fn reference() -> serde_json::Value {
        // Vendored in the repository; reference/README.md says how it was generated.
        serde_json::from_str(include_str!("../../reference/panda_kinematics_pinocchio.json")).unwrap()
    }

    fn as_f64s(v: &serde_json::Value) -> Vec<f64> {
        v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
    }

    #[test]
    fn matches_pinocchio_reference_for_flange_and_tcp() {
        let doc = reference();
        let cases = doc["cases"].as_array().unwrap();
        assert_eq!(cases.len(), 24);
        for (frame, model) in [("panda_link8", panda_flange()), ("panda_hand_tcp", panda())] {
            let mut data = KinematicsData::<7>::new();
            for case in cases {
                let q: [f64; 7] = as_f64s(&case["q_rad"]).try_into().unwrap();
                forward_kinematics(&model, &q, &mut data);
                let f = &case["frames"][frame];
                let p = as_f64s(&f["position_m"]);
                for k in 0..3 {
                    assert!((data.base_T_tool.translation_m[k] - p[k]).abs() <= 1e-9, "{frame} position at {q:?}");
                }
                let r = as_f64s(&f["rotation_row_major"]);
                for a in 0..3 {
                    for b in 0..3 {
                        assert!((data.base_T_tool.rotation[(a, b)] - r[3 * a + b]).abs() <= 1e-9, "{frame} rotation");
                    }
                }
                let rows = f["jacobian_world_aligned_rows_vx_vy_vz_wx_wy_wz"].as_array().unwrap();
                for (a, row) in rows.iter().enumerate() {
                    for (b, v) in as_f64s(row).iter().enumerate() {
                        assert!((data.jacobian[(a, b)] - v).abs() <= 1e-9, "{frame} J[{a},{b}] at {q:?}");
                    }
                }
            }
        }
    }

    /// Central finite differences of FK against the analytic Jacobian.
    #[test]
    fn jacobian_matches_finite_differences() {
        let model = panda();
        let q = [0.3, -0.4, 0.2, -2.0, 0.5, 1.9, -0.6];
        let mut data = KinematicsData::<7>::new();
        forward_kinematics(&model, &q, &mut data);
        let j = data.jacobian;
        let r0 = data.base_T_tool.rotation;
        let h = 1e-6;
        for i in 0..7 {
            let mut qp = q;
            let mut qm = q;
            qp[i] += h;
            qm[i] -= h;
            let tp = tool_pose(&model, &qp);
            let tm = tool_pose(&model, &qm);
            let dp = (tp.translation_m - tm.translation_m) / (2.0 * h);
            // ω^ = Ṙ Rᵀ
            let w = (tp.rotation - tm.rotation) / (2.0 * h) * r0.transpose();
            let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            for k in 0..3 {
                assert!((dp[k] - j[(k, i)]).abs() < 1e-7, "linear column {i}");
                assert!((omega[k] - j[(3 + k, i)]).abs() < 1e-7, "angular column {i}");
            }
        }
    }

    /// A planar 3R arm with unit-free closed form: x = Σ l cos(Σθ), y = Σ l sin(Σθ).
    #[test]
    fn planar_arm_closed_form() {
        let l = [0.5, 0.3, 0.2];
        let rev = |x: f64| JointDesc {
            kind: JointKind::Revolute,
            origin_xyz_m: [x, 0.0, 0.0],
            origin_rpy_rad: [0.0; 3],
            axis: [0.0, 0.0, 1.0],
            q_min: -3.0,
            q_max: 3.0,
            qd_max: 1.0,
            qdd_max: 1.0,
            qddd_max: 1.0,
        };
        let joints = [rev(0.0), rev(l[0]), rev(l[1]), JointDesc::fixed([l[2], 0.0, 0.0], [0.0; 3])];
        let model = RobotModel::<3>::from_joints(&joints).unwrap();
        let q = [0.4, -1.1, 0.7];
        let mut data = KinematicsData::<3>::new();
        forward_kinematics(&model, &q, &mut data);
        let (a1, a2, a3) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
        let x = l[0] * a1.cos() + l[1] * a2.cos() + l[2] * a3.cos();
        let y = l[0] * a1.sin() + l[1] * a2.sin() + l[2] * a3.sin();
        assert!((data.base_T_tool.translation_m - Vector3::new(x, y, 0.0)).norm() < 1e-14);
        // ∂x/∂θ1 = -y, ∂y/∂θ1 = x; ∂x/∂θ3 = -l3 sin(a3)
        assert!((data.jacobian[(0, 0)] + y).abs() < 1e-14 && (data.jacobian[(1, 0)] - x).abs() < 1e-14);
        assert!((data.jacobian[(0, 2)] + l[2] * a3.sin()).abs() < 1e-14);
        assert!((data.jacobian[(5, 1)] - 1.0).abs() < 1e-14);
        // Yaw of the tool is the sum of the angles.
        assert!((data.base_T_tool.rotation[(1, 0)].atan2(data.base_T_tool.rotation[(0, 0)]) - a3).abs() < 1e-14);
    }

    /// An actuated joint with a ±3 rad range and unit rate limits.
    fn test_joint(kind: JointKind, xyz: [f64; 3], rpy: [f64; 3], axis: [f64; 3]) -> JointDesc {
        JointDesc {
            kind,
            origin_xyz_m: xyz,
            origin_rpy_rad: rpy,
            axis,
            q_min: -3.0,
            q_max: 3.0,
            qd_max: 1.0,
            qdd_max: 1.0,
            qddd_max: 1.0,
        }
    }

    /// The textbook chain: the product of the URDF's homogeneous transforms with each joint's
    /// Rodrigues rotation about its own axis (or translation along it), computed independently
    /// of the model's turned frames.
    fn homogeneous_product(joints: &[JointDesc], q: &[f64]) -> Transform {
        let mut t = Transform::identity();
        let mut k = 0;
        for j in joints {
            t = t.compose(&Transform::from_xyz_rpy(j.origin_xyz_m, j.origin_rpy_rad));
            let axis = Vector3::from(j.axis).normalize();
            match j.kind {
                JointKind::Fixed => continue,
                JointKind::Prismatic => t = t.compose(&Transform::new(Matrix3::identity(), axis * q[k])),
                _ => {
                    let r = crate::spatial::axis_angle_matrix(&axis, q[k].sin(), q[k].cos());
                    t = t.compose(&Transform::new(r, Vector3::zeros()));
                }
            }
            k += 1;
        }
        t
    }

    /// z joints whose origins are rolls about x (the form the kinematics multiplies in two
    /// columns) or no rotation at all, as the Panda's, at angles other than its quarter turns.
    #[test]
    fn rolls_about_x_match_the_homogeneous_product() {
        let joint = |xyz: [f64; 3], roll: f64| test_joint(JointKind::Revolute, xyz, [roll, 0.0, 0.0], [0.0, 0.0, 1.0]);
        let joints = [
            joint([0.0, 0.0, 0.3], 0.0),
            joint([0.1, -0.2, 0.0], 0.7),
            joint([0.0, 0.3, 0.05], -1.9),
            joint([0.08, 0.0, 0.0], std::f64::consts::FRAC_PI_2),
            JointDesc::fixed([0.0, 0.0, 0.1], [0.0; 3]),
        ];
        let model = RobotModel::<4>::from_joints(&joints).unwrap();
        let mut data = KinematicsData::<4>::new();
        for q in [[0.0; 4], [0.4, -1.1, 2.5, -0.3], [-2.9, 2.2, -0.4, 1.3]] {
            forward_kinematics(&model, &q, &mut data);
            let want = homogeneous_product(&joints, &q);
            assert!((data.base_T_tool.translation_m - want.translation_m).norm() < 1e-14, "position at {q:?}");
            assert!((data.base_T_tool.rotation - want.rotation).norm() < 1e-14, "rotation at {q:?}");
        }
    }

    /// Axes other than +z (the model turns each joint's frames so that it moves about local z):
    /// the tool pose against the product of the URDF's homogeneous transforms with each joint's
    /// Rodrigues rotation about its own axis (the textbook chain, computed independently here),
    /// and the Jacobian against central finite differences of that reference.
    #[test]
    fn arbitrary_axes_match_the_homogeneous_product() {
        let joint = test_joint;
        let joints = [
            joint(JointKind::Revolute, [0.0, 0.0, 0.2], [0.1, 0.0, 0.0], [1.0, 0.0, 0.0]),
            joint(JointKind::Revolute, [0.1, 0.0, 0.3], [0.0, 0.4, -0.2], [0.0, -1.0, 0.0]),
            JointDesc::fixed([0.0, 0.05, 0.0], [0.0, 0.0, 0.7]),
            joint(JointKind::Prismatic, [0.0, 0.2, 0.0], [0.3, -0.1, 0.2], [0.3, 0.5, -0.8]),
            joint(JointKind::Continuous, [0.2, 0.0, 0.1], [-1.2, 0.5, 0.0], [0.0, 0.0, -1.0]),
            // A quarter-turn origin on a z joint after a -z one.
            joint(
                JointKind::Revolute,
                [0.0, 0.0, 0.1],
                [std::f64::consts::FRAC_PI_2, 0.0, -std::f64::consts::FRAC_PI_2],
                [0.0, 0.0, 1.0],
            ),
            joint(JointKind::Revolute, [0.0, 0.1, 0.1], [0.0, 0.0, 0.0], [-0.6, 0.0, 0.8]),
            JointDesc::fixed([0.05, 0.0, 0.1], [0.2, 0.3, 0.4]),
        ];
        let tool = Transform::from_xyz_rpy([0.0, 0.0, 0.1], [0.0, 0.5, 0.0]);
        let model = RobotModel::<6>::from_joints(&joints).unwrap().with_tool(tool);
        let reference = |q: &[f64; 6]| homogeneous_product(&joints, q).compose(&tool);
        let mut data = KinematicsData::<6>::new();
        for q in [[0.0; 6], [0.4, -1.1, 0.25, 2.5, -0.3, 0.8], [-2.9, 2.2, -0.4, -7.0, 1.3, -2.6]] {
            forward_kinematics(&model, &q, &mut data);
            let want = reference(&q);
            assert!((data.base_T_tool.translation_m - want.translation_m).norm() < 1e-14, "position at {q:?}");
            assert!((data.base_T_tool.rotation - want.rotation).norm() < 1e-14, "rotation at {q:?}");
            let h = 1e-6;
            for i in 0..6 {
                let (mut qp, mut qm) = (q, q);
                qp[i] += h;
                qm[i] -= h;
                let (tp, tm) = (reference(&qp), reference(&qm));
                let dp = (tp.translation_m - tm.translation_m) / (2.0 * h);
                let w = (tp.rotation - tm.rotation) / (2.0 * h) * want.rotation.transpose();
                let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
                for k in 0..3 {
                    assert!((dp[k] - data.jacobian[(k, i)]).abs() < 1e-8, "linear column {i} at {q:?}");
                    assert!((omega[k] - data.jacobian[(3 + k, i)]).abs() < 1e-8, "angular column {i} at {q:?}");
                }
            }
        }
    }

    #[test]
    fn model_construction_rejects_bad_descriptions() {
        let mut joints = crate::model::panda_joints();
        assert!(RobotModel::<6>::from_joints(&joints).is_err());
        joints[2].axis = [0.0; 3];
        assert!(RobotModel::<7>::from_joints(&joints).is_err());
        let mut joints = crate::model::panda_joints();
        joints[1].q_min = 2.0;
        assert!(RobotModel::<7>::from_joints(&joints).is_err());
        let mut joints = crate::model::panda_joints();
        joints[4].qdd_max = f64::NAN;
        assert!(RobotModel::<7>::from_joints(&joints).is_err());
    }
}
