"""What a Franka cell's sensors report, as the harness feeds it to the library (the default), and the exact
sensing of the physics as a labelled option (`TrialParams.exact_sensing`).

- External force (`ForceReport`): libfranka's estimate of the force on the tool, O_F_ext_hat_K, is the
  model-based residual of the joint torques, so it carries a pose- and payload-dependent offset of a few
  newtons and noise. Modelled as the physics' filtered force plus a per-trial offset per axis (uniform in
  +-`offset_max_n`) plus white Gaussian noise per sample. Two modes: `state`, the 1 kHz robot state (every
  planner cycle, no delay: a ros_control plugin reading franka_state_interface); `topic`,
  franka_state_controller's F_ext at its publish_rate (30 Hz) delivered `latency_s` later, stamped with
  the sample's time (the node and, as configured today, the plugin).
- Gripper (`GripperReport`): franka_gripper_node reads the hand at 10 Hz and republishes the last reading
  on /franka_gripper/joint_states at 30 Hz; the ROS wrapper's holding rule (`FingerStateTracker`,
  ros1_wrapper/src/gripper.cpp, with config/franka_control.yaml's stall_time 0.3 s) turns that width
  stream into moving / holding. Nothing about contacts reaches the library.
- Perception (`Camera`): a camera above the work area sees the object unless the robot hides it (rays from
  the camera to points of the object's face toward it, MuJoCo's mj_ray: the hand over the object in the
  last centimetres of a descent and during closure hides it); frames are dropped at random, and the latency
  varies from frame to frame (frames still arrive in order, stamped with their capture time).
"""

import math
from collections import deque
from dataclasses import dataclass

import mujoco
import numpy as np

import reactive_grasp as rg

# franka_state_controller's default publish_rate (franka_ros/franka_control/config/default_controllers.yaml).
FORCE_TOPIC_HZ = 30.0
# franka_gripper_node: the hand is read at 10 Hz, joint_states published at 30 Hz (its publish_rate).
GRIPPER_READ_HZ = 10.0
GRIPPER_PUBLISH_HZ = 30.0


@dataclass(frozen=True)
class HoldingRule:
    """The ROS wrapper's holding rule (ros1_wrapper gripper.h HoldingRule), config/franka_control.yaml's values."""

    min_width_m: float = 0.002
    open_margin_m: float = 0.003
    stall_time_s: float = 0.3
    stall_tolerance_m: float = 0.0005
    max_width_m: float = 0.08


class FingerStateTracker:
    """The wrapper's FingerStateTracker (ros1_wrapper/src/gripper.cpp): width samples -> (moving, holding).
    holding = the last command was CLOSE, the width stayed within stall_tolerance for stall_time, and
    min_width < width < open width - open_margin."""

    def __init__(self, rule=HoldingRule()):
        self.rule = rule
        self.close_commanded = False
        self.open_width_m = rule.max_width_m
        self.awaiting_motion = False
        self.have_anchor = False
        self.anchor_t_s = 0.0
        self.anchor_width_m = 0.0

    def on_command(self, command, width_m=float("nan")):
        if command == rg.GripperCommand.NONE:
            return
        self.close_commanded = command == rg.GripperCommand.CLOSE
        if command == rg.GripperCommand.OPEN and math.isfinite(width_m) and width_m > 0.0:
            self.open_width_m = min(width_m, self.rule.max_width_m)
        self.awaiting_motion = True

    def update(self, t_s, width_m):
        r = self.rule
        if self.awaiting_motion:
            there = (width_m <= r.min_width_m if self.close_commanded
                     else abs(width_m - self.open_width_m) <= r.stall_tolerance_m)
            if there:
                self.awaiting_motion = False
        if not self.have_anchor or abs(width_m - self.anchor_width_m) > r.stall_tolerance_m or t_s < self.anchor_t_s:
            if self.have_anchor:
                self.awaiting_motion = False
            self.have_anchor, self.anchor_t_s, self.anchor_width_m = True, t_s, width_m
        moving = self.awaiting_motion or t_s - self.anchor_t_s < r.stall_time_s
        holding = (self.close_commanded and not moving and width_m > r.min_width_m
                   and width_m < self.open_width_m - r.open_margin_m)
        return moving, holding


class GripperReport:
    """franka_gripper_node's cadence and the wrapper's rule: `poll(t, width)` every 1 ms step returns None or
    the report (stamp_s, width_m, moving, holding) published since the previous step. The node's timers run
    on their own clock: readings at read_phase_s + k / read_hz, publications at publish_phase_s + k /
    publish_hz (the harness draws both phases per trial), each stamped with its own instant."""

    def __init__(self, rule=HoldingRule(), read_hz=GRIPPER_READ_HZ, publish_hz=GRIPPER_PUBLISH_HZ, read_phase_s=0.0,
                 publish_phase_s=0.0):
        self.tracker = FingerStateTracker(rule)
        self.read_period_s, self.publish_period_s = 1.0 / read_hz, 1.0 / publish_hz
        self.read_phase_s, self.publish_phase_s = read_phase_s, publish_phase_s
        self.reads = self.publications = 0  # counted, so that no rounding accumulates
        self.read_width_m = None

    def command(self, command, width_m=float("nan")):
        self.tracker.on_command(command, width_m)

    def poll(self, t_s, true_width_m):
        # The physics is known at the 1 ms ticks: a reading between two ticks takes the width at the later.
        while self.read_phase_s + self.reads * self.read_period_s <= t_s + 1e-9:
            # The fingers' contact penetration can make the simulated width a few micrometres negative;
            # the hand's encoder reports no width below zero.
            self.read_width_m = max(float(true_width_m), 0.0)
            self.reads += 1
        stamp = None
        while self.publish_phase_s + self.publications * self.publish_period_s <= t_s + 1e-9:
            stamp = self.publish_phase_s + self.publications * self.publish_period_s
            self.publications += 1
        if stamp is None or self.read_width_m is None:
            return None
        moving, holding = self.tracker.update(stamp, self.read_width_m)
        return stamp, self.read_width_m, moving, holding


class ForceReport:
    """The external force as the robot estimates it: `poll(t, true_force)` every 1 ms step returns None or a
    report (stamp_s, force_n) that reaches the caller at `t`. `state`: a sample every `state_period_s` (the
    planner's cycle), undelayed; `topic`: a sample every 1/`topic_hz`, delivered `latency_s` later."""

    def __init__(self, rng, mode="topic", offset_max_n=4.0, noise_n=1.0, topic_hz=FORCE_TOPIC_HZ, latency_s=0.03,
                 state_period_s=0.001):
        if mode not in ("state", "topic"):
            raise ValueError(f"force mode {mode!r}: state or topic")
        self.rng, self.mode, self.noise_n = rng, mode, noise_n
        self.offset_n = rng.uniform(-offset_max_n, offset_max_n, 3)
        self.period_s = state_period_s if mode == "state" else 1.0 / topic_hz
        self.latency_s = 0.0 if mode == "state" else latency_s
        self.samples = 0  # sample k at k * period_s (counted, so that no rounding accumulates)
        self.queue = deque()

    def measure(self, true_force_n):
        return np.asarray(true_force_n, dtype=float) + self.offset_n + self.rng.normal(0.0, self.noise_n, 3)

    def poll(self, t_s, true_force_n):
        if self.samples * self.period_s <= t_s + 1e-9:
            # Sampled at this tick (the first at or after the sample's time), stamped with it.
            self.queue.append((t_s + self.latency_s, t_s, self.measure(true_force_n)))
            while self.samples * self.period_s <= t_s + 1e-9:
                self.samples += 1
        out = None
        while self.queue and self.queue[0][0] <= t_s + 1e-9:
            _, stamp, f = self.queue.popleft()
            out = (stamp, f)
        return out


# A camera above the belt's far side (its far edge is at x = 0.7 m), 0.7 m up, looking down at the belt and
# the table at about 45 deg: the hand hides the object over the last one or two centimetres of a descent (up
# to 10 cm when the fingers' axis points at the camera) and during closure; the arm, coming from the robot's
# side, does not hide it on the way.
CAMERA_POS_M = np.array([1.1, 0.0, 0.7])
# The object counts as detected when at least this fraction of its sampled face points is visible.
VISIBLE_FRACTION_MIN = 0.6
# Face points sampled: a 3 x 3 grid over the face, its outer points at this fraction of the half size.
FACE_INSET = 0.8


class Camera:
    """Frames at `rate_hz`: each is captured (the object's pose with noise), hidden when the robot occludes
    the object, dropped with probability `drop_probability` (or inside the `dropout` window), and delivered after `latency_s` plus a uniform
    jitter in [0, `jitter_s`], in capture order."""

    def __init__(self, m, d, rng, obj_body, half_m, robot_bodies, rate_hz, latency_s, jitter_s=0.0,
                 drop_probability=0.0, occlusion=True, position_noise_m=0.0, orientation_noise_rad=0.0,
                 dropout=None, camera_pos_m=CAMERA_POS_M):
        self.m, self.d, self.rng = m, d, rng
        self.obj, self.half = obj_body, half_m
        self.robot = set(robot_bodies)
        self.period_s, self.latency_s, self.jitter_s = 1.0 / rate_hz, latency_s, jitter_s
        self.drop_probability, self.occlusion = drop_probability, occlusion
        self.pos_noise, self.rot_noise = position_noise_m, orientation_noise_rad
        self.cam = np.asarray(camera_pos_m, dtype=float)
        # Nothing is delivered from frames captured in [start, end) s (a blind spell).
        self.dropout = dropout
        self.last_delivery_s = -math.inf
        self.queue = deque()
        self._geomid = np.zeros(1, dtype=np.int32)
        self.frames = self.occluded = self.dropped = 0

    def face_points(self):
        """World points on the object's face toward the camera (a 3 x 3 grid, inset from the edges)."""
        c = self.d.xpos[self.obj]
        r = self.d.xmat[self.obj].reshape(3, 3)
        to_cam = r.T @ (self.cam - c)
        axis = int(np.argmax(np.abs(to_cam)))
        n = np.zeros(3)
        n[axis] = math.copysign(self.half, to_cam[axis])
        u, v = [k for k in range(3) if k != axis]
        pts = []
        for su in (-1, 0, 1):
            for sv in (-1, 0, 1):
                p = n.copy()
                p[u], p[v] = su * FACE_INSET * self.half, sv * FACE_INSET * self.half
                pts.append(p)
        # 0.5 mm inside the face, so the ray's first hit on an unoccluded point is the object itself.
        return [c + r @ (p - 0.0005 * np.sign(n)) for p in pts]

    def visible_fraction(self):
        seen = 0
        pts = self.face_points()
        for p in pts:
            vec = p - self.cam
            mujoco.mj_ray(self.m, self.d, self.cam, vec, None, 1, -1, self._geomid)
            g = int(self._geomid[0])
            seen += g >= 0 and self.m.geom_bodyid[g] == self.obj
        return seen / len(pts)

    def capture(self, t_s, pose_fn):
        """Captures the frames due at `t_s`; `pose_fn()` gives the object's true (position, rotation)."""
        while self.frames * self.period_s <= t_s + 1e-9:
            stamp = t_s  # captured at this tick (frames counted, so that no rounding accumulates)
            self.frames += 1
            p_obj, r_obj = pose_fn()
            pos = p_obj + self.rng.normal(0.0, self.pos_noise, 3)
            rot = exp_so3(self.rng.normal(0.0, self.rot_noise, 3)) @ r_obj
            # Always drawn, so the noise of later frames does not depend on what was hidden.
            drop = self.rng.uniform() < self.drop_probability
            late = self.latency_s + (self.rng.uniform(0.0, self.jitter_s) if self.jitter_s > 0.0 else 0.0)
            if self.occlusion and self.visible_fraction() < VISIBLE_FRACTION_MIN:
                self.occluded += 1
                continue
            if drop or (self.dropout is not None and self.dropout[0] <= stamp < self.dropout[1]):
                self.dropped += 1
                continue
            self.last_delivery_s = max(stamp + late, self.last_delivery_s)
            self.queue.append((self.last_delivery_s, stamp, pos, rot))

    def deliver(self, t_s):
        """The frames that reach the caller by `t_s`: [(stamp_s, position, rotation)]."""
        out = []
        while self.queue and self.queue[0][0] <= t_s + 1e-9:
            _, stamp, pos, rot = self.queue.popleft()
            out.append((stamp, pos, rot))
        return out


def exp_so3(w):
    th = np.linalg.norm(w)
    if th < 1e-12:
        return np.eye(3)
    k = w / th
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * kx + (1 - math.cos(th)) * kx @ kx
