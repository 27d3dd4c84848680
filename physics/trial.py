"""One physics trial of the conveyor task: perception -> reactive_grasp planner (its setpoint period) ->
interpolator (1 kHz) -> the Franka joint velocity interface -> MuJoCo (1 ms steps), with the hand, the
collision reflex, the lift and the outcome with its cause.

The harness's own part of the pick (the controller ends at the grasp pose, it has no lift phase):
1. Approach: perceived object poses (rate, latency, noise, dropouts as rgc) go to rg_controller_set_target
   as the grasp pose: the cube's centre, tool z down, the cube's yaw folded to the nearest of its four
   symmetric grasps (rgc's cube_grasp_yaw); raised where needed so the fingertips, 9.5 mm below the tool
   frame, stay 5 mm above the belt (2 mm for the 2.5 cm cube, 0 for the 5 cm one).
2. On the library's grasp event the hand closes (grasp force 40 N); perception keeps feeding the target.
3. Closure ends when the fingers stall (below 2 mm/s for 30 ms) or close fully. Both fingers on the object:
   holding; one: one-sided; none: empty.
4. Holding: rg_controller_clear_target, then a fixed target 10 cm above the tool's position at the end of
   closure, the tool's orientation then, re-stamped at the perception rate (not perceived: the harness's
   own goal).
With the library's pick phases (`pick_enabled`, the default; issue 13) steps 2-4 are the library's: the
hand follows `gripper_command` (CLOSE: grasp with `gripper_force_n`; OPEN: open), and every planner cycle
the harness reports the hand with rg_controller_set_gripper_state: moving until the fingers stall (as in
3) or close fully, holding = stalled with both fingers on the object (lost once no finger has touched it
for 0.1 s), empty = closed fully. An empty closure or a slip is the library's to retry; the trial fails
when the library reports FAILED (with the last miss as the cause) or by the deadline.
Reach (the paper's Table 2 criterion, §5.1: "reach the target pose with the end effector with a maximum
error norm of 2.5 cm and 0.3 radians", the gripper not considered): at every planner cycle before the grasp
event the measured tool pose against the true grasp pose of the object (the physics' pose, not the
perceived one); `reach_s` is the first cycle within both.
5. Success: the object's bottom at least 5 cm above its support (the belt, the table; in the handover, where
   the person let go), continuously for 1 s, and both
   fingers still on it, with no reflex. The lift has 4 s to get there.
"""

import math
import time
from collections import deque
from dataclasses import asdict, dataclass, field

import mujoco
import numpy as np

import reactive_grasp as rg

from . import scene
from .franka import Panda
from .world import TASKS

DT_S = 0.001
CLOSE_STALL_SPEED_M_S = 0.002
CLOSE_STALL_S = 0.03
CLOSE_MIN_S = 0.05
LIFT_HEIGHT_M = 0.10
LIFT_SUCCESS_M = 0.05
HOLD_S = 1.0
LIFT_TIMEOUT_S = 4.0
MAX_TRIAL_S = 60.0
# franka_description: the rubber tips end 0.0584 + 0.04525 + 0.00925 m below the hand, the tool frame is at
# 0.1034 m.
FINGERTIP_BELOW_TCP_M = 0.0584 + 0.04525 + 0.00925 - 0.1034
FINGERTIP_CLEARANCE_M = 0.005

REACH_POSITION_M = 0.025
REACH_ORIENTATION_RAD = 0.3

CAUSES = ("reflex", "knocked", "empty", "one-sided", "slipped", "lift-timeout", "deadline", "limit")


@dataclass
class TrialParams:
    speed_m_min: float = 5.0
    perception_hz: float = 30.0
    latency_s: float = 1.0 / 30.0
    position_noise_m: float = 0.001
    orientation_noise_rad: float = 0.01
    seed: int = 1
    cube_size_m: float = 0.05
    mass_kg: float = 0.2
    lateral_offset_m: float = 0.0
    start_offset_m: float = 0.0
    object_yaw_rad: float = 0.0
    # Perception delivers nothing in [start, end) s.
    dropout: tuple = None
    # Belt pauses ((start, duration) s) and an on-the-fly speed profile (breakpoints (t_s, m/min) of a
    # piecewise-linear profile held after the last; empty: the constant speed), as rgc's conveyor.
    pauses: tuple = ()
    speed_profile: tuple = ()
    # "conveyor", "tabletop" or "handover" (physics/world.py).
    task: str = "conveyor"
    # Tabletop: pushes (t_s, duration_s, dx_m, dy_m). Tabletop and handover: the object's start (x, y, z);
    # handover: the object's orientation (w, x, y, z, the grasp's) and the drift of the person's hand.
    pushes: tuple = ()
    object_xyz_m: tuple = None
    object_quat_wxyz: tuple = None
    drift_amplitude_m: tuple = (0.0, 0.0, 0.0)
    drift_frequency_hz: tuple = (0.0, 0.0, 0.0)
    drift_phase_rad: tuple = (0.0, 0.0, 0.0)
    grasp_force_n: float = 40.0
    reflex: bool = True
    # Controller parameters set by name through the ABI's table after the task's own, ((name, value), ...).
    config: tuple = ()
    # Tests: start with the tool already at this grasp pose (base frame) and the hand open.
    start_q_rad: tuple = None
    # A box (centre, half sizes) in the scene; with `obstacle_window_s` (t_in, t_out) it stands there only
    # then (parked elsewhere before and after: an obstacle crossing the path); with `obstacle_perceived` the
    # controller's clearance query sees it while it stands (the distance to the box).
    obstacle: tuple = None
    obstacle_window_s: tuple = None
    obstacle_perceived: bool = False


@dataclass
class TrialResult:
    success: bool
    cause: str
    detail: str
    time_s: float
    grasp_event_s: float
    lift_start_s: float
    closure_width_m: float
    pre_closure_contact: bool
    peak_force_approach_n: float
    peak_force_closure_n: float
    peak_force_lift_n: float
    peak_force_raw_n: float
    peak_tau_fraction: float
    limit_violations: int
    rejected_targets: int
    # Arc length of the measured joint trajectory until the grasp event, sum of |dq|_2 (Table 1's effort).
    effort_rad: float
    # The first planner cycle with the tool within 2.5 cm and 0.3 rad of the true grasp pose (NaN: never).
    reach_s: float
    # The control law (rg_control_law) the trial ran.
    law: int
    # Smallest distance from the tool frame to the obstacle box while it stands, at the planner cycles (NaN: none).
    obstacle_clearance_m: float
    wall_s: float
    params: dict = field(default_factory=dict)
    # The pick phases: attempts the library made (1 with the harness's own closure).
    attempts: int = 1


# The harness's stages (peak forces, causes) of the library's pick phases.
PICK_STAGE = {
    rg.Phase.APPROACHING: "approach",
    rg.Phase.DESCENDING: "approach",
    rg.Phase.RETREATING: "approach",
    rg.Phase.CLOSING: "closure",
    rg.Phase.LIFTING: "lift",
    rg.Phase.DONE: "lift",
}
# Holding is lost once no finger has touched the object for this long.
HOLD_LOST_S = 0.1


class PickHand:
    """The hand as the library's pick phases drive it: follows gripper_command and judges its own state
    (moving / holding) as a Franka Hand reports it."""

    def __init__(self):
        self.cmd = rg.GripperCommand.NONE
        self.since = 0.0
        self.stall_since = None
        self.moving = False
        self.holding = False
        self.last_touch = -1.0
        self.width_m = float("nan")
        self.miss_cause = ""
        self.miss_detail = ""

    def command(self, arm, out, t):
        if out.gripper_command == self.cmd:
            return
        self.cmd, self.since, self.stall_since = out.gripper_command, t, None
        self.moving, self.holding = True, False
        if self.cmd == rg.GripperCommand.CLOSE:
            arm.hand_grasp(out.gripper_force_n)
        elif self.cmd == rg.GripperCommand.OPEN:
            arm.hand_open()

    def observe(self, arm, on_object, t):
        width = arm.finger_width_m()
        if on_object & {"left", "right"}:
            self.last_touch = t
        if not self.moving:
            if self.holding and (t - self.last_touch > HOLD_LOST_S or width < 1e-3):
                self.holding = False  # slipped out of the hand
            return
        still = arm.finger_speed_m_s() <= CLOSE_STALL_SPEED_M_S and t - self.since >= CLOSE_MIN_S
        self.stall_since = (self.stall_since if self.stall_since is not None else t) if still else None
        settled = self.stall_since is not None and t - self.stall_since >= CLOSE_STALL_S
        if self.cmd == rg.GripperCommand.CLOSE and (settled or width < 1e-3):
            self.moving, self.width_m = False, width
            self.holding = width >= 1e-3 and {"left", "right"} <= on_object
        elif self.cmd == rg.GripperCommand.OPEN and settled:
            self.moving = False

    def record_miss(self, stage, on_object):
        fingers = on_object & {"left", "right"}
        if stage == "closure" and self.width_m < 1e-3:
            self.miss_cause, self.miss_detail = "empty", f"width {self.width_m * 1e3:.1f} mm"
        elif stage == "closure":
            self.miss_cause, self.miss_detail = "one-sided", f"fingers on the object: {sorted(fingers) or 'none'}"
        else:
            self.miss_cause, self.miss_detail = "slipped", "the object left the hand during the lift"


def exp_so3(w):
    th = np.linalg.norm(w)
    if th < 1e-12:
        return np.eye(3)
    k = w / th
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * kx + (1 - math.cos(th)) * kx @ kx


class StreamMonitor:
    """The commanded stream against the Franka limits, as the robot checks it (finite differences over
    1 ms of consecutive commands, the integrated position against the joint range)."""

    def __init__(self, limits, dt):
        self.lim, self.dt = limits, dt
        self.prev = np.zeros(7)
        self.prev_acc = np.zeros(7)
        self.violations = 0
        self.first = None

    def push(self, qd, q_d):
        lim, tol = self.lim, 1e-6
        acc = (qd - self.prev) / self.dt
        jerk = (acc - self.prev_acc) / self.dt
        bad = []
        if np.any(np.abs(qd) > lim.qd_max_rad_s * (1 + tol)):
            bad.append("velocity")
        if np.any(np.abs(acc) > lim.qdd_max_rad_s2 * (1 + tol)):
            bad.append("acceleration")
        if np.any(np.abs(jerk) > lim.qddd_max_rad_s3 * (1 + tol)):
            bad.append("jerk")
        if np.any(q_d < lim.q_min_rad - tol) or np.any(q_d > lim.q_max_rad + tol):
            bad.append("position")
        if bad:
            self.violations += 1
            self.first = self.first or ", ".join(bad)
        self.prev, self.prev_acc = qd, acc


def rotation_from_quat_xyzw(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def rotation_angle_rad(r):
    return math.acos(max(-1.0, min(1.0, 0.5 * (np.trace(r) - 1.0))))


def box_distance_m(points, center, half):
    """Distance from each point to an axis-aligned box (0 inside)."""
    return np.linalg.norm(np.maximum(np.abs(np.asarray(points) - center) - half, 0.0), axis=1)


def build(params):
    """The MuJoCo model and data of a trial's scene."""
    if params.object_xyz_m is None:
        x, y, z = scene.BELT_X_M + params.lateral_offset_m, scene.BELT_START_Y_M + params.start_offset_m, None
    else:
        x, y, z = params.object_xyz_m
        z = z if params.task == "handover" else None
    opts = scene.SceneOptions(
        task=params.task,
        cube_size_m=params.cube_size_m,
        cube_mass_kg=params.mass_kg,
        object_x_m=x,
        object_y_m=y,
        object_z_m=z,
        object_quat_wxyz=params.object_quat_wxyz,
        object_yaw_rad=params.object_yaw_rad,
        obstacle=params.obstacle,
    )
    xml, bodies = scene.scene_xml(opts)
    m = mujoco.MjModel.from_xml_string(xml)
    return m, mujoco.MjData(m), bodies


def run(params, model=None):
    """Runs one trial; a pure function of `params` (and the library)."""
    wall0 = time.perf_counter()
    model = model or rg.Model.panda()
    limits = model.limits()
    m, d, bodies = build(params)
    arm = Panda(m, d, bodies, DT_S)
    q0 = np.array(params.start_q_rad) if params.start_q_rad is not None else rg.Model.q_ready()
    arm.reset(q0)
    world = TASKS[params.task](m, d, params)
    obj = m.body("object").id
    obj_v = m.joint("object_free").dofadr[0]
    d.qvel[obj_v : obj_v + 3] = world.initial_object_velocity()
    effort = 0.0
    effort_at_grasp = float("nan")
    mujoco.mj_forward(m, d)

    cfg = rg.Config()
    world.configure(cfg)
    for name, value in params.config:
        cfg.set(name, value)
    # The library's pick phases run over every law; without them the harness closes and lifts.
    pick = bool(cfg.pick_enabled)
    # With the pick phases the pre-grasp on the grasp's approach axis takes the virtual orientation's role; the
    # virtual orientation would point the approach axis along the way to the pre-grasp, swinging the fingers
    # near the table and the arm into its limits (docs/RESULTS.md: every remaining tabletop and handover
    # failure). `--set virtual_orientation=1` still gives it to the pick.
    if world.virtual_orientation and not pick:
        cfg.virtual_orientation = True
    ctl = rg.Controller(model, cfg)
    obstacle_in = params.obstacle is not None and params.obstacle_window_s is None
    if params.obstacle is not None:
        ob_mocap = m.body_mocapid[m.body("obstacle_body").id]
        ob_center, ob_half = np.array(params.obstacle[0]), np.array(params.obstacle[1])
        if params.obstacle_perceived:
            far = np.full(1, np.inf)

            def clearance(points):
                return box_distance_m(points, ob_center, ob_half) if obstacle_in else np.broadcast_to(far, len(points))

            ctl.set_clearance_callback(clearance)
    interp = rg.Interpolator(model, q0, cfg)
    period = cfg.setpoint_period_s
    rng = np.random.default_rng(params.seed)
    monitor = StreamMonitor(limits, DT_S)

    queue = deque()
    next_meas = 0.0
    next_plan = 0.0
    phase = "approach"
    grasp_s = lift_s = lifted_since = None
    close_stall_since = None
    closure_width = float("nan")
    lift_goal = None
    pre_contact = None
    peaks = {"approach": 0.0, "closure": 0.0, "lift": 0.0}
    raw_peak = 0.0
    rejected = 0
    reach_s = None
    obstacle_clearance = math.inf
    cause, detail = None, ""
    support_z = world.support_z_m
    half = 0.5 * params.cube_size_m
    on_support = params.task != "handover"
    grasp_dz = max(0.0, FINGERTIP_BELOW_TCP_M + FINGERTIP_CLEARANCE_M - half) if on_support else 0.0
    hand = PickHand() if pick else None
    out = None
    lift_phase_s = 0.0
    t = 0.0
    k = 0
    while True:
        t = k * DT_S
        if t > MAX_TRIAL_S:
            cause, detail = "deadline", "trial time cap"
            break
        world.before_step(t)
        if params.obstacle_window_s is not None:
            obstacle_in = params.obstacle_window_s[0] <= t < params.obstacle_window_s[1]
            d.mocap_pos[ob_mocap] = ob_center if obstacle_in else scene.PARKED_M
        mujoco.mj_step1(m, d)
        p_obj = d.xpos[obj]
        r_obj = d.xmat[obj].reshape(3, 3)

        missed = world.missed(t, p_obj) if phase == "approach" else None
        if missed:
            cause, detail = "deadline", missed
            break

        # Perception at its rate, delivered after the latency, unless dropped.
        while next_meas <= t + 1e-12:
            pos = p_obj + rng.normal(0.0, params.position_noise_m, 3)
            rot = exp_so3(rng.normal(0.0, params.orientation_noise_rad, 3)) @ r_obj
            dropped = params.dropout is not None and params.dropout[0] <= next_meas < params.dropout[1]
            if not dropped:
                queue.append((next_meas + params.latency_s, next_meas, pos, rot))
            next_meas += 1.0 / params.perception_hz
            if phase == "lift" and not pick:
                ctl.set_target(t, lift_goal[0], lift_goal[1])
        while queue and queue[0][0] <= t + 1e-12:
            _, stamp, pos, rot = queue.popleft()
            if pick or phase in ("approach", "closure"):
                try:
                    ctl.set_target(stamp, pos + [0.0, 0.0, grasp_dz], world.grasp_quat_xyzw(rot))
                except rg.Error:
                    rejected += 1

        # The planner at its period reads q, qd from the physics.
        if t + 1e-12 >= next_plan:
            next_plan += period
            q, qd = arm.q(), arm.qd()
            if params.obstacle is not None and obstacle_in:
                tool_p = arm.tool_pose()[0]
                obstacle_clearance = min(obstacle_clearance, float(box_distance_m([tool_p], ob_center, ob_half)[0]))
            if phase == "approach" and reach_s is None:
                p_tool, r_tool = arm.tool_pose()
                r_grasp = rotation_from_quat_xyzw(world.grasp_quat_xyzw(r_obj))
                if (np.linalg.norm(p_tool - (p_obj + [0.0, 0.0, grasp_dz])) <= REACH_POSITION_M
                        and rotation_angle_rad(r_grasp.T @ r_tool) <= REACH_ORIENTATION_RAD):
                    reach_s = t
            scale = world.speed_scale(arm.tool_pose()[0])
            if scale is not None:
                ctl.set_speed_scale(scale)
            if pick:
                ctl.set_gripper_state(t, arm.finger_width_m(), hand.moving, hand.holding)
                # The robot's own filtered estimate of the force on the tool (what the reflex thresholds).
                ctl.set_external_force(t, arm.wrench_f[:3])
            out = ctl.update(t, q, qd)
            interp.set_setpoint(out.qd_setpoint_rad_s, q)
            if pick:
                previous = "lift" if phase == "hold" else phase
                phase = PICK_STAGE.get(out.phase, previous)
                phase = "hold" if phase == "lift" and previous == "lift" and lifted_since is not None else phase
                hand.command(arm, out, t)
                if out.grasp_event and grasp_s is None:
                    grasp_s, effort_at_grasp = t, effort
                if phase == "lift" and previous != "lift":
                    lift_s = t if lift_s is None else lift_s
                    lift_phase_s = t
                    support_z = world.on_hold() if previous == "closure" else support_z
                if previous != phase and phase == "approach" and out.phase == rg.Phase.RETREATING:
                    hand.record_miss(previous, on_object)
                if out.phase == rg.Phase.FAILED:
                    cause, detail = hand.miss_cause or "empty", f"{out.attempt} attempts: {hand.miss_detail}"
                    break
            elif out.grasp_event and phase == "approach":
                phase, grasp_s, effort_at_grasp = "closure", t, effort
                arm.hand_grasp(params.grasp_force_n)

        effort += float(np.linalg.norm(d.qvel[arm.vadr])) * DT_S
        qd_cmd = interp.sample()
        arm.command_velocity(qd_cmd)
        monitor.push(qd_cmd, arm.q_d)
        arm.hand_control()
        mujoco.mj_step2(m, d)
        k += 1

        contacts = arm.contacts()
        on_object = {arm.finger_bodies.get(b, "hand") for b, g, _, _ in contacts if m.geom_bodyid[g] == obj}
        arm.update_estimate(contacts)
        stage = "lift" if phase == "hold" else phase
        peaks[stage] = max(peaks[stage], arm.external_force_n())
        if contacts:
            raw_peak = max(raw_peak, float(np.linalg.norm(sum(f for _, _, f, _ in contacts))))
        if pick:
            hand.observe(arm, on_object, t)
        if phase == "approach" and on_object and pre_contact is None and grasp_s is None:
            pre_contact = f"{'/'.join(sorted(on_object))} touched the object at {t:.3f} s"
        tripped = arm.reflex() if params.reflex else None
        if tripped:
            touching = sorted({f"{m.body(b).name}-{m.geom(g).name}" for b, g, _, _ in contacts})
            cause, detail = "reflex", f"{phase}: {tripped}; contacts {', '.join(touching) or 'none now'}"
            break
        if monitor.violations:
            cause, detail = "limit", f"{phase}: {monitor.first}"
            break

        if phase == "closure" and not pick:
            moving = arm.finger_speed_m_s() > CLOSE_STALL_SPEED_M_S or t - grasp_s < CLOSE_MIN_S
            close_stall_since = None if moving else (close_stall_since if close_stall_since is not None else t)
            closed = arm.finger_width_m() < 1e-3
            if closed or (close_stall_since is not None and t - close_stall_since >= CLOSE_STALL_S):
                closure_width = arm.finger_width_m()
                fingers = on_object & {"left", "right"}
                if len(fingers) == 0:
                    cause, detail = "empty", f"width {closure_width * 1e3:.1f} mm"
                    break
                if len(fingers) == 1:
                    cause, detail = "one-sided", f"only the {fingers.pop()} finger on the object"
                    break
                phase, lift_s, lift_phase_s = "lift", t, t
                support_z = world.on_hold()
                ctl.clear_target()
                p_tool, r_tool = arm.tool_pose()
                lift_goal = (p_tool + np.array([0.0, 0.0, LIFT_HEIGHT_M]), rg.quaternion_from_rotation(r_tool))
                ctl.set_target(t, lift_goal[0], lift_goal[1])
        elif phase in ("lift", "hold"):
            held = {"left", "right"} <= on_object
            height = world.height_above_support_m(p_obj, support_z)
            # (With the pick phases a slip is the library's to retry.)
            if not pick and not held and np.linalg.norm(p_obj - arm.tool_pose()[0]) > 0.03:
                cause, detail = "slipped", f"{phase}: object {height * 1e3:.0f} mm above its support, out of the hand"
                break
            if height >= LIFT_SUCCESS_M and held:
                lifted_since = lifted_since if lifted_since is not None else t
                phase = "hold"
                if t - lifted_since >= HOLD_S:
                    break
            else:
                lifted_since = None
                phase = "lift"
                if t - lift_phase_s > LIFT_TIMEOUT_S:
                    cause, detail = "lift-timeout", f"object {height * 1e3:.0f} mm above its support after {LIFT_TIMEOUT_S} s"
                    break

    if pick:
        closure_width = hand.width_m
    success = cause is None
    if not success and pre_contact is not None and cause not in ("reflex", "limit"):
        detail = f"{cause} after: {pre_contact}; {detail}"
        cause = "knocked"
    return TrialResult(
        success=success,
        cause="" if success else cause,
        detail=detail if not success else (pre_contact or ""),
        time_s=t,
        grasp_event_s=grasp_s if grasp_s is not None else float("nan"),
        lift_start_s=lift_s if lift_s is not None else float("nan"),
        closure_width_m=closure_width,
        pre_closure_contact=pre_contact is not None,
        peak_force_approach_n=peaks["approach"],
        peak_force_closure_n=peaks["closure"],
        peak_force_lift_n=peaks["lift"],
        peak_force_raw_n=raw_peak,
        peak_tau_fraction=arm.peak_tau_fraction,
        limit_violations=monitor.violations,
        rejected_targets=rejected,
        effort_rad=effort_at_grasp,
        reach_s=reach_s if reach_s is not None else float("nan"),
        law=int(cfg.law),
        obstacle_clearance_m=obstacle_clearance if math.isfinite(obstacle_clearance) else float("nan"),
        wall_s=time.perf_counter() - wall0,
        params=asdict(params),
        attempts=int(out.attempt) if pick and out is not None else 1,
    )
