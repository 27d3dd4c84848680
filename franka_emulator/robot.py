"""The emulated Panda behind the network protocol: the joint velocity motion generator feeding the joint
impedance controller (physics/franka.py's Panda on physics/scene.py's MuJoCo scene), the robot's checks of
the commanded stream and of the measured state, the collision thresholds and reflex, the external force
estimates (from the contacts, with an offset and noise), and the Franka Hand's commands.

The limits are the robot's (the Franka Control Interface's table, as the robot enforces them), not the
project's: the emulator judges the command stream independently of the library that produced it."""

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from physics import scene
from physics.franka import HAND_KD_NS_M, HAND_KP_N_M, HAND_MAX_FORCE_N, HAND_MAX_WIDTH_M, Panda

from . import protocol as P

DT_S = 0.001
# Franka Control Interface limits (Panda): joint range, velocity, acceleration, jerk.
Q_MIN_RAD = np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
Q_MAX_RAD = np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
QD_MAX_RAD_S = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
QDD_MAX_RAD_S2 = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])
QDDD_MAX_RAD_S3 = np.array([7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0])

# franka_description's hand: flange -> TCP (panda_hand_tcp), what Desk sets as F_T_EE for the Franka Hand.
F_T_EE = np.array([[math.cos(-math.pi / 4), -math.sin(-math.pi / 4), 0, 0],
                   [math.sin(-math.pi / 4), math.cos(-math.pi / 4), 0, 0],
                   [0, 0, 1, 0.1034], [0, 0, 0, 1]])
HAND_MASS_KG = 0.73 + 2 * 0.015

NOISE_BATCH = 1000
# Commands in a row without a RobotCommand before the robot stops with communication_constraints_violation.
MAX_LOST_COMMANDS = 20
# A motion that is finished at this joint speed or more cannot stop within one cycle inside the
# acceleration limit: the robot stops it with a reflex (libfranka: "Motion finished commanded, but the robot
# is still moving!").
FINISH_SPEED_TOL_RAD_S = QDD_MAX_RAD_S2 * DT_S


class StreamCheck:
    """The robot's check of a joint velocity command stream: sampled every 1 ms, acceleration and jerk as
    the first and second finite differences of consecutive commands; the integrated position against the
    joint range. Each violated rule is the error flag the robot raises."""

    def __init__(self):
        self.prev = np.zeros(7)
        self.prev_acc = np.zeros(7)
        self.q_c = np.zeros(7)
        self.detail = ""

    def start(self, q_d, dq_d, ddq_d):
        """The motion starts from the robot's desired state."""
        self.q_c = np.array(q_d, dtype=float)
        self.prev = np.array(dq_d, dtype=float)
        self.prev_acc = np.array(ddq_d, dtype=float)

    def check(self, dq_c):
        """The error names the command `dq_c` violates (empty: accepted, and it becomes the previous)."""
        dq_c = np.asarray(dq_c, dtype=float)
        bad = []
        if not np.all(np.isfinite(dq_c)):
            return ["joint_motion_generator_velocity_limits_violation"]
        acc = (dq_c - self.prev) / DT_S
        jerk = (acc - self.prev_acc) / DT_S
        q_c = self.q_c + dq_c * DT_S
        if np.any(np.abs(dq_c) > QD_MAX_RAD_S):
            bad.append("joint_motion_generator_velocity_limits_violation")
        if np.any(np.abs(acc) > QDD_MAX_RAD_S2):
            bad.append("joint_motion_generator_velocity_discontinuity")
        if np.any(np.abs(jerk) > QDDD_MAX_RAD_S3):
            bad.append("joint_motion_generator_acceleration_discontinuity")
        if np.any(q_c < Q_MIN_RAD) or np.any(q_c > Q_MAX_RAD):
            bad.append("joint_motion_generator_position_limits_violation")
        if not bad:
            self.prev, self.prev_acc, self.q_c = dq_c, acc, q_c
        else:
            j = int(np.argmax(np.maximum.reduce([np.abs(dq_c) / QD_MAX_RAD_S, np.abs(acc) / QDD_MAX_RAD_S2,
                                                 np.abs(jerk) / QDDD_MAX_RAD_S3])))
            self.detail = (f"joint {j + 1}: dq_c {dq_c[j]:+.6f} rad/s after {self.prev[j]:+.6f}, acceleration "
                           f"{acc[j]:+.3f} rad/s^2, jerk {jerk[j]:+.1f} rad/s^3")
        return bad


@dataclass
class CollisionBehavior:
    """SetCollisionBehavior's thresholds (the robot's defaults before franka_control sets them: franka_hw's)."""

    lower_torque_acc: np.ndarray = field(default_factory=lambda: np.array([20.0, 20, 18, 18, 16, 14, 12]))
    upper_torque_acc: np.ndarray = field(default_factory=lambda: np.array([20.0, 20, 18, 18, 16, 14, 12]))
    lower_torque: np.ndarray = field(default_factory=lambda: np.array([20.0, 20, 18, 18, 16, 14, 12]))
    upper_torque: np.ndarray = field(default_factory=lambda: np.array([20.0, 20, 18, 18, 16, 14, 12]))
    lower_force_acc: np.ndarray = field(default_factory=lambda: np.array([20.0, 20, 20, 25, 25, 25]))
    upper_force_acc: np.ndarray = field(default_factory=lambda: np.array([20.0, 20, 20, 25, 25, 25]))
    lower_force: np.ndarray = field(default_factory=lambda: np.array([20.0, 20, 20, 25, 25, 25]))
    upper_force: np.ndarray = field(default_factory=lambda: np.array([20.0, 20, 20, 25, 25, 25]))

    @classmethod
    def from_request(cls, payload):
        v = np.frombuffer(payload, dtype="<f8", count=4 * 7 + 4 * 6)
        t, f = v[:28].reshape(4, 7), v[28:].reshape(4, 6)
        return cls(t[0].copy(), t[1].copy(), t[2].copy(), t[3].copy(), f[0].copy(), f[1].copy(), f[2].copy(),
                   f[3].copy())


@dataclass
class EstimateNoise:
    """A real robot's external force estimate is off by a few newtons at rest and noisy (model errors,
    friction, the torque sensors): a constant offset per axis drawn once, plus white noise per sample."""

    force_offset_n: float = 1.5
    moment_offset_nm: float = 0.15
    torque_offset_nm: float = 0.3
    force_noise_n: float = 0.4
    moment_noise_nm: float = 0.04
    torque_noise_nm: float = 0.1


class EmulatedPanda(Panda):
    """physics' Panda with the hand's speed a parameter (Move and Grasp carry one)."""

    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self.hand_speed_m_s = 0.05

    def hand_control(self):
        step = self.hand_speed_m_s * self.dt
        err = self.finger_target_m - self.finger_des_m
        v_des = math.copysign(self.hand_speed_m_s, err) if abs(err) > step else 0.0
        self.finger_des_m += max(-step, min(step, err))
        d = self.d
        f = HAND_KP_N_M * (self.finger_des_m - d.qpos[self.fq]) + HAND_KD_NS_M * (v_des - d.qvel[self.fv])
        limit = self.grasp_force_n
        d.ctrl[self.finger_act] = np.clip(f, -limit, limit)


class Hand:
    """The Franka Hand's commands as the gripper executes them: Homing, Move(width, speed),
    Grasp(width, epsilon_inner, epsilon_outer, speed, force), Stop. A command is done when the fingers
    reach the width or stall (below 2 mm/s for 30 ms). Grasp succeeds (and is_grasped holds) while
    width - epsilon_inner <= measured width <= width + epsilon_outer, libfranka's rule."""

    STALL_SPEED_M_S = 0.002
    STALL_S = 0.03
    MIN_S = 0.05

    def __init__(self, arm):
        self.arm = arm
        self.pending = None  # (kind, command_id, request tuple, start time)
        self.stall_since = None
        self.grasp_band = None  # (lo, hi) while a grasp holds
        self.homing_stage = 0

    def start(self, kind, command_id, request, t):
        """Begins a command; returns the (command_id, status) of a command it preempts, or None."""
        preempted = self.pending
        self.pending = (kind, command_id, request, t)
        self.stall_since = None
        self.grasp_band = None
        arm = self.arm
        if kind == P.G_HOMING:
            self.homing_stage = 0
            arm.hand_speed_m_s, arm.grasp_force_n = 0.05, HAND_MAX_FORCE_N
            arm.finger_target_m = HAND_MAX_WIDTH_M / 2
        elif kind == P.G_MOVE:
            width, speed = request
            arm.hand_speed_m_s, arm.grasp_force_n = max(speed, 1e-3) / 2, HAND_MAX_FORCE_N
            arm.finger_target_m = min(max(width, 0.0), HAND_MAX_WIDTH_M) / 2
        elif kind == P.G_GRASP:
            width, eps_in, eps_out, speed, force = request
            arm.hand_speed_m_s, arm.grasp_force_n = max(speed, 1e-3) / 2, min(force, HAND_MAX_FORCE_N)
            # The hand closes towards the width and beyond it until it is blocked: it grasps what is there.
            arm.finger_target_m = 0.0
        if preempted is not None:
            return preempted[1], P.G_ABORTED
        return None

    def stop(self):
        """Stop: the fingers stay where they are; a running command ends unsuccessfully."""
        arm = self.arm
        w = arm.finger_width_m() / 2
        arm.finger_target_m = arm.finger_des_m = w
        done = self.pending
        self.pending = None
        return (done[1], P.G_UNSUCCESSFUL) if done is not None else None

    def width_m(self):
        return self.arm.finger_width_m()

    def is_grasped(self):
        if self.grasp_band is None:
            return False
        lo, hi = self.grasp_band
        return lo <= self.width_m() <= hi

    def step(self, t):
        """After the physics step: (command_id, status) of a command that finished now, else None."""
        if self.pending is None:
            return None
        kind, cid, req, t0 = self.pending
        arm = self.arm
        still = arm.finger_speed_m_s() <= self.STALL_SPEED_M_S and t - t0 >= self.MIN_S
        self.stall_since = (self.stall_since if self.stall_since is not None else t) if still else None
        settled = self.stall_since is not None and t - self.stall_since >= self.STALL_S
        reached = abs(arm.finger_des_m - arm.finger_target_m) < 1e-9
        if not settled or not (reached or kind in (P.G_GRASP, P.G_MOVE)):
            return None
        if kind == P.G_HOMING and self.homing_stage == 0:
            # Homing closes once after opening fully (the hand measures its width range), then opens again.
            self.homing_stage = 1
            arm.finger_target_m = 0.0
            self.pending = (kind, cid, req, t)
            self.stall_since = None
            return None
        if kind == P.G_HOMING and self.homing_stage == 1:
            self.homing_stage = 2
            arm.finger_target_m = HAND_MAX_WIDTH_M / 2
            self.pending = (kind, cid, req, t)
            self.stall_since = None
            return None
        self.pending = None
        if kind == P.G_MOVE and not reached:
            # Blocked before the width: the hand stops there, unsuccessfully.
            arm.finger_target_m = arm.finger_des_m = self.width_m() / 2
            return cid, P.G_UNSUCCESSFUL
        if kind == P.G_GRASP:
            width, eps_in, eps_out, _, _ = req
            w = self.width_m()
            if width - eps_in <= w <= width + eps_out:
                self.grasp_band = (width - eps_in, width + eps_out)
                return cid, P.G_SUCCESS
            # Nothing (or the wrong size) in the hand: open stays where it stopped.
            arm.finger_target_m = arm.finger_des_m = w / 2
            return cid, P.G_UNSUCCESSFUL
        return cid, P.G_SUCCESS


class Robot:
    """The robot side: state, motion, checks, reflex, over one MuJoCo scene (arm, hand, world)."""

    def __init__(self, m, d, bodies, model, q0, seed=1, noise=None, world=None):
        self.m, self.d, self.model = m, d, model
        self.arm = EmulatedPanda(m, d, bodies, DT_S)
        self.arm.reset(q0)
        self.arm.grasp_force_n = HAND_MAX_FORCE_N
        self.hand = Hand(self.arm)
        self.world = world
        self.rng = np.random.default_rng(seed)
        self.noise = noise or EstimateNoise()
        n = self.noise
        self.offset_wrench = np.concatenate([self.rng.uniform(-n.force_offset_n, n.force_offset_n, 3),
                                             self.rng.uniform(-n.moment_offset_nm, n.moment_offset_nm, 3)])
        self.offset_tau = self.rng.uniform(-n.torque_offset_nm, n.torque_offset_nm, 7)
        self.collision = CollisionBehavior()
        self._draw_noise()
        self.t = 0.0
        self.k = 0
        self.mode = P.MODE_IDLE
        self.mg = P.MG_IDLE
        self.errors = np.zeros(41, dtype=np.uint8)
        self.reflex_reason = np.zeros(41, dtype=np.uint8)
        self.check = StreamCheck()
        self.dq_d = np.zeros(7)
        self.ddq_d = np.zeros(7)
        self.cmd = np.zeros(7)
        self.tau_ext = np.zeros(7)
        self.wrench = np.zeros(6)
        self.joint_contact = np.zeros(7)
        self.cart_contact = np.zeros(6)
        self.joint_collision = np.zeros(7)
        self.cart_collision = np.zeros(6)
        self.contacts = []
        self.reflexes = 0
        self.error_log = []  # (t, names) of every error the robot raised
        self.peak_force_n = 0.0
        self.success_window = np.ones(100, dtype=bool)
        self.F_T_EE_cm = np.ascontiguousarray(F_T_EE.reshape(16, order="F"))
        self.success_count = len(self.success_window)
        self._fill_constants()

    # --- the motion ---
    def start_motion(self):
        """Move (joint velocity, joint impedance): the motion generator starts from the desired state."""
        if self.mg != P.MG_IDLE or self.errors.any():
            return False
        # last_motion_errors (reflex_reason) says what stopped the previous motion until the next one starts.
        self.reflex_reason[:] = 0
        self.check.start(self.arm.q_d, self.dq_d, self.ddq_d)
        self.mg, self.mode = P.MG_JOINT_VELOCITY, P.MODE_MOVE
        self.cmd[:] = self.dq_d
        return True

    def command(self, dq_c, finished):
        """A RobotCommand during the motion. Returns None, "finished", or the error names (the motion stops)."""
        if self.mg != P.MG_JOINT_VELOCITY:
            return None
        bad = self.check.check(dq_c)
        if bad:
            self.raise_errors(bad)
            return bad
        self.cmd[:] = dq_c
        if finished:
            if np.any(np.abs(self.cmd) >= FINISH_SPEED_TOL_RAD_S):
                j = int(np.argmax(np.abs(self.cmd) / FINISH_SPEED_TOL_RAD_S))
                self.check.detail = (f"motion finished with joint {j + 1} commanded at {self.cmd[j]:+.4f} rad/s: "
                                     "it cannot stop within one cycle")
                bad = ["joint_motion_generator_velocity_discontinuity"]
                self.raise_errors(bad)
                return bad
            self.end_motion()
            return "finished"
        return None

    def end_motion(self):
        self.mg, self.mode = P.MG_IDLE, P.MODE_IDLE
        self.cmd[:] = 0.0
        self.dq_d[:] = 0.0
        self.ddq_d[:] = 0.0

    def raise_errors(self, names):
        """The robot stops: the motion generator ends, the joint impedance holds where the arm is (no jump:
        the desired position is the measured one), robot_mode reflex until AutomaticErrorRecovery."""
        for n in names:
            self.errors[P.ERROR_INDEX[n]] = 1
            self.reflex_reason[P.ERROR_INDEX[n]] = 1
        self.error_log.append((self.t, list(names)))
        self.reflexes += 1
        self.mg, self.mode = P.MG_IDLE, P.MODE_REFLEX
        self.cmd[:] = 0.0
        self.dq_d[:] = 0.0
        self.ddq_d[:] = 0.0
        self.arm.q_d = self.arm.q().copy()

    def recover(self):
        """AutomaticErrorRecovery: clears the errors; the robot is idle again."""
        if self.mg != P.MG_IDLE:
            return False
        self.errors[:] = 0
        self.mode = P.MODE_IDLE
        return True

    # --- one 1 ms cycle ---
    def step(self, commanded=True):
        """Advances the physics by 1 ms with the current command (zero when idle)."""
        m, d, arm = self.m, self.d, self.arm
        if self.world is not None:
            self.world.before_step(self.t)
        mujoco.mj_step1(m, d)
        prev = self.dq_d.copy()
        self.dq_d[:] = self.cmd if self.mg == P.MG_JOINT_VELOCITY else 0.0
        self.ddq_d[:] = (self.dq_d - prev) / DT_S
        arm.command_velocity(self.dq_d)
        arm.hand_control()
        mujoco.mj_step2(m, d)
        self.t += DT_S
        self.k += 1
        i = self.k % len(self.success_window)
        self.success_count += int(commanded) - int(self.success_window[i])
        self.success_window[i] = commanded
        self.contacts = arm.contacts()
        arm.update_estimate(self.contacts)
        j = self.k % NOISE_BATCH
        if j == 0:
            self._draw_noise()
        self.wrench = arm.wrench_f + self.offset_wrench + self._noise_w[j]
        self.tau_ext = arm.tau_ext_f + self.offset_tau + self._noise_tau[j]
        self.peak_force_n = max(self.peak_force_n, float(np.linalg.norm(arm.wrench_f[:3])))
        self._thresholds()
        self._measured_checks()

    def _draw_noise(self):
        """White noise of the estimates for the next NOISE_BATCH cycles (drawn in one call: cheaper)."""
        n = self.noise
        scale_w = np.array([n.force_noise_n] * 3 + [n.moment_noise_nm] * 3)
        self._noise_w = self.rng.normal(0.0, 1.0, (NOISE_BATCH, 6)) * scale_w
        self._noise_tau = self.rng.normal(0.0, n.torque_noise_nm, (NOISE_BATCH, 7))

    def _thresholds(self):
        c = self.collision
        moving = self.mg != P.MG_IDLE and np.any(np.abs(self.ddq_d) > 1e-6)
        lt, ut = (c.lower_torque_acc, c.upper_torque_acc) if moving else (c.lower_torque, c.upper_torque)
        lf, uf = (c.lower_force_acc, c.upper_force_acc) if moving else (c.lower_force, c.upper_force)
        self.joint_contact = (np.abs(self.tau_ext) > lt).astype(float)
        self.joint_collision = (np.abs(self.tau_ext) > ut).astype(float)
        self.cart_contact = (np.abs(self.wrench) > lf).astype(float)
        self.cart_collision = (np.abs(self.wrench) > uf).astype(float)
        if self.mode == P.MODE_REFLEX:
            return
        names = []
        if self.joint_collision.any():
            names.append("joint_reflex")
        if self.cart_collision.any():
            names.append("cartesian_reflex")
        if names:
            self.raise_errors(names)

    def _measured_checks(self):
        if self.mode == P.MODE_REFLEX:
            return
        q, qd = self.arm.q(), self.arm.qd()
        names = []
        if np.any(q < Q_MIN_RAD) or np.any(q > Q_MAX_RAD):
            names.append("joint_position_limits_violation")
        if np.any(np.abs(qd) > QD_MAX_RAD_S):
            names.append("joint_velocity_violation")
        if names:
            self.raise_errors(names)

    def lost_command(self):
        """A cycle of the motion without a RobotCommand: the robot keeps the last one; too many in a row
        stop it with communication_constraints_violation."""
        self.lost = getattr(self, "lost", 0) + 1
        if self.lost >= MAX_LOST_COMMANDS:
            self.raise_errors(["communication_constraints_violation"])
            self.lost = 0
            return True
        return False

    # --- the RobotState datagram ---
    def _fill_constants(self):
        self._make_views()
        s = self.views
        s["F_T_EE"][:] = self.F_T_EE_cm
        s["EE_T_K"][:] = np.eye(4).reshape(16, order="F")
        s["F_T_NE"][:] = self.F_T_EE_cm
        s["NE_T_EE"][:] = np.eye(4).reshape(16, order="F")
        s["m_ee"][0] = HAND_MASS_KG
        s["I_ee"][:] = np.diag([0.001, 0.0025, 0.0017]).reshape(9)
        s["F_x_Cee"][:] = [-0.01, 0.0, 0.03]

    def pack_state(self):
        """The RobotState datagram (written into one buffer through views made once: no allocation of the
        2373 bytes per cycle)."""
        v, arm = self.views, self.arm
        v["message_id"][0] = self.k + 1
        q, qd = self.d.qpos[arm.qadr], self.d.qvel[arm.vadr]
        self._q[:] = q
        self._q_d[:] = arm.q_d
        self.model.lib.O_T_J9(self._q_ptr, self._f_t_ee_ptr, self._o_t_ee_ptr)
        self.model.lib.O_T_J9(self._q_d_ptr, self._f_t_ee_ptr, self._o_t_ee_d_ptr)
        v["O_T_EE_c"][:] = v["O_T_EE_d"]
        v["tau_J"][:] = arm.tau
        v["tau_J_d"][:] = arm.tau - self.d.qfrc_bias[arm.vadr]
        v["q"][:] = q
        v["q_d"][:] = arm.q_d
        v["dq"][:] = qd
        v["dq_d"][:] = self.dq_d
        v["ddq_d"][:] = self.ddq_d
        v["theta"][:] = q
        v["dtheta"][:] = qd
        v["elbow"][0] = q[2]
        v["elbow_d"][0] = arm.q_d[2]
        v["joint_contact"][:] = self.joint_contact
        v["cartesian_contact"][:] = self.cart_contact
        v["joint_collision"][:] = self.joint_collision
        v["cartesian_collision"][:] = self.cart_collision
        # The robot reports the force it exerts on the environment (franka_ros' F_ext): minus the force on it.
        np.negative(self.tau_ext, out=v["tau_ext_hat_filtered"])
        o_f = v["O_F_ext_hat_K"]
        np.negative(self.wrench, out=o_f)
        r = self.d.site_xmat[arm.tcp].reshape(3, 3)
        k = v["K_F_ext_hat_K"]
        k[:3] = r.T @ o_f[:3]
        k[3:] = r.T @ o_f[3:]
        v["motion_generator_mode"][0] = self.mg
        v["errors"][:] = self.errors
        v["reflex_reason"][:] = self.reflex_reason
        v["robot_mode"][0] = self.mode
        v["control_command_success_rate"][0] = self.success_count / len(self.success_window)
        return self.buf

    def _make_views(self):
        import ctypes

        self.buf = bytearray(P.ROBOT_STATE.itemsize)
        self.views = {}
        for name, (dt, off) in P.ROBOT_STATE.fields.items():
            base, shape = (dt.base, dt.shape) if dt.shape else (dt, (1,))
            self.views[name] = np.frombuffer(self.buf, dtype=base, count=int(np.prod(shape)), offset=off)
        self.state = self.views  # SetEEToK / SetNEToEE / SetLoad write here
        self._q, self._q_d = np.zeros(7), np.zeros(7)
        dp = ctypes.POINTER(ctypes.c_double)
        self._q_ptr = self._q.ctypes.data_as(dp)
        self._q_d_ptr = self._q_d.ctypes.data_as(dp)
        self._f_t_ee_ptr = self.F_T_EE_cm.ctypes.data_as(dp)
        self._o_t_ee_ptr = self.views["O_T_EE"].ctypes.data_as(dp)
        self._o_t_ee_d_ptr = self.views["O_T_EE_d"].ctypes.data_as(dp)
        self.views["O_ddP_O"][:] = [0.0, 0.0, -9.81]
        self.views["controller_mode"][0] = P.CTRL_JOINT_IMPEDANCE
        self.views["elbow"][1] = -1.0
        self.views["elbow_d"][1] = -1.0


def load_scene(options, q0=None):
    """The physics/ scene (the same MJCF, the same Panda) for the emulator."""
    xml, bodies = scene.scene_xml(options)
    m = mujoco.MjModel.from_xml_string(xml)
    return m, mujoco.MjData(m), bodies
