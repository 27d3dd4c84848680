//! The control laws as strategies over shared steps. Per cycle the controller gives the law
//! the same input ([`LawInput`]: the measured kinematics, the target estimate, the goal the
//! supervisor chose) and the same integrals ([`LawState`]: the PI of §5 and the orientation
//! integral); the law returns a twist ([`LawStep`]); the resolution into joint velocities (the
//! damped pseudo-inverse, the null-space tasks, the braking before position limits, the scaling
//! into the velocity limits, §3.5), the limit shaping of the setpoint and the grasp trigger or
//! the pick are the controller's, the same for every law. The laws: ours (§3,
//! [`crate::tracker`]) and the §5.1 baselines PIJ and VS ([`crate::baseline`]).

use nalgebra::{SVector, Vector3};

use crate::advance::AdvancePi;
use crate::config::ControllerConfig;
use crate::cycle::StopReason;
use crate::estimate::TargetEstimator;
use crate::goal::TrackGoal;
use crate::kinematics::KinematicsData;
use crate::model::RobotModel;

/// What every law reads in a cycle.
#[derive(Debug, Clone, Copy)]
pub struct LawInput<'a, const N: usize> {
    /// The configuration.
    pub cfg: &'a ControllerConfig,
    /// The robot model.
    pub model: &'a RobotModel<N>,
    /// Forward kinematics and Jacobian of the measured configuration.
    pub kin: &'a KinematicsData<N>,
    /// The target estimate (its velocity presets the integrals).
    pub estimate: &'a TargetEstimator,
    /// The target's acceleration to feed forward into the PI's integral
    /// ([`crate::acceleration`]; zero when not fed forward).
    pub acceleration_m_s2: Vector3<f64>,
    /// The goal the supervisor chose.
    pub goal: &'a TrackGoal,
    /// The external speed scale in [0, 1] (§4.3).
    pub speed_scale: f64,
    /// This cycle's period.
    pub dt_s: f64,
}

/// The integrals every law keeps across cycles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawState<const N: usize> {
    /// The PI of §5 (ours: α along the line; the baselines: their direct servo).
    pub pi: AdvancePi,
    /// The orientation integral within the integral zone.
    pub orientation_integral_rad_s: Vector3<f64>,
    /// The tool was within `alpha_integral_zone_m` of the goal last cycle.
    pub in_integral_zone: bool,
    /// The open-loop PIJ's joint velocity, computed at the perception stamped
    /// `open_loop_stamp_s` under the speed scale `open_loop_scale`.
    pub open_loop_qd_rad_s: SVector<f64, N>,
    /// See `open_loop_qd_rad_s` (`None`: none computed yet).
    pub open_loop_stamp_s: Option<f64>,
    /// See `open_loop_qd_rad_s`.
    pub open_loop_scale: f64,
}

impl<const N: usize> Default for LawState<N> {
    fn default() -> Self {
        Self {
            pi: AdvancePi::default(),
            orientation_integral_rad_s: Vector3::zeros(),
            in_integral_zone: false,
            open_loop_qd_rad_s: SVector::zeros(),
            open_loop_stamp_s: None,
            open_loop_scale: 0.0,
        }
    }
}

impl<const N: usize> LawState<N> {
    /// Forgets the integrals.
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

/// What a law returns: the tool's twist and how the shared resolution treats it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawStep {
    /// The twist `[v; ω]` (base frame), already within the law's Cartesian caps.
    pub twist: SVector<f64, 6>,
    /// Scale of the null-space tasks (0 while ours holds an obstacle stop, else 1).
    pub secondary_scale: f64,
    /// Why the law slowed the command to zero, if it did.
    pub stop_reason: StopReason,
    /// Command zero at once, no resolution (the clearance query failed).
    pub command_zero: bool,
    /// The motion ran at full speed (no obstacle slowing it, speed scale above zero).
    pub unslowed: bool,
}
