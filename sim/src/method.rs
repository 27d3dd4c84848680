//! The control laws the simulator compares (§5.1): ours, the two closed-loop baselines and
//! the paper's open-loop PIJ, the core's `law` parameter ([`ControlLaw`]), so that the rest of
//! the loop (perception, the 1 kHz micro-interpolation, the robot, the metrics) is the same for
//! all.

use reactive_grasp::Error;
use reactive_grasp::controller::{ControlLaw, Controller, ControllerConfig};
use reactive_grasp::model::RobotModel;
use serde::Serialize;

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
    /// The paper's pseudo-inverse Jacobian baseline, open loop (§5.1; the core's
    /// `ControlLaw::PijOpenLoop`); `Pij` above is the closed-loop servo.
    #[serde(rename = "pij_open_loop")]
    PijOpenLoop,
}

impl Method {
    pub const ALL: [Method; 4] = [Method::Ours, Method::Pij, Method::Vs, Method::PijOpenLoop];
    /// What `rgc bench` runs unless told otherwise (`--method`): the methods of the committed
    /// tables in docs/results.
    pub const BENCH_DEFAULT: [Method; 3] = [Method::Ours, Method::Pij, Method::Vs];

    pub fn name(self) -> &'static str {
        match self {
            Method::Ours => "ours",
            Method::Pij => "pij",
            Method::Vs => "vs",
            Method::PijOpenLoop => "pij_open_loop",
        }
    }

    /// The value of `--method` that selects it.
    pub fn cli_name(self) -> &'static str {
        match self {
            Method::PijOpenLoop => "pij-open-loop",
            m => m.name(),
        }
    }

    /// The label the paper's tables use.
    pub fn label(self) -> &'static str {
        match self {
            Method::Ours => "OURS",
            Method::Pij => "PIJ",
            Method::Vs => "VS",
            Method::PijOpenLoop => "PIJ open loop",
        }
    }

    /// The core's `law` parameter of this method.
    pub fn law(self) -> ControlLaw {
        match self {
            Method::Ours => ControlLaw::Ours,
            Method::Pij => ControlLaw::Pij,
            Method::Vs => ControlLaw::Vs,
            Method::PijOpenLoop => ControlLaw::PijOpenLoop,
        }
    }

    /// The core's controller for `model` with `config` and this method's law (the baselines
    /// share its target estimate, PI, speed caps, damping and grasp tolerances).
    pub fn planner(self, model: RobotModel<7>, config: ControllerConfig) -> Result<Controller<7>, Error> {
        Controller::new(model, ControllerConfig { law: self.law(), ..config })
    }
}
