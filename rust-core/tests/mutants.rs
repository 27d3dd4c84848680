//! Tests that kill deliberate mistakes in the core: each one checks a property
//! of the paper's law (§3, Eqs. 2–25) against something computed here independently —
//! a closed form, the geometry of the exported path, a least-squares fit of our own —
//! and names above it the mutation of the source it was seen to fail on.
//!
//! The commanded Cartesian velocity is read as `J(q) q̇`: the planner is run repeatedly
//! at one instant (dt = 0: nothing integrates, the path stays) until its setpoint's step
//! limit has settled, so `q̇` is the undamped Eq. (20) solution whose null-space part
//! `J` does not see.

use nalgebra::{DMatrix, DVector, Rotation3, SMatrix, SVector, Unit, Vector3, Vector6};
use reactive_grasp::controller::{BASE_FRAME, Controller, ControllerConfig, PlannerInput, PlannerOutput, flags};
use reactive_grasp::kinematics::{KinematicsData, forward_kinematics};
use reactive_grasp::model::{PANDA_Q_READY_RAD, panda};
use reactive_grasp::regulation::{ClearanceQuery, NoObstacles, QueryFailed, eq25_scale};
use reactive_grasp::spatial::Transform;

const DT_S: f64 = 1.0 / 60.0;

fn kinematics(q: &[f64; 7]) -> KinematicsData<7> {
    let mut kin = KinematicsData::<7>::new();
    forward_kinematics(&panda(), q, &mut kin);
    kin
}

/// Joint velocities producing the tool twist `[v; 0]` (nalgebra's SVD pseudo-inverse,
/// independent of the core's damped one).
fn joint_velocity_for(q: &[f64; 7], v_m_s: &Vector3<f64>) -> [f64; 7] {
    let j: SMatrix<f64, 6, 7> = kinematics(q).jacobian;
    let pinv = j.pseudo_inverse(1e-12).unwrap();
    let qd: SVector<f64, 7> = pinv * Vector6::new(v_m_s.x, v_m_s.y, v_m_s.z, 0.0, 0.0, 0.0);
    qd.into()
}

fn input(t_s: f64, q: [f64; 7], qd: Option<[f64; 7]>) -> PlannerInput<7> {
    PlannerInput::measured(t_s, q, qd)
}

/// The defaults, with the speeds these tests' closed forms assume pinned: the advance
/// saturates at α_max below the Cartesian cap, so `J q̇` is never capped.
fn config() -> ControllerConfig {
    ControllerConfig {
        alpha_max_m_s: 0.3,
        linear_speed_max_m_s: 0.6,
        pick_enabled: false,
        ..ControllerConfig::default()
    }
}

fn controller(config: ControllerConfig) -> Controller<7> {
    Controller::new(panda(), config).unwrap()
}

fn aim(c: &mut Controller<7>, t_s: f64, position_m: &Vector3<f64>, rotation: &nalgebra::Matrix3<f64>) {
    c.set_target(t_s, BASE_FRAME, &Transform::new(*rotation, *position_m)).unwrap();
}

/// The command the planner settles on at `(t, q)`, from a copy of `c`: the copy (returned,
/// with its path) and the commanded linear tool velocity `J q̇`.
fn settled(
    c: &Controller<7>,
    t_s: f64,
    q: &[f64; 7],
    query: &mut dyn ClearanceQuery,
) -> (Controller<7>, PlannerOutput<7>, Vector3<f64>) {
    let mut c = c.clone();
    let mut out = PlannerOutput::default();
    let mut previous = [f64::NAN; 7];
    for _ in 0..2000 {
        c.update(&input(t_s, *q, None), query, &mut out).unwrap();
        if out.qd_setpoint_rad_s == previous {
            break;
        }
        previous = out.qd_setpoint_rad_s;
    }
    assert_eq!(out.qd_setpoint_rad_s, previous, "the setpoint did not settle");
    let distorting = flags::STEP_LIMITED
        | flags::JOINT_VELOCITY_SATURATED
        | flags::CARTESIAN_SPEED_CAPPED
        | flags::POSITION_BRAKING
        | flags::NEAR_SINGULARITY;
    assert_eq!(out.flags & distorting, 0, "flags {:#x}: J q̇ is not the twist", out.flags);
    let qd = SVector::<f64, 7>::from(out.qd_setpoint_rad_s);
    let v = (kinematics(q).jacobian * qd).fixed_rows::<3>(0).into_owned();
    (c, out, v)
}

/// An ideal robot that follows the (already step-limited) setpoint for one cycle.
fn step(q: &mut [f64; 7], out: &PlannerOutput<7>) {
    for (qi, qd) in q.iter_mut().zip(out.qd_setpoint_rad_s) {
        *qi += qd * DT_S;
    }
}

fn angle_rad(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.normalize().dot(&b.normalize()).clamp(-1.0, 1.0).acos()
}

/// One cycle with the tool standing at the goal's position at `q` (ready pose), moving at
/// `v_tool`, the goal rotated by `angle_rad` about a fixed axis from the tool's rotation.
fn grasp_event_at_the_goal(angle_rad: f64, v_tool_m_s: Vector3<f64>) -> PlannerOutput<7> {
    let q = PANDA_Q_READY_RAD;
    let tool = kinematics(&q).base_T_tool;
    let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
    let r_goal = tool.rotation * Rotation3::from_axis_angle(&axis, angle_rad).into_inner();
    let mut c = controller(config());
    aim(&mut c, 0.0, &tool.translation_m, &r_goal);
    let mut out = PlannerOutput::default();
    c.update(&input(0.0, q, Some(joint_velocity_for(&q, &v_tool_m_s))), &mut NoObstacles, &mut out).unwrap();
    assert!(out.distance_to_target_m < 1e-12);
    // The reported error is the geodesic angle we built in.
    assert!((out.orientation_error_rad - angle_rad).abs() < 1e-9);
    out
}

// Kills (line numbers at 954cd1f): controller.rs:208 `ControllerConfig::grasp_tolerances_met`, the orientation check
// `&& orientation_error_rad <= self.grasp_orientation_tolerance_rad` deleted.
/// At the goal's position and at rest, a target rotated beyond the orientation tolerance
/// does not fire the grasp event; rotated within it, it does.
#[test]
fn grasp_event_waits_for_the_orientation() {
    let tol = config().grasp_orientation_tolerance_rad;
    let out = grasp_event_at_the_goal(3.0 * tol, Vector3::zeros());
    assert!(!out.grasp_event, "fired {} rad away from the grasp orientation", out.orientation_error_rad);
    assert!(grasp_event_at_the_goal(0.5 * tol, Vector3::zeros()).grasp_event);
}

// Kills: controller.rs:209 `ControllerConfig::grasp_tolerances_met`, the velocity check
// `&& relative_speed_m_s <= self.grasp_velocity_tolerance_m_s` deleted (or controller.rs:811
// passing 0 for the relative speed).
/// At the grasp pose, a tool moving relative to the (static) target faster than the
/// velocity tolerance does not fire the grasp event; slower than it, it does. The tool's
/// speed is set through the measured joint velocities, from an SVD pseudo-inverse.
#[test]
fn grasp_event_waits_for_the_relative_speed() {
    let tol = config().grasp_velocity_tolerance_m_s;
    let dir = Vector3::new(0.6, -0.64, 0.48);
    assert!(!grasp_event_at_the_goal(0.0, dir * (4.0 * tol)).grasp_event, "fired moving at 4× the tolerance");
    assert!(grasp_event_at_the_goal(0.0, dir * (0.4 * tol)).grasp_event);
}

/// A target sweeping through the tool's position at `v_target` for 1 s, perceived at
/// 60 Hz; the tool stands at that position moving at `v_tool`. Whether the grasp event
/// fired on the way.
fn grasp_event_for_a_passing_target(v_target_m_s: Vector3<f64>, v_tool_m_s: Vector3<f64>) -> bool {
    let q = PANDA_Q_READY_RAD;
    let tool = kinematics(&q).base_T_tool;
    let qd = Some(joint_velocity_for(&q, &v_tool_m_s));
    let mut c = controller(config());
    let mut out = PlannerOutput::default();
    let cycles = 60;
    let mut fired = false;
    for k in 0..=cycles {
        let t = k as f64 * DT_S;
        let position = tool.translation_m + v_target_m_s * (t - cycles as f64 * DT_S);
        aim(&mut c, t, &position, &tool.rotation);
        c.update(&input(t, q, qd), &mut NoObstacles, &mut out).unwrap();
        fired |= out.grasp_event;
    }
    // The goal did reach the tool's position, with its velocity known.
    let tol = config().grasp_position_tolerance_m;
    assert!(out.distance_to_target_m < 0.5 * tol, "the goal is {} m from the tool", out.distance_to_target_m);
    assert!((Vector3::from(out.target_velocity_m_s) - v_target_m_s).norm() < 1e-3);
    fired
}

// Kills: the same mutations as `grasp_event_waits_for_the_relative_speed`, and a relative
// speed computed from the tool's velocity alone (controller.rs:810 `v_ee.norm()`).
/// The speed that matters is relative: a target passing a tool at rest at 4× the velocity
/// tolerance does not fire the event; the same target with the tool moving with it does.
#[test]
fn grasp_event_waits_for_a_fast_target_and_fires_moving_with_it() {
    let tol = config().grasp_velocity_tolerance_m_s;
    let v = Vector3::new(0.0, 1.0, 0.0) * (4.0 * tol);
    assert!(
        !grasp_event_for_a_passing_target(v, Vector3::zeros()),
        "fired with the target passing at 4× the tolerance"
    );
    assert!(grasp_event_for_a_passing_target(v, v));
}

// Kills: the integral preset on entering the integral zone dropped — controller.rs:727
// `self.pi.preset(self.estimate.velocity_m_s(), ..)` deleted, or advance.rs:58
// `AdvancePi::preset` setting zero.
/// A target receding at constant velocity along the line: on the first cycle inside the
/// integral zone the PI's integral is the target's velocity, so the advance is the closed
/// form `α = k_p d + v·S` (S the line's direction, here the target's), not `k_p d`.
#[test]
fn advance_integral_starts_at_the_target_velocity() {
    let cfg = config();
    let mut c = controller(cfg);
    let mut q = PANDA_Q_READY_RAD;
    let tool = kinematics(&q).base_T_tool;
    let dir = Vector3::new(1.0, 0.0, 0.0);
    let v_target = 0.04;
    // Within the unsaturated range at the zone's edge: k_p · zone + v < α_max.
    assert!(cfg.alpha_kp_per_s * cfg.alpha_integral_zone_m + v_target < cfg.alpha_max_m_s);
    let start = tool.translation_m + dir * 0.2;
    let mut out = PlannerOutput::default();
    let mut entered = None;
    for k in 0..600 {
        let t = k as f64 * DT_S;
        aim(&mut c, t, &(start + dir * (v_target * t)), &tool.rotation);
        c.update(&input(t, q, None), &mut NoObstacles, &mut out).unwrap();
        if out.distance_to_target_m < cfg.alpha_integral_zone_m {
            entered = Some(out);
            break;
        }
        step(&mut q, &out);
    }
    let out = entered.expect("the tool never reached the integral zone");
    let v_est = Vector3::from(out.target_velocity_m_s);
    assert!((v_est - dir * v_target).norm() < 1e-3, "velocity estimate {v_est:?}");
    assert_eq!(out.velocity_scale, 1.0);
    let expected = cfg.alpha_kp_per_s * out.distance_to_target_m + v_est.dot(&dir);
    assert!(
        (out.alpha_m_s - expected).abs() < 1e-3,
        "α {} at d = {}: expected k_p d + v·S = {expected}",
        out.alpha_m_s,
        out.distance_to_target_m
    );
}

/// Least-squares cubics `y(x)`, `z(x)` through `points` (x centred), and their unit tangent
/// at `x` — an independent fit of the local window of §3.3 (Eqs. 2–3, 11).
fn tangent_of_cubic_fit(points: &[Vector3<f64>], x: f64) -> Vector3<f64> {
    let xc = points.iter().map(|p| p.x).sum::<f64>() / points.len() as f64;
    let a = DMatrix::from_fn(points.len(), 4, |i, k| (points[i].x - xc).powi(k as i32));
    let svd = a.svd(true, true);
    let slope = |coord: usize| {
        let b = DVector::from_iterator(points.len(), points.iter().map(|p| p[coord]));
        let g = svd.solve(&b, 1e-14).unwrap();
        let u = x - xc;
        g[1] + 2.0 * g[2] * u + 3.0 * g[3] * u * u
    };
    Vector3::new(1.0, slope(1), slope(2)).normalize()
}

// Kills: controller.rs:730 `Controller::track`, the advance along the straight tool-to-goal
// direction instead of the fitted S (`self.pi.update(&gains, &to_goal, &eval.s, ..)` with
// `&to_goal.normalize()` for `&eval.s`).
/// The tool runs along a straight line for a while; then the target moves so that EE⁺
/// turns by 30° at the tool. With the trace gain at zero the commanded linear velocity
/// is the advance alone, and it lies along the tangent of a cubic fit (our own) of the
/// exported local window of EE⁻ ∪ EE⁺ (§3.3) — not along goal − tool.
#[test]
fn advance_follows_the_fitted_tangent_on_a_bent_path() {
    let cfg = ControllerConfig { target_filter_s: 0.0, target_prediction_max_s: 0.0, ..config() };
    let half = cfg.window_half_size;
    let mut c = controller(cfg);
    let mut q = PANDA_Q_READY_RAD;
    let tool = kinematics(&q).base_T_tool;
    let goal_a = tool.translation_m + Vector3::new(0.25, 0.0, 0.0);
    let mut out = PlannerOutput::default();
    let mut t = 0.0;
    while c.path_minus().count() < 2 * half {
        aim(&mut c, t, &goal_a, &tool.rotation);
        c.update(&input(t, q, None), &mut NoObstacles, &mut out).unwrap();
        step(&mut q, &out);
        t += DT_S;
        assert!(t < 2.0, "the tool did not advance");
    }
    let w = c.path_plus().next().unwrap();
    let bend = Rotation3::from_axis_angle(&Vector3::z_axis(), 30f64.to_radians());
    let goal_b = w + bend * (goal_a - w);
    aim(&mut c, t, &goal_b, &tool.rotation);
    let mut c0 = c.clone();
    c0.set_config(ControllerConfig { trace_gain_per_s: 0.0, ..cfg }).unwrap();
    let (after, _, v) = settled(&c0, t, &q, &mut NoObstacles);
    let p = kinematics(&q).base_T_tool.translation_m;

    let minus: Vec<Vector3<f64>> = after.path_minus().copied().collect();
    let mut window: Vec<Vector3<f64>> = minus[minus.len() - half..].to_vec();
    window.extend(after.path_plus().take(half + 1));
    assert_eq!(window.len(), 2 * half + 1);
    let s = tangent_of_cubic_fit(&window, p.x);
    let to_goal = goal_b - p;
    assert!(angle_rad(&s, &to_goal) > 5f64.to_radians(), "the path did not bend at the tool");
    assert!(v.dot(&s) > 0.0);
    let off = angle_rad(&v, &s);
    assert!(off < 0.5f64.to_radians(), "advance {:.2}° off the fitted tangent", off.to_degrees());
}

// Kills: controller.rs:713 `Controller::track`, Eq. (25) ignored (`let r = if self.obstacle_stop
// { 0.0 } else { reg.scale };` with `1.0` for `reg.scale`).
/// A wall across a straight EE⁺ through the waypoint at arc d (clearance = distance to the
/// wall, 1-Lipschitz) blocks the path there; with d_min below the waypoint spacing, the
/// free arc and the distance to the first blocked waypoint give the same Eq. (25) scale.
/// The commanded speed is α_max (the advance is saturated far from the goal) times
/// `1 − (d_max − d)/(d_max − d_min)`, along the line.
#[test]
fn commanded_speed_follows_eq25_in_the_distance_to_the_blocked_waypoint() {
    let cfg = ControllerConfig { d_min_m: 0.005, ..config() };
    assert!(cfg.d_min_m < cfg.waypoint_spacing_m);
    let q = PANDA_Q_READY_RAD;
    let tool = kinematics(&q).base_T_tool;
    let dir = Vector3::new(1.0, 0.0, 0.0);
    let p0 = tool.translation_m;
    for d in [0.08, 0.13, 0.2] {
        let x_wall = p0.x + d;
        let mut wall = |points: &[[f64; 3]], clearance: &mut [f64]| -> Result<(), QueryFailed> {
            for (c, p) in clearance.iter_mut().zip(points) {
                *c = (x_wall - p[0]).max(0.0);
            }
            Ok(())
        };
        let mut c = controller(cfg);
        aim(&mut c, 0.0, &(p0 + dir * 0.35), &tool.rotation);
        let (_, out, v) = settled(&c, 0.0, &q, &mut wall);
        let scale = 1.0 - (cfg.d_max_m - d) / (cfg.d_max_m - cfg.d_min_m);
        assert!((scale - eq25_scale(d, cfg.d_min_m, cfg.d_max_m)).abs() < 1e-12);
        assert!(
            out.blocked && (out.distance_to_blocked_m - d).abs() < 1e-9,
            "blocked at {}",
            out.distance_to_blocked_m
        );
        assert!((out.velocity_scale - scale).abs() < 1e-9, "scale {} at d = {d}", out.velocity_scale);
        let expected = dir * (cfg.alpha_max_m_s * scale);
        assert!((v - expected).norm() < 1e-6, "commanded {v:?}, Eq. (25) gives {expected:?} at d = {d}");
    }
}

// Kills: controller.rs `clearance_step_3_7` passing a fixed reading to `regulate` instead of
// `cfg.obstacle_distance`.
/// A wall across a straight EE⁺ at arc 0.155 m with d_min = 0.05 m: the first blocked waypoint
/// w_o is at 0.11 m (clearance 0.045 m < d_min). The paper's reading (the default) scales by
/// Eq. (25) at d = 0.11 m; the free-arc reading by the free arc 0.105 m over d_max − d_min,
/// Eq. (25) at the wall's distance 0.155 m.
#[test]
fn the_configured_eq25_distance_is_the_one_regulated_on() {
    use reactive_grasp::regulation::ObstacleDistance;
    let q = PANDA_Q_READY_RAD;
    let tool = kinematics(&q).base_T_tool;
    let p0 = tool.translation_m;
    let x_wall = p0.x + 0.155;
    let mut wall = |points: &[[f64; 3]], clearance: &mut [f64]| -> Result<(), QueryFailed> {
        for (c, p) in clearance.iter_mut().zip(points) {
            *c = (x_wall - p[0]).max(0.0);
        }
        Ok(())
    };
    for (distance, d) in [(ObstacleDistance::Waypoint, 0.11), (ObstacleDistance::FreeArc, 0.155)] {
        let cfg = ControllerConfig { obstacle_distance: distance, ..config() };
        assert_eq!(cfg.d_min_m, 0.05);
        let mut c = controller(cfg);
        aim(&mut c, 0.0, &(p0 + Vector3::x() * 0.35), &tool.rotation);
        let (_, out, _) = settled(&c, 0.0, &q, &mut wall);
        assert!(out.blocked && (out.distance_to_blocked_m - 0.11).abs() < 1e-9, "{}", out.distance_to_blocked_m);
        let scale = eq25_scale(d, cfg.d_min_m, cfg.d_max_m);
        assert!((out.velocity_scale - scale).abs() < 1e-9, "{distance:?}: scale {} vs {scale}", out.velocity_scale);
    }
}

// Kills: controller.rs:753 `Controller::track`, the trace term zeroed (`TraceEval { c: eval.c *
// adv.line_weight, .. }` with `eval.c * 0.0`), or law.rs:25 `eq20_twist` without its
// `−ξ C̄_pᵀ C̄` term.
/// Eq. (10): with the tool displaced 1.2 cm off a straight EE⁺ along the base x axis (so
/// that C̄ is the offset itself and C̄_p is [0 I]), the commanded velocity has, across the
/// line, exactly `ξ` times the vector from the tool to its foot on the line; along the
/// line, the saturated advance α_max.
#[test]
fn trace_term_pulls_back_to_the_line_at_xi_times_the_distance() {
    let cfg = config();
    let q0 = PANDA_Q_READY_RAD;
    let tool = kinematics(&q0).base_T_tool;
    let p0 = tool.translation_m;
    let mut c = controller(cfg);
    aim(&mut c, 0.0, &(p0 + Vector3::new(0.3, 0.0, 0.0)), &tool.rotation);
    let mut out = PlannerOutput::default();
    c.update(&input(0.0, q0, None), &mut NoObstacles, &mut out).unwrap();
    // Displace the tool sideways (and a little along the line, by second-order terms).
    let dq = joint_velocity_for(&q0, &Vector3::new(0.0, 0.01, -0.006));
    let q1: [f64; 7] = std::array::from_fn(|i| q0[i] + dq[i]);
    let p1 = kinematics(&q1).base_T_tool.translation_m;
    aim(&mut c, DT_S, &(p0 + Vector3::new(0.3, 0.0, 0.0)), &tool.rotation);
    let (_, _, v) = settled(&c, DT_S, &q1, &mut NoObstacles);
    let to_line = Vector3::new(0.0, p0.y - p1.y, p0.z - p1.z);
    assert!(to_line.norm() > 0.01);
    let across = Vector3::new(0.0, v.y, v.z);
    assert!(
        (across - to_line * cfg.trace_gain_per_s).norm() < 1e-6,
        "across the line {across:?}, ξ·(foot − p) = {:?}",
        to_line * cfg.trace_gain_per_s
    );
    assert!((v.x - cfg.alpha_max_m_s).abs() < 1e-6, "along the line {}", v.x);
}
