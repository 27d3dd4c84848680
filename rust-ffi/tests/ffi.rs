//! The C ABI called from Rust: NULL, wrong lengths, NaN and bad enums give the documented
//! status and never a crash; out-parameters stay untouched on failure; results equal the
//! Rust API's. (The C and C++ suites under tests/ cover the same from the other side.)

use core::ffi::c_void;
use std::ffi::CStr;
use std::ptr::{null, null_mut};

use reactive_grasp::controller::{Phase, StopReason};
use reactive_grasp::interpolation::StreamState;
use reactive_grasp::kinematics::tool_pose;
use reactive_grasp::model::{PANDA_Q_READY_RAD, panda, panda_joints};
use reactive_grasp_ffi::*;

fn panda_model() -> *mut rg_model {
    let mut m = null_mut();
    assert_eq!(unsafe { rg_model_new_panda(&mut m) }, rg_status::RG_OK);
    m
}

fn last_error(c: *const rg_controller) -> String {
    unsafe { CStr::from_ptr(rg_controller_last_error(c)) }.to_string_lossy().into_owned()
}

#[test]
fn free_null_is_a_no_op_and_null_arguments_are_refused() {
    unsafe {
        rg_model_free(null_mut());
        rg_controller_free(null_mut());
        rg_interpolator_free(null_mut());
        assert_eq!(rg_model_new_panda(null_mut()), rg_status::RG_ERR_NULL_POINTER);
        assert_eq!(rg_config_init(null_mut()), rg_status::RG_ERR_NULL_POINTER);
        let mut dof = 99usize;
        assert_eq!(rg_model_dof(null_mut(), &mut dof), rg_status::RG_ERR_NULL_POINTER);
        assert_eq!(dof, 99);
        let mut c = null_mut();
        assert_eq!(rg_controller_new(null(), null(), &mut c), rg_status::RG_ERR_NULL_POINTER);
        assert!(c.is_null());
        assert!(!rg_status_str(rg_status::RG_ERR_PANIC as i32).is_null());
        assert_eq!(CStr::from_ptr(rg_status_str(12345)).to_str().unwrap(), "unknown status");
        assert_eq!(rg_abi_version(), RG_ABI_VERSION);
        // Handle-less failures leave their message in the thread's rg_last_error().
        assert!(CStr::from_ptr(rg_last_error()).to_str().unwrap().contains("NULL"));
        let mut q = [0.0; 7];
        assert_eq!(rg_panda_q_ready(q.as_mut_ptr(), 7), rg_status::RG_OK);
        assert_eq!(q, PANDA_Q_READY_RAD);
        assert_eq!(CStr::from_ptr(rg_last_error()).to_str().unwrap(), "");
        assert_eq!(rg_panda_q_ready(q.as_mut_ptr(), 6), rg_status::RG_ERR_WRONG_LENGTH);
    }
}

#[test]
fn kinematics_through_the_abi_equal_the_rust_api_and_reject_bad_lengths() {
    let m = panda_model();
    let q = [0.3, -0.4, 0.2, -2.0, 0.5, 1.9, -0.6];
    let (mut p, mut quat, mut rot, mut jac) = ([0.0; 3], [0.0; 4], [0.0; 9], [0.0; 42]);
    unsafe {
        let s = rg_model_forward_kinematics(
            m,
            q.as_ptr(),
            7,
            p.as_mut_ptr(),
            quat.as_mut_ptr(),
            rot.as_mut_ptr(),
            jac.as_mut_ptr(),
            42,
        );
        assert_eq!(s, rg_status::RG_OK);
        let t = tool_pose(&panda(), &q);
        for k in 0..3 {
            assert_eq!(p[k], t.translation_m[k]);
        }
        for a in 0..3 {
            for b in 0..3 {
                assert_eq!(rot[3 * a + b], t.rotation[(a, b)]);
            }
        }
        let before = p;
        assert_eq!(
            rg_model_forward_kinematics(m, q.as_ptr(), 6, p.as_mut_ptr(), quat.as_mut_ptr(), null_mut(), null_mut(), 0),
            rg_status::RG_ERR_WRONG_LENGTH
        );
        assert_eq!(
            rg_model_forward_kinematics(
                m,
                q.as_ptr(),
                7,
                p.as_mut_ptr(),
                quat.as_mut_ptr(),
                null_mut(),
                jac.as_mut_ptr(),
                41
            ),
            rg_status::RG_ERR_WRONG_LENGTH
        );
        let mut bad = q;
        bad[2] = f64::NAN;
        assert_eq!(
            rg_model_forward_kinematics(
                m,
                bad.as_ptr(),
                7,
                p.as_mut_ptr(),
                quat.as_mut_ptr(),
                null_mut(),
                null_mut(),
                0
            ),
            rg_status::RG_ERR_NON_FINITE
        );
        assert_eq!(p, before, "out-parameters untouched on failure");
        rg_model_free(m);
    }
}

/// The built-in Panda's joints as C joint descriptions.
fn panda_descs() -> Vec<rg_joint_desc> {
    panda_joints()
        .iter()
        .map(|j| rg_joint_desc {
            kind: j.kind as i32,
            origin_xyz_m: j.origin_xyz_m,
            origin_rpy_rad: j.origin_rpy_rad,
            axis: j.axis,
            q_min: j.q_min,
            q_max: j.q_max,
            qd_max: j.qd_max,
            qdd_max: j.qdd_max,
            qddd_max: j.qddd_max,
        })
        .collect()
}

#[test]
fn joint_arrays_build_models_and_bad_enums_are_refused() {
    let descs = panda_descs();
    unsafe {
        let mut m = null_mut();
        assert_eq!(rg_model_new_from_joints(descs.as_ptr(), descs.len(), &mut m), rg_status::RG_OK);
        let mut dof = 0;
        assert_eq!(rg_model_dof(m, &mut dof), rg_status::RG_OK);
        assert_eq!(dof, 7);
        rg_model_free(m);
        let mut bad = descs.clone();
        bad[3].kind = 7;
        let mut m2 = null_mut();
        assert_eq!(rg_model_new_from_joints(bad.as_ptr(), bad.len(), &mut m2), rg_status::RG_ERR_INVALID_ENUM);
        assert!(m2.is_null());
        // Four actuated joints: unsupported.
        assert_eq!(rg_model_new_from_joints(descs.as_ptr(), 4, &mut m2), rg_status::RG_ERR_UNSUPPORTED_DOF);
        // Six: a 6-DoF arm is supported.
        let mut six = descs[..6].to_vec();
        six.push(descs[7]);
        assert_eq!(rg_model_new_from_joints(six.as_ptr(), six.len(), &mut m2), rg_status::RG_OK);
        rg_model_free(m2);
    }
}

struct Sphere {
    center: [f64; 3],
    radius: f64,
    calls: usize,
}

unsafe extern "C" fn sphere_clearance(user: *mut c_void, points: *const f64, n: usize, out: *mut f64) -> i32 {
    let s = unsafe { &mut *(user as *mut Sphere) };
    s.calls += 1;
    let pts = unsafe { std::slice::from_raw_parts(points, 3 * n) };
    let out = unsafe { std::slice::from_raw_parts_mut(out, n) };
    for k in 0..n {
        let d = ((pts[3 * k] - s.center[0]).powi(2)
            + (pts[3 * k + 1] - s.center[1]).powi(2)
            + (pts[3 * k + 2] - s.center[2]).powi(2))
        .sqrt();
        out[k] = (d - s.radius).max(0.0);
    }
    0
}

unsafe extern "C" fn failing_clearance(_: *mut c_void, _: *const f64, _: usize, _: *mut f64) -> i32 {
    -1
}

#[test]
fn controller_and_interpolator_close_the_loop_through_the_abi() {
    unsafe {
        let m = panda_model();
        let mut cfg = std::mem::zeroed::<rg_config>();
        assert_eq!(rg_config_init(&mut cfg), rg_status::RG_OK);
        cfg.pick_enabled = 0; // the paper's grasp event (the pick phases: tests/controller_pick.rs)
        let mut c = null_mut();
        assert_eq!(rg_controller_new(m, &cfg, &mut c), rg_status::RG_OK);
        let mut it = null_mut();
        assert_eq!(rg_interpolator_new(m, &cfg, PANDA_Q_READY_RAD.as_ptr(), 7, &mut it), rg_status::RG_OK);
        let (mut dc, mut di) = (0usize, 0usize);
        assert_eq!(rg_controller_dof(c, &mut dc), rg_status::RG_OK);
        assert_eq!(rg_interpolator_dof(it, &mut di), rg_status::RG_OK);
        assert_eq!((dc, di), (7, 7));
        let mut sphere = Sphere { center: [2.0, 2.0, 2.0], radius: 0.05, calls: 0 };
        assert_eq!(
            rg_controller_set_clearance_callback(c, Some(sphere_clearance), (&mut sphere as *mut Sphere).cast()),
            rg_status::RG_OK
        );
        let down = [1.0, 0.0, 0.0, 0.0];
        let goal = [0.45, 0.1, 0.25];
        let mut q = PANDA_Q_READY_RAD;
        let mut out = std::mem::zeroed::<rg_planner_output>();
        let mut y = [0.0; 7];
        let mut events = 0;
        for k in 0..240 {
            let t = k as f64 / 60.0;
            assert_eq!(rg_controller_set_target(c, t, 0, goal.as_ptr(), down.as_ptr()), rg_status::RG_OK);
            assert_eq!(rg_controller_update(c, t, q.as_ptr(), 7, null(), 0, &mut out), rg_status::RG_OK);
            events += out.grasp_event as usize;
            assert_eq!(
                rg_interpolator_set_setpoint(it, out.qd_setpoint_rad_s.as_ptr(), 7, q.as_ptr(), 7),
                rg_status::RG_OK
            );
            for _ in 0..17 {
                let mut st = i32::from(StreamState::Stopped);
                assert_eq!(rg_interpolator_sample(it, y.as_mut_ptr(), 7, &mut st), rg_status::RG_OK);
                for i in 0..7 {
                    q[i] += y[i] * 1e-3;
                }
            }
        }
        assert_eq!(events, 1);
        assert_eq!(out.phase, i32::from(Phase::GraspReady));
        assert!(sphere.calls >= 240);
        let p = tool_pose(&panda(), &q).translation_m;
        assert!(((p.x - goal[0]).powi(2) + (p.y - goal[1]).powi(2) + (p.z - goal[2]).powi(2)).sqrt() < 0.01);
        // Paths.
        let mut n = 0usize;
        assert_eq!(rg_controller_path_plus(c, null_mut(), 0, &mut n), rg_status::RG_ERR_BUFFER_TOO_SMALL);
        assert!(n >= 1);
        let mut buf = vec![0.0; 3 * n];
        assert_eq!(rg_controller_path_plus(c, buf.as_mut_ptr(), n, &mut n), rg_status::RG_OK);
        // Bad inputs: the documented statuses, with a message; the last good target stays.
        let nan = [f64::NAN, 0.0, 0.0];
        assert_eq!(rg_controller_set_target(c, 5.0, 0, nan.as_ptr(), down.as_ptr()), rg_status::RG_ERR_NON_FINITE);
        assert!(last_error(c).contains("NaN"));
        let not_unit = [0.0, 0.0, 0.0, 3.0];
        assert_eq!(
            rg_controller_set_target(c, 5.0, 0, goal.as_ptr(), not_unit.as_ptr()),
            rg_status::RG_ERR_NON_UNIT_QUATERNION
        );
        assert_eq!(rg_controller_set_target(c, 5.0, 9, goal.as_ptr(), down.as_ptr()), rg_status::RG_ERR_UNKNOWN_FRAME);
        assert_eq!(rg_controller_set_speed_scale(c, 2.0), rg_status::RG_ERR_OUT_OF_RANGE);
        assert_eq!(rg_controller_update(c, 5.0, q.as_ptr(), 6, null(), 0, &mut out), rg_status::RG_ERR_WRONG_LENGTH);
        assert_eq!(rg_controller_update(c, 5.0, q.as_ptr(), 7, null(), 0, null_mut()), rg_status::RG_ERR_NULL_POINTER);
        let mut frame = 0usize;
        assert_eq!(rg_controller_frame_id(c, c"camera".as_ptr(), &mut frame), rg_status::RG_ERR_UNKNOWN_FRAME);
        let cam_p = [0.5, 0.0, 1.0];
        assert_eq!(
            rg_controller_add_frame(c, c"camera".as_ptr(), cam_p.as_ptr(), down.as_ptr(), &mut frame),
            rg_status::RG_OK
        );
        assert_eq!(frame, 1);
        // A config from a different build of the header is refused.
        let mut cfg2 = cfg;
        cfg2.struct_size -= 8;
        assert_eq!(rg_controller_set_config(c, &cfg2), rg_status::RG_ERR_INCOMPATIBLE_STRUCT);
        cfg2 = cfg;
        cfg2.d_min_m = 1.0;
        assert_eq!(rg_controller_set_config(c, &cfg2), rg_status::RG_ERR_INVALID_CONFIG);
        // A failing clearance callback stops the robot.
        assert_eq!(rg_controller_set_clearance_callback(c, Some(failing_clearance), null_mut()), rg_status::RG_OK);
        assert_eq!(rg_controller_set_target(c, 4.0, 0, goal.as_ptr(), down.as_ptr()), rg_status::RG_OK);
        assert_eq!(rg_controller_update(c, 4.0, q.as_ptr(), 7, null(), 0, &mut out), rg_status::RG_OK);
        assert_eq!(out.stop_reason, i32::from(StopReason::ClearanceQueryFailed));
        assert_eq!(rg_interpolator_sample(it, y.as_mut_ptr(), 6, null_mut()), rg_status::RG_ERR_WRONG_LENGTH);
        rg_interpolator_free(it);
        rg_controller_free(c);
        rg_model_free(m);
    }
}

#[test]
fn helpers_validate_their_input() {
    unsafe {
        let cyl = rg_interaction_cylinder { base_center_m: [0.6, 0.0, 0.0], radius_m: 0.2, height_m: 1.0 };
        let mut s = 0.0;
        let p = [0.6, 0.5, 0.5];
        assert_eq!(rg_interaction_cylinder_speed_scale(&cyl, p.as_ptr(), 0.6, 0.2, &mut s), rg_status::RG_OK);
        assert!((s - 0.6).abs() < 1e-12);
        assert_eq!(
            rg_interaction_cylinder_speed_scale(&cyl, p.as_ptr(), 0.6, 1.5, &mut s),
            rg_status::RG_ERR_OUT_OF_RANGE
        );
        let r = [1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0];
        let mut q = [0.0; 4];
        assert_eq!(rg_rotation_to_quaternion(r.as_ptr(), q.as_mut_ptr()), rg_status::RG_OK);
        assert!((q[0].abs() - 1.0).abs() < 1e-12);
        let skew = [1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(rg_rotation_to_quaternion(skew.as_ptr(), q.as_mut_ptr()), rg_status::RG_ERR_OUT_OF_RANGE);
    }
}

/// The table's offsets are those of the Rust `rg_config` (the C layout is checked from C by
/// tests/c99_header.c): setting a row by name changes exactly the bytes at its offset.
#[test]
fn config_table_rows_address_their_fields_and_errors_name_them() {
    use reactive_grasp::config::ParamKind;
    let n = rg_config_param_count();
    assert_eq!(n, 81);
    let bytes = |c: &rg_config| unsafe {
        std::slice::from_raw_parts((c as *const rg_config).cast::<u8>(), size_of::<rg_config>()).to_vec()
    };
    let mut init = unsafe { std::mem::zeroed::<rg_config>() };
    assert_eq!(unsafe { rg_config_init(&mut init) }, rg_status::RG_OK);
    let size_of_kind = |kind: i32| match ParamKind::try_from(kind).unwrap() {
        ParamKind::Real => 8,
        ParamKind::Integer => size_of::<usize>(),
        ParamKind::Bool => 1,
        ParamKind::Enum => 4,
    };
    let infos: Vec<rg_param_info> = (0..n)
        .map(|k| {
            let mut info = unsafe { std::mem::zeroed::<rg_param_info>() };
            assert_eq!(unsafe { rg_config_param_info(k, &mut info) }, rg_status::RG_OK);
            info
        })
        .collect();
    // Padding bytes (after a boolean) may hold anything: only field bytes are compared.
    let mut field_byte = vec![false; size_of::<rg_config>()];
    field_byte[..size_of::<usize>()].fill(true);
    for info in &infos {
        let range = info.offset..info.offset + size_of_kind(info.kind);
        assert!(range.clone().all(|b| !field_byte[b]), "fields overlap");
        field_byte[range].fill(true);
    }
    for (k, info) in infos.iter().enumerate() {
        let name = unsafe { CStr::from_ptr(info.name) };
        let mut index = usize::MAX;
        assert_eq!(unsafe { rg_config_param_index(name.as_ptr(), &mut index) }, rg_status::RG_OK);
        assert_eq!(index, k);
        let value = match ParamKind::try_from(info.kind).unwrap() {
            ParamKind::Real if info.max_value.is_finite() => 0.5 * (info.default_value + info.max_value),
            ParamKind::Real => info.default_value + 0.5,
            // A value other than the default: the minimum, or one above it where that is the default.
            ParamKind::Integer if info.default_value == info.min_value => info.min_value + 1.0,
            ParamKind::Integer => info.min_value,
            ParamKind::Bool => 1.0 - info.default_value,
            ParamKind::Enum => info.max_value,
        };
        let mut c = init;
        assert_eq!(unsafe { rg_config_set_param(&mut c, name.as_ptr(), value) }, rg_status::RG_OK, "{name:?}");
        let (before, after) = (bytes(&init), bytes(&c));
        let changed: Vec<usize> = (0..before.len()).filter(|&b| field_byte[b] && before[b] != after[b]).collect();
        assert!(!changed.is_empty(), "{name:?}");
        let own = info.offset..info.offset + size_of_kind(info.kind);
        assert!(changed.iter().all(|b| own.contains(b)), "{name:?}: {changed:?}");
        let mut got = f64::NAN;
        assert_eq!(unsafe { rg_config_get_param(&c, name.as_ptr(), &mut got) }, rg_status::RG_OK);
        assert_eq!(got, value);
    }
    let mut c = init;
    assert_eq!(
        unsafe { rg_config_set_param(&mut c, c"alpha_max_m_s".as_ptr(), -1.0) },
        rg_status::RG_ERR_INVALID_CONFIG
    );
    let msg = unsafe { CStr::from_ptr(rg_last_error()) }.to_str().unwrap();
    assert_eq!(msg, "alpha_max_m_s = -1 is out of range (0, inf) m/s");
    assert_eq!(bytes(&c), bytes(&init));
    assert_eq!(unsafe { rg_config_set_param(&mut c, c"alpha".as_ptr(), 1.0) }, rg_status::RG_ERR_UNKNOWN_PARAMETER);
    assert!(unsafe { CStr::from_ptr(rg_last_error()) }.to_str().unwrap().contains("\"alpha\""));
    c.d_min_m = 0.3;
    assert_eq!(unsafe { rg_config_validate(&c) }, rg_status::RG_ERR_INVALID_CONFIG);
    assert!(unsafe { CStr::from_ptr(rg_last_error()) }.to_str().unwrap().contains("d_min_m must be < d_max_m"));
}

/// Every boolean of `rg_config` is a C-safe `uint8_t`: a byte other than 0 or 1 (memset, an
/// uninitialised byte, another language's true) is refused by every call that reads the struct,
/// naming the field, and never copied back as if valid.
#[test]
fn a_config_boolean_byte_other_than_0_or_1_is_refused_naming_the_field() {
    let last = || unsafe { CStr::from_ptr(rg_last_error()) }.to_str().unwrap().to_owned();
    let mut init = unsafe { std::mem::zeroed::<rg_config>() };
    assert_eq!(unsafe { rg_config_init(&mut init) }, rg_status::RG_OK);
    let m = panda_model();
    for byte in [2u8, 0x80, 0xff] {
        for name in ["virtual_orientation", "pick_enabled"] {
            let mut c = init;
            let mut index = 0;
            let cname = std::ffi::CString::new(name).unwrap();
            assert_eq!(unsafe { rg_config_param_index(cname.as_ptr(), &mut index) }, rg_status::RG_OK);
            let mut info = unsafe { std::mem::zeroed::<rg_param_info>() };
            assert_eq!(unsafe { rg_config_param_info(index, &mut info) }, rg_status::RG_OK);
            unsafe { *(&mut c as *mut rg_config).cast::<u8>().add(info.offset) = byte };
            let expected = format!("{name} = {byte} is not a bool (0 or 1)");
            assert_eq!(unsafe { rg_config_validate(&c) }, rg_status::RG_ERR_INVALID_CONFIG);
            assert_eq!(last(), expected);
            let mut ctl = null_mut();
            assert_eq!(unsafe { rg_controller_new(m, &c, &mut ctl) }, rg_status::RG_ERR_INVALID_CONFIG);
            assert!(ctl.is_null());
            assert_eq!(last(), expected);
            let mut it = null_mut();
            let r = unsafe { rg_interpolator_new(m, &c, PANDA_Q_READY_RAD.as_ptr(), 7, &mut it) };
            assert_eq!(r, rg_status::RG_ERR_INVALID_CONFIG);
            // Setting another parameter does not launder the bad byte into a valid struct.
            let before = c;
            assert_eq!(
                unsafe { rg_config_set_param(&mut c, c"alpha_max_m_s".as_ptr(), 0.2) },
                rg_status::RG_ERR_INVALID_CONFIG
            );
            assert_eq!(last(), expected);
            assert_eq!(unsafe { *(&c as *const rg_config).cast::<u8>().add(info.offset) }, byte);
            assert_eq!(before.alpha_max_m_s, c.alpha_max_m_s);
        }
    }
    unsafe { rg_model_free(m) };
}

/// `rg_gripper_state.moving` and `.holding` are C-safe `uint8_t`: 0x02, 0x80 or 0xff is refused
/// naming the field (never read as false: a held object taken for an empty hand makes the pick
/// retreat from it), and the refused report changes nothing.
#[test]
fn a_gripper_state_boolean_other_than_0_or_1_is_refused_naming_the_field() {
    let m = panda_model();
    let mut c = null_mut();
    assert_eq!(unsafe { rg_controller_new(m, null(), &mut c) }, rg_status::RG_OK);
    for bad in [0x02u8, 0x80, 0xff] {
        let holding = rg_gripper_state { stamp_s: 0.0, width_m: 0.05, moving: 0, holding: bad };
        assert_eq!(unsafe { rg_controller_set_gripper_state(c, &holding) }, rg_status::RG_ERR_OUT_OF_RANGE);
        assert_eq!(last_error(c), format!("rg_gripper_state.holding (0 or 1) = {bad} is out of range"));
        let moving = rg_gripper_state { stamp_s: 0.0, width_m: 0.05, moving: bad, holding: 1 };
        assert_eq!(unsafe { rg_controller_set_gripper_state(c, &moving) }, rg_status::RG_ERR_OUT_OF_RANGE);
        assert_eq!(last_error(c), format!("rg_gripper_state.moving (0 or 1) = {bad} is out of range"));
    }
    for (moving, holding) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
        let ok = rg_gripper_state { stamp_s: 0.0, width_m: 0.05, moving, holding };
        assert_eq!(unsafe { rg_controller_set_gripper_state(c, &ok) }, rg_status::RG_OK, "{moving} {holding}");
    }
    unsafe {
        rg_controller_free(c);
        rg_model_free(m);
    }
}

/// A caller's size that would overflow a size computation. Each
/// is a clear error (never a wrapped length, a panic or a poisoned handle), and the handle
/// works afterwards.
fn overflowing_sizes_cases() {
    unsafe {
        let m = panda_model();
        let mut c = null_mut();
        assert_eq!(rg_controller_new(m, null(), &mut c), rg_status::RG_OK);
        let (goal, down) = ([0.45, 0.1, 0.25], [1.0, 0.0, 0.0, 0.0]);
        let mut out = std::mem::zeroed::<rg_planner_output>();
        // Move for a while so that both EE⁺ and EE⁻ hold points.
        let mut q = PANDA_Q_READY_RAD;
        for k in 0..60 {
            let t = k as f64 / 60.0;
            assert_eq!(rg_controller_set_target(c, t, 0, goal.as_ptr(), down.as_ptr()), rg_status::RG_OK);
            assert_eq!(rg_controller_update(c, t, q.as_ptr(), 7, null(), 0, &mut out), rg_status::RG_OK);
            for i in 0..7 {
                q[i] += out.qd_setpoint_rad_s[i] / 60.0;
            }
        }
        let mut buf = vec![0.0; 3 * 1024];
        for copy in [rg_controller_path_plus, rg_controller_path_minus] {
            let mut needed = 0;
            assert_eq!(copy(c, null_mut(), 0, &mut needed), rg_status::RG_ERR_BUFFER_TOO_SMALL);
            assert!(needed > 0);
            for capacity in [usize::MAX / 3 + 1, usize::MAX, usize::MAX / 24 + 1] {
                let mut n = 12345;
                assert_eq!(copy(c, buf.as_mut_ptr(), capacity, &mut n), rg_status::RG_ERR_OUT_OF_RANGE, "{capacity}");
                assert_eq!(n, 12345, "a failed call wrote *n_points");
                assert!(
                    last_error(c).contains("capacity") || last_error(c).contains("points_xyz_m"),
                    "{}",
                    last_error(c)
                );
            }
            let mut n = 0;
            assert_eq!(copy(c, buf.as_mut_ptr(), 1024, &mut n), rg_status::RG_OK, "the controller is not poisoned");
            assert_eq!(n, needed);
        }
        // Lengths checked against the DoF before any slice is formed.
        assert_eq!(
            rg_controller_update(c, 1.0, q.as_ptr(), usize::MAX, q.as_ptr(), usize::MAX, &mut out),
            rg_status::RG_ERR_WRONG_LENGTH
        );
        let (mut p, mut quat, mut jac) = ([0.0; 3], [0.0; 4], [0.0; 42]);
        let s = rg_model_forward_kinematics(
            m,
            q.as_ptr(),
            7,
            p.as_mut_ptr(),
            quat.as_mut_ptr(),
            null_mut(),
            jac.as_mut_ptr(),
            usize::MAX,
        );
        assert_eq!(s, rg_status::RG_ERR_WRONG_LENGTH);
        assert_eq!(rg_panda_q_ready(q.as_mut_ptr(), usize::MAX), rg_status::RG_ERR_WRONG_LENGTH);
        // A joint array no memory can hold, or more descriptions than any chain needs.
        let descs = panda_descs();
        let n_bytes_overflow = usize::MAX / size_of::<rg_joint_desc>() + 1;
        for n in [usize::MAX, n_bytes_overflow, 257] {
            let mut model = null_mut();
            assert_eq!(rg_model_new_from_joints(descs.as_ptr(), n, &mut model), rg_status::RG_ERR_OUT_OF_RANGE, "{n}");
            assert!(model.is_null());
        }
        let mut model = null_mut();
        assert_eq!(rg_model_new_from_joints(descs.as_ptr(), descs.len(), &mut model), rg_status::RG_OK);
        rg_model_free(model);
        rg_controller_free(c);
        rg_model_free(m);
    }
}

/// Runs [`overflowing_sizes_cases`] in a child process (this test binary, filtered to this
/// test) and checks that the library wrote nothing to stderr: no panic message, no backtrace.
#[test]
fn overflowing_sizes_are_errors_and_write_nothing_to_stderr() {
    const CHILD: &str = "RG_TEST_OVERFLOW_CHILD";
    if std::env::var_os(CHILD).is_some() {
        overflowing_sizes_cases();
        return;
    }
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "overflowing_sizes_are_errors_and_write_nothing_to_stderr",
            "--test-threads=1",
            "--nocapture",
        ])
        .env(CHILD, "1")
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "the cases failed in the child:\n{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("1 passed"), "the child did not run the cases:\n{stdout}");
    assert!(out.stderr.is_empty(), "the library wrote to stderr:\n{}", String::from_utf8_lossy(&out.stderr));
}

fn cycle_input(t_s: f64, q: &[f64; 7]) -> rg_cycle_input {
    let mut i = unsafe { core::mem::zeroed::<rg_cycle_input>() };
    assert_eq!(unsafe { rg_cycle_input_init(&mut i) }, rg_status::RG_OK);
    assert_eq!(i.struct_size, core::mem::size_of::<rg_cycle_input>());
    (i.t_s, i.q_rad, i.n_q) = (t_s, q.as_ptr(), 7);
    i
}

fn with_target(mut i: rg_cycle_input, stamp_s: f64, frame_id: usize, position_m: [f64; 3]) -> rg_cycle_input {
    i.has_target = 1;
    (i.target_stamp_s, i.target_frame_id) = (stamp_s, frame_id);
    i.target_frame_T_goal_position_m = position_m;
    i.target_frame_T_goal_quat_xyzw = [1.0, 0.0, 0.0, 0.0];
    i
}

#[test]
fn a_step_validates_every_part_of_its_input_before_applying_any() {
    let m = panda_model();
    let mut c = null_mut();
    assert_eq!(unsafe { rg_controller_new(m, null(), &mut c) }, rg_status::RG_OK);
    let q = PANDA_Q_READY_RAD;
    let mut out: rg_planner_output = unsafe { core::mem::zeroed() };
    out.alpha_m_s = 123.0;
    let good = with_target(cycle_input(1.0, &q), 1.0, 0, [0.5, 0.0, 0.2]);
    let nan_force = rg_external_force { stamp_s: 1.0, base_force_n: [0.0, f64::NAN, 0.0] };
    let refused: Vec<(rg_cycle_input, rg_status, &str)> = vec![
        (
            rg_cycle_input { has_external_force: 1, external_force: nan_force, ..good },
            rg_status::RG_ERR_NON_FINITE,
            "base_force_n",
        ),
        (
            rg_cycle_input { struct_size: good.struct_size - 8, ..good },
            rg_status::RG_ERR_INCOMPATIBLE_STRUCT,
            "rg_cycle_input.struct_size",
        ),
        (rg_cycle_input { struct_size: usize::MAX, ..good }, rg_status::RG_ERR_INCOMPATIBLE_STRUCT, "struct_size"),
        (
            rg_cycle_input { has_target: 2, ..good },
            rg_status::RG_ERR_OUT_OF_RANGE,
            "rg_cycle_input.has_target (0 or 1) = 2",
        ),
        (
            rg_cycle_input { has_gripper_state: 0x80, ..good },
            rg_status::RG_ERR_OUT_OF_RANGE,
            "rg_cycle_input.has_gripper_state (0 or 1) = 128",
        ),
        (rg_cycle_input { has_external_force: 2, ..good }, rg_status::RG_ERR_OUT_OF_RANGE, "has_external_force"),
        (rg_cycle_input { has_speed_scale: 0xff, ..good }, rg_status::RG_ERR_OUT_OF_RANGE, "has_speed_scale"),
        (
            rg_cycle_input { has_speed_scale: 1, speed_scale: f64::NAN, ..good },
            rg_status::RG_ERR_NON_FINITE,
            "speed scale",
        ),
        (
            rg_cycle_input { has_speed_scale: 1, speed_scale: 1.5, ..good },
            rg_status::RG_ERR_OUT_OF_RANGE,
            "speed scale",
        ),
        (
            rg_cycle_input {
                has_gripper_state: 1,
                gripper_state: rg_gripper_state { stamp_s: 1.0, width_m: 0.05, moving: 0, holding: 2 },
                ..good
            },
            rg_status::RG_ERR_OUT_OF_RANGE,
            "rg_gripper_state.holding",
        ),
        (with_target(good, 1.0, 7, [0.5, 0.0, 0.2]), rg_status::RG_ERR_UNKNOWN_FRAME, "frame"),
        (with_target(good, f64::NAN, 0, [0.5, 0.0, 0.2]), rg_status::RG_ERR_NON_FINITE, "stamp_s"),
        (with_target(good, 1.0, 0, [0.5, f64::NAN, 0.2]), rg_status::RG_ERR_NON_FINITE, "position_m"),
        (rg_cycle_input { n_q: 6, ..good }, rg_status::RG_ERR_WRONG_LENGTH, "q_rad"),
        (rg_cycle_input { q_rad: null(), ..good }, rg_status::RG_ERR_NULL_POINTER, "q_rad is NULL"),
        (rg_cycle_input { qd_rad_s: q.as_ptr(), n_qd: 8, ..good }, rg_status::RG_ERR_WRONG_LENGTH, "qd_rad_s"),
        (rg_cycle_input { t_s: f64::INFINITY, ..good }, rg_status::RG_ERR_NON_FINITE, "t_s"),
    ];
    for (k, (input, status, message)) in refused.iter().enumerate() {
        assert_eq!(unsafe { rg_controller_step(c, input, &mut out) }, *status, "case {k}: {}", last_error(c));
        assert!(last_error(c).contains(message), "case {k}: {:?} lacks {message:?}", last_error(c));
        assert_eq!(out.alpha_m_s, 123.0, "case {k} wrote the output");
    }
    assert_eq!(unsafe { rg_controller_step(c, null(), &mut out) }, rg_status::RG_ERR_NULL_POINTER);
    assert_eq!(unsafe { rg_controller_step(c, &good, null_mut()) }, rg_status::RG_ERR_NULL_POINTER);
    assert_eq!(unsafe { rg_controller_step(null_mut(), &good, &mut out) }, rg_status::RG_ERR_NULL_POINTER);
    assert_eq!(unsafe { rg_cycle_input_init(null_mut()) }, rg_status::RG_ERR_NULL_POINTER);
    // Nothing was applied and the clock did not advance: an earlier cycle is accepted, idle.
    let idle = cycle_input(0.5, &q);
    assert_eq!(unsafe { rg_controller_step(c, &idle, &mut out) }, rg_status::RG_OK);
    assert_eq!(out.phase, i32::from(Phase::Idle));
    assert_eq!(out.stop_reason, i32::from(StopReason::NoTarget));
    // The valid input is applied and the cycle runs on it.
    assert_eq!(unsafe { rg_controller_step(c, &good, &mut out) }, rg_status::RG_OK, "{}", last_error(c));
    assert_ne!(out.phase, i32::from(Phase::Idle));
    let p = tool_pose(&panda(), &q).translation_m;
    let d = ((0.5 - p[0]).powi(2) + p[1].powi(2) + (0.2 - p[2]).powi(2)).sqrt();
    assert!((out.distance_to_target_m - d).abs() < 1e-12);
    unsafe {
        rg_controller_free(c);
        rg_model_free(m);
    }
}

/// A step with every part present and the setters followed by `rg_controller_update` drive two
/// controllers identically.
#[test]
fn a_step_equals_the_setters_then_an_update() {
    let m = panda_model();
    let (mut a, mut b) = (null_mut(), null_mut());
    unsafe {
        assert_eq!(rg_controller_new(m, null(), &mut a), rg_status::RG_OK);
        assert_eq!(rg_controller_new(m, null(), &mut b), rg_status::RG_OK);
    }
    let mut q = PANDA_Q_READY_RAD;
    let qd = [0.0; 7];
    let (mut out_a, mut out_b): (rg_planner_output, rg_planner_output) = unsafe { core::mem::zeroed() };
    for k in 0..120 {
        let t = k as f64 / 60.0;
        let mut i = with_target(cycle_input(t, &q), t, 0, [0.5, -0.2 + 0.05 * t, 0.15]);
        (i.qd_rad_s, i.n_qd) = (qd.as_ptr(), 7);
        i.has_gripper_state = 1;
        i.gripper_state = rg_gripper_state { stamp_s: t, width_m: 0.08, moving: 0, holding: 0 };
        i.has_external_force = 1;
        i.external_force = rg_external_force { stamp_s: t, base_force_n: [0.0, 0.0, -0.5] };
        i.has_speed_scale = 1;
        i.speed_scale = 0.75;
        unsafe {
            assert_eq!(rg_controller_step(a, &i, &mut out_a), rg_status::RG_OK, "{}", last_error(a));
            let (p, quat) = (i.target_frame_T_goal_position_m, i.target_frame_T_goal_quat_xyzw);
            assert_eq!(rg_controller_set_target(b, t, 0, p.as_ptr(), quat.as_ptr()), rg_status::RG_OK);
            assert_eq!(rg_controller_set_gripper_state(b, &i.gripper_state), rg_status::RG_OK);
            assert_eq!(rg_controller_set_external_force(b, &i.external_force), rg_status::RG_OK);
            assert_eq!(rg_controller_set_speed_scale(b, 0.75), rg_status::RG_OK);
            assert_eq!(rg_controller_update(b, t, q.as_ptr(), 7, qd.as_ptr(), 7, &mut out_b), rg_status::RG_OK);
        }
        assert_eq!(out_a.qd_setpoint_rad_s, out_b.qd_setpoint_rad_s, "cycle {k}");
        assert_eq!(
            (out_a.phase, out_a.gripper.command, out_a.attempt),
            (out_b.phase, out_b.gripper.command, out_b.attempt)
        );
        assert_eq!(out_a.distance_to_target_m.to_bits(), out_b.distance_to_target_m.to_bits());
        assert_eq!(out_a.velocity_scale.to_bits(), out_b.velocity_scale.to_bits());
        for (qi, v) in q.iter_mut().zip(out_a.qd_setpoint_rad_s) {
            *qi += v / 60.0;
        }
    }
    assert!(out_a.velocity_scale <= 0.75);
    unsafe {
        rg_controller_free(a);
        rg_controller_free(b);
        rg_model_free(m);
    }
}
