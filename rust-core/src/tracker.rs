//! Ours: the paper's tracking law (§3), one step per section. EE⁻/EE⁺ toward the goal
//! (§3.2); the local fit and `C̄`, `C̄_p`, `S` (§3.3); α from the PI (§5); the orientation
//! correction (§3.4, optionally the virtual orientation of §4); the clearance of EE⁺ and the
//! regulation of Eq. (25) (§3.7); the twist of Eq. (20) (§3.5). The resolution into joint
//! velocities is shared by every law ([`crate::strategy`]).

use nalgebra::{SVector, Vector3};

use crate::advance::Advance;
use crate::config::ControllerConfig;
use crate::cycle::{PlannerOutput, StopReason, flags};
use crate::goal::GoalAdvance;
use crate::law::eq20_twist;
use crate::line::LinePath;
use crate::orientation::{angular_correction_base, log_so3, virtual_orientation};
use crate::regulation::{ClearanceQuery, regulate_segments};
use crate::strategy::{LawInput, LawState, LawStep};
use crate::trace::{MAX_WINDOW, TraceEval, TraceFit};

/// Largest number of points of EE⁺ asked in one clearance query.
pub const MAX_QUERY_POINTS: usize = 256;
/// Eq. (25) alone only approaches `d_min` asymptotically (speed ∝ remaining free arc);
/// below this scale the regulation latches a full stop, i.e. the arm comes to rest with
/// 10 % of `d_max − d_min` of free path left, and above `RESUME_SCALE` it releases.
const STOP_SCALE: f64 = 0.1;
const RESUME_SCALE: f64 = 0.2;

/// EE⁺ turning by more than 60° between cycles restarts the line from the tool.
const CORNER_COS: f64 = 0.5;

/// Capacity of EE⁺ (longer lines get a larger spacing) and of the EE⁻ history.
pub const MAX_PATH_POINTS: usize = 1024;

/// What the advance step (§3.5 / §5) hands to the orientation and twist steps.
#[derive(Debug, Clone, Copy)]
struct AdvanceStep {
    /// Predicted goal − tool position (base frame).
    to_goal: Vector3<f64>,
    distance_m: f64,
    adv: Advance,
}

/// Ours' own state: the line (EE⁻, EE⁺), the fit's window, the clearance query's buffers
/// and the latched obstacle stop.
#[derive(Debug, Clone)]
pub struct Tracker {
    line: LinePath,
    obstacle_stop: bool,
    window: [Vector3<f64>; MAX_WINDOW],
    query_points: [[f64; 3]; MAX_QUERY_POINTS],
    /// `|query_points[k] − query_points[k − 1]|` (entry 0 unused).
    query_segment_m: [f64; MAX_QUERY_POINTS],
    query_clearance: [f64; MAX_QUERY_POINTS],
}

impl Tracker {
    /// A tracker with an empty line of waypoint spacing `spacing_m` (allocates the line).
    pub fn new(spacing_m: f64) -> Self {
        Self {
            line: LinePath::new(spacing_m, MAX_PATH_POINTS, MAX_PATH_POINTS),
            obstacle_stop: false,
            window: [Vector3::zeros(); MAX_WINDOW],
            query_points: [[0.0; 3]; MAX_QUERY_POINTS],
            query_segment_m: [0.0; MAX_QUERY_POINTS],
            query_clearance: [0.0; MAX_QUERY_POINTS],
        }
    }

    /// Starts a new line from the tool at the next cycle.
    pub fn clear_line(&mut self) {
        self.line.clear();
    }

    /// EE⁺, from the current waypoint to the goal.
    pub fn path_plus(&self) -> &[Vector3<f64>] {
        self.line.plus()
    }

    /// EE⁻, oldest first (bounded history).
    pub fn path_minus(&self) -> impl Iterator<Item = &Vector3<f64>> + '_ {
        self.line.minus()
    }

    /// One cycle of ours toward `x.goal`.
    pub fn step<const N: usize>(
        &mut self,
        x: &LawInput<N>,
        st: &mut LawState<N>,
        clearance: &mut dyn ClearanceQuery,
        o: &mut PlannerOutput<N>,
    ) -> LawStep {
        let eval = self.path_step_3_2(x, &x.goal.base_T_goal.translation_m, &mut o.flags);
        let Some(r) = self.clearance_step_3_7(x, clearance, o) else {
            return LawStep {
                twist: SVector::zeros(),
                secondary_scale: 0.0,
                stop_reason: StopReason::ClearanceQueryFailed,
                command_zero: true,
                unslowed: false,
            };
        };
        let advance = self.advance_step_3_5(x, st, &eval, r, o);
        let omega = self.orientation_step_3_4(x, st, &advance, r, o);
        let twist = self.twist_eq20(x, st, &eval, &advance, &omega, r, o);
        LawStep {
            twist,
            secondary_scale: self.fade(),
            stop_reason: if r == 0.0 { StopReason::ObstacleOnPath } else { StopReason::None },
            command_zero: false,
            unslowed: r > 0.999 && x.speed_scale > 0.0,
        }
    }

    /// §3.2 (EE⁻ / EE⁺ toward the predicted `goal`) and §3.3 (the local fit around w_ee):
    /// C̄, C̄_p and S at the tool.
    fn path_step_3_2<const N: usize>(
        &mut self,
        x: &LawInput<N>,
        goal: &Vector3<f64>,
        flags_out: &mut u32,
    ) -> TraceEval {
        let p = x.kin.base_T_tool.translation_m;
        if self.line.is_empty() {
            self.line.restart(&p, goal);
        }
        self.line.advance(&p);
        let previous_direction = *self.line.direction();
        if (self.line.plus()[0] - p).norm() > x.cfg.reanchor_distance_m {
            self.line.restart(&p, goal);
        }
        self.line.regenerate(goal);
        // A target that jumped sideways or behind the tool turns EE⁺ sharply: start a new
        // straight line from the tool (as the human model does) instead of fitting a corner.
        if self.line.direction().dot(&previous_direction) < CORNER_COS {
            self.line.restart(&p, goal);
        }

        // §3.3: local fit around w_ee. If the fitted curve no longer heads toward the
        // goal (the target moved sideways faster than the path could bend), the path
        // restarts as a fresh straight line from the tool.
        let mut eval = self.local_trace(x.cfg, &p, flags_out);
        if eval.s.dot(self.line.direction()) < CORNER_COS && self.line.minus_len() > 0 {
            self.line.restart(&p, goal);
            eval = self.local_trace(x.cfg, &p, flags_out);
        }
        eval
    }

    /// §3.7: clearance of the tool and of EE⁺ up to d_max ahead, and the scale `r` of
    /// Eq. (25) (0 while the latched obstacle stop holds). `None` when the query failed
    /// (treated as blocked at the tool). Sets `o.velocity_scale` (r × the external scale).
    fn clearance_step_3_7<const N: usize>(
        &mut self,
        x: &LawInput<N>,
        clearance: &mut dyn ClearanceQuery,
        o: &mut PlannerOutput<N>,
    ) -> Option<f64> {
        let cfg = x.cfg;
        let p = x.kin.base_T_tool.translation_m;
        let mut m = 0;
        let mut arc = 0.0;
        let mut prev = p;
        self.query_points[m] = p.into();
        m += 1;
        for w in self.line.plus().iter().skip(1) {
            if m == MAX_QUERY_POINTS || arc > cfg.d_max_m + cfg.waypoint_spacing_m {
                break;
            }
            let segment = (w - prev).norm();
            arc += segment;
            prev = *w;
            self.query_points[m] = (*w).into();
            self.query_segment_m[m] = segment;
            m += 1;
        }
        let answered = clearance.clearance(&self.query_points[..m], &mut self.query_clearance[..m]).is_ok()
            // A NaN or -inf clearance says nothing about the path: treated as a failed query
            // (-inf made every later cycle fail its finite-output check, found by tests/fuzz_abi.cpp).
            && !self.query_clearance[..m].iter().any(|c| c.is_nan() || *c == f64::NEG_INFINITY);
        if !answered {
            o.blocked = true;
            o.blocked_waypoint_m = p.into();
            o.distance_to_blocked_m = 0.0;
            o.min_clearance_m = 0.0;
            return None;
        }
        let segments = &self.query_segment_m;
        let reg = regulate_segments(
            m,
            |k| segments[k],
            &self.query_clearance[..m],
            cfg.d_min_m,
            cfg.d_max_m,
            cfg.obstacle_distance,
        );
        o.min_clearance_m = reg.min_clearance_m;
        if let Some(k) = reg.blocked_index {
            o.blocked = true;
            o.blocked_waypoint_m = self.query_points[k];
            o.distance_to_blocked_m = reg.distance_to_blocked_m;
        }
        // Eq. (25) scales the advance; the latched stop zeroes every term, and the motion
        // resumes by itself when the path clears.
        if reg.scale < STOP_SCALE {
            self.obstacle_stop = true;
        } else if reg.scale > RESUME_SCALE {
            self.obstacle_stop = false;
        }
        let r = if self.obstacle_stop { 0.0 } else { reg.scale };
        // The external scale (§4.3) caps every Cartesian speed, the PI's α included.
        o.velocity_scale = r * x.speed_scale;
        Some(r)
    }

    /// Every term is faded out while the latched obstacle stop holds.
    fn fade(&self) -> f64 {
        if self.obstacle_stop { 0.0 } else { 1.0 }
    }

    /// §3.5 / §5: the advancing speed α from the PI on the remaining distance (the
    /// integral preset with the target's velocity on entering the integral zone), with the
    /// object's velocity fed forward, or the supervisor's velocity instead ([`GoalAdvance`]).
    fn advance_step_3_5<const N: usize>(
        &self,
        x: &LawInput<N>,
        st: &mut LawState<N>,
        eval: &TraceEval,
        r: f64,
        o: &mut PlannerOutput<N>,
    ) -> AdvanceStep {
        let (cfg, goal, dt) = (x.cfg, x.goal, x.dt_s);
        let s = x.speed_scale;
        let p_goal = goal.base_T_goal.translation_m;
        let to_goal = p_goal - x.kin.base_T_tool.translation_m;
        let distance = to_goal.norm();
        o.distance_to_target_m = distance;
        if (p_goal - x.model.first_joint_origin_m()).norm() > x.model.reach_bound_m() {
            o.flags |= flags::OUT_OF_REACH;
        }
        if let GoalAdvance::Servo(v) = goal.advance {
            let adv = Advance { velocity_m_s: v, alpha_m_s: v.dot(&eval.s), line_weight: 0.0, saturated: false };
            o.alpha_m_s = adv.alpha_m_s * r * self.fade();
            return AdvanceStep { to_goal, distance_m: distance, adv };
        }
        let mut gains = cfg.advance_gains();
        gains.alpha_max_m_s *= s;
        // Entering the integral zone: preset the integral with the target's velocity.
        if distance < cfg.alpha_integral_zone_m && !st.in_integral_zone {
            st.pi.preset(x.estimate.velocity_m_s(), gains.alpha_max_m_s);
        }
        st.in_integral_zone = distance < cfg.alpha_integral_zone_m;
        let mut adv = st.pi.update(&gains, &to_goal, &eval.s, dt, r > 0.999 && s > 0.0);
        if st.in_integral_zone && r > 0.999 && s > 0.0 {
            // İ = k_i e + a: no steady lag behind an accelerating target.
            st.pi.accelerate(&x.acceleration_m_s2, dt, gains.alpha_max_m_s);
        }
        o.alpha_m_s = adv.alpha_m_s * r * self.fade();
        if goal.advance == GoalAdvance::LawWithObjectVelocity {
            // The line law passes only `I·S`: add the integral across S (weighted as the line
            // law) and, outside the integral zone where the integral has not learned the
            // object's motion, the rest of the estimated velocity (continuous at the zone's
            // edge, where the integral is preset with it).
            let i = *st.pi.integral_m_s();
            let learned = (i - eval.s * i.dot(&eval.s)) * adv.line_weight;
            adv.velocity_m_s += if st.in_integral_zone { learned } else { learned + (x.estimate.velocity_m_s() - i) };
        }
        AdvanceStep { to_goal, distance_m: distance, adv }
    }

    /// §3.4: the orientation correction ω toward the grasp orientation, optionally the
    /// virtual one along EE⁺ (§4), and its integral inside the integral zone. Sets
    /// `o.orientation_error_rad` (to the grasp orientation itself).
    fn orientation_step_3_4<const N: usize>(
        &self,
        x: &LawInput<N>,
        st: &mut LawState<N>,
        advance: &AdvanceStep,
        r: f64,
        o: &mut PlannerOutput<N>,
    ) -> Vector3<f64> {
        let (cfg, goal, dt) = (x.cfg, x.goal, x.dt_s);
        let r_ee = x.kin.base_T_tool.rotation;
        let r_grasp = goal.base_T_goal.rotation;
        let r_des = if cfg.virtual_orientation && goal.virtual_orientation {
            virtual_orientation(&r_grasp, &advance.to_goal, advance.distance_m, cfg.virtual_orientation_blend_m)
        } else {
            r_grasp
        };
        let omega = angular_correction_base(&r_ee, &r_des);
        if r > 0.999 && x.speed_scale > 0.0 && advance.distance_m < cfg.alpha_integral_zone_m {
            cfg.integrate_orientation(&mut st.orientation_integral_rad_s, &omega, dt);
        }
        o.orientation_error_rad = log_so3(&(r_grasp.transpose() * r_ee)).norm();
        omega
    }

    /// §3.5, Eq. (20), with the Cartesian caps (scaled by the external scale): α S
    /// replaced by the PI's advance (α S on the line, the terminal servo at the goal) and
    /// the trace term weighted out where the line ends.
    // The equation's operands, each from its own step.
    #[allow(clippy::too_many_arguments)]
    fn twist_eq20<const N: usize>(
        &self,
        x: &LawInput<N>,
        st: &LawState<N>,
        eval: &TraceEval,
        advance: &AdvanceStep,
        omega: &Vector3<f64>,
        r: f64,
        o: &mut PlannerOutput<N>,
    ) -> SVector<f64, 6> {
        let cfg = x.cfg;
        let s = x.speed_scale;
        let trace = TraceEval { c: eval.c * advance.adv.line_weight, ..*eval };
        let mut twist = eq20_twist(&trace, 0.0, cfg.trace_gain_per_s, cfg.orientation_gain_per_s, omega);
        let v_adv = advance.adv.velocity_m_s * r;
        let w_int = st.orientation_integral_rad_s * r;
        for k in 0..3 {
            twist[k] += v_adv[k];
            twist[3 + k] += w_int[k];
        }
        let (v_cap, w_cap) = (cfg.linear_speed_max_m_s * s, cfg.angular_speed_max_rad_s * s);
        let v = twist.fixed_rows::<3>(0).norm();
        if v > v_cap {
            twist.fixed_rows_mut::<3>(0).scale_mut(v_cap / v);
            o.flags |= flags::CARTESIAN_SPEED_CAPPED;
        }
        let w = twist.fixed_rows::<3>(3).norm();
        if w > w_cap {
            twist.fixed_rows_mut::<3>(3).scale_mut(w_cap / w);
            o.flags |= flags::CARTESIAN_SPEED_CAPPED;
        }
        twist * self.fade()
    }

    /// C̄, C̄_p and S at `p` from the fit around the current waypoint, S oriented toward
    /// the goal along EE⁺; the straight line's direction when the fit is degenerate.
    fn local_trace(&mut self, cfg: &ControllerConfig, p: &Vector3<f64>, flags_out: &mut u32) -> TraceEval {
        let n = self.line.window(cfg.window_half_size, &mut self.window);
        let direction = *self.line.direction();
        match TraceFit::fit(&self.window[..n], cfg.polynomial_degree) {
            Some(fit) => {
                let mut e = fit.eval(p);
                if e.s.dot(&direction) < 0.0 {
                    e.s = -e.s;
                }
                e
            }
            None => {
                *flags_out |= flags::FIT_FALLBACK;
                TraceEval { c: Default::default(), c_p: Default::default(), s: direction }
            }
        }
    }
}
