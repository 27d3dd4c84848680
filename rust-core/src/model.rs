//! Robot model: a serial chain built from joint descriptions exactly as walking a URDF
//! with urdfdom yields them (type, origin xyz + rpy relative to the parent, axis,
//! limits). The model is constant after construction (Pinocchio's model/data split);
//! all per-call scratch lives in [`crate::kinematics::KinematicsData`].

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::error::{Error, check_finite};
use crate::spatial::{MAX_POSITION_M, Transform, check_position};

/// How far a measured joint position may lie outside the model's range `[q_min, q_max]`
/// (rad, or m for a prismatic joint) before it is rejected: a robot that brakes at its limit
/// can be measured slightly beyond it; more than this is a wrong joint order, unit or sensor.
pub const Q_RANGE_TOLERANCE: f64 = 0.1;
/// Largest |q| accepted for a joint without position limits (continuous), in rad (~160 turns).
pub const MAX_UNLIMITED_Q_RAD: f64 = 1000.0;
/// A measured joint velocity may exceed the joint's velocity limit by at most this factor
/// (beyond it the value is not a velocity the arm can have).
pub const MEASURED_VELOCITY_FACTOR: f64 = 2.0;
/// Largest |q_min|, |q_max| of a revolute joint, in rad (as a joint without limits).
pub const MAX_JOINT_RANGE_RAD: f64 = MAX_UNLIMITED_Q_RAD;
/// Largest velocity limit of a model (rad/s or m/s), about ten times the fastest industrial
/// joints: beyond it a limit is a wrong unit or a placeholder such as DBL_MAX, whose squares and
/// braking distances overflow the stream's arithmetic. Every limit is at least [`MIN_JOINT_LIMIT`].
pub const MAX_JOINT_VELOCITY: f64 = 100.0;
/// Largest acceleration limit (rad/s² or m/s²).
pub const MAX_JOINT_ACCELERATION: f64 = 1e4;
/// Largest jerk limit (rad/s³ or m/s³).
pub const MAX_JOINT_JERK: f64 = 1e7;
/// Smallest velocity, acceleration and jerk limit: below it a joint cannot move in any useful
/// time (and its step budgets would underflow toward zero).
pub const MIN_JOINT_LIMIT: f64 = 1e-3;

crate::value_enum::value_enum! {
    /// Joint type of a joint description. Values are stable (the ABI carries them): never renumber.
    pub enum JointKind {
        /// Rotation about the axis, within position limits.
        Revolute = 0,
        /// Translation along the axis.
        Prismatic = 1,
        /// No motion: folded into the chain.
        Fixed = 2,
        /// Revolute without position limits.
        Continuous = 3,
    }
}

impl JointKind {
    fn is_actuated(self) -> bool {
        !matches!(self, JointKind::Fixed)
    }
}

crate::declare::declared_struct! {
    $ for_each_joint_desc_field;
    /// One joint as a URDF describes it, plus the acceleration and jerk limits that a URDF
    /// does not carry (they come from configuration, e.g. `franka_limits.md`).
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct JointDesc {
        /// Revolute, prismatic, fixed or continuous.
        pub kind: JointKind,
        /// `parent_T_joint` translation.
        pub origin_xyz_m: [f64; 3],
        /// `parent_T_joint` rotation, URDF roll-pitch-yaw.
        pub origin_rpy_rad: [f64; 3],
        /// Motion axis in the joint frame (need not be normalised; must be non-zero).
        pub axis: [f64; 3],
        /// Lower position limit (rad or m; ignored for fixed and continuous joints).
        pub q_min: f64,
        /// Upper position limit.
        pub q_max: f64,
        /// Velocity limit (rad/s or m/s).
        pub qd_max: f64,
        /// Acceleration limit (rad/s² or m/s²).
        pub qdd_max: f64,
        /// Jerk limit (rad/s³ or m/s³).
        pub qddd_max: f64,
    }
}

impl JointDesc {
    /// A fixed joint (no motion, no limits) at this origin.
    pub fn fixed(origin_xyz_m: [f64; 3], origin_rpy_rad: [f64; 3]) -> Self {
        Self {
            kind: JointKind::Fixed,
            origin_xyz_m,
            origin_rpy_rad,
            axis: [0.0, 0.0, 1.0],
            q_min: 0.0,
            q_max: 0.0,
            qd_max: 0.0,
            qdd_max: 0.0,
            qddd_max: 0.0,
        }
    }
}

crate::declare::declared_struct! {
    $ for_each_joint_limits_field;
    /// Per-joint limits of the actuated joints, in the robot's own units.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct JointLimits<const N: usize> {
        /// Lower position limits.
        pub q_min_rad: [f64; N],
        /// Upper position limits.
        pub q_max_rad: [f64; N],
        /// Velocity limits.
        pub qd_max_rad_s: [f64; N],
        /// Acceleration limits.
        pub qdd_max_rad_s2: [f64; N],
        /// Jerk limits.
        pub qddd_max_rad_s3: [f64; N],
    }
}

impl<const N: usize> JointLimits<N> {
    /// Checks joint positions an input claims the arm has: finite, and within each joint's
    /// range widened by [`Q_RANGE_TOLERANCE`] (within ±[`MAX_UNLIMITED_Q_RAD`] for a joint
    /// without limits).
    pub fn check_positions(&self, what: &'static str, q: &[f64; N]) -> Result<(), Error> {
        // Every cycle: one branch-free pass (inside the finite accepted range implies finite);
        // the checks in their order, for the error, only when it fails.
        let mut inside = true;
        for i in 0..N {
            let (lo, hi) = self.accepted_position_range(i);
            inside &= (lo..=hi).contains(&q[i]);
        }
        if inside { Ok(()) } else { self.position_error(what, q) }
    }

    /// Joint `i`'s accepted positions (see [`Self::check_positions`]).
    #[inline(always)]
    fn accepted_position_range(&self, i: usize) -> (f64, f64) {
        if self.q_min_rad[i].is_finite() && self.q_max_rad[i].is_finite() {
            (self.q_min_rad[i] - Q_RANGE_TOLERANCE, self.q_max_rad[i] + Q_RANGE_TOLERANCE)
        } else {
            (-MAX_UNLIMITED_Q_RAD, MAX_UNLIMITED_Q_RAD)
        }
    }

    /// The error [`Self::check_positions`] reports for `q`: the first non-finite value, else
    /// the first joint outside its accepted range (`Ok` if there is none).
    #[cold]
    fn position_error(&self, what: &'static str, q: &[f64; N]) -> Result<(), Error> {
        check_finite(what, q)?;
        for i in 0..N {
            let limited = self.q_min_rad[i].is_finite() && self.q_max_rad[i].is_finite();
            let (lo, hi) = self.accepted_position_range(i);
            if !(lo..=hi).contains(&q[i]) {
                // The joint's own limits in the message (the tolerance said in words): the
                // widened ends would print as rounding noise (2.8973 + 0.1 = 2.9973000000000001).
                return Err(if limited {
                    Error::OutsideRange {
                        what,
                        index: Some(i),
                        value: q[i],
                        min: self.q_min_rad[i],
                        max: self.q_max_rad[i],
                        note: "rad (the joint's limits; accepted up to Q_RANGE_TOLERANCE = 0.1 beyond them)",
                    }
                } else {
                    Error::OutsideRange {
                        what,
                        index: Some(i),
                        value: q[i],
                        min: lo,
                        max: hi,
                        note: "rad (MAX_UNLIMITED_Q_RAD, a joint without limits)",
                    }
                });
            }
        }
        Ok(())
    }

    /// Checks joint velocities an input claims the arm has: finite, and within
    /// [`MEASURED_VELOCITY_FACTOR`] × each joint's velocity limit.
    pub fn check_velocities(&self, what: &'static str, qd: &[f64; N]) -> Result<(), Error> {
        check_finite(what, qd)?;
        for i in 0..N {
            let bound = MEASURED_VELOCITY_FACTOR * self.qd_max_rad_s[i];
            if qd[i].abs() > bound {
                return Err(Error::OutsideRange {
                    what,
                    index: Some(i),
                    value: qd[i],
                    min: -bound,
                    max: bound,
                    note: "rad/s (MEASURED_VELOCITY_FACTOR = 2 times the joint's velocity limit)",
                });
            }
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ChainJoint {
    /// Transform from the previous actuated joint's moving frame to this joint's frame
    /// (fixed joints in between folded in), both frames turned so that their motion axis is
    /// the local z axis: the joint's own motion is then a rotation about z or a translation
    /// along it (Pinocchio's RevoluteZ), which costs a quarter of a general axis's product.
    pub origin: Transform,
    /// The form of `origin.rotation`, for the kinematics to skip the products by its exact
    /// zeros and ones.
    pub rotation: OriginRotation,
    pub prismatic: bool,
}

/// The form of a chain joint's origin rotation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum OriginRotation {
    /// Exactly the identity.
    Identity,
    /// A rotation about the local x axis: first row and column exactly `(1, 0, 0)` (the
    /// Panda's, whose URDF origins are rolls of ±π/2), so `R · origin` leaves the first
    /// column of `R` as it is.
    AboutX,
    /// Any other rotation.
    General,
}

impl OriginRotation {
    fn of(r: &Matrix3<f64>) -> Self {
        if *r == Matrix3::identity() {
            Self::Identity
        } else if r[(0, 0)] == 1.0 && [r[(0, 1)], r[(0, 2)], r[(1, 0)], r[(2, 0)]] == [0.0; 4] {
            Self::AboutX
        } else {
            Self::General
        }
    }
}

/// A rotation taking the local z axis onto the unit `axis`: the identity for z itself (the
/// Panda's joints, so their chain stays exactly the URDF's numbers), a half turn about x for
/// -z, the shortest rotation otherwise.
fn z_onto(axis: &Vector3<f64>) -> Matrix3<f64> {
    let z = Vector3::z();
    if *axis == z {
        return Matrix3::identity();
    }
    if *axis == -z {
        return Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
    }
    match Rotation3::rotation_between(&z, axis) {
        Some(r) => r.into_inner(),
        // Antiparallel within rounding: a half turn about x.
        None => Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)),
    }
}

/// A constant serial-chain model with `N` actuated joints.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel<const N: usize> {
    pub(crate) joints: [ChainJoint; N],
    /// From the last actuated joint's moving frame (turned as in [`ChainJoint`]) to the flange
    /// (trailing fixed joints).
    pub(crate) last_T_flange: Transform,
    /// From the flange to the tool frame (configurable tool offset).
    pub(crate) flange_T_tool: Transform,
    /// `last_T_flange · flange_T_tool`, kept with them so that kinematics does not compose it
    /// each call.
    pub(crate) last_T_tool: Transform,
    /// [`Self::reach_bound_m`], kept with the chain and the tool it is computed from (the
    /// planner reads it every cycle).
    reach_bound_m: f64,
    /// Limits of the actuated joints.
    pub limits: JointLimits<N>,
}

impl<const N: usize> RobotModel<N> {
    /// Builds the chain from joints ordered base → tip. Fixed joints are folded into the
    /// next actuated joint's origin (or into the flange when they trail the last one).
    /// The number of actuated joints must equal `N`.
    pub fn from_joints(joints: &[JointDesc]) -> Result<Self, Error> {
        let actuated = joints.iter().filter(|j| j.kind.is_actuated()).count();
        if actuated != N {
            return Err(Error::InvalidModel {
                what: "number of actuated joints differs from the model's DoF",
                joint: actuated,
            });
        }
        let mut chain =
            [ChainJoint { origin: Transform::identity(), rotation: OriginRotation::Identity, prismatic: false }; N];
        // The previous actuated joint's turn (z_onto of its axis), undone on the next origin.
        let mut prev_turn = Matrix3::identity();
        let mut limits = JointLimits {
            q_min_rad: [0.0; N],
            q_max_rad: [0.0; N],
            qd_max_rad_s: [0.0; N],
            qdd_max_rad_s2: [0.0; N],
            qddd_max_rad_s3: [0.0; N],
        };
        let mut pending = Transform::identity();
        let mut k = 0;
        for (i, j) in joints.iter().enumerate() {
            check_finite("joint origin_xyz_m", &j.origin_xyz_m)
                .map_err(|_| Error::InvalidModel { what: "non-finite origin", joint: i })?;
            check_position("joint origin_xyz_m", &j.origin_xyz_m).map_err(|_| Error::InvalidModel {
                what: "origin farther than MAX_POSITION_M (10 m) from the parent frame",
                joint: i,
            })?;
            check_finite("joint origin_rpy_rad", &j.origin_rpy_rad)
                .map_err(|_| Error::InvalidModel { what: "non-finite origin", joint: i })?;
            let origin = pending.compose(&Transform::from_xyz_rpy(j.origin_xyz_m, j.origin_rpy_rad));
            if !j.kind.is_actuated() {
                pending = origin;
                continue;
            }
            let axis = Vector3::from(j.axis);
            if !axis.iter().all(|v| v.is_finite()) || axis.norm() < 1e-9 {
                return Err(Error::InvalidModel { what: "axis is zero or non-finite", joint: i });
            }
            let (q_min, q_max) = if j.kind == JointKind::Continuous {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                if !(j.q_min.is_finite() && j.q_max.is_finite() && j.q_min < j.q_max) {
                    return Err(Error::InvalidModel {
                        what: "position limits must be finite with q_min < q_max",
                        joint: i,
                    });
                }
                if j.kind == JointKind::Prismatic && (j.q_min.abs() > MAX_POSITION_M || j.q_max.abs() > MAX_POSITION_M)
                {
                    return Err(Error::InvalidModel {
                        what: "prismatic position limits beyond MAX_POSITION_M (10 m)",
                        joint: i,
                    });
                }
                if j.kind == JointKind::Revolute
                    && (j.q_min.abs() > MAX_JOINT_RANGE_RAD || j.q_max.abs() > MAX_JOINT_RANGE_RAD)
                {
                    return Err(Error::InvalidModel {
                        what: "revolute position limits beyond MAX_JOINT_RANGE_RAD (1000 rad)",
                        joint: i,
                    });
                }
                (j.q_min, j.q_max)
            };
            let bounds = [
                (j.qd_max, MAX_JOINT_VELOCITY, "qd_max must be finite, in [1e-3, 100] (MAX_JOINT_VELOCITY)"),
                (j.qdd_max, MAX_JOINT_ACCELERATION, "qdd_max must be finite, in [1e-3, 1e4] (MAX_JOINT_ACCELERATION)"),
                (j.qddd_max, MAX_JOINT_JERK, "qddd_max must be finite, in [1e-3, 1e7] (MAX_JOINT_JERK)"),
            ];
            for (v, max, what) in bounds {
                // NaN fails the range test too.
                if !(MIN_JOINT_LIMIT..=max).contains(&v) {
                    return Err(Error::InvalidModel { what, joint: i });
                }
            }
            let turn = z_onto(&axis.normalize());
            let origin = Transform::new(
                prev_turn.transpose() * origin.rotation * turn,
                prev_turn.transpose() * origin.translation_m,
            );
            chain[k] = ChainJoint {
                origin,
                rotation: OriginRotation::of(&origin.rotation),
                prismatic: j.kind == JointKind::Prismatic,
            };
            prev_turn = turn;
            limits.q_min_rad[k] = q_min;
            limits.q_max_rad[k] = q_max;
            limits.qd_max_rad_s[k] = j.qd_max;
            limits.qdd_max_rad_s2[k] = j.qdd_max;
            limits.qddd_max_rad_s3[k] = j.qddd_max;
            pending = Transform::identity();
            k += 1;
        }
        let last_T_flange =
            Transform::new(prev_turn.transpose() * pending.rotation, prev_turn.transpose() * pending.translation_m);
        let mut model = Self {
            joints: chain,
            last_T_flange,
            flange_T_tool: Transform::identity(),
            last_T_tool: last_T_flange,
            reach_bound_m: 0.0,
            limits,
        };
        model.reach_bound_m = model.compute_reach_bound_m();
        Ok(model)
    }

    /// Replaces the flange → tool offset (e.g. a different gripper or grasp depth). Its
    /// translation must be within [`MAX_POSITION_M`] ([`Transform::from_position_quaternion`]
    /// checks that; [`crate::controller::Controller::new`] checks the model again).
    pub fn with_tool(mut self, flange_T_tool: Transform) -> Self {
        self.flange_T_tool = flange_T_tool;
        self.last_T_tool = self.last_T_flange.compose(&flange_T_tool);
        self.reach_bound_m = self.compute_reach_bound_m();
        self
    }

    /// The tool offset from the flange.
    pub fn flange_T_tool(&self) -> &Transform {
        &self.flange_T_tool
    }

    /// Largest distance the tool can be from the first joint's origin: an upper bound
    /// on reach used to report unreachable targets.
    pub fn reach_bound_m(&self) -> f64 {
        self.reach_bound_m
    }

    /// [`Self::reach_bound_m`] from the chain and the tool.
    fn compute_reach_bound_m(&self) -> f64 {
        let mut total = 0.0;
        for j in self.joints.iter().skip(1) {
            total += j.origin.translation_m.norm();
        }
        total + self.last_T_flange.translation_m.norm() + self.flange_T_tool.translation_m.norm()
    }

    pub(crate) fn first_joint_origin_m(&self) -> Vector3<f64> {
        self.joints[0].origin.translation_m
    }
}

/// Franka Panda joint names, base → tip.
pub const PANDA_JOINT_NAMES: [&str; 7] =
    ["panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4", "panda_joint5", "panda_joint6", "panda_joint7"];

/// The Panda "ready" configuration used by franka_ros as home.
pub const PANDA_Q_READY_RAD: [f64; 7] = [
    0.0,
    -core::f64::consts::FRAC_PI_4,
    0.0,
    -3.0 * core::f64::consts::FRAC_PI_4,
    0.0,
    core::f64::consts::FRAC_PI_2,
    core::f64::consts::FRAC_PI_4,
];

/// The joint list of `panda.urdf` from `panda_link0` to `panda_hand_tcp` (finger joints
/// excluded), with the limits of the Franka Control Interface specification
/// (`franka_limits.md`).
pub fn panda_joints() -> [JointDesc; 10] {
    use core::f64::consts::FRAC_PI_2 as H;
    const QMIN: [f64; 7] = [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973];
    const QMAX: [f64; 7] = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973];
    const QD: [f64; 7] = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61];
    const QDD: [f64; 7] = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0];
    const QDDD: [f64; 7] = [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0];
    const XYZ: [[f64; 3]; 7] = [
        [0.0, 0.0, 0.333],
        [0.0, 0.0, 0.0],
        [0.0, -0.316, 0.0],
        [0.0825, 0.0, 0.0],
        [-0.0825, 0.384, 0.0],
        [0.0, 0.0, 0.0],
        [0.088, 0.0, 0.0],
    ];
    const RPY: [[f64; 3]; 7] =
        [[0.0, 0.0, 0.0], [-H, 0.0, 0.0], [H, 0.0, 0.0], [H, 0.0, 0.0], [-H, 0.0, 0.0], [H, 0.0, 0.0], [H, 0.0, 0.0]];
    let rev = |i: usize| JointDesc {
        kind: JointKind::Revolute,
        origin_xyz_m: XYZ[i],
        origin_rpy_rad: RPY[i],
        axis: [0.0, 0.0, 1.0],
        q_min: QMIN[i],
        q_max: QMAX[i],
        qd_max: QD[i],
        qdd_max: QDD[i],
        qddd_max: QDDD[i],
    };
    [
        rev(0),
        rev(1),
        rev(2),
        rev(3),
        rev(4),
        rev(5),
        rev(6),
        // panda_joint8 (flange), panda_hand_joint, panda_hand_tcp_joint
        JointDesc::fixed([0.0, 0.0, 0.107], [0.0; 3]),
        JointDesc::fixed([0.0; 3], [0.0, 0.0, -core::f64::consts::FRAC_PI_4]),
        JointDesc::fixed([0.0, 0.0, 0.1034], [0.0; 3]),
    ]
}

/// Built-in Panda: base `panda_link0`, tool `panda_hand_tcp`.
pub fn panda() -> RobotModel<7> {
    RobotModel::from_joints(&panda_joints()).expect("built-in Panda description is valid")
}

/// Built-in Panda with the tool at the flange (`panda_link8`).
pub fn panda_flange() -> RobotModel<7> {
    RobotModel::from_joints(&panda_joints()[..8]).expect("built-in Panda description is valid")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{KinematicsData, forward_kinematics};

    /// The kept bound follows the tool, and bounds the tool's distance from the first joint's
    /// origin over the joint range.
    #[test]
    fn reach_bound_follows_the_tool_and_bounds_the_reach() {
        let bare = panda();
        let tool = Transform::new(nalgebra::Matrix3::identity(), Vector3::new(0.0, 0.0, 0.3));
        let tooled = panda().with_tool(tool);
        assert_eq!(bare.reach_bound_m(), bare.compute_reach_bound_m());
        assert_eq!(tooled.reach_bound_m(), tooled.compute_reach_bound_m());
        assert!(tooled.reach_bound_m() > bare.reach_bound_m() + 0.29);
        let mut kin = KinematicsData::new();
        let mut seed = 99u64;
        for _ in 0..200 {
            let q: [f64; 7] = core::array::from_fn(|i| {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
                tooled.limits.q_min_rad[i] + u * (tooled.limits.q_max_rad[i] - tooled.limits.q_min_rad[i])
            });
            forward_kinematics(&tooled, &q, &mut kin);
            let r = (kin.base_T_tool.translation_m - tooled.first_joint_origin_m()).norm();
            assert!(r <= tooled.reach_bound_m(), "reach {r} beyond the bound {}", tooled.reach_bound_m());
        }
    }
}
