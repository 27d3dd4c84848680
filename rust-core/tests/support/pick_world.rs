//! A kinematic pick world for the pick phases' tests: an ideal arm (follows the setpoint),
//! an object on a belt, perceived every planner cycle, and a two-finger hand that closes at
//! a speed and holds the object when it is centred within the opening, else closes empty.

use nalgebra::Vector3;
use reactive_grasp::controller::{BASE_FRAME, Controller, ControllerConfig, PlannerInput, PlannerOutput};
use reactive_grasp::kinematics::tool_pose;
use reactive_grasp::model::{PANDA_Q_READY_RAD, panda};
use reactive_grasp::pick::{ExternalForce, GripperCommand, GripperState};
use reactive_grasp::regulation::NoObstacles;

/// Planner period.
pub const DT_S: f64 = 1.0 / 60.0;
/// Tool pointing down (tool z = −base z): the approach axis is straight down.
pub const DOWN: [f64; 4] = [1.0, 0.0, 0.0, 0.0];

/// The world of one pick.
pub struct PickWorld {
    pub controller: Controller<7>,
    pub q: [f64; 7],
    pub qd: [f64; 7],
    pub t_s: f64,
    /// Object (grasp pose) position and belt velocity.
    pub object_m: Vector3<f64>,
    pub belt_m_s: Vector3<f64>,
    /// The object is there (false: every closure is empty).
    pub present: bool,
    /// The object is in the hand (moves with the tool).
    pub held: bool,
    pub width_m: f64,
    pub object_width_m: f64,
    /// The belt's (the holder's) acceleration.
    pub belt_accel_m_s2: Vector3<f64>,
    /// Contact stiffness between the hand and the object's holder (0: no force reports):
    /// from the fingers' arrival on the object until `settle_s` later (the gripper's stall
    /// detection) the holder keeps moving the object and the tool feels `−k·Δ`, `Δ` its
    /// displacement relative to the object since the arrival.
    pub contact_k_n_m: f64,
    pub settle_s: f64,
    /// (time of arrival, tool − object then), during the contact window.
    pub contact: Option<(f64, Vector3<f64>)>,
    /// The force on the tool reported this cycle.
    pub force_n: Vector3<f64>,
    /// A broken hand: the fingers stay where they are and the reports say `moving` = this.
    pub stuck: Option<bool>,
    /// The camera does not see the object (the hand hides it).
    pub hidden: bool,
    /// Perceive every this many planner cycles (1: every cycle).
    pub perception_every: usize,
    /// Planner cycles so far.
    pub cycles: usize,
    /// Added to every force report (the robot's estimate's offset); with a nonzero offset the
    /// force is reported every cycle.
    pub force_offset_n: Vector3<f64>,
}

impl PickWorld {
    /// The object 20 cm ahead of the ready pose's tool, on a belt moving along +y.
    pub fn new(config: ControllerConfig, belt_m_s: f64) -> Self {
        let q = PANDA_Q_READY_RAD;
        let tool = tool_pose(&panda(), &q).translation_m;
        Self {
            controller: Controller::new(panda(), config).unwrap(),
            q,
            qd: [0.0; 7],
            t_s: 0.0,
            object_m: tool + Vector3::new(0.1, -0.15, -0.2),
            belt_m_s: Vector3::new(0.0, belt_m_s, 0.0),
            present: true,
            held: false,
            width_m: config.gripper_width_m,
            object_width_m: 0.05,
            belt_accel_m_s2: Vector3::zeros(),
            contact_k_n_m: 0.0,
            settle_s: 0.0,
            contact: None,
            force_n: Vector3::zeros(),
            stuck: None,
            hidden: false,
            perception_every: 1,
            cycles: 0,
            force_offset_n: Vector3::zeros(),
        }
    }

    /// The tool position at the current joint state.
    pub fn tool_m(&self) -> Vector3<f64> {
        tool_pose(self.controller.model(), &self.q).translation_m
    }

    /// One planner cycle: perceive, plan, move the arm, move the hand, report the hand.
    pub fn step(&mut self, out: &mut PlannerOutput<7>) {
        let p = self.object_m;
        if !self.hidden && self.cycles % self.perception_every == 0 {
            self.controller.set_target_pose(self.t_s, BASE_FRAME, [p.x, p.y, p.z], DOWN).unwrap();
        }
        self.cycles += 1;
        let input = PlannerInput::measured(self.t_s, self.q, Some(self.qd));
        self.controller.update(&input, &mut NoObstacles, out).unwrap();
        let before = self.tool_m();
        for i in 0..7 {
            self.qd[i] = out.qd_setpoint_rad_s[i];
            self.q[i] += self.qd[i] * DT_S;
        }
        let tool_moved = self.tool_m() - before;
        self.t_s += DT_S;
        if self.held {
            self.object_m += tool_moved;
        } else {
            self.object_m += self.belt_m_s * DT_S;
            self.belt_m_s += self.belt_accel_m_s2 * DT_S;
        }
        self.hand(out.gripper.command, out.gripper.speed_m_s);
        if self.contact_k_n_m > 0.0 || self.force_offset_n != Vector3::zeros() {
            self.force_n = match self.contact {
                Some((_, d0)) if self.contact_k_n_m > 0.0 => -(self.tool_m() - self.object_m - d0) * self.contact_k_n_m,
                _ => Vector3::zeros(),
            };
            let f = ExternalForce { stamp_s: self.t_s, base_force_n: self.force_n + self.force_offset_n };
            self.controller.set_external_force(&f).unwrap();
        }
    }

    /// The hand: fingers move at `speed`; closing stops on the object if it lies between the
    /// fingers (its centre within the free play of the opening), else at zero.
    fn hand(&mut self, command: GripperCommand, speed_m_s: f64) {
        if let Some(moving) = self.stuck {
            let state = GripperState { stamp_s: self.t_s, width_m: self.width_m, moving, holding: false };
            self.controller.set_gripper_state(&state).unwrap();
            return;
        }
        let open = self.controller.config().gripper_width_m;
        let d = self.tool_m() - self.object_m;
        let between = self.present && d.norm() < 0.5 * (open - self.object_width_m) + 1e-3;
        let (target, moving) = match command {
            GripperCommand::Close if between || self.held => (self.object_width_m, true),
            GripperCommand::Close => (0.0, true),
            GripperCommand::Open => (open, true),
            GripperCommand::None => (self.width_m, false),
        };
        let step = speed_m_s * DT_S;
        self.width_m += (target - self.width_m).clamp(-step, step);
        let arrived = (self.width_m - target).abs() < 1e-12;
        if command == GripperCommand::Open {
            self.held = false;
        } else if command == GripperCommand::Close && arrived && target > 0.0 && !self.held {
            let since = *self.contact.get_or_insert((self.t_s, self.tool_m() - self.object_m));
            if self.t_s - since.0 >= self.settle_s {
                self.held = true;
                self.contact = None;
            }
        }
        let arrived = arrived && (self.held || command != GripperCommand::Close || target == 0.0);
        let state =
            GripperState { stamp_s: self.t_s, width_m: self.width_m, moving: moving && !arrived, holding: self.held };
        self.controller.set_gripper_state(&state).unwrap();
    }
}
