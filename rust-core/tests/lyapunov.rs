//! The Lyapunov property of §3.5: with α = 0, along the closed loop of Eq. (20) the
//! function `V = ½‖C̄(p)‖² + ½‖e_R‖²` (Eq. 16) never increases, and its rate equals the
//! closed form of Eq. (22), `V̇ = −ξ ‖C̄_pᵀ C̄‖² − K_R ‖e_R‖²` — checked here by finite
//! differences of V along an integrated trajectory of the Panda.

use nalgebra::{Rotation3, SVector, Vector3};
use reactive_grasp::kinematics::{KinematicsData, forward_kinematics};
use reactive_grasp::law::{eq20_twist, eq22_vdot, resolve_within_bounds};
use reactive_grasp::model::panda;
use reactive_grasp::orientation::{angular_correction_base, orientation_error};
use reactive_grasp::trace::TraceFit;

#[test]
fn v_never_increases_and_matches_eq22_with_alpha_zero() {
    let model = panda();
    let (xi, kr) = (4.0, 3.0);
    // A curved path (parabola in the x–y plane, slight rise in z) near the workspace centre.
    let pts: Vec<Vector3<f64>> = (0..11)
        .map(|k| {
            let x = 0.35 + 0.02 * k as f64;
            Vector3::new(x, 1.5 * (x - 0.45) * (x - 0.45) - 0.05, 0.30 + 0.1 * (x - 0.35))
        })
        .collect();
    let fit = TraceFit::fit(&pts, 3).unwrap();
    let r_goal = Rotation3::from_euler_angles(std::f64::consts::PI, 0.1, 0.3).into_inner();
    // Start 3 cm off the curve with a 0.4 rad orientation error.
    let mut q = [0.1, -0.3, 0.05, -2.2, 0.1, 1.9, 0.9];
    let mut kin = KinematicsData::<7>::new();
    let dt = 1e-4;
    let mut v_prev = f64::INFINITY;
    let mut worst_rate_error: f64 = 0.0;
    let lo = [-10.0; 7];
    let hi = [10.0; 7];
    let v_of = |kin: &KinematicsData<7>| {
        let e = fit.eval(&kin.base_T_tool.translation_m);
        let er = orientation_error(&kin.base_T_tool.rotation, &r_goal);
        (0.5 * e.c.norm_squared() + 0.5 * er.norm_squared(), e, er)
    };
    forward_kinematics(&model, &q, &mut kin);
    let v0 = v_of(&kin).0;
    assert!(v0 > 1e-3, "start must be off the curve: V0 = {v0}");
    for _ in 0..20_000 {
        forward_kinematics(&model, &q, &mut kin);
        let (v, e, er) = v_of(&kin);
        assert!(v <= v_prev + 1e-12, "V increased: {v_prev} -> {v}");
        let omega = angular_correction_base(&kin.base_T_tool.rotation, &r_goal);
        let twist = eq20_twist(&e, 0.0, xi, kr, &omega);
        // Undamped (far from singularities) and without a secondary task: J J⁺ = I.
        let res = resolve_within_bounds(&kin.jacobian, &twist, &SVector::zeros(), &lo, &hi, 1e-9, 0.05);
        assert_eq!(res.damping, 0.0);
        // One explicit Euler step and the finite-difference rate of V.
        let mut q1 = q;
        for i in 0..7 {
            q1[i] += res.qd_rad_s[i] * dt;
        }
        let mut kin1 = KinematicsData::<7>::new();
        forward_kinematics(&model, &q1, &mut kin1);
        let rate_fd = (v_of(&kin1).0 - v) / dt;
        let rate_eq22 = eq22_vdot(&e, xi, kr, &er);
        worst_rate_error = worst_rate_error.max((rate_fd - rate_eq22).abs() / (rate_eq22.abs() + 1e-6));
        q = q1;
        v_prev = v;
    }
    forward_kinematics(&model, &q, &mut kin);
    let v_end = v_of(&kin).0;
    assert!(v_end < 1e-3 * v0, "V converged from {v0} to {v_end}");
    assert!(worst_rate_error < 1e-2, "finite-difference V̇ differs from Eq. (22) by {worst_rate_error}");
}
