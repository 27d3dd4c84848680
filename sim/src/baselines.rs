//! The closed-loop baselines of §5.1, as strong as their idea allows.
//!
//! - **PIJ**, pseudo-inverse Jacobian control: `q̇ = J⁺ K [e_p; e_o]`.
//! - **VS**, position-based visual servoing: the pose error expressed in the camera frame
//!   (the eye-in-hand camera is mounted parallel to the gripper, so the tool frame), a
//!   Cartesian velocity from it capped *per axis*, mapped through `J⁺`.
//!
//! As the paper does, both get what ours gets, so that only the control law differs:
//! the same target estimate (low-pass, velocity, prediction; [`TargetEstimator`]), the
//! same PI against tail-chase (the advance PI of ours, as a direct servo on the position
//! error, with the same gains, integral zone, anti-windup and preset from the velocity
//! estimate), the same orientation gain and integral, the same damped pseudo-inverse,
//! the same maximum end-effector speed (α_max), the same uniform scaling into the joint
//! velocity limits, the same limit shaping of the setpoint ([`shape_setpoint`](reactive_grasp::limits::shape_setpoint), which
//! also brakes before position limits) and the same grasp trigger. What they lack is
//! what defines ours: the straight line re-shaped as the target moves, the trace term
//! that keeps the tool on it, the regulation on obstacles (§4.4: "the other baselines
//! cannot handle dynamic environments"), the joint-limit and posture tasks in the null
//! space and the saturation of bounded joints in the null space.
//!
//! "Same maximum end-effector speed" for VS means per-axis caps of `α_max / √3`: the
//! largest speed a per-axis capped velocity can reach is then α_max, as for the others.
//! This is VS's known weakness (§5.1: "typically capped and require careful tuning of the
//! maximum speed along each axis … overly conservative when handling fast motions").

use nalgebra::{SVector, Vector3, Vector6};
use reactive_grasp::Error;
use reactive_grasp::advance::AdvancePi;
use reactive_grasp::controller::{
    ControllerConfig, Phase, PlannerInput, PlannerOutput, StopReason, begin_cycle, flags, shape_setpoint_flags,
};
use reactive_grasp::estimate::{TargetEstimate, TargetEstimator, check_target_pose};
use reactive_grasp::kinematics::{KinematicsData, forward_kinematics};
use reactive_grasp::law::damped_pseudo_inverse;
use reactive_grasp::limits::StepBudget;
use reactive_grasp::model::RobotModel;
use reactive_grasp::orientation::{angular_correction_base, log_so3};
use reactive_grasp::regulation::ClearanceQuery;
use reactive_grasp::spatial::Transform;

use crate::method::Planner;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaselineLaw {
    Pij,
    Vs,
}

/// A baseline planner for the 7-joint arm.
#[derive(Debug, Clone)]
pub struct Baseline {
    law: BaselineLaw,
    model: RobotModel<7>,
    config: ControllerConfig,
    budget: StepBudget<7>,
    kin: KinematicsData<7>,
    estimate: TargetEstimator,
    pi: AdvancePi,
    orientation_integral_rad_s: Vector3<f64>,
    in_integral_zone: bool,
    qd_previous: [f64; 7],
    grasp_latched: bool,
    speed_scale: f64,
    last_t_s: Option<f64>,
}

impl Baseline {
    pub fn new(law: BaselineLaw, model: RobotModel<7>, config: ControllerConfig) -> Result<Self, Error> {
        config.validate()?;
        Ok(Self {
            law,
            budget: config.stream.budget(&model.limits),
            model,
            config,
            kin: KinematicsData::new(),
            estimate: TargetEstimator::default(),
            pi: AdvancePi::default(),
            orientation_integral_rad_s: Vector3::zeros(),
            in_integral_zone: false,
            qd_previous: [0.0; 7],
            grasp_latched: false,
            speed_scale: 1.0,
            last_t_s: None,
        })
    }

    /// The Cartesian twist `[v; ω]` the law asks for, in the base frame.
    fn twist(&mut self, target: &TargetEstimate, t_s: f64, dt: f64, o: &mut PlannerOutput<7>) -> Vector6<f64> {
        let cfg = self.config;
        let s = self.speed_scale;
        let p = self.kin.base_T_tool.translation_m;
        let r_ee = self.kin.base_T_tool.rotation;
        let goal = self.estimate.predicted_position_m(&cfg.estimator_params(), t_s).unwrap_or(p);
        let e = goal - p;
        let distance = e.norm();
        o.distance_to_target_m = distance;

        // The same PI as ours, as a direct servo everywhere (no line to advance along):
        // v = k_p e + k_i ∫ e, capped at α_max, integral preset on entering its zone.
        let mut gains = cfg.advance_gains();
        gains.alpha_max_m_s *= s;
        gains.terminal_m = f64::MAX;
        if distance < cfg.alpha_integral_zone_m && !self.in_integral_zone {
            self.pi.preset(self.estimate.velocity_m_s(), gains.alpha_max_m_s);
        }
        self.in_integral_zone = distance < cfg.alpha_integral_zone_m;
        let dir = if distance > 1e-12 { e / distance } else { Vector3::x() };
        let adv = self.pi.update(&gains, &e, &dir, dt, s > 0.0);
        let v = adv.velocity_m_s;
        o.alpha_m_s = v.norm();

        let r_goal = target.base_T_goal.rotation;
        let omega = angular_correction_base(&r_ee, &r_goal);
        if s > 0.0 && distance < cfg.alpha_integral_zone_m {
            cfg.integrate_orientation(&mut self.orientation_integral_rad_s, &omega, dt);
        }
        o.orientation_error_rad = log_so3(&(r_goal.transpose() * r_ee)).norm();
        let w = omega * cfg.orientation_gain_per_s + self.orientation_integral_rad_s;

        let (v_cap, w_cap) = (gains.alpha_max_m_s, cfg.angular_speed_max_rad_s * s);
        match self.law {
            BaselineLaw::Pij => {
                let mut w = w;
                let n = w.norm();
                if n > w_cap {
                    w *= w_cap / n;
                    o.flags |= flags::CARTESIAN_SPEED_CAPPED;
                }
                Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
            }
            BaselineLaw::Vs => {
                // Camera (tool) frame, each axis capped so that the norm stays within the caps.
                let (v_axis, w_axis) = (v_cap / 3f64.sqrt(), w_cap / 3f64.sqrt());
                let mut v_c = r_ee.transpose() * v;
                let mut w_c = r_ee.transpose() * w;
                for k in 0..3 {
                    if v_c[k].abs() > v_axis || w_c[k].abs() > w_axis {
                        o.flags |= flags::CARTESIAN_SPEED_CAPPED;
                    }
                    v_c[k] = v_c[k].clamp(-v_axis, v_axis);
                    w_c[k] = w_c[k].clamp(-w_axis, w_axis);
                }
                let v = r_ee * v_c;
                let w = r_ee * w_c;
                Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
            }
        }
    }
}

impl Planner for Baseline {
    fn set_target(&mut self, stamp_s: f64, base_T_goal: &Transform) -> Result<(), Error> {
        check_target_pose(stamp_s, base_T_goal)?;
        self.estimate.update(&self.config.estimator_params(), stamp_s, base_T_goal)
    }

    fn set_speed_scale(&mut self, scale: f64) -> Result<(), Error> {
        if !(0.0..=1.0).contains(&scale) {
            return Err(Error::OutOfRange { what: "speed scale", value: scale });
        }
        self.speed_scale = scale;
        Ok(())
    }

    fn update(
        &mut self,
        input: &PlannerInput<7>,
        _clearance: &mut dyn ClearanceQuery,
        out: &mut PlannerOutput<7>,
    ) -> Result<(), Error> {
        let cfg = self.config;
        let dt = begin_cycle(input, &self.model.limits, &mut self.last_t_s, cfg.stream.setpoint_period_s)?;
        forward_kinematics(&self.model, &input.q_rad, &mut self.kin);
        let mut o = PlannerOutput::<7> { base_T_tool: self.kin.base_T_tool, ..Default::default() };
        o.target_velocity_m_s = (*self.estimate.velocity_m_s()).into();
        o.velocity_scale = self.speed_scale;

        let mut qd_desired = [0.0; 7];
        let target = self.estimate.estimate().copied();
        let reason = match target {
            None => StopReason::NoTarget,
            Some(t) if input.t_s - t.stamp_s > cfg.target_timeout_s => StopReason::TargetStale,
            Some(t) => {
                let twist = self.twist(&t, input.t_s, dt, &mut o);
                let j = self.kin.jacobian;
                let dpi = damped_pseudo_inverse(&j, cfg.manipulability_threshold, cfg.damping_max);
                let qd: SVector<f64, 7> = dpi.pinv * twist;
                o.manipulability = dpi.manipulability;
                o.damping = dpi.damping;
                let k = self.budget.velocity_limit_scale(qd.as_slice());
                if k < 1.0 {
                    o.flags |= flags::JOINT_VELOCITY_SATURATED;
                }
                for i in 0..7 {
                    qd_desired[i] = qd[i] * k;
                }
                // The same trigger as ours: within the tolerances and moving with the target.
                let qd_now = SVector::<f64, 7>::from(input.qd_rad_s.unwrap_or(self.qd_previous));
                let v_ee = (j * qd_now).fixed_rows::<3>(0).into_owned();
                let v_rel = (v_ee - self.estimate.velocity_m_s()).norm();
                if !self.grasp_latched
                    && cfg.grasp_tolerances_met(o.distance_to_target_m, o.orientation_error_rad, v_rel)
                {
                    self.grasp_latched = true;
                    o.grasp_event = true;
                }
                StopReason::None
            }
        };
        let mut shaped = [0.0; 7];
        o.flags |= shape_setpoint_flags(&self.budget, &input.q_rad, &self.qd_previous, &qd_desired, &mut shaped);
        self.qd_previous = shaped;
        o.qd_setpoint_rad_s = shaped;
        o.stop_reason = reason;
        o.phase = match (target, reason) {
            (None, _) => Phase::Idle,
            (_, StopReason::None) if self.grasp_latched => Phase::GraspReady,
            (_, StopReason::None) => Phase::Approaching,
            _ => Phase::Stopping,
        };
        *out = o;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use reactive_grasp::kinematics::tool_pose;
    use reactive_grasp::model::{PANDA_Q_READY_RAD, panda};
    use reactive_grasp::regulation::QueryFailed;

    struct Free;
    impl ClearanceQuery for Free {
        fn clearance(&mut self, _: &[[f64; 3]], c: &mut [f64]) -> Result<(), QueryFailed> {
            c.fill(f64::INFINITY);
            Ok(())
        }
    }

    /// Kinematic closed loop at the planner rate (q += q̇ dt) toward a static goal 0.2 m
    /// away along one base axis, returning the tool positions.
    fn static_run(law: BaselineLaw, offset_m: Vector3<f64>) -> (Vec<Vector3<f64>>, Vector3<f64>) {
        let model = panda();
        let cfg = ControllerConfig::default();
        let mut b = Baseline::new(law, model.clone(), cfg).unwrap();
        let start = tool_pose(&model, &PANDA_Q_READY_RAD);
        let goal = Transform::new(start.rotation, start.translation_m + offset_m);
        let mut q = PANDA_Q_READY_RAD;
        let dt = cfg.stream.setpoint_period_s;
        let mut out = PlannerOutput::<7>::default();
        let mut path = Vec::new();
        for k in 0..600 {
            let t = k as f64 * dt;
            b.set_target(t, &goal).unwrap();
            b.update(&PlannerInput { t_s: t, q_rad: q, qd_rad_s: None }, &mut Free, &mut out).unwrap();
            for i in 0..7 {
                q[i] += out.qd_setpoint_rad_s[i] * dt;
            }
            path.push(tool_pose(&model, &q).translation_m);
        }
        (path, goal.translation_m)
    }

    /// PIJ on a static goal with the orientation already right: J⁺ reproduces the
    /// twist exactly (no damping at the ready pose), so the tool moves on the straight
    /// segment to the goal and its speed never exceeds α_max.
    #[test]
    fn pij_goes_straight_to_a_static_goal_at_most_alpha_max() {
        let offset = Vector3::new(0.12, -0.15, -0.1);
        let (path, goal) = static_run(BaselineLaw::Pij, offset);
        let start = path[0] - (path[1] - path[0]);
        let dir = offset.normalize();
        let alpha = ControllerConfig::default().alpha_max_m_s;
        let dt = ControllerConfig::default().stream.setpoint_period_s;
        for w in path.windows(2) {
            let off_line = (w[1] - start) - dir * (w[1] - start).dot(&dir);
            assert!(off_line.norm() < 2e-3, "off the straight line by {}", off_line.norm());
            // Euler steps through the curved FK map: speeds agree with the twist to second order.
            assert!((w[1] - w[0]).norm() / dt <= alpha * 1.005);
        }
        assert!((path.last().unwrap() - goal).norm() < 1e-4);
    }

    /// VS caps each camera-frame axis at α_max/√3: a goal straight along one axis is
    /// approached at ≈ α_max/√3, never faster, where PIJ reaches α_max.
    #[test]
    fn vs_caps_each_axis_at_alpha_over_sqrt3() {
        let cfg = ControllerConfig::default();
        let dt = cfg.stream.setpoint_period_s;
        let offset = Vector3::new(0.0, 0.3, 0.0);
        let (vs, goal) = static_run(BaselineLaw::Vs, offset);
        let (pij, _) = static_run(BaselineLaw::Pij, offset);
        let peak = |p: &[Vector3<f64>]| p.windows(2).map(|w| (w[1] - w[0]).norm() / dt).fold(0.0, f64::max);
        let cap = cfg.alpha_max_m_s / 3f64.sqrt();
        assert!(peak(&vs) <= cap * 1.005 && peak(&vs) > 0.95 * cap, "VS peak {}", peak(&vs));
        assert!(peak(&pij) > 0.99 * cfg.alpha_max_m_s);
        assert!((vs.last().unwrap() - goal).norm() < 1e-4);
    }

    #[test]
    fn invalid_targets_are_rejected_and_the_last_good_one_kept() {
        let model = panda();
        let mut b = Baseline::new(BaselineLaw::Pij, model.clone(), ControllerConfig::default()).unwrap();
        let good = tool_pose(&model, &PANDA_Q_READY_RAD);
        b.set_target(0.0, &good).unwrap();
        let mut bad = good;
        bad.translation_m.x = f64::NAN;
        assert!(matches!(b.set_target(0.1, &bad), Err(Error::NonFinite { .. })));
        assert!(b.set_target(f64::INFINITY, &good).is_err());
        let mut skewed = good;
        skewed.rotation *= 1.01;
        assert!(matches!(b.set_target(0.2, &skewed), Err(Error::InvalidConfig { .. })));
        let mut q = PANDA_Q_READY_RAD;
        let mut out = PlannerOutput::<7>::default();
        q[2] = f64::NAN;
        assert!(b.update(&PlannerInput { t_s: 0.0, q_rad: q, qd_rad_s: None }, &mut Free, &mut out).is_err());
        let qd = [0.0, 0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0];
        let input = PlannerInput { t_s: 0.0, q_rad: PANDA_Q_READY_RAD, qd_rad_s: Some(qd) };
        assert!(matches!(b.update(&input, &mut Free, &mut out), Err(Error::NonFinite { what: "qd_rad_s", index: 3 })));
        assert!(b.set_speed_scale(1.5).is_err());
        assert_eq!(b.estimate.estimate().unwrap().stamp_s, 0.0);
    }
}
