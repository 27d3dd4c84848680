//! The baselines of §5.1, selected by the parameter `law` ([`ControlLaw::Pij`],
//! [`ControlLaw::PijOpenLoop`], [`ControlLaw::Vs`]):
//!
//! - **PIJ servo** (`Pij`), a closed-loop pseudo-inverse Jacobian servo: `q̇ = J⁺ [v; ω]` every
//!   cycle from the measured pose. `J⁺` reproduces the twist, so the path is the straight
//!   segment to the goal: stronger than the paper's PIJ, as strong as the idea allows.
//! - **Open-loop PIJ** (`PijOpenLoop`), the paper's (§5.1: "joint commands that minimize the
//!   norm of the required joint velocities … applied in open loop, the resulting motion does
//!   not necessarily follow a straight path"): when a perception arrives, the joint velocity
//!   `q̇ = J⁺(q_k) [v_k; ω_k]` from the same PI; until the next one that joint velocity is
//!   applied as it is, without looking at the measured pose (a straight line in joint space,
//!   curved in Cartesian space). It is passed to the shared resolution as the twist it makes
//!   at the current configuration, `J(q) q̇_k`, so that the limits and the braking apply.
//! - **VS**, position-based visual servoing: the same twist expressed in the camera frame
//!   (the eye-in-hand camera is mounted parallel to the gripper, so the tool frame), capped
//!   *per axis*, mapped through `J⁺`.
//!
//! As in the paper, both get what ours gets, so that only the control law differs: the same
//! target estimate with low-pass, velocity and prediction; the same advance PI, as a direct
//! servo on the position error, with its gains, integral zone, anti-windup and preset from the
//! velocity estimate; the same orientation gain and integral; the same resolution into joint
//! velocities (the damped pseudo-inverse, the joint-limit and posture tasks in the null space,
//! the braking before position limits, the uniform scaling into the velocity limits); the same
//! limit shaping of the setpoint; the same grasp trigger, pick phases, speed scale and stop
//! request; and the same maximum end-effector speed, `linear_speed_max_m_s` (§5.1: "tuned to
//! guarantee the same maximum controlled velocity of the end effector"; the PI's own cap is that
//! speed too, since for them the PI's output is the whole motion). What they lack is what
//! defines ours: the line re-shaped as the target moves, the trace term that keeps the tool on
//! it, and the regulation on obstacles (Eq. 25; §4.4: "the other baselines cannot handle
//! dynamic environments": the clearance is never queried). Under the pick ([`crate::pick`])
//! they track the phase's goal; where the pick servoes the tool (descent, closure, lift,
//! retreat) its velocity replaces their PI's.
//!
//! "Same maximum end-effector speed" for VS means per-axis caps of `linear_speed_max_m_s / √3`
//! (and `angular_speed_max_rad_s / √3`; parameter `vs_axis_speed_fraction`, default `1/√3`): the
//! largest speed a per-axis capped velocity can reach is then the common cap. This is VS's
//! known weakness (§5.1: "typically capped and require careful tuning of the maximum speed along
//! each axis … overly conservative when handling fast motions"); `vs_axis_speed_fraction = 1`
//! is its sensitivity row (each axis at the common cap, the norm up to √3 times it).
//!
//! They are strategies over the same shared steps as ours ([`crate::strategy`]): only the
//! twist below is theirs.

use nalgebra::{SVector, Vector3};

use crate::config::ControlLaw;
use crate::cycle::{PlannerOutput, StopReason, flags};
use crate::goal::GoalAdvance;
use crate::law::damped_pseudo_inverse;
use crate::orientation::{angular_correction_base, log_so3};
use crate::strategy::{LawInput, LawState, LawStep};

/// One cycle of a baseline law toward `x.goal`: its twist. Never stops by itself.
pub fn step<const N: usize>(
    law: ControlLaw,
    x: &LawInput<N>,
    st: &mut LawState<N>,
    o: &mut PlannerOutput<N>,
) -> LawStep {
    o.velocity_scale = x.speed_scale;
    let stamp_s = x.estimate.estimate().map(|e| e.stamp_s);
    let twist = if law != ControlLaw::PijOpenLoop {
        twist(law, x, st, o)
    } else if stamp_s.is_some() && stamp_s == st.open_loop_stamp_s && x.speed_scale == st.open_loop_scale {
        // Between perceptions: the joint velocity of the last one, open loop.
        report_errors(x, o);
        x.kin.jacobian * st.open_loop_qd_rad_s
    } else {
        let t = twist(law, x, st, o);
        let dpi = damped_pseudo_inverse(&x.kin.jacobian, x.cfg.manipulability_threshold, x.cfg.damping_max);
        st.open_loop_qd_rad_s = dpi.pinv * t;
        st.open_loop_stamp_s = stamp_s;
        st.open_loop_scale = x.speed_scale;
        t
    };
    LawStep {
        twist,
        secondary_scale: 1.0,
        stop_reason: StopReason::None,
        command_zero: false,
        unslowed: x.speed_scale > 0.0,
    }
}

/// The distance and orientation error to the goal, reported in `o` (no state changes).
fn report_errors<const N: usize>(x: &LawInput<N>, o: &mut PlannerOutput<N>) {
    let tool = &x.kin.base_T_tool;
    o.distance_to_target_m = (x.goal.base_T_goal.translation_m - tool.translation_m).norm();
    o.orientation_error_rad = log_so3(&(x.goal.base_T_goal.rotation.transpose() * tool.rotation)).norm();
}

/// The Cartesian twist `[v; ω]` a baseline asks for, in the base frame.
fn twist<const N: usize>(
    law: ControlLaw,
    x: &LawInput<N>,
    st: &mut LawState<N>,
    o: &mut PlannerOutput<N>,
) -> SVector<f64, 6> {
    let (cfg, goal, dt, s) = (x.cfg, x.goal, x.dt_s, x.speed_scale);
    let p = x.kin.base_T_tool.translation_m;
    let r_ee = x.kin.base_T_tool.rotation;
    let e = goal.base_T_goal.translation_m - p;
    let distance = e.norm();
    o.distance_to_target_m = distance;

    // The same PI as ours, as a direct servo everywhere (no line to advance along):
    // v = k_p e + k_i ∫ e, capped at the common speed, integral preset on entering its zone.
    let (v_cap, w_cap) = (cfg.linear_speed_max_m_s * s, cfg.angular_speed_max_rad_s * s);
    let v = match goal.advance {
        GoalAdvance::Servo(v) => v,
        advance => {
            let mut gains = cfg.advance_gains();
            gains.alpha_max_m_s = v_cap;
            gains.terminal_m = f64::MAX;
            if distance < cfg.alpha_integral_zone_m && !st.in_integral_zone {
                st.pi.preset(x.estimate.velocity_m_s(), gains.alpha_max_m_s);
            }
            st.in_integral_zone = distance < cfg.alpha_integral_zone_m;
            let dir = if distance > 1e-12 { e / distance } else { Vector3::x() };
            let v = st.pi.update(&gains, &e, &dir, dt, s > 0.0).velocity_m_s;
            if st.in_integral_zone && s > 0.0 {
                // The same feed-forward of the target's acceleration as ours.
                st.pi.accelerate(&x.acceleration_m_s2, dt, gains.alpha_max_m_s);
            }
            if advance == GoalAdvance::LawWithObjectVelocity && !st.in_integral_zone {
                // Outside the zone the integral has not learned the goal's motion: the
                // estimated velocity instead, within the common speed cap.
                let v = v + (x.estimate.velocity_m_s() - st.pi.integral_m_s());
                let n = v.norm();
                if n > v_cap { v * (v_cap / n) } else { v }
            } else {
                v
            }
        }
    };
    o.alpha_m_s = v.norm();

    let r_goal = goal.base_T_goal.rotation;
    let omega = angular_correction_base(&r_ee, &r_goal);
    if s > 0.0 && distance < cfg.alpha_integral_zone_m {
        cfg.integrate_orientation(&mut st.orientation_integral_rad_s, &omega, dt);
    }
    o.orientation_error_rad = log_so3(&(r_goal.transpose() * r_ee)).norm();
    let mut w = omega * cfg.orientation_gain_per_s + st.orientation_integral_rad_s;

    match law {
        ControlLaw::Vs => {
            // Camera (tool) frame, each axis capped (by default so that the norm stays within
            // the caps).
            let (v_axis, w_axis) = (v_cap * cfg.vs_axis_speed_fraction, w_cap * cfg.vs_axis_speed_fraction);
            let mut v_c = r_ee.transpose() * v;
            let mut w_c = r_ee.transpose() * w;
            for k in 0..3 {
                if v_c[k].abs() > v_axis || w_c[k].abs() > w_axis {
                    o.flags |= flags::CARTESIAN_SPEED_CAPPED;
                }
                v_c[k] = v_c[k].clamp(-v_axis, v_axis);
                w_c[k] = w_c[k].clamp(-w_axis, w_axis);
            }
            let (v, w) = (r_ee * v_c, r_ee * w_c);
            SVector::<f64, 6>::new(v.x, v.y, v.z, w.x, w.y, w.z)
        }
        // PIJ (servo, and open loop at a perception; not dispatched here, ours): v is within
        // the cap by the PI; ω capped in norm.
        _ => {
            let n = w.norm();
            if n > w_cap {
                w *= w_cap / n;
                o.flags |= flags::CARTESIAN_SPEED_CAPPED;
            }
            SVector::<f64, 6>::new(v.x, v.y, v.z, w.x, w.y, w.z)
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use crate::config::{ControlLaw, ControllerConfig};
    use crate::controller::{BASE_FRAME, Controller, PlannerInput, PlannerOutput};
    use crate::error::Error;
    use crate::kinematics::tool_pose;
    use crate::model::{PANDA_Q_READY_RAD, panda};
    use crate::regulation::{ClearanceQuery, QueryFailed};
    use crate::spatial::Transform;

    /// Answers every point as blocked, and counts the queries: the baselines must not ask.
    struct Walls(usize);
    impl ClearanceQuery for Walls {
        fn clearance(&mut self, _: &[[f64; 3]], c: &mut [f64]) -> Result<(), QueryFailed> {
            self.0 += 1;
            c.fill(0.0);
            Ok(())
        }
    }

    /// Kinematic closed loop at the planner rate (q += q̇ dt) toward a static goal at `offset_m`
    /// from the ready pose, returning the tool positions.
    fn static_run(law: ControlLaw, offset_m: Vector3<f64>) -> (Vec<Vector3<f64>>, Vector3<f64>) {
        let (path, goal, _) = perceived_run(law, offset_m, 1);
        (path, goal)
    }

    /// [`static_run`] with the goal perceived every `every` cycles, also returning the joint
    /// setpoints.
    fn perceived_run(
        law: ControlLaw,
        offset_m: Vector3<f64>,
        every: usize,
    ) -> (Vec<Vector3<f64>>, Vector3<f64>, Vec<[f64; 7]>) {
        let model = panda();
        // The paper's baselines: no pick (its phases would make a pre-grasp the goal).
        let cfg = ControllerConfig { law, pick_enabled: false, ..Default::default() };
        let mut b = Controller::new(model.clone(), cfg).unwrap();
        let start = tool_pose(&model, &PANDA_Q_READY_RAD);
        let goal = Transform::new(start.rotation, start.translation_m + offset_m);
        let mut q = PANDA_Q_READY_RAD;
        let dt = cfg.stream.setpoint_period_s;
        let mut out = PlannerOutput::<7>::default();
        let mut path = Vec::new();
        let mut walls = Walls(0);
        let mut setpoints = Vec::new();
        for k in 0..600 {
            let t = k as f64 * dt;
            if k % every == 0 {
                b.set_target(t, BASE_FRAME, &goal).unwrap();
            }
            b.update(&PlannerInput::measured(t, q, None), &mut walls, &mut out).unwrap();
            for i in 0..7 {
                q[i] += out.qd_setpoint_rad_s[i] * dt;
            }
            path.push(tool_pose(&model, &q).translation_m);
            setpoints.push(out.qd_setpoint_rad_s);
        }
        assert_eq!(walls.0, 0, "a baseline queried the clearance");
        (path, goal.translation_m, setpoints)
    }

    /// The open-loop PIJ perceiving every cycle is the PIJ servo (the same twist every cycle);
    /// perceiving every 12th cycle it still reaches the goal, but between perceptions it moves
    /// on the joint velocity of the last one: the tool leaves the straight segment.
    #[test]
    fn open_loop_pij_is_the_servo_at_every_perception_and_open_loop_between() {
        let offset = Vector3::new(0.12, -0.15, -0.1);
        let (servo, goal, _) = perceived_run(ControlLaw::Pij, offset, 1);
        let (every_cycle, _, _) = perceived_run(ControlLaw::PijOpenLoop, offset, 1);
        for (a, b) in servo.iter().zip(&every_cycle) {
            assert!((a - b).norm() < 1e-12);
        }
        let (open, _, _) = perceived_run(ControlLaw::PijOpenLoop, offset, 12);
        assert!((open.last().unwrap() - goal).norm() < 1e-3, "{}", (open.last().unwrap() - goal).norm());
        let start = servo[0] - (servo[1] - servo[0]);
        let dir = offset.normalize();
        let off_line = |p: &Vector3<f64>| ((p - start) - dir * (p - start).dot(&dir)).norm();
        let worst = open.iter().map(off_line).fold(0.0, f64::max);
        assert!(worst > 2e-3, "off the straight line by only {worst}");
    }

    /// PIJ on a static goal with the orientation already right: J⁺ reproduces the twist
    /// exactly (no damping at the ready pose), so the tool moves on the straight segment to
    /// the goal, through walls it never asks about, and its speed never exceeds the common cap.
    #[test]
    fn pij_goes_straight_to_a_static_goal_at_most_the_speed_cap() {
        let offset = Vector3::new(0.12, -0.15, -0.1);
        let (path, goal) = static_run(ControlLaw::Pij, offset);
        let start = path[0] - (path[1] - path[0]);
        let dir = offset.normalize();
        let cfg = ControllerConfig::default();
        let dt = cfg.stream.setpoint_period_s;
        for w in path.windows(2) {
            let off_line = (w[1] - start) - dir * (w[1] - start).dot(&dir);
            assert!(off_line.norm() < 2e-3, "off the straight line by {}", off_line.norm());
            // Euler steps through the curved FK map: speeds agree with the twist to second order.
            assert!((w[1] - w[0]).norm() / dt <= cfg.linear_speed_max_m_s * 1.005);
        }
        assert!((path.last().unwrap() - goal).norm() < 1e-4);
    }

    /// VS caps each camera-frame axis at the cap over √3: a goal straight along one axis is
    /// approached at ≈ cap/√3, never faster, where PIJ reaches the cap.
    #[test]
    fn vs_caps_each_axis_at_the_speed_cap_over_sqrt3() {
        let cfg = ControllerConfig::default();
        let dt = cfg.stream.setpoint_period_s;
        let offset = Vector3::new(0.0, 0.3, 0.0);
        let (vs, goal) = static_run(ControlLaw::Vs, offset);
        let (pij, _) = static_run(ControlLaw::Pij, offset);
        let peak = |p: &[Vector3<f64>]| p.windows(2).map(|w| (w[1] - w[0]).norm() / dt).fold(0.0, f64::max);
        let cap = cfg.linear_speed_max_m_s / 3f64.sqrt();
        assert!(peak(&vs) <= cap * 1.005 && peak(&vs) > 0.95 * cap, "VS peak {}", peak(&vs));
        assert!(peak(&pij) > 0.99 * cfg.linear_speed_max_m_s);
        assert!((vs.last().unwrap() - goal).norm() < 1e-4);
    }

    /// The baselines share the controller's input checks: a bad input changes nothing.
    #[test]
    fn invalid_inputs_are_rejected_by_the_baselines_too() {
        let model = panda();
        let cfg = ControllerConfig { law: ControlLaw::Vs, pick_enabled: false, ..Default::default() };
        let mut b = Controller::new(model.clone(), cfg).unwrap();
        let good = tool_pose(&model, &PANDA_Q_READY_RAD);
        b.set_target(0.0, BASE_FRAME, &good).unwrap();
        let mut q = PANDA_Q_READY_RAD;
        let mut out = PlannerOutput::<7>::default();
        q[2] = f64::NAN;
        let mut walls = Walls(0);
        assert!(b.update(&PlannerInput::measured(0.0, q, None), &mut walls, &mut out).is_err());
        let qd = [0.0, 0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0];
        let input = PlannerInput::measured(0.0, PANDA_Q_READY_RAD, Some(qd));
        assert!(matches!(b.update(&input, &mut walls, &mut out), Err(Error::NonFinite { what: "qd_rad_s", index: 3 })));
        assert_eq!(out, PlannerOutput::<7>::default());
    }
}
