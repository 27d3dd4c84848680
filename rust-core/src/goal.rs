//! What the tracker follows in one cycle: a goal pose and how to advance to it.
//!
//! The paper's controller (§3) tracks the predicted grasp pose with its own advance. A
//! supervisor above it (the pick, [`crate::pick`]) chooses another goal per phase and, in the
//! phases that move relative to the object, the tool's translational velocity itself; the
//! control law still resolves that motion into joint velocities (orientation, limits,
//! resolution), so every law runs under the same supervisor.

use nalgebra::Vector3;

use crate::spatial::Transform;

/// How the tool's translation advances toward the goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GoalAdvance {
    /// The law's own advance (ours: α from the PI along the line, §3.5/§5).
    Law,
    /// The law's own advance plus the goal's velocity it does not already pass on: the goal
    /// moves with an object that the line law alone (`I·S`, capped at α_max) catches up with
    /// slowly. For ours the PI integral's part across the line and, outside the integral zone,
    /// the estimated object velocity; the baselines' direct servo passes the integral in full.
    LawWithObjectVelocity,
    /// The supervisor's velocity for the tool (base frame): the law's advance is replaced.
    Servo(Vector3<f64>),
}

/// The tracker's goal in one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackGoal {
    /// The pose to track (base frame).
    pub base_T_goal: Transform,
    /// How the translation advances.
    pub advance: GoalAdvance,
    /// Whether the virtual orientation (§4, parameter `virtual_orientation`) may replace the
    /// goal's orientation far from it (only on the way to the object: pointed along a lift it
    /// would turn a gripped object over).
    pub virtual_orientation: bool,
}

impl TrackGoal {
    /// The paper's goal: the predicted grasp pose with the law's own advance.
    pub fn paper(base_T_grasp: Transform) -> Self {
        Self { base_T_goal: base_T_grasp, advance: GoalAdvance::Law, virtual_orientation: true }
    }
}

/// What the tracker reports back to the supervisor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracked {
    /// Why the tracker slowed the command to zero, if it did.
    pub stop_reason: crate::cycle::StopReason,
    /// The motion ran at full speed (no obstacle slowing it, speed scale above zero): an
    /// integral may learn from this cycle's error (conditional anti-windup).
    pub unslowed: bool,
}
