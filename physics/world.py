"""What moves the object in each task, when it is missed, and the grasp it asks for (rgc's scenarios,
sim/src/scenario.rs, in physics): the conveyor belt, the tabletop cube pushed by a person's finger, the
handover object held by a person's drifting hand that lets go once the gripper holds it; the belt that
stops and restarts, a person nudging the cube on the belt during the descent, and Table 2's curved path (a
carrier moving the object on a circle, §5.1).

The paper's tasks 2-3 approach with the virtual orientation (§4); the harness gives it to no method (the
baselines' law has no use for it, and the pick's pre-grasp on the approach axis takes its role):
`--set virtual_orientation=1` sets it for every method alike."""

import math

import numpy as np

import reactive_grasp as rg

from . import scene

# rgc: tabletop and handover have 15 s to the grasp event; the conveyor has the photocell.
TASK_DEADLINE_S = 15.0
# Handover (§4.3, rgc): full speed beyond 0.3 m from the operator's area, down to 0.5 at its boundary.
HANDOVER_SLOW_DISTANCE_M = 0.3
HANDOVER_MIN_SCALE = 0.5
# A push: the finger appears this long before it starts, 1 cm short of the cube, and retracts 2 cm after.
PUSH_LEAD_S = 0.15
PUSH_GAP_M = 0.01
PUSH_RETRACT_S = 0.1
PUSH_RETRACT_M = 0.02


def top_grasp_quat_xyzw(yaw):
    """Rz(yaw) Rx(pi) as (x, y, z, w): tool z down, as the Panda's ready pose."""
    return np.array([math.cos(0.5 * yaw), math.sin(0.5 * yaw), 0.0, 0.0])


def cube_grasp_yaw(yaw):
    """The cube's symmetric grasp yaw nearest 0 (period 90 deg), as rgc's cube_grasp_yaw."""
    q = 0.5 * math.pi
    return yaw - q * round(yaw / q)


def yaw_of(rot):
    return math.atan2(rot[1, 0], rot[0, 0])


def smoothstep(x):
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


class World:
    """The conveyor (the default task)."""

    support_z_m = scene.BELT_TOP_Z_M

    def __init__(self, m, d, params):
        self.m, self.d, self.p = m, d, params
        self.half = 0.5 * params.cube_size_m
        self.obj = m.body("object").id

    def configure(self, cfg):
        """Task-specific controller parameters (rgc's default_config_for). The cube grasped from above has four
        equivalent grasps: the library keeps the one it follows, whatever yaw the detector folds to."""
        cfg.grasp_symmetry_order = 4

    def initial_object_velocity(self):
        return np.zeros(3)

    def before_step(self, t):
        """Drives the kinematic parts of the scene for the step starting at `t`."""

    def missed(self, t, p_obj):
        """None, or why the object can no longer be grasped (checked before the grasp event)."""
        return f"no grasp event within {TASK_DEADLINE_S:g} s" if t >= TASK_DEADLINE_S else None

    def grasp_quat_xyzw(self, rot):
        """The tool orientation for a perceived object orientation: from above, the cube's nearest yaw."""
        return top_grasp_quat_xyzw(cube_grasp_yaw(yaw_of(rot)))

    def speed_scale(self, tool_p):
        return None

    def on_hold(self):
        """The gripper holds the object: returns the support height the lift is measured from."""
        return self.support_z_m

    def height_above_support_m(self, p_obj, support_z):
        return p_obj[2] - self.half - support_z


class Conveyor(World):
    """The belt (pauses, speed profiles) and, with `params.nudge`, a person's finger that pushes the cube once
    the tool comes down over it (trigger_m, delay_s, duration_s, dx_m, dy_m): triggered when the tool is within
    trigger_m above the cube's top and 5 cm of it across, the push starts delay_s later, from 1 cm behind the
    cube, riding with the belt."""

    NUDGE_ACROSS_M = 0.05

    def __init__(self, m, d, params):
        super().__init__(m, d, params)
        self.belt_q = m.joint("belt_slide").qposadr[0]
        self.belt_v = m.joint("belt_slide").dofadr[0]
        self.travel = 0.0
        self.nudge = params.nudge
        if self.nudge is not None:
            self.mocap = m.body_mocapid[m.body("pusher").id]
            self.tcp = m.site(scene.TCP_SITE).id
            self.nudge_s = None  # when the push starts
            self.nudge_start = None
            self.nudge_travel = 0.0

    def initial_object_velocity(self):
        return np.array([0.0, belt_speed_m_s(self.p, 0.0), 0.0])

    def before_step(self, t):
        # The belt is driven kinematically; the object rides on it by friction.
        v = belt_speed_m_s(self.p, t)
        if self.p.pauses or self.p.speed_profile:
            self.d.qpos[self.belt_q] = self.travel
            self.travel += v * 1e-3
        else:
            self.d.qpos[self.belt_q] = v * t
        self.d.qvel[self.belt_v] = v
        if self.nudge is not None:
            self.nudge_step(t, v)

    def nudge_step(self, t, belt_v):
        trigger_m, delay_s, dur, dx, dy = self.nudge
        d = self.d
        c, tool = d.xpos[self.obj], d.site_xpos[self.tcp]
        if self.nudge_s is None:
            above = tool[2] - (c[2] + self.half)
            if 0.0 <= above <= trigger_m and np.linalg.norm(tool[:2] - c[:2]) <= self.NUDGE_ACROSS_M:
                self.nudge_s = t + delay_s
            return
        disp = np.array([dx, dy, 0.0])
        u = disp / float(np.linalg.norm(disp))
        if t < self.nudge_s - PUSH_LEAD_S:
            return
        if self.nudge_start is None:
            # Behind the cube where it is now, facing the push, at the belt's surface.
            self.nudge_start = c - u * (self.half + scene.PUSHER_HALF_M[0] + PUSH_GAP_M)
            self.nudge_start[2] = self.support_z_m + scene.PUSHER_HALF_M[2] + 0.002
            yaw = math.atan2(u[1], u[0])
            d.mocap_quat[self.mocap] = [math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw)]
        self.nudge_travel += belt_v * 1e-3
        if t >= self.nudge_s + dur + PUSH_RETRACT_S:
            d.mocap_pos[self.mocap] = scene.PARKED_M
            return
        push = (PUSH_GAP_M + float(np.linalg.norm(disp))) * smoothstep((t - self.nudge_s) / dur)
        back = PUSH_RETRACT_M * smoothstep((t - self.nudge_s - dur) / PUSH_RETRACT_S)
        d.mocap_pos[self.mocap] = self.nudge_start + [0.0, self.nudge_travel, 0.0] + u * (push - back)

    def missed(self, t, p_obj):
        return f"object at the photocell at {t:.2f} s" if p_obj[1] >= scene.PHOTOCELL_Y_M else None


def belt_speed_m_s(params, t):
    """The belt's surface speed at `t` (profile, then pauses)."""
    if any(start <= t < start + dur for start, dur in params.pauses):
        return 0.0
    prof = params.speed_profile
    if not prof:
        return params.speed_m_min / 60.0
    if t <= prof[0][0]:
        return prof[0][1] / 60.0
    for (t0, v0), (t1, v1) in zip(prof, prof[1:]):
        if t < t1:
            return (v0 + (v1 - v0) * (t - t0) / (t1 - t0)) / 60.0
    return prof[-1][1] / 60.0


class Tabletop(World):
    """A cube on the table pushed 2-3 times by a person's finger (a kinematic box) while the arm approaches;
    each push (t_s, duration_s, dx_m, dy_m) drives the finger from 1 cm behind the cube through the
    displacement, then back."""

    support_z_m = scene.TABLE_TOP_Z_M

    def __init__(self, m, d, params):
        super().__init__(m, d, params)
        self.mocap = m.body_mocapid[m.body("pusher").id]
        self.active = None

    def configure(self, cfg):
        cfg.alpha_max_m_s = 0.25
        cfg.linear_speed_max_m_s = 0.25  # the task's speed is every law's end-effector cap (rgc's)

    def before_step(self, t):
        d = self.d
        for i, (t0, dur, dx, dy) in enumerate(self.p.pushes):
            if t0 - PUSH_LEAD_S <= t < t0 + dur + PUSH_RETRACT_S:
                disp = np.array([dx, dy, 0.0])
                length = float(np.linalg.norm(disp))
                u = disp / length
                if self.active != i:
                    # Placed behind the cube where it is now (the person sees it), facing the push.
                    c = d.xpos[self.obj].copy()
                    self.active = i
                    self.start = c - u * (self.half + scene.PUSHER_HALF_M[0] + PUSH_GAP_M)
                    self.start[2] = self.support_z_m + scene.PUSHER_HALF_M[2] + 0.002
                    yaw = math.atan2(u[1], u[0])
                    d.mocap_quat[self.mocap] = [math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw)]
                push = (PUSH_GAP_M + length) * smoothstep((t - t0) / dur)
                back = PUSH_RETRACT_M * smoothstep((t - t0 - dur) / PUSH_RETRACT_S)
                d.mocap_pos[self.mocap] = self.start + u * (push - back)
                return
        self.active = None
        d.mocap_pos[self.mocap] = scene.PARKED_M


class Handover(World):
    """The object held by a person's hand (a kinematic body welded to it) that drifts in 3-D; the grasp
    approaches along +x tilted 45 deg down (rgc); the person lets go when the gripper holds the object."""

    def __init__(self, m, d, params):
        super().__init__(m, d, params)
        self.mocap = m.body_mocapid[m.body("human_hand").id]
        self.weld = m.equality("human_grip").id
        self.start = np.array(params.object_xyz_m)
        c = self.start
        self.cylinder = (np.array([c[0] + 0.05, c[1], 0.0]), 0.12, 0.9)

    def configure(self, cfg):
        cfg.alpha_max_m_s = 0.25
        cfg.linear_speed_max_m_s = 0.25  # the task's speed is every law's end-effector cap (rgc's)

    def drift_m(self, t):
        a, f, ph = (np.array(v) for v in (self.p.drift_amplitude_m, self.p.drift_frequency_hz, self.p.drift_phase_rad))
        return a * np.sin(2.0 * math.pi * f * t + ph)

    def before_step(self, t):
        self.d.mocap_pos[self.mocap] = self.start + self.drift_m(t)

    def grasp_quat_xyzw(self, rot):
        # The object's frame is the grasp's (its faces are aligned with the tool's axes).
        return rg.quaternion_from_rotation(rot)

    def speed_scale(self, tool_p):
        base, radius, height = self.cylinder
        return rg.interaction_cylinder_speed_scale(
            base, radius, height, tool_p, HANDOVER_SLOW_DISTANCE_M, HANDOVER_MIN_SCALE
        )

    def on_hold(self):
        self.d.eq_active[self.weld] = 0
        return float(self.d.xpos[self.obj][2] - self.half)


class Curve(World):
    """Table 2's curved path (§5.1, rgc's curve scenario): the object carried on a circle (centre, radius,
    start angle, sense: `params.curve`) at the path speed, turning with it, by a kinematic carrier welded to
    it (released once the gripper holds it); missed at the end of the half circle."""

    def __init__(self, m, d, params):
        super().__init__(m, d, params)
        self.mocap = m.body_mocapid[m.body("carrier").id]
        self.weld = m.equality("carrier_grip").id
        self.yaw0 = params.object_yaw_rad

    def state(self, t):
        """(position, yaw, velocity) of the carried object at `t`."""
        cx, cy, cz, radius, start, sense = self.p.curve
        v = self.p.speed_m_min / 60.0
        turned = sense * v * max(t, 0.0) / radius
        th = start + turned
        pos = np.array([cx + radius * math.cos(th), cy + radius * math.sin(th), cz])
        vel = sense * v * np.array([-math.sin(th), math.cos(th), 0.0])
        return pos, self.yaw0 + turned, vel

    def initial_object_velocity(self):
        return self.state(0.0)[2]

    def before_step(self, t):
        pos, yaw, _ = self.state(t)
        self.d.mocap_pos[self.mocap] = pos
        self.d.mocap_quat[self.mocap] = [math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw)]

    def missed(self, t, p_obj):
        radius = self.p.curve[3]
        end_s = math.pi * radius / (self.p.speed_m_min / 60.0)
        return f"the carrier ended its half circle at {end_s:.2f} s" if t >= end_s else None

    def on_hold(self):
        self.d.eq_active[self.weld] = 0
        return float(self.d.xpos[self.obj][2] - self.half)


def curve_start(curve):
    """The object's start (x, y, z) on a `curve` (TrialParams.curve)."""
    cx, cy, cz, radius, start, _ = curve
    return (cx + radius * math.cos(start), cy + radius * math.sin(start), cz)


TASKS = {"conveyor": Conveyor, "tabletop": Tabletop, "handover": Handover, "curve": Curve}
