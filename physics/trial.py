"""One physics trial: perception -> reactive_grasp planner (its setpoint period) -> interpolator (1 kHz) -> the
Franka joint velocity interface -> MuJoCo (1 ms steps), with the hand, the collision reflex, the lift and the
outcome with its cause. The conveyor, tabletop, handover and curved-path tasks are physics/world.py's.

What the library hears is what a Franka cell's sensors report (physics/sensors.py, the default): camera
frames the hand can hide, with varying latency and dropped frames; the external force estimate with a
per-trial offset and noise, from franka_state_controller's 30 Hz topic (or the 1 kHz robot state); the
gripper's widths as franka_gripper_node publishes them, holding by the ROS wrapper's width rule.
`exact_sensing` (a labelled option) gives it the physics' exact values instead.

The harness's own part of the pick (the paper's controller and the baselines, which end at the grasp pose):
1. Approach: perceived object poses go to rg_controller_set_target as the grasp pose: the cube's centre,
   tool z down, the cube's yaw folded to the nearest of its four symmetric grasps (rgc's cube_grasp_yaw);
   raised where needed so the fingertips, 9.5 mm below the tool frame, stay 5 mm above the belt (2 mm for
   the 2.5 cm cube, 0 for the 5 cm one).
2. On the library's grasp event the hand closes with the pick's grasp force (gripper_force_n); perception
   keeps feeding the target.
3. Closure ends when the hand says so: with sensors, the wrapper's rule on the published widths (stalled:
   holding, or not); exact, the fingers' true stall (below 2 mm/s for 30 ms) and both fingers on the object.
   Not holding: the hand opens and the controller approaches again, up to the pick's pick_max_attempts.
4. Holding: rg_controller_clear_target, then a fixed target 10 cm above the tool's position at the end of
   closure, the tool's orientation then, re-stamped at the perception rate (not perceived: the harness's
   own goal).
With the library's pick phases (`pick_enabled`, the default) steps 2-4 are the library's: the hand follows
`gripper_command` (CLOSE: grasp with `gripper_force_n`; OPEN: open), and the harness reports the hand with
rg_controller_set_gripper_state and the force with rg_controller_set_external_force as the sensors deliver
them (exact: every planner cycle, the hand's true state: moving until the fingers stall or close fully,
holding = stalled with both fingers on the object, lost once no finger has touched it for 0.1 s). An empty
closure or a slip is the library's to retry; the trial fails when the library reports FAILED (with the last
miss as the cause) or by the deadline.
Reach (the paper's Table 2 criterion, §5.1: "reach the target pose with the end effector with a maximum
error norm of 2.5 cm and 0.3 radians", the gripper not considered): at every planner cycle before the grasp
event the measured tool pose against the true grasp pose of the object (the physics' pose, not the
perceived one); `reach_s` is the first cycle within both.
5. Success: the object's bottom at least 5 cm above its support (the belt, the table; in the handover and
   on the curve, where the carrier let go), continuously for 1 s, and both fingers still on it, with no
   reflex. The lift has 4 s to get there. (The harness judges outcomes on the physics' truth.)
"""

import math
import time
from dataclasses import asdict, dataclass, field

import mujoco
import numpy as np

import reactive_grasp as rg

from . import scene
from .franka import HAND_MAX_WIDTH_M, Panda
from .sensors import Camera, ForceReport, GripperReport, exp_so3  # noqa: F401 (exp_so3: importable here)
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

CAUSES = ("reflex", "knocked", "empty", "one-sided", "slipped", "lift-timeout", "deadline", "limit", "stale")
# The controller holding still on a stale target this long ends the trial (cause "stale": it waits for a
# perception that does not come, e.g. the object hidden by the hand).
STALE_FAIL_S = 2.0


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
    # "conveyor", "tabletop", "handover" or "curve" (physics/world.py).
    task: str = "conveyor"
    # Tabletop: pushes (t_s, duration_s, dx_m, dy_m). Tabletop and handover: the object's start (x, y, z);
    # handover: the object's orientation (w, x, y, z, the grasp's) and the drift of the person's hand.
    pushes: tuple = ()
    object_xyz_m: tuple = None
    object_quat_wxyz: tuple = None
    drift_amplitude_m: tuple = (0.0, 0.0, 0.0)
    drift_frequency_hz: tuple = (0.0, 0.0, 0.0)
    drift_phase_rad: tuple = (0.0, 0.0, 0.0)
    # The harness's own closure (the three laws): the grasp force and the attempts; None: the pick's
    # (the library's gripper_force_n and pick_max_attempts), so every method closes alike.
    grasp_force_n: float = None
    attempts: int = None
    reflex: bool = True
    # Sensing (physics/sensors.py). False, the default: the sensors as a Franka cell has them (force estimate
    # with a per-trial offset and noise from franka_state_controller's topic or the robot state, the gripper
    # as franka_gripper_node and the wrapper's holding rule report it, a camera the hand occludes, varying
    # latency, dropped frames). True: the physics' exact values (the labelled ideal option).
    exact_sensing: bool = False
    force_mode: str = "topic"
    force_offset_max_n: float = 4.0
    force_noise_n: float = 1.0
    force_latency_s: float = 0.03
    latency_jitter_s: float = 0.02
    drop_probability: float = 0.05
    occlusion: bool = True
    # The belt's friction coefficient (None: scene.BELT_FRICTION; low: the cube slides when the belt changes speed).
    belt_friction: float = None
    # Conveyor: a person nudges the cube during the descent: once the tool is within `trigger_m` above the
    # cube's top and 5 cm of it across, after `delay_s`, a finger pushes it by (dx, dy) m over `duration_s`
    # (trigger_m, delay_s, duration_s, dx_m, dy_m).
    nudge: tuple = None
    # Curve (Table 2's curved path): the carrier's circle (centre x, y, z; radius; start angle; sense +-1).
    curve: tuple = None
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
    # Attempts made (the library's with the pick phases, the harness's closure otherwise).
    attempts: int = 1
    # Perception frames captured, hidden by the robot, dropped at random.
    frames: int = 0
    frames_occluded: int = 0
    frames_dropped: int = 0
    # External force reports the controller refused.
    rejected_forces: int = 0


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
            return False
        """Sends a changed command to the hand; True when it changed."""
        self.cmd, self.since, self.stall_since = out.gripper_command, t, None
        self.moving, self.holding = True, False
        if self.cmd == rg.GripperCommand.CLOSE:
            arm.hand_grasp(out.gripper_force_n)
        elif self.cmd == rg.GripperCommand.OPEN:
            arm.hand_open()
        return True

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
        z = z if params.task in ("handover", "curve") else None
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
        belt_friction=params.belt_friction,
        pusher=params.nudge is not None,
    )
    xml, bodies = scene.scene_xml(opts)
    m = mujoco.MjModel.from_xml_string(xml)
    return m, mujoco.MjData(m), bodies


# Seeds of the sensor models' draws, beside the trial's seed (so the perception noise does not depend on them).
SENSOR_SEED = 0x5E75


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
    ctl = rg.Controller(model, cfg)
    # The harness's closure closes as the pick does: its grasp force and its attempts.
    grasp_force_n = params.grasp_force_n if params.grasp_force_n is not None else float(cfg.gripper_force_n)
    max_attempts = params.attempts if params.attempts is not None else int(cfg.pick_max_attempts)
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
    half = 0.5 * params.cube_size_m
    exact = params.exact_sensing
    camera = Camera(m, d, rng, obj, half, arm.robot_bodies, params.perception_hz, params.latency_s,
                    jitter_s=0.0 if exact else params.latency_jitter_s,
                    drop_probability=0.0 if exact else params.drop_probability,
                    occlusion=params.occlusion and not exact, position_noise_m=params.position_noise_m,
                    orientation_noise_rad=params.orientation_noise_rad, dropout=params.dropout)
    sensor_rng = np.random.default_rng([params.seed, SENSOR_SEED])
    force_report = None if exact else ForceReport(sensor_rng, params.force_mode, params.force_offset_max_n,
                                                  params.force_noise_n, latency_s=params.force_latency_s,
                                                  state_period_s=DT_S)
    # franka_gripper_node's timers are not the controller's: their phases are drawn per trial.
    grip_report = None if exact else GripperReport(read_phase_s=float(sensor_rng.uniform(0.0, 0.1)),
                                                   publish_phase_s=float(sensor_rng.uniform(0.0, 1.0 / 30.0)))
    grip_state = None  # the last gripper report (stamp, width, moving, holding)
    force_rejected = 0

    next_plan = 0.0
    next_restamp = 0.0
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
    on_support = params.task not in ("handover", "curve")
    grasp_dz = max(0.0, FINGERTIP_BELOW_TCP_M + FINGERTIP_CLEARANCE_M - half) if on_support else 0.0
    hand = PickHand() if pick else None
    attempt = 0  # the harness's closures (without the pick phases)
    closing_since = None
    out = None
    lift_phase_s = 0.0
    on_object = set()
    stale_since = None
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

        missed = world.missed(t, p_obj) if phase in ("approach", "reopen") else None
        if missed:
            cause, detail = "deadline", missed
            break

        # Perception: frames at its rate, hidden, dropped, delivered late (sensors.Camera).
        camera.capture(t, lambda: (p_obj.copy(), r_obj.copy()))
        for stamp, pos, rot in camera.deliver(t):
            if pick or phase in ("approach", "closure"):
                try:
                    ctl.set_target(stamp, pos + [0.0, 0.0, grasp_dz], world.grasp_quat_xyzw(rot))
                except rg.Error:
                    rejected += 1
        if phase in ("lift", "hold") and not pick and t + 1e-12 >= next_restamp:
            next_restamp = t + 1.0 / params.perception_hz
            ctl.set_target(t, lift_goal[0], lift_goal[1])

        # The robot's reports as a cell has them (sensors.py): the force estimate, the gripper's state.
        if not exact:
            g = grip_report.poll(t, arm.finger_width_m())
            if g is not None:
                grip_state = g
                if pick:
                    ctl.set_gripper_state(*g)
            f = force_report.poll(t, arm.wrench_f[:3]) if pick else None
            if f is not None:
                try:
                    ctl.set_external_force(*f)
                except rg.Error:
                    force_rejected += 1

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
            if pick and exact:
                # Exact sensing: the hand's true state and the physics' filtered force, every cycle.
                ctl.set_gripper_state(t, max(arm.finger_width_m(), 0.0), hand.moving, hand.holding)
                ctl.set_external_force(t, arm.wrench_f[:3])
            out = ctl.update(t, q, qd)
            interp.set_setpoint(out.qd_setpoint_rad_s, q)
            if out.stop_reason == rg.StopReason.TARGET_STALE:
                stale_since = t if stale_since is None else stale_since
                if t - stale_since >= STALE_FAIL_S:
                    cause = "stale"
                    detail = (f"{phase}: the controller held still on a stale target for {STALE_FAIL_S:g} s "
                              f"(phase {rg.Phase(out.phase).name}, {camera.occluded} of {camera.frames} frames hidden)")
                    break
            else:
                stale_since = None
            if pick:
                previous = "lift" if phase == "hold" else phase
                phase = PICK_STAGE.get(out.phase, previous)
                phase = "hold" if phase == "lift" and previous == "lift" and lifted_since is not None else phase
                if hand.command(arm, out, t) and grip_report is not None:
                    grip_report.command(out.gripper_command, out.gripper_width_m)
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
                phase, closing_since = "closure", t
                attempt += 1
                if grasp_s is None:
                    grasp_s, effort_at_grasp = t, effort
                arm.hand_grasp(grasp_force_n)
                if grip_report is not None:
                    grip_report.command(rg.GripperCommand.CLOSE)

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
        stage = {"hold": "lift", "reopen": "approach"}.get(phase, phase)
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
            # The harness's closure ends when the hand says so: exact, the fingers' true stall and contacts;
            # with sensors, the wrapper's rule on franka_gripper_node's widths (holding or not).
            ended, held_now = False, False
            if exact:
                moving = arm.finger_speed_m_s() > CLOSE_STALL_SPEED_M_S or t - closing_since < CLOSE_MIN_S
                close_stall_since = None if moving else (close_stall_since if close_stall_since is not None else t)
                closed = arm.finger_width_m() < 1e-3
                if closed or (close_stall_since is not None and t - close_stall_since >= CLOSE_STALL_S):
                    ended, held_now = True, not closed and {"left", "right"} <= on_object
            elif grip_state is not None and grip_state[0] > closing_since + CLOSE_MIN_S and not grip_state[2]:
                ended, held_now = True, grip_state[3]
            if ended:
                closure_width = arm.finger_width_m()
                fingers = on_object & {"left", "right"}
                if not held_now:
                    if closure_width < 1e-3 or not fingers:
                        cause, detail = "empty", f"width {closure_width * 1e3:.1f} mm"
                    else:
                        cause, detail = "one-sided", f"only the {sorted(fingers)} finger on the object"
                    if attempt >= max_attempts:
                        detail = f"{attempt} attempts: {detail}"
                        break
                    # Open and let the controller approach again (a new grasp event once it is there).
                    cause = None
                    phase, closing_since = "reopen", t
                    arm.hand_open()
                    if grip_report is not None:
                        grip_report.command(rg.GripperCommand.OPEN, HAND_MAX_WIDTH_M)
                    ctl.clear_target()
                else:
                    phase, lift_s, lift_phase_s = "lift", t, t
                    support_z = world.on_hold()
                    ctl.clear_target()
                    p_tool, r_tool = arm.tool_pose()
                    lift_goal = (p_tool + np.array([0.0, 0.0, LIFT_HEIGHT_M]), rg.quaternion_from_rotation(r_tool))
                    ctl.set_target(t, lift_goal[0], lift_goal[1])
                    next_restamp = t + 1.0 / params.perception_hz
        elif phase == "reopen":
            opened = (arm.finger_width_m() >= HAND_MAX_WIDTH_M - 1e-3 if exact
                      else grip_state is not None and grip_state[0] > closing_since + CLOSE_MIN_S and not grip_state[2])
            if opened:
                phase = "approach"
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
        attempts=int(out.attempt) if pick and out is not None else max(attempt, 1),
        frames=camera.frames,
        frames_occluded=camera.occluded,
        frames_dropped=camera.dropped,
        rejected_forces=force_rejected,
    )

