//! Scenarios of §4 (and §5.1's curved path): how the target — the desired tool pose for
//! the grasp, in the base frame — moves, when the trial ends, and the obstacle.

use nalgebra::{Matrix3, Rotation3, Vector3};
use reactive_grasp::spatial::Transform;
use serde::Serialize;

use crate::rng::Rng;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ScenarioKind {
    /// Task 1: a cube on a conveyor belt, 0.9 m to the photocell.
    Conveyor,
    /// Task 2: a cube on the table pushed 2–3 times while the robot approaches.
    Tabletop,
    /// Task 3: a hand-held object drifting in 3-D inside the operator's area.
    Handover,
    /// §5.1: a curved path at 5 m/min.
    Curve,
    /// §5.1: a straight target path (resembling task 1) at any speed.
    Linear,
}

impl ScenarioKind {
    pub fn name(self) -> &'static str {
        match self {
            ScenarioKind::Conveyor => "conveyor",
            ScenarioKind::Tabletop => "tabletop",
            ScenarioKind::Handover => "handover",
            ScenarioKind::Curve => "curve",
            ScenarioKind::Linear => "linear",
        }
    }
}

/// Everything that defines one trial. A trial is a pure function of these values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioParams {
    pub kind: ScenarioKind,
    /// Belt / path speed (conveyor, curve).
    pub target_speed_m_min: f64,
    pub perception_hz: f64,
    pub latency_ms: f64,
    /// Standard deviation of the perceived position, per axis.
    pub position_noise_m: f64,
    /// Standard deviation of the perceived orientation, per axis (rotation vector).
    pub orientation_noise_rad: f64,
    pub seed: u64,
    /// An obstacle appears on the path and later leaves.
    pub obstacle: bool,
    /// First-order time constant of the robot's joint-velocity tracking.
    pub robot_lag_s: f64,
    /// Conveyor: start position along the belt (0 = nominal, positive = closer to the photocell).
    pub start_offset_m: f64,
    /// Conveyor: belt pauses, (start time, duration) in s.
    pub pauses: Vec<(f64, f64)>,
    /// Object yaw relative to the nominal pose (the gripper uses the symmetric grasp
    /// closest to its own yaw: a cube repeats every 90°).
    pub object_yaw_rad: f64,
    /// Time the gripper needs to close; the tool must stay on the object meanwhile.
    pub gripper_close_s: f64,
    /// Success tolerances during closure (Table 2: 2.5 cm and 0.3 rad).
    pub success_position_m: f64,
    pub success_orientation_rad: f64,
    /// Perception delivers nothing in this window, (start, end) in s: the target goes stale.
    pub perception_dropout: Option<(f64, f64)>,
    /// Probability that a measurement arrives corrupted (NaN), as a failing detector would.
    pub corrupt_probability: f64,
    /// Conveyor: the belt speed changes on the fly (conveyor b, §4.1): breakpoints
    /// `(t_s, speed_m_min)` of a piecewise-linear profile, held after the last; empty: the
    /// constant `target_speed_m_min`.
    pub speed_profile: Vec<(f64, f64)>,
    /// Conveyor: across-belt offset of the object (toward the robot is negative).
    pub lateral_offset_m: f64,
    /// Linear and curve: draw the path's placement, direction and (curve) radius from the
    /// seed instead of the nominal path (§5.1's trials on several trajectories).
    pub path_variation: bool,
    /// Each joint of the start configuration is offset from the ready pose by a uniform
    /// draw in ±this (from the seed), inside the joint range.
    pub start_posture_jitter_rad: f64,
    /// Draw the grasp yaw from the seed, uniform over a cube's distinct grasps (±45°) and
    /// independent of the path's direction (`rgc bench`, §5.1's fairness), on top of
    /// `object_yaw_rad` on the conveyor. Off (the nominal scene, `rgc run`): the grasp is
    /// aligned with the path (the line's direction, the belt, the curve's start).
    pub draw_grasp_yaw: bool,
}

impl ScenarioParams {
    pub fn new(kind: ScenarioKind) -> Self {
        Self {
            kind,
            target_speed_m_min: 5.0,
            perception_hz: 60.0,
            latency_ms: 20.0,
            position_noise_m: 0.001,
            orientation_noise_rad: 0.01,
            seed: 1,
            obstacle: false,
            robot_lag_s: 0.005,
            start_offset_m: 0.0,
            pauses: Vec::new(),
            object_yaw_rad: 0.0,
            gripper_close_s: 0.2,
            success_position_m: 0.025,
            success_orientation_rad: 0.3,
            perception_dropout: None,
            corrupt_probability: 0.0,
            speed_profile: Vec::new(),
            lateral_offset_m: 0.0,
            path_variation: false,
            start_posture_jitter_rad: 0.0,
            draw_grasp_yaw: false,
        }
    }
}

/// Nominal grasp orientation from above: tool z down, as the Panda's ready pose.
fn top_grasp(yaw: f64) -> Matrix3<f64> {
    (Rotation3::from_axis_angle(&Vector3::z_axis(), yaw)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI))
    .into_inner()
}

/// A grasp yaw drawn uniformly over a cube's distinct grasps (±45°), independently of the
/// path's direction: with the grasp aligned with the path, VS's per-axis speed caps would sit
/// exactly on the path's axis in every trial.
fn grasp_yaw_draw(rng: &mut Rng) -> f64 {
    rng.range(-std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_4)
}

/// A cube's grasp yaw: the symmetric equivalent of `yaw` closest to 0 (period 90°).
pub fn cube_grasp_yaw(yaw: f64) -> f64 {
    let q = std::f64::consts::FRAC_PI_2;
    yaw - q * (yaw / q).round()
}

fn smoothstep(x: f64) -> f64 {
    reactive_grasp::interpolation::sigmoid(x)
}

/// A push of the tabletop cube: displacement applied smoothly over `duration_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Push {
    t_s: f64,
    duration_s: f64,
    displacement_m: Vector3<f64>,
    yaw_rad: f64,
}

/// The target's true motion for one trial.
#[derive(Debug, Clone)]
pub struct TargetMotion {
    params: ScenarioParams,
    start_m: Vector3<f64>,
    pushes: Vec<Push>,
    drift_amplitude_m: Vector3<f64>,
    drift_frequency_hz: Vector3<f64>,
    drift_phase: Vector3<f64>,
    base_yaw: f64,
    /// Linear: start point and unit direction; curve: centre, radius, start angle, sense.
    line_start_m: Vector3<f64>,
    line_direction: Vector3<f64>,
    curve_center_m: Vector3<f64>,
    curve_radius_m: f64,
    curve_start_rad: f64,
    curve_sense: f64,
    /// Handover: the operator's area.
    pub interaction_area: Option<reactive_grasp::regulation::InteractionCylinder>,
}

pub const CONVEYOR_X_M: f64 = 0.55;
pub const CONVEYOR_Z_M: f64 = 0.05;
pub const CONVEYOR_LENGTH_M: f64 = 0.9;
/// Longest simulated trial.
pub const MAX_TRIAL_S: f64 = 60.0;

/// The tabletop working area (§4.2: 0.6 × 0.4 m).
pub const TABLE_X_M: (f64, f64) = (0.3, 0.7);
pub const TABLE_Y_M: (f64, f64) = (-0.3, 0.3);
pub const CURVE_CENTER_M: [f64; 3] = [0.42, 0.0, 0.05];
pub const CURVE_RADIUS_M: f64 = 0.22;
/// Length of the §5.1 straight paths (as the conveyor's).
pub const LINEAR_PATH_LENGTH_M: f64 = 0.9;

impl TargetMotion {
    pub fn new(params: &ScenarioParams) -> Self {
        let mut rng = Rng::new(params.seed.wrapping_mul(0x5851_F42D_4C95_7F2D).wrapping_add(17));
        let mut m = TargetMotion {
            params: params.clone(),
            start_m: Vector3::zeros(),
            pushes: Vec::new(),
            drift_amplitude_m: Vector3::zeros(),
            drift_frequency_hz: Vector3::zeros(),
            drift_phase: Vector3::zeros(),
            base_yaw: 0.0,
            line_start_m: Vector3::zeros(),
            line_direction: Vector3::y(),
            curve_center_m: Vector3::from(CURVE_CENTER_M),
            curve_radius_m: CURVE_RADIUS_M,
            curve_start_rad: -std::f64::consts::FRAC_PI_2,
            curve_sense: 1.0,
            interaction_area: None,
        };
        match params.kind {
            ScenarioKind::Conveyor => {
                m.start_m = Vector3::new(
                    CONVEYOR_X_M + params.lateral_offset_m,
                    -0.5 * CONVEYOR_LENGTH_M + params.start_offset_m,
                    CONVEYOR_Z_M,
                );
                // With draw_grasp_yaw, placed on the belt at a yaw drawn independently of the belt's
                // direction (a grasp aligned with the path would favour VS's per-axis caps); the
                // parameter turns it further.
                let placed = if params.draw_grasp_yaw { grasp_yaw_draw(&mut rng) } else { 0.0 };
                m.base_yaw = cube_grasp_yaw(params.object_yaw_rad + placed);
            }
            ScenarioKind::Tabletop => {
                // A cube in the 0.4 × 0.6 m working area (x ∈ [0.3, 0.7], y ∈ [−0.3, 0.3]),
                // pushed 2–3 times by a few cm, never out of the area.
                let inside = |p: &Vector3<f64>| {
                    (TABLE_X_M.0..=TABLE_X_M.1).contains(&p.x) && (TABLE_Y_M.0..=TABLE_Y_M.1).contains(&p.y)
                };
                m.start_m = Vector3::new(rng.range(0.35, 0.6), rng.range(-0.2, 0.2), 0.03);
                m.base_yaw = cube_grasp_yaw(rng.range(-0.6, 0.6) + params.object_yaw_rad);
                let n = 2 + (rng.uniform() * 2.0) as usize;
                // The operator pushes while the robot approaches: the first push early, the
                // others every 0.4–0.7 s.
                let mut t = rng.range(0.4, 0.8);
                let mut pos = m.start_m;
                for _ in 0..n {
                    let mut d = Vector3::zeros();
                    for attempt in 0..20 {
                        let ang = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
                        let len = rng.range(0.03, 0.07);
                        d = Vector3::new(len * ang.cos(), len * ang.sin(), 0.0);
                        if inside(&(pos + d)) {
                            break;
                        }
                        if attempt == 19 {
                            // Push toward the middle of the area.
                            let mid = Vector3::new(0.5 * (TABLE_X_M.0 + TABLE_X_M.1), 0.0, pos.z);
                            d = (mid - pos).normalize() * len;
                        }
                    }
                    pos += d;
                    m.pushes.push(Push {
                        t_s: t,
                        duration_s: rng.range(0.1, 0.25),
                        displacement_m: d,
                        yaw_rad: rng.range(-0.25, 0.25),
                    });
                    t += rng.range(0.4, 0.7);
                }
            }
            ScenarioKind::Handover => {
                m.start_m = Vector3::new(rng.range(0.5, 0.62), rng.range(-0.25, 0.25), rng.range(0.3, 0.45));
                m.base_yaw = rng.range(-0.3, 0.3);
                m.drift_amplitude_m = Vector3::new(rng.range(0.01, 0.03), rng.range(0.02, 0.05), rng.range(0.02, 0.04));
                m.drift_frequency_hz = Vector3::new(rng.range(0.05, 0.2), rng.range(0.05, 0.2), rng.range(0.05, 0.2));
                m.drift_phase = Vector3::new(rng.range(0.0, 6.3), rng.range(0.0, 6.3), rng.range(0.0, 6.3));
                m.interaction_area = Some(reactive_grasp::regulation::InteractionCylinder {
                    base_center_m: [m.start_m.x + 0.05, m.start_m.y, 0.0],
                    radius_m: 0.12,
                    height_m: 0.9,
                });
            }
            ScenarioKind::Curve => {
                if params.path_variation {
                    m.curve_center_m =
                        Vector3::new(rng.range(0.38, 0.46), rng.range(-0.05, 0.05), rng.range(0.05, 0.2));
                    m.curve_radius_m = rng.range(0.18, 0.26);
                    m.curve_sense = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
                    m.curve_start_rad = -m.curve_sense * std::f64::consts::FRAC_PI_2 + rng.range(-0.3, 0.3);
                }
                m.base_yaw = if params.draw_grasp_yaw { grasp_yaw_draw(&mut rng) } else { 0.0 };
            }
            ScenarioKind::Linear => {
                let (center, angle, sense) = if params.path_variation {
                    let c = Vector3::new(rng.range(0.42, 0.6), rng.range(-0.1, 0.1), rng.range(0.05, 0.25));
                    (c, rng.range(-0.5, 0.5), if rng.uniform() < 0.5 { 1.0 } else { -1.0 })
                } else {
                    (Vector3::new(0.5, 0.0, 0.1), 0.0, 1.0)
                };
                // The path crosses the workspace in front of the robot, at `angle` from +y.
                m.line_direction = Vector3::new(-angle.sin(), angle.cos(), 0.0) * sense;
                m.line_start_m = center - m.line_direction * (0.5 * LINEAR_PATH_LENGTH_M);
                m.base_yaw = if params.draw_grasp_yaw { grasp_yaw_draw(&mut rng) } else { cube_grasp_yaw(angle) };
            }
        }
        m
    }

    fn speed_m_s(&self) -> f64 {
        self.params.target_speed_m_min / 60.0
    }

    /// `∫₀ᵗ v` of the speed profile, in m (constant speed without one).
    fn profile_travel_m(&self, t_s: f64) -> f64 {
        let prof = &self.params.speed_profile;
        let t_s = t_s.max(0.0);
        let mut travel = 0.0;
        let mut t0 = 0.0;
        let mut v0 = prof
            .first()
            .map_or(self.params.target_speed_m_min, |p| if p.0 <= 0.0 { p.1 } else { self.params.target_speed_m_min })
            / 60.0;
        for &(t1, v1) in prof {
            let v1 = v1 / 60.0;
            if t1 <= t0 {
                v0 = v1;
                continue;
            }
            if t_s <= t1 {
                let v_t = v0 + (v1 - v0) * (t_s - t0) / (t1 - t0);
                return travel + 0.5 * (v0 + v_t) * (t_s - t0);
            }
            travel += 0.5 * (v0 + v1) * (t1 - t0);
            t0 = t1;
            v0 = v1;
        }
        travel + v0 * (t_s - t0)
    }

    /// Belt travel until `t_s`, with pauses.
    fn belt_travel_m(&self, t_s: f64) -> f64 {
        // Without a profile, the closed form the C++ closed loop (tests/closed_loop.hpp)
        // reproduces to 12 digits.
        if self.params.speed_profile.is_empty() {
            let mut moving = t_s.max(0.0);
            for &(start, duration) in &self.params.pauses {
                moving -= (t_s - start).clamp(0.0, duration);
            }
            return self.speed_m_s() * moving;
        }
        let mut travel = self.profile_travel_m(t_s);
        for &(start, duration) in &self.params.pauses {
            travel -= self.profile_travel_m(t_s.min(start + duration)) - self.profile_travel_m(t_s.min(start));
        }
        travel
    }

    /// The true grasp pose at `t_s`.
    pub fn pose(&self, t_s: f64) -> Transform {
        match self.params.kind {
            ScenarioKind::Conveyor => {
                let p = self.start_m + Vector3::y() * self.belt_travel_m(t_s);
                Transform::new(top_grasp(self.base_yaw), p)
            }
            ScenarioKind::Tabletop => {
                let mut p = self.start_m;
                let mut yaw = self.base_yaw;
                for push in &self.pushes {
                    let s = smoothstep((t_s - push.t_s) / push.duration_s);
                    p += push.displacement_m * s;
                    yaw += push.yaw_rad * s;
                }
                Transform::new(top_grasp(cube_grasp_yaw(yaw)), p)
            }
            ScenarioKind::Handover => {
                let w = 2.0 * std::f64::consts::PI * t_s;
                let d = Vector3::new(
                    self.drift_amplitude_m.x * (w * self.drift_frequency_hz.x + self.drift_phase.x).sin(),
                    self.drift_amplitude_m.y * (w * self.drift_frequency_hz.y + self.drift_phase.y).sin(),
                    self.drift_amplitude_m.z * (w * self.drift_frequency_hz.z + self.drift_phase.z).sin(),
                );
                // Approach along +x tilted 45° downward (the ready pose pitched forward),
                // turned by the operator's wrist.
                let r = Rotation3::from_axis_angle(&Vector3::z_axis(), self.base_yaw)
                    * Rotation3::from_axis_angle(&Vector3::y_axis(), -std::f64::consts::FRAC_PI_4)
                    * Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
                Transform::new(r.into_inner(), self.start_m + d)
            }
            ScenarioKind::Curve => {
                let c = self.curve_center_m;
                let turned = self.curve_sense * self.speed_m_s() * t_s.max(0.0) / self.curve_radius_m;
                let theta = self.curve_start_rad + turned;
                let p = c + Vector3::new(theta.cos(), theta.sin(), 0.0) * self.curve_radius_m;
                // The cube turns with the belt; perception keeps the grasp continuous (the
                // symmetric grasp nearest the previous one), so no 90° jumps.
                Transform::new(top_grasp(self.base_yaw + turned), p)
            }
            ScenarioKind::Linear => {
                let travel = (self.speed_m_s() * t_s.max(0.0)).min(LINEAR_PATH_LENGTH_M);
                Transform::new(top_grasp(self.base_yaw), self.line_start_m + self.line_direction * travel)
            }
        }
    }

    /// When the trial fails if not grasped: the photocell for the conveyor (0.9 m of belt),
    /// the end of the curve, a fixed budget otherwise; never more than [`MAX_TRIAL_S`]
    /// (a belt at rest never reaches the photocell).
    pub fn deadline_s(&self) -> f64 {
        self.natural_deadline_s().min(MAX_TRIAL_S)
    }

    fn natural_deadline_s(&self) -> f64 {
        match self.params.kind {
            ScenarioKind::Conveyor if self.params.speed_profile.is_empty() => {
                let travel = CONVEYOR_LENGTH_M - self.params.start_offset_m;
                let mut t = travel / self.speed_m_s().max(1e-6);
                // Pauses that start before the object reaches the photocell delay it.
                let mut pauses = self.params.pauses.clone();
                pauses.sort_by(|a, b| a.0.total_cmp(&b.0));
                for (start, duration) in pauses {
                    if start < t {
                        t += duration;
                    }
                }
                t
            }
            ScenarioKind::Conveyor => {
                // The travel is monotone in t: bisect for the photocell.
                let travel = CONVEYOR_LENGTH_M - self.params.start_offset_m;
                if self.belt_travel_m(MAX_TRIAL_S) < travel {
                    return MAX_TRIAL_S;
                }
                let (mut lo, mut hi) = (0.0, MAX_TRIAL_S);
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    if self.belt_travel_m(mid) < travel { lo = mid } else { hi = mid }
                }
                hi
            }
            ScenarioKind::Linear => LINEAR_PATH_LENGTH_M / self.speed_m_s().max(1e-6),
            ScenarioKind::Curve => std::f64::consts::PI * self.curve_radius_m / self.speed_m_s().max(1e-6),
            ScenarioKind::Tabletop | ScenarioKind::Handover => 15.0,
        }
    }
}

/// A sphere that appears on the path and later leaves (§4.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    pub center_m: Vector3<f64>,
    pub radius_m: f64,
    pub appear_s: f64,
    pub leave_s: f64,
}

impl Obstacle {
    pub fn present(&self, t_s: f64) -> bool {
        t_s >= self.appear_s && t_s < self.leave_s
    }

    pub fn clearance_m(&self, p: &Vector3<f64>) -> f64 {
        ((p - self.center_m).norm() - self.radius_m).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conveyor_reaches_the_photocell_at_the_deadline_with_pauses() {
        let mut p = ScenarioParams::new(ScenarioKind::Conveyor);
        p.pauses = vec![(2.0, 1.5)];
        let m = TargetMotion::new(&p);
        let t = m.deadline_s();
        assert!((t - (0.9 / (5.0 / 60.0) + 1.5)).abs() < 1e-9);
        let y = m.pose(t).translation_m.y;
        assert!((y - 0.45).abs() < 1e-9);
    }

    #[test]
    fn cube_yaw_symmetry() {
        assert!((cube_grasp_yaw(135f64.to_radians()).abs() - 45f64.to_radians()).abs() < 1e-12);
        assert!((cube_grasp_yaw(60f64.to_radians()) + 30f64.to_radians()).abs() < 1e-12);
        assert!((cube_grasp_yaw(-45f64.to_radians()).abs() - 45f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn tabletop_pushes_stay_in_the_area_and_move_a_few_cm() {
        for seed in 0..20 {
            let mut p = ScenarioParams::new(ScenarioKind::Tabletop);
            p.seed = seed;
            let m = TargetMotion::new(&p);
            assert!((2..=3).contains(&m.pushes.len()));
            for push in &m.pushes {
                let d = push.displacement_m.norm();
                assert!((0.03..=0.07).contains(&d));
            }
            let end = m.pose(20.0).translation_m;
            assert!(end.x >= TABLE_X_M.0 && end.x <= TABLE_X_M.1 && end.y >= TABLE_Y_M.0 && end.y <= TABLE_Y_M.1);
        }
    }

    /// The belt's travel is ∫ v of the piecewise-linear profile (trapezoids by hand), the
    /// photocell deadline is where it reaches the belt length, and a profile that is
    /// constant gives what the constant speed gives, pauses included.
    #[test]
    fn speed_profile_travel_and_deadline() {
        let mut p = ScenarioParams::new(ScenarioKind::Conveyor);
        p.speed_profile = vec![(0.0, 3.0), (1.0, 3.0), (1.5, 9.0)];
        let m = TargetMotion::new(&p);
        let y0 = m.pose(0.0).translation_m.y;
        let at = |t: f64| m.pose(t).translation_m.y - y0;
        assert!((at(0.5) - 0.025).abs() < 1e-12);
        assert!((at(1.25) - (0.05 + 0.5 * (3.0 + 6.0) / 60.0 * 0.25)).abs() < 1e-12);
        assert!((at(2.0) - (0.05 + 0.05 + 0.075)).abs() < 1e-12);
        let t = m.deadline_s();
        assert!((at(t) - 0.9).abs() < 1e-9, "travel at the deadline {}", at(t));
        assert!((t - (2.0 + (0.9 - 0.175) / 0.15)).abs() < 1e-9);

        let mut c = ScenarioParams::new(ScenarioKind::Conveyor);
        c.pauses = vec![(1.0, 0.7), (3.0, 0.4)];
        let mut q = c.clone();
        q.speed_profile = vec![(0.0, 5.0)];
        let (mc, mq) = (TargetMotion::new(&c), TargetMotion::new(&q));
        for k in 0..100 {
            let t = k as f64 * 0.137;
            assert!((mc.pose(t).translation_m - mq.pose(t).translation_m).norm() < 1e-12);
        }
        assert!((mc.deadline_s() - mq.deadline_s()).abs() < 1e-9);
        // A belt that stops for good never reaches the photocell.
        let mut s = ScenarioParams::new(ScenarioKind::Conveyor);
        s.speed_profile = vec![(0.0, 5.0), (1.0, 0.0)];
        assert_eq!(TargetMotion::new(&s).deadline_s(), MAX_TRIAL_S);
    }

    #[test]
    fn linear_and_curved_paths_vary_with_the_seed_and_keep_their_length() {
        let mut seen = Vec::new();
        for seed in 0..20 {
            let mut p = ScenarioParams::new(ScenarioKind::Linear);
            p.seed = seed;
            p.path_variation = true;
            p.target_speed_m_min = 8.0;
            let m = TargetMotion::new(&p);
            let t = m.deadline_s();
            assert!((t - 0.9 / (8.0 / 60.0)).abs() < 1e-12);
            let (a, b) = (m.pose(0.0).translation_m, m.pose(t).translation_m);
            assert!(((b - a).norm() - LINEAR_PATH_LENGTH_M).abs() < 1e-9);
            // Through the workspace in front of the robot, within the Panda's reach.
            let mid = 0.5 * (a + b);
            assert!(mid.x > 0.4 && mid.x < 0.62 && mid.z >= 0.05 && mid.z <= 0.25);
            assert!((m.pose(t + 5.0).translation_m - b).norm() < 1e-12, "the path ends at its end");
            seen.push(a);

            let mut c = ScenarioParams::new(ScenarioKind::Curve);
            c.seed = seed;
            c.path_variation = true;
            let mc = TargetMotion::new(&c);
            let r = (mc.pose(0.0).translation_m - mc.curve_center_m).norm();
            assert!((0.18..=0.26).contains(&r) && (r - mc.curve_radius_m).abs() < 1e-12);
            // Half a turn at the deadline.
            let end = mc.pose(mc.deadline_s()).translation_m;
            assert!((end - mc.pose(0.0).translation_m).norm() > 2.0 * r - 1e-9);
        }
        seen.dedup();
        assert_eq!(seen.len(), 20);
        // Without variation: the nominal path.
        let p = ScenarioParams::new(ScenarioKind::Curve);
        let m = TargetMotion::new(&p);
        let expect = Vector3::from(CURVE_CENTER_M) + Vector3::new(0.0, -CURVE_RADIUS_M, 0.0);
        assert!((m.pose(0.0).translation_m - expect).norm() < 1e-12);
    }
}
