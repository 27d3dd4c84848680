//! The robot model handle (`rg_model`): the built-in Panda or a chain of joint descriptions,
//! its limits, tool offset and forward kinematics.

use core::ffi::c_char;

use super::{
    Fail, LastError, ToC, dof_out, expect_len, fixed, free_handle, from_c, guarded, impl_handle, last_error_of,
    put_handle, rg_joint_desc, rg_joint_limits, rg_status, with_handle,
};
use reactive_grasp::error::Error;
use reactive_grasp::kinematics::{KinematicsData, forward_kinematics};
use reactive_grasp::model::{JointDesc, JointKind, RobotModel, panda};
use reactive_grasp::spatial::Transform;

pub(super) enum ModelAny {
    D6(RobotModel<6>, Box<KinematicsData<6>>),
    D7(RobotModel<7>, Box<KinematicsData<7>>),
}

/// A robot model (serial chain) with its kinematics workspace.
pub struct rg_model {
    pub(super) inner: ModelAny,
    error: LastError,
    pub(super) poisoned: bool,
}

impl_handle!(rg_model);

impl rg_model {
    pub(super) fn dof(&self) -> usize {
        match self.inner {
            ModelAny::D6(..) => 6,
            ModelAny::D7(..) => 7,
        }
    }
}

fn box_model(inner: ModelAny, out: *mut *mut rg_model) {
    put_handle(rg_model { inner, error: LastError::new(), poisoned: false }, out);
}

/// Most joint descriptions `rg_model_new_from_joints` takes.
const MAX_JOINT_DESCS: usize = 256;

/// The built-in Franka Panda of `panda.urdf` (base `panda_link0`, tool `panda_hand_tcp`)
/// with the limits of the Franka Control Interface.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_model_new_panda(out: *mut *mut rg_model) -> rg_status {
    guarded(|| {
        check_null!(out, "out");
        box_model(ModelAny::D7(panda(), Box::default()), out);
        Ok(())
    })
}

/// A model from `n` joint descriptions ordered base → tip (fixed joints allowed and folded
/// in), at most 256 (`RG_ERR_OUT_OF_RANGE` beyond). The number of actuated joints must be 6 or 7.
/// Each description within the bounds of `rg_joint_desc` (origins within 10 m, limits of
/// physical magnitude), else `RG_ERR_INVALID_MODEL` naming the joint and the bound.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_model_new_from_joints(
    joints: *const rg_joint_desc,
    n: usize,
    out: *mut *mut rg_model,
) -> rg_status {
    guarded(|| {
        // Bounded work and memory per call: a chain of 6 or 7 actuated joints with fixed ones
        // between them never needs more (and `n` is never multiplied unchecked).
        if n > MAX_JOINT_DESCS {
            return Err(Error::OutOfRange { what: "n (at most 256 joint descriptions)", value: n as f64 }.into());
        }
        let js = slice_in!(joints, n, "joints");
        check_null!(out, "out");
        let mut descs = Vec::with_capacity(n);
        for (i, j) in js.iter().enumerate() {
            let d: JointDesc = from_c(j)?;
            let actuated = d.kind != JointKind::Fixed;
            let bounded = d.kind != JointKind::Continuous;
            let geometry = d.origin_xyz_m.iter().chain(&d.origin_rpy_rad).chain(&d.axis);
            let finite = geometry.into_iter().all(|v| v.is_finite())
                && (!actuated || [d.qd_max, d.qdd_max, d.qddd_max].iter().all(|v| v.is_finite()))
                && (!actuated || !bounded || (d.q_min.is_finite() && d.q_max.is_finite()));
            if !finite {
                return Err(Error::NonFinite { what: "joints[i] (origin, axis or limits)", index: i }.into());
            }
            descs.push(d);
        }
        let actuated = descs.iter().filter(|d| d.kind != JointKind::Fixed).count();
        let inner = match actuated {
            6 => ModelAny::D6(RobotModel::<6>::from_joints(&descs)?, Box::default()),
            7 => ModelAny::D7(RobotModel::<7>::from_joints(&descs)?, Box::default()),
            _ => {
                return Err(Fail::msg(rg_status::RG_ERR_UNSUPPORTED_DOF, "the chain must have 6 or 7 actuated joints"));
            }
        };
        box_model(inner, out);
        Ok(())
    })
}

/// Frees a model (NULL: nothing). Controllers and interpolators made from it keep their own copy.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_model_free(model: *mut rg_model) {
    free_handle(model)
}

/// Number of actuated joints. (Model functions take a non-const handle because the handle
/// records the last error and, for kinematics, holds the workspace.)
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_model_dof(model: *mut rg_model, dof: *mut usize) -> rg_status {
    dof_out(model, dof, rg_model::dof)
}

/// The model's joint limits.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_model_limits(model: *mut rg_model, limits: *mut rg_joint_limits) -> rg_status {
    with_handle(model, |m| {
        let out = ref_out!(limits, "limits");
        *out = match &m.inner {
            ModelAny::D6(r, _) => r.limits.to_c(),
            ModelAny::D7(r, _) => r.limits.to_c(),
        };
        Ok(())
    })
}

/// Sets the tool offset `flange_T_tool` (position + quaternion x, y, z, w), where the
/// "flange" is the frame the described chain ends in (for `rg_model_new_panda`,
/// `panda_hand_tcp`; for a joint array, the child frame of its last joint). It replaces any
/// previous offset (it does not compose with it). Use it for another gripper or a grasp depth.
/// The position within 10 m of the flange (`MAX_POSITION_M`), the quaternion of norm 1 ± 1e-3.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_model_set_tool(
    model: *mut rg_model,
    position_m: *const f64,
    quat_xyzw: *const f64,
) -> rg_status {
    with_handle(model, |m| {
        let p = array_in!(position_m, 3, "position_m");
        let q = array_in!(quat_xyzw, 4, "quat_xyzw");
        let t = Transform::from_position_quaternion(p, q)?;
        match &mut m.inner {
            ModelAny::D6(r, _) => *r = r.clone().with_tool(t),
            ModelAny::D7(r, _) => *r = r.clone().with_tool(t),
        }
        Ok(())
    })
}

/// Forward kinematics at `q_rad[0..n]` (n = DoF): `base_T_tool` as position and quaternion;
/// optionally (non-NULL) the row-major rotation (9 values) and the 6×n geometric Jacobian in
/// the base frame, row-major, linear rows first (`jacobian_len` must be 6·n).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_model_forward_kinematics(
    model: *mut rg_model,
    q_rad: *const f64,
    n: usize,
    base_T_tool_position_m: *mut f64,
    base_T_tool_quat_xyzw: *mut f64,
    base_R_tool_row_major: *mut f64,
    jacobian_row_major: *mut f64,
    jacobian_len: usize,
) -> rg_status {
    /// Validates everything first, then computes and writes straight into the caller's
    /// buffers: nothing is written on failure, and nothing is copied twice.
    #[allow(clippy::too_many_arguments)]
    fn run<const N: usize>(
        r: &RobotModel<N>,
        kin: &mut KinematicsData<N>,
        q: &[f64],
        pos: &mut [f64],
        quat: &mut [f64],
        rot: Option<&mut [f64]>,
        jac: Option<&mut [f64]>,
    ) -> Result<(), Fail> {
        let q: [f64; N] = fixed(q, "q_rad")?;
        reactive_grasp::error::check_finite("q_rad", &q)?;
        if let Some(j) = &jac {
            if j.len() != 6 * N {
                return Err(Error::WrongLength { what: "jacobian_row_major", expected: 6 * N, got: j.len() }.into());
            }
        }
        forward_kinematics(r, &q, kin);
        pos.copy_from_slice(kin.base_T_tool.translation_m.as_slice());
        quat.copy_from_slice(&kin.base_T_tool.quaternion_xyzw());
        if let Some(rot) = rot {
            for a in 0..3 {
                for b in 0..3 {
                    rot[3 * a + b] = kin.base_T_tool.rotation[(a, b)];
                }
            }
        }
        if let Some(jac) = jac {
            for a in 0..6 {
                for b in 0..N {
                    jac[N * a + b] = kin.jacobian[(a, b)];
                }
            }
        }
        Ok(())
    }
    with_handle(model, |m| {
        let dof = m.dof();
        expect_len(n, dof, "q_rad")?;
        if !jacobian_row_major.is_null() {
            expect_len(jacobian_len, 6 * dof, "jacobian_row_major")?;
        }
        let q = slice_in!(q_rad, n, "q_rad");
        let pos = slice_out!(base_T_tool_position_m, 3, "base_T_tool_position_m");
        let quat = slice_out!(base_T_tool_quat_xyzw, 4, "base_T_tool_quat_xyzw");
        let rot = opt_slice_out!(base_R_tool_row_major, 9, "base_R_tool_row_major");
        let jac = opt_slice_out!(jacobian_row_major, jacobian_len, "jacobian_row_major");
        match &mut m.inner {
            ModelAny::D6(r, k) => run(r, k, q, pos, quat, rot, jac),
            ModelAny::D7(r, k) => run(r, k, q, pos, quat, rot, jac),
        }
    })
}

/// The message of the last failed call on this model.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_model_last_error(model: *const rg_model) -> *const c_char {
    last_error_of(model, c"model is NULL")
}
