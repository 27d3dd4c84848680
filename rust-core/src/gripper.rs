//! What the caller reports about the hand (the gripper's state, the external force on the
//! tool) and what the controller asks of the gripper.

use nalgebra::Vector3;

use crate::error::Error;

crate::value_enum::value_enum! {
    /// What the caller should do with the gripper, in the planner output
    /// (a level, repeated every cycle). Values are stable (the ABI carries them): never renumber.
    pub enum GripperCommand {
        /// No request (pick disabled, or no target).
        None = 0,
        /// Open to gripper_width_m at gripper_speed_m_s.
        Open = 1,
        /// Grasp: close at gripper_speed_m_s with gripper_force_n.
        Close = 2,
    }
}

crate::declare::declared_struct! {
    $ for_each_gripper_state_field;
    /// What the caller reports about the gripper.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct GripperState {
        /// Controller clock, as the targets' stamps.
        pub stamp_s: f64,
        /// Measured opening between the fingers.
        pub width_m: f64,
        /// The fingers are still moving (closing or opening not finished).
        pub moving: bool,
        /// The gripper's own judgement: an object is held between the fingers under force.
        pub holding: bool,
    }
}

impl GripperState {
    /// Rejects a stamp outside the controller's clock range (the same check as a cycle's
    /// `t_s` and a target's stamp), a non-finite width and a width outside
    /// `[0, MAX_POSITION_M]`.
    pub fn check(&self) -> Result<(), Error> {
        crate::error::check_time("gripper stamp_s", "gripper stamp_s beyond ±MAX_TIME_S (1e10 s)", self.stamp_s)?;
        crate::error::check_finite("gripper width_m", &[self.width_m])?;
        if !(0.0..=crate::spatial::MAX_POSITION_M).contains(&self.width_m) {
            return Err(Error::OutOfRange { what: "gripper width_m", value: self.width_m });
        }
        Ok(())
    }
}

/// The largest external force a report may carry (far beyond what a Panda measures).
pub const MAX_EXTERNAL_FORCE_N: f64 = 1e4;

crate::declare::declared_struct! {
    $ for_each_external_force_field;
    /// What the caller reports about the external force on the tool: the force the environment
    /// exerts on the robot, at the tool, in the base frame (libfranka's `O_F_ext_hat_K` is the
    /// force the robot exerts, the opposite sign: franka_ros' `F_ext` negated).
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct ExternalForce {
        /// Controller clock, as the targets' stamps.
        pub stamp_s: f64,
        /// The force the environment exerts on the robot at the tool (base frame; franka_ros'
        /// `F_ext`, libfranka's `O_F_ext_hat_K`, is the force the robot exerts: negate it).
        pub base_force_n: Vector3<f64>,
    }
}

impl ExternalForce {
    /// Rejects a stamp outside the controller's clock range, a non-finite force and a
    /// component beyond [`MAX_EXTERNAL_FORCE_N`].
    pub fn check(&self) -> Result<(), Error> {
        crate::error::check_time("force stamp_s", "force stamp_s beyond ±MAX_TIME_S (1e10 s)", self.stamp_s)?;
        crate::error::check_finite("base_force_n", self.base_force_n.as_slice())?;
        if let Some(&v) = self.base_force_n.iter().find(|v| v.abs() > MAX_EXTERNAL_FORCE_N) {
            return Err(Error::OutOfRange { what: "base_force_n beyond ±MAX_EXTERNAL_FORCE_N (1e4 N)", value: v });
        }
        Ok(())
    }
}

crate::declare::declared_struct! {
    $ for_each_gripper_request_field;
    /// The gripper command of a cycle, as the planner output carries it.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct GripperRequest {
        /// What the gripper should do.
        pub command: GripperCommand,
        /// Opening for Open, the expected object width for Close.
        pub width_m: f64,
        /// Speed of the opening between the fingers (the width's rate, franka_gripper's Move and
        /// Grasp `speed`: each finger moves at half of it).
        pub speed_m_s: f64,
        /// Grasp force for Close.
        pub force_n: f64,
    }
}

impl Default for GripperRequest {
    fn default() -> Self {
        Self { command: GripperCommand::None, width_m: 0.0, speed_m_s: 0.0, force_n: 0.0 }
    }
}
