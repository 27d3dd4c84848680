//! The cost of the C ABI over the Rust call (criterion). Reproduce with
//! `cargo bench -p reactive_grasp_ffi --bench abi`; figures in docs/PERFORMANCE.md.

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use reactive_grasp::kinematics::{KinematicsData, forward_kinematics};
use reactive_grasp::model::{PANDA_Q_READY_RAD, panda};

/// The cost of the C ABI over the Rust call: the same work through the exported functions
/// (panic guard, pointer and length checks, copies into caller buffers) and directly.
fn abi_overhead(c: &mut Criterion) {
    use reactive_grasp_ffi::*;
    let q = [0.3, -0.4, 0.2, -2.0, 0.5, 1.9, -0.6];
    let mut m = std::ptr::null_mut();
    assert_eq!(unsafe { rg_model_new_panda(&mut m) }, rg_status::RG_OK);
    let (mut p, mut quat, mut jac) = ([0.0; 3], [0.0; 4], [0.0; 42]);
    c.bench_function("abi_fk_and_jacobian_6x7", |b| {
        b.iter(|| unsafe {
            black_box(rg_model_forward_kinematics(
                m,
                black_box(q.as_ptr()),
                7,
                p.as_mut_ptr(),
                quat.as_mut_ptr(),
                std::ptr::null_mut(),
                jac.as_mut_ptr(),
                42,
            ))
        })
    });
    let model = panda();
    let mut data = KinematicsData::<7>::new();
    c.bench_function("rust_fk_jacobian_and_quaternion", |b| {
        b.iter(|| {
            forward_kinematics(&model, black_box(&q), &mut data);
            black_box(data.base_T_tool.quaternion_xyzw());
        })
    });
    // The same outputs as the ABI call: position, quaternion and the row-major Jacobian.
    let mut jac_rm = [0.0; 42];
    c.bench_function("rust_fk_with_abi_outputs", |b| {
        b.iter(|| {
            forward_kinematics(&model, black_box(&q), &mut data);
            p.copy_from_slice(data.base_T_tool.translation_m.as_slice());
            quat.copy_from_slice(&data.base_T_tool.quaternion_xyzw());
            for a in 0..6 {
                for k in 0..7 {
                    jac_rm[7 * a + k] = data.jacobian[(a, k)];
                }
            }
            black_box((&p, &quat, &jac_rm));
        })
    });
    let mut it = std::ptr::null_mut();
    assert_eq!(
        unsafe { rg_interpolator_new(m, std::ptr::null(), PANDA_Q_READY_RAD.as_ptr(), 7, &mut it) },
        rg_status::RG_OK
    );
    let sp = [0.1; 7];
    assert_eq!(unsafe { rg_interpolator_set_setpoint(it, sp.as_ptr(), 7, std::ptr::null(), 0) }, rg_status::RG_OK);
    let mut y = [0.0; 7];
    c.bench_function("abi_interpolator_sample", |b| {
        b.iter(|| unsafe { black_box(rg_interpolator_sample(it, y.as_mut_ptr(), 7, std::ptr::null_mut())) })
    });
    c.bench_function("abi_version_call", |b| b.iter(|| black_box(rg_abi_version())));
    unsafe {
        rg_interpolator_free(it);
        rg_model_free(m);
    }
}

criterion_group!(benches, abi_overhead);
criterion_main!(benches);
