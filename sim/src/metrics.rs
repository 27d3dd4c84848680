//! Metrics of §5 and the robot's own limit checks.
//!
//! The Franka checks the commanded joint-velocity stream by finite differences over
//! 1 ms (`franka_limits.md`); [`LimitMonitor`] applies exactly that rule with the
//! unmargined limits, and checks the joint positions.

use reactive_grasp::model::JointLimits;
use serde::Serialize;

/// Counts of (sample, joint) pairs over each limit.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct LimitViolations {
    pub position: u64,
    pub velocity: u64,
    pub acceleration: u64,
    pub jerk: u64,
}

impl LimitViolations {
    pub fn total(&self) -> u64 {
        self.position + self.velocity + self.acceleration + self.jerk
    }
}

/// Peak |value| / limit over the run, worst joint.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct PeakFractions {
    pub velocity: f64,
    pub acceleration: f64,
    pub jerk: f64,
}

#[derive(Debug, Clone)]
pub struct LimitMonitor {
    limits: JointLimits<7>,
    dt: f64,
    history: [[f64; 7]; 2],
    samples: u64,
    violations: LimitViolations,
    peaks: PeakFractions,
}

impl LimitMonitor {
    /// The stream is assumed to start from rest (two zero samples before the first).
    pub fn new(limits: &JointLimits<7>, dt: f64) -> Self {
        Self {
            limits: *limits,
            dt,
            history: [[0.0; 7]; 2],
            samples: 0,
            violations: LimitViolations::default(),
            peaks: PeakFractions::default(),
        }
    }

    pub fn push(&mut self, qd_cmd: &[f64; 7], q: &[f64; 7]) {
        let l = &self.limits;
        for i in 0..7 {
            let v = qd_cmd[i];
            let a = (v - self.history[1][i]) / self.dt;
            let j = (v - 2.0 * self.history[1][i] + self.history[0][i]) / (self.dt * self.dt);
            let fv = v.abs() / l.qd_max_rad_s[i];
            let fa = a.abs() / l.qdd_max_rad_s2[i];
            let fj = j.abs() / l.qddd_max_rad_s3[i];
            self.peaks.velocity = self.peaks.velocity.max(fv);
            self.peaks.acceleration = self.peaks.acceleration.max(fa);
            self.peaks.jerk = self.peaks.jerk.max(fj);
            self.violations.velocity += (fv > 1.0) as u64;
            self.violations.acceleration += (fa > 1.0) as u64;
            self.violations.jerk += (fj > 1.0) as u64;
            self.violations.position += (q[i] < l.q_min_rad[i] || q[i] > l.q_max_rad[i]) as u64;
        }
        self.history[0] = self.history[1];
        self.history[1] = *qd_cmd;
        self.samples += 1;
    }

    pub fn finish(&self) -> (LimitViolations, PeakFractions) {
        (self.violations, self.peaks)
    }
}

/// Cartesian path length of a polyline.
pub fn path_length_m(points: &[[f64; 3]]) -> f64 {
    points
        .windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2) + (w[1][2] - w[0][2]).powi(2)).sqrt())
        .sum()
}

/// Effort as §5.1 defines it, "the amount of path traveled in configuration space": the
/// arc length of the joint trajectory, Σ_k ‖Δq_k‖₂.
pub fn effort_rad(q: &[[f64; 7]]) -> f64 {
    q.windows(2).map(|w| (0..7).map(|i| (w[1][i] - w[0][i]).powi(2)).sum::<f64>().sqrt()).sum()
}

/// Total joint travel, Σ_k Σ_i |Δq_i| (each joint's distance, summed).
pub fn joint_travel_rad(q: &[[f64; 7]]) -> f64 {
    q.windows(2).map(|w| (0..7).map(|i| (w[1][i] - w[0][i]).abs()).sum::<f64>()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use reactive_grasp::model::panda;

    #[test]
    fn path_length_and_effort_by_hand() {
        // A 3-4-5 triangle leg pair: 3 + 4 = 7; back and forth doubles.
        let pts = [[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [3.0, 4.0, 0.0], [0.0, 0.0, 0.0]];
        assert!((path_length_m(&pts) - 12.0).abs() < 1e-12);
        let mut q = [[0.0; 7]; 3];
        q[1][0] = 0.5;
        q[1][6] = -0.25;
        q[2][0] = 0.25;
        assert!((joint_travel_rad(&q) - (0.5 + 0.25 + 0.25 + 0.25)).abs() < 1e-12);
        // Arc length: √(0.5² + 0.25²) then √(0.25² + 0.25²).
        assert!((effort_rad(&q) - (0.3125f64.sqrt() + 0.125f64.sqrt())).abs() < 1e-12);
    }

    #[test]
    fn monitor_flags_a_velocity_step_as_the_robot_would() {
        let l = panda().limits;
        let mut m = LimitMonitor::new(&l, 1e-3);
        let q = reactive_grasp::model::PANDA_Q_READY_RAD;
        m.push(&[0.0; 7], &q);
        // A 0.1 rad/s step in 1 ms on joint 2 is 100 rad/s² (limit 7.5) and 1e5 rad/s³.
        let mut step = [0.0; 7];
        step[1] = 0.1;
        m.push(&step, &q);
        let (v, p) = m.finish();
        assert_eq!((v.velocity, v.acceleration, v.jerk, v.position), (0, 1, 1, 0));
        assert!((p.acceleration - 100.0 / 7.5).abs() < 1e-9);
    }
}
