"""The robot as the Franka Control Interface implements it, on the MuJoCo model of physics/scene.py.

- Joint velocity interface: the commanded velocity is integrated into a desired position q_d (1 kHz) and
  tracked by the internal joint impedance controller with gravity (and Coriolis) compensation,
  tau = b(q, qd) + K (q_d - q) + D (qd_cmd - qd), with libfranka's default joint impedance K
  (examples_common setDefaultBehavior, franka_ros) and D for critical damping of each joint's own inertia.
  The torque is rate-limited to 1000 N m/s and clipped to 87/87/87/87/12/12/12 N m.
- The hand: coupled fingers (scene equality), 80 mm opening, 0.05 m/s per finger, grasp force limited to
  the Franka Hand's 70 N continuous.
- The collision reflex: the external joint torques tau_ext = sum_c J_c^T f_c over the contacts on the
  robot's bodies and the external wrench at the tool, F = pinv(J^T) tau_ext, against franka_ros's default
  collision thresholds (20/20/18/18/16/14/12 N m; 20 N and 25 N m per Cartesian axis), both low-pass
  filtered (the robot thresholds its filtered estimate, libfranka's tau_ext_hat_filtered).
"""

import math

import mujoco
import numpy as np

from . import scene

TAU_MAX_NM = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
TAU_RATE_MAX_NM_S = 1000.0
JOINT_STIFFNESS_NM_RAD = np.array([3000.0, 3000.0, 3000.0, 2500.0, 2500.0, 2000.0, 2000.0])
REFLEX_TORQUE_NM = np.array([20.0, 20.0, 18.0, 18.0, 16.0, 14.0, 12.0])
REFLEX_FORCE_N = 20.0
REFLEX_MOMENT_NM = 25.0
REFLEX_FILTER_S = 0.01

HAND_MAX_WIDTH_M = 0.08
HAND_FINGER_SPEED_M_S = 0.05
HAND_MAX_FORCE_N = 70.0
HAND_GRASP_FORCE_N = 40.0
HAND_KP_N_M = 2000.0
HAND_KD_NS_M = 20.0


class Panda:
    """Indices into the MuJoCo model and the robot's controllers; one per trial."""

    def __init__(self, m, d, robot_bodies, dt):
        self.m, self.d, self.dt = m, d, dt
        self.qadr = np.array([m.joint(n).qposadr[0] for n in scene.ARM_JOINTS])
        self.vadr = np.array([m.joint(n).dofadr[0] for n in scene.ARM_JOINTS])
        self.fq = np.array([m.joint(n).qposadr[0] for n in scene.FINGER_JOINTS])
        self.fv = np.array([m.joint(n).dofadr[0] for n in scene.FINGER_JOINTS])
        self.arm_act = np.array([m.actuator(f"{n}_motor").id for n in scene.ARM_JOINTS])
        self.finger_act = np.array([m.actuator(f"{n}_motor").id for n in scene.FINGER_JOINTS])
        self.tcp = m.site(scene.TCP_SITE).id
        self.robot_bodies = {m.body(b).id for b in robot_bodies}
        self.finger_bodies = {m.body("panda_leftfinger").id: "left", m.body("panda_rightfinger").id: "right"}
        self.hand_body = m.body("panda_hand").id
        self.q_d = None
        self.tau = np.zeros(7)
        self.peak_tau_fraction = 0.0
        # Hand
        self.finger_target_m = HAND_MAX_WIDTH_M / 2
        self.finger_des_m = HAND_MAX_WIDTH_M / 2
        self.grasp_force_n = HAND_GRASP_FORCE_N
        # Reflex estimate
        self.tau_ext_f = np.zeros(7)
        self.wrench_f = np.zeros(6)
        self._jacp = np.zeros((3, m.nv))
        self._jact = np.zeros((3, m.nv))
        self._jacr = np.zeros((3, m.nv))
        self._f6 = np.zeros(6)
        # Diagonal entries of the sparse (lower-triangular CSR) mass matrix d.M: the last of each row.
        self._diag = m.M_rowadr[self.vadr] + m.M_rownnz[self.vadr] - 1

    def reset(self, q, finger_m=HAND_MAX_WIDTH_M / 2):
        d = self.d
        d.qpos[self.qadr] = q
        d.qvel[self.vadr] = 0.0
        d.qpos[self.fq] = finger_m
        self.q_d = np.array(q, dtype=float)
        self.finger_target_m = self.finger_des_m = finger_m
        # The robot already holds this pose when the trial starts: its torque is the gravity torque (else
        # the rate limit would let the arm sag for the ~40 ms it takes to build up).
        mujoco.mj_forward(self.m, d)
        self.tau = d.qfrc_bias[self.vadr].copy()

    # --- measurements (what the planner gets: read back from the physics) ---
    def q(self):
        return self.d.qpos[self.qadr].copy()

    def qd(self):
        return self.d.qvel[self.vadr].copy()

    def tool_pose(self):
        return self.d.site_xpos[self.tcp].copy(), self.d.site_xmat[self.tcp].reshape(3, 3).copy()

    def finger_width_m(self):
        return float(self.d.qpos[self.fq].sum())

    # --- the FCI joint velocity interface ---
    def command_velocity(self, qd_cmd):
        """One 1 kHz sample of the commanded joint velocity; call after mj_step1 (bias and mass matrix of
        the current state)."""
        d = self.d
        self.q_d += qd_cmd * self.dt
        q, qd = d.qpos[self.qadr], d.qvel[self.vadr]
        inertia = d.M[self._diag]
        damping = 2.0 * np.sqrt(JOINT_STIFFNESS_NM_RAD * inertia)
        tau = d.qfrc_bias[self.vadr] + JOINT_STIFFNESS_NM_RAD * (self.q_d - q) + damping * (qd_cmd - qd)
        step = TAU_RATE_MAX_NM_S * self.dt
        tau = np.clip(tau, self.tau - step, self.tau + step)
        tau = np.clip(tau, -TAU_MAX_NM, TAU_MAX_NM)
        self.tau = tau
        self.peak_tau_fraction = max(self.peak_tau_fraction, float(np.max(np.abs(tau) / TAU_MAX_NM)))
        d.ctrl[self.arm_act] = tau

    # --- the hand ---
    def hand_open(self):
        self.finger_target_m = HAND_MAX_WIDTH_M / 2

    def hand_grasp(self, force_n=HAND_GRASP_FORCE_N):
        """Close at the hand's speed; on contact the force saturates at `force_n` (<= 70 N)."""
        self.finger_target_m = 0.0
        self.grasp_force_n = min(force_n, HAND_MAX_FORCE_N)

    def hand_control(self):
        step = HAND_FINGER_SPEED_M_S * self.dt
        err = self.finger_target_m - self.finger_des_m
        v_des = math.copysign(HAND_FINGER_SPEED_M_S, err) if abs(err) > step else 0.0
        self.finger_des_m += max(-step, min(step, err))
        d = self.d
        f = HAND_KP_N_M * (self.finger_des_m - d.qpos[self.fq]) + HAND_KD_NS_M * (v_des - d.qvel[self.fv])
        limit = self.grasp_force_n if self.finger_target_m < HAND_MAX_WIDTH_M / 2 else HAND_MAX_FORCE_N
        d.ctrl[self.finger_act] = np.clip(f, -limit, limit)

    def finger_speed_m_s(self):
        return float(np.abs(self.d.qvel[self.fv]).max())

    # --- contacts and the collision reflex ---
    def contacts(self):
        """The contacts on the robot this step: list of (robot body id, other geom id, world force on the
        robot [N], point), after mj_step2 (forces of the constraint solve)."""
        m, d = self.m, self.d
        out = []
        if d.ncon == 0:
            return out
        g1, g2 = d.contact.geom1, d.contact.geom2
        b1, b2 = m.geom_bodyid[g1], m.geom_bodyid[g2]
        for i in range(d.ncon):
            r1, r2 = b1[i] in self.robot_bodies, b2[i] in self.robot_bodies
            if not (r1 or r2):
                continue
            mujoco.mj_contactForce(m, d, i, self._f6)
            f_on_2 = d.contact.frame[i].reshape(3, 3).T @ self._f6[:3]
            if r2:
                out.append((int(b2[i]), int(g1[i]), f_on_2, d.contact.pos[i].copy()))
            else:
                out.append((int(b1[i]), int(g2[i]), -f_on_2, d.contact.pos[i].copy()))
        return out

    def external_estimate(self, contacts):
        """(tau_ext, wrench at the tool in base axes), raw, from the contacts on the robot."""
        m, d = self.m, self.d
        tau = np.zeros(7)
        for body, _, f, p in contacts:
            mujoco.mj_jac(m, d, self._jacp, None, p, body)
            tau += self._jacp[:, self.vadr].T @ f
        if not contacts:
            return tau, np.zeros(6)
        mujoco.mj_jacSite(m, d, self._jact, self._jacr, self.tcp)
        jac = np.vstack([self._jact[:, self.vadr], self._jacr[:, self.vadr]])
        wrench = np.linalg.pinv(jac.T) @ tau
        return tau, wrench

    def update_estimate(self, contacts):
        """The filtered external torque and tool wrench, updated with this step's contacts."""
        tau, wrench = self.external_estimate(contacts)
        a = self.dt / (REFLEX_FILTER_S + self.dt)
        self.tau_ext_f += a * (tau - self.tau_ext_f)
        self.wrench_f += a * (wrench - self.wrench_f)

    def external_force_n(self):
        """Magnitude of the filtered external force at the tool (what the reflex thresholds per axis)."""
        return float(np.linalg.norm(self.wrench_f[:3]))

    def reflex(self):
        """None, or what tripped franka_ros's default collision thresholds (the filtered estimate)."""
        over_tau = np.abs(self.tau_ext_f) > REFLEX_TORQUE_NM
        over_f = np.abs(self.wrench_f[:3]) > REFLEX_FORCE_N
        over_m = np.abs(self.wrench_f[3:]) > REFLEX_MOMENT_NM
        if not (over_tau.any() or over_f.any() or over_m.any()):
            return None
        what = []
        if over_tau.any():
            j = int(np.argmax(np.abs(self.tau_ext_f) / REFLEX_TORQUE_NM))
            what.append(f"tau_ext joint {j + 1} = {self.tau_ext_f[j]:+.1f} N m")
        if over_f.any():
            what.append(f"force {self.external_force_n():.1f} N")
        if over_m.any():
            what.append(f"moment {np.linalg.norm(self.wrench_f[3:]):.1f} N m")
        return "; ".join(what)
