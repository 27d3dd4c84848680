//! What a planner cycle reports besides its setpoint: the phase, why the command is (ramping)
//! to zero, and the flags of what limited it. Below the controller and the pick supervisor,
//! which both speak it.

crate::ffi::abi_enum! {
    /// Controller phase in `rg_planner_output.phase`. Values are part of the C ABI: never renumber.
    pub enum Phase as rg_phase {
        /// No target yet.
        Idle = 0 as RG_PHASE_IDLE,
        /// Moving along the line toward the target.
        Approaching = 1 as RG_PHASE_APPROACHING,
        /// Within the grasp tolerances (latched); the tool keeps tracking the target.
        GraspReady = 2 as RG_PHASE_GRASP_READY,
        /// Commanding a smooth stop (the stop reason says why).
        Stopping = 3 as RG_PHASE_STOPPING,
        /// Pick: at the pre-grasp and moving with the object, descending along the approach axis.
        Descending = 4 as RG_PHASE_DESCENDING,
        /// Pick: the grasp event fired, the gripper is commanded closed; the tool follows the object across the approach axis and holds still along it.
        Closing = 5 as RG_PHASE_CLOSING,
        /// Pick: the gripper reports holding; lifting along the lift direction by the lift height.
        Lifting = 6 as RG_PHASE_LIFTING,
        /// Pick: lifted and holding; zero command (ramped), the object in the hand.
        Done = 7 as RG_PHASE_DONE,
        /// Pick: empty closure, slip or a closure without a settled gripper report; the gripper commanded open, backing off to the pre-grasp, then approaching again (a new attempt).
        Retreating = 8 as RG_PHASE_RETREATING,
        /// Pick: ended without the object, the stop reason says why (attempts exhausted, or a phase outlasted its time bound); smooth stop, gripper open (closed after a lift that timed out: it may hold the object).
        Failed = 9 as RG_PHASE_FAILED,
    }
}

// Not derived: abi_enum! takes no `#[default]` on a variant.
#[allow(clippy::derivable_impls)]
impl Default for Phase {
    fn default() -> Self {
        Phase::Idle
    }
}

crate::ffi::abi_enum! {
    /// Why the command is (ramping) to zero, in `rg_planner_output.stop_reason`. Values are
    /// part of the C ABI: never renumber.
    pub enum StopReason as rg_stop_reason {
        /// Not stopping.
        None = 0 as RG_STOP_NONE,
        /// No target has been set (or it was cleared).
        NoTarget = 1 as RG_STOP_NO_TARGET,
        /// The target is older than `target_timeout_s`.
        TargetStale = 2 as RG_STOP_TARGET_STALE,
        /// An obstacle within `d_min_m` of the path stopped the advance (Eq. 25).
        ObstacleOnPath = 3 as RG_STOP_OBSTACLE_ON_PATH,
        /// The clearance query failed: treated as blocked at the tool.
        ClearanceQueryFailed = 4 as RG_STOP_CLEARANCE_QUERY_FAILED,
        /// A stop was requested (until resumed).
        StopRequested = 5 as RG_STOP_REQUESTED,
        /// The pick finished: the arm holds the object.
        PickDone = 6 as RG_STOP_PICK_DONE,
        /// The pick's attempts are exhausted (each ended in an empty closure or a slip).
        PickFailed = 7 as RG_STOP_PICK_FAILED,
        /// The pick failed: the gripper did not report the commanded opening within `gripper_timeout_s` (approaching or retreating), or the last attempt's closure had no settled report within it.
        PickGripperTimeout = 8 as RG_STOP_PICK_GRIPPER_TIMEOUT,
        /// The pick failed: an attempt did not reach the pre-grasp (matched to the object, gripper open) within `pick_approach_timeout_s`.
        PickApproachTimeout = 9 as RG_STOP_PICK_APPROACH_TIMEOUT,
        /// The pick failed: the descent did not meet the grasp tolerances within `pick_descent_timeout_s`.
        PickDescentTimeout = 10 as RG_STOP_PICK_DESCENT_TIMEOUT,
        /// The pick failed: the lift did not arrive within `pick_lift_timeout_s` (the gripper stays closed).
        PickLiftTimeout = 11 as RG_STOP_PICK_LIFT_TIMEOUT,
        /// The pick failed: the retreat did not reach the pre-grasp within `pick_retreat_timeout_s`.
        PickRetreatTimeout = 12 as RG_STOP_PICK_RETREAT_TIMEOUT,
    }
}

// Not derived: abi_enum! takes no `#[default]` on a variant.
#[allow(clippy::derivable_impls)]
impl Default for StopReason {
    fn default() -> Self {
        StopReason::None
    }
}

/// Bits of [`crate::controller::PlannerOutput::flags`]. Values are part of the C ABI.
pub mod flags {
    /// The desired joint velocity exceeded a joint's limit and was scaled down.
    pub const JOINT_VELOCITY_SATURATED: u32 = 1;
    /// The setpoint change was limited to what one transition can do.
    pub const STEP_LIMITED: u32 = 2;
    /// A joint is braking before its position limit.
    pub const POSITION_BRAKING: u32 = 4;
    /// The target is beyond the arm's reach: the motion saturates toward it.
    pub const OUT_OF_REACH: u32 = 8;
    /// The pseudo-inverse is damped (near a singularity).
    pub const NEAR_SINGULARITY: u32 = 16;
    /// The local fit was degenerate; the straight line direction was used.
    pub const FIT_FALLBACK: u32 = 32;
    /// The Cartesian speed cap was active.
    pub const CARTESIAN_SPEED_CAPPED: u32 = 64;
}
