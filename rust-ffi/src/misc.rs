//! Calls without a handle: version, status strings, the Panda's ready pose, the interaction
//! cylinder of §4.3 and rotation matrices.

use core::ffi::c_char;
use std::ffi::CStr;

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

use super::{RG_ABI_VERSION, expect_len, from_c, guarded, rg_interaction_cylinder, rg_status};
use reactive_grasp::error::Error;
use reactive_grasp::regulation::InteractionCylinder;

/// The ABI version of the loaded library (`RG_ABI_VERSION` of the header it was built with).
#[unsafe(no_mangle)]
pub extern "C" fn rg_abi_version() -> u32 {
    RG_ABI_VERSION
}

/// A static, NUL-terminated description of a status value (never NULL).
#[unsafe(no_mangle)]
pub extern "C" fn rg_status_str(status: i32) -> *const c_char {
    let s: &'static CStr = match status {
        0 => c"ok",
        1 => c"a required pointer was NULL",
        2 => c"an array length does not match",
        3 => c"a number was NaN or infinite",
        4 => c"a quaternion is not unit",
        5 => c"unknown frame",
        6 => c"invalid configuration",
        7 => c"invalid robot model",
        8 => c"value out of range",
        9 => c"invalid enum value",
        10 => c"unsupported number of joints (6 or 7)",
        11 => c"string is not valid UTF-8",
        12 => c"buffer too small",
        13 => c"struct_size does not match this library",
        14 => c"handle poisoned by an earlier internal error",
        15 => c"internal error caught at the C boundary",
        16 => c"unknown configuration parameter",
        _ => c"unknown status",
    };
    s.as_ptr()
}

/// The Panda's "ready" configuration (franka_ros home) into `q_rad[0..n]`, n = 7.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_panda_q_ready(q_rad: *mut f64, n: usize) -> rg_status {
    guarded(|| {
        expect_len(n, 7, "q_rad")?;
        let out = slice_out!(q_rad, n, "q_rad");
        out.copy_from_slice(&reactive_grasp::model::PANDA_Q_READY_RAD);
        Ok(())
    })
}

/// Speed scale in [`min_scale`, 1] for a tool at `p_m` near the operator's area (§4.3): 1
/// beyond `slow_distance_m` from the cylinder, falling linearly to `min_scale` at its boundary.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_interaction_cylinder_speed_scale(
    cylinder: *const rg_interaction_cylinder,
    p_m: *const f64,
    slow_distance_m: f64,
    min_scale: f64,
    scale: *mut f64,
) -> rg_status {
    guarded(|| {
        let c: InteractionCylinder = from_c(ref_in!(cylinder, "cylinder"))?;
        let p = array_in!(p_m, 3, "p_m");
        let out = ref_out!(scale, "scale");
        let values = [
            c.base_center_m[0],
            c.base_center_m[1],
            c.base_center_m[2],
            c.radius_m,
            c.height_m,
            p[0],
            p[1],
            p[2],
            slow_distance_m,
            min_scale,
        ];
        reactive_grasp::error::check_finite("cylinder speed scale arguments", &values)?;
        if c.radius_m < 0.0 || c.height_m < 0.0 || slow_distance_m < 0.0 || !(0.0..=1.0).contains(&min_scale) {
            return Err(Error::OutOfRange {
                what: "radius, height, slow distance >= 0 and min_scale in [0, 1]",
                value: min_scale,
            }
            .into());
        }
        *out = c.speed_scale(&p, slow_distance_m, min_scale);
        Ok(())
    })
}

/// Converts a row-major rotation matrix to a quaternion `(x, y, z, w)` (for callers that
/// hold poses as matrices). The matrix must be orthonormal within 1e-6.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_rotation_to_quaternion(rotation_row_major: *const f64, quat_xyzw: *mut f64) -> rg_status {
    guarded(|| {
        let r = array_in!(rotation_row_major, 9, "rotation_row_major");
        let out = slice_out!(quat_xyzw, 4, "quat_xyzw");
        reactive_grasp::error::check_finite("rotation_row_major", &r)?;
        let m = Matrix3::from_row_slice(&r);
        if (m.transpose() * m - Matrix3::identity()).norm() > 1e-6 || m.determinant() < 0.0 {
            return Err(super::Fail::msg(rg_status::RG_ERR_OUT_OF_RANGE, "rotation is not orthonormal"));
        }
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
        out.copy_from_slice(&[q.i, q.j, q.k, q.w]);
        Ok(())
    })
}
