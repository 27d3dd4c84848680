//! The control laws the simulator compares (§5.1): ours and the two closed-loop
//! baselines, behind one planner interface so that the rest of the loop (perception,
//! the 1 kHz micro-interpolation, the robot, the metrics) is the same for all.

use reactive_grasp::Error;
use reactive_grasp::controller::{BASE_FRAME, Controller, ControllerConfig, PlannerInput, PlannerOutput};
use reactive_grasp::model::RobotModel;
use reactive_grasp::pick::GripperState;
use reactive_grasp::regulation::ClearanceQuery;
use reactive_grasp::spatial::Transform;
use serde::Serialize;

use crate::baselines::{Baseline, BaselineLaw};

/// Which control law plans the setpoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The reactive grasp controller (§3).
    Ours,
    /// Pseudo-inverse Jacobian control, `q̇ = J⁺ K [e_p; e_o]`, with the same PI.
    Pij,
    /// Position-based visual servoing: the pose error in the camera (tool) frame, capped
    /// per axis, mapped through `J⁺`, with the same PI.
    Vs,
}

impl Method {
    pub const ALL: [Method; 3] = [Method::Ours, Method::Pij, Method::Vs];

    pub fn name(self) -> &'static str {
        match self {
            Method::Ours => "ours",
            Method::Pij => "pij",
            Method::Vs => "vs",
        }
    }

    /// The label the paper's tables use.
    pub fn label(self) -> &'static str {
        match self {
            Method::Ours => "OURS",
            Method::Pij => "PIJ",
            Method::Vs => "VS",
        }
    }

    /// A planner of this method for `model`, parameterised by `config` (the baselines take
    /// its speed caps, PI gains, damping, target estimate and grasp tolerances).
    pub fn planner(self, model: RobotModel<7>, config: ControllerConfig) -> Result<Box<dyn Planner>, Error> {
        Ok(match self {
            Method::Ours => Box::new(Controller::new(model, config)?),
            Method::Pij => Box::new(Baseline::new(BaselineLaw::Pij, model, config)?),
            Method::Vs => Box::new(Baseline::new(BaselineLaw::Vs, model, config)?),
        })
    }
}

/// One planner cycle per setpoint period, as [`Controller`]'s.
pub trait Planner: Send {
    /// A perceived grasp pose in the base frame; rejected (the last good one kept) when invalid.
    fn set_target(&mut self, stamp_s: f64, base_T_goal: &Transform) -> Result<(), Error>;
    /// External speed scale in [0, 1] (§4.3).
    fn set_speed_scale(&mut self, scale: f64) -> Result<(), Error>;
    fn update(
        &mut self,
        input: &PlannerInput<7>,
        clearance: &mut dyn ClearanceQuery,
        out: &mut PlannerOutput<7>,
    ) -> Result<(), Error>;
    /// The hand's state for the pick phases (ignored by laws without them).
    fn set_gripper_state(&mut self, _state: &GripperState) -> Result<(), Error> {
        Ok(())
    }
}

impl Planner for Controller<7> {
    fn set_target(&mut self, stamp_s: f64, base_T_goal: &Transform) -> Result<(), Error> {
        Controller::set_target(self, stamp_s, BASE_FRAME, base_T_goal)
    }

    fn set_speed_scale(&mut self, scale: f64) -> Result<(), Error> {
        Controller::set_speed_scale(self, scale)
    }

    fn set_gripper_state(&mut self, state: &GripperState) -> Result<(), Error> {
        Controller::set_gripper_state(self, state)
    }

    fn update(
        &mut self,
        input: &PlannerInput<7>,
        clearance: &mut dyn ClearanceQuery,
        out: &mut PlannerOutput<7>,
    ) -> Result<(), Error> {
        Controller::update(self, input, clearance, out)
    }
}
