"""The robot (TCP 1337 + UDP) and gripper (TCP 1338 + UDP) servers around one emulated Panda, in
lockstep with the command exchange: during a motion each RobotState waits for the RobotCommand that
answers it before the physics advances 1 ms (a real-time kernel is not needed; the emulator never runs
ahead of the wall clock, so libfranka's own timeouts still hold). Idle, it streams states at 1 kHz."""

import json
import math
import select
import socket
import struct
import time

import numpy as np

from physics import scene, trial
from physics.sensors import Camera
from physics.world import TASKS, Conveyor

from . import protocol as P
from .robot import EstimateNoise, Robot

# franka_ros' ready pose (franka_control's move_to_start): where the emulated robot starts.
READY_Q_RAD = [0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4]
# /clock every this many cycles (5 ms of ROS time resolution: rospy's publish costs about as much as a
# physics step, so every cycle would halve the emulator's speed).
CLOCK_EVERY = 5
# A trial whose hand has held the object this long without lifting it ends (a lift takes about 1.5 s to
# the 5 cm and the 1 s hold; the pick's own lift timeout is shorter).
HELD_NOT_LIFTED_S = 8.0
# How long the robot waits for the command of a state before it counts it as lost (wall clock).
COMMAND_WAIT_S = 0.5


class Client:
    def __init__(self, sock, header):
        self.sock = sock
        self.framer = P.Framer(header)
        self.addr = sock.getpeername()


class HeldWorld:
    """A physics/world.py task held still until the trial starts: the belt, the pushes, the person's hand
    run from the first motion the robot is asked for (the task's clock starts then, with the controller, as
    physics/'s trial starts with it, not with the emulator)."""

    def __init__(self, world, m, d):
        self.world, self.d = world, d
        self.conveyor = isinstance(world, Conveyor)
        if self.conveyor:
            self.belt_q = m.joint("belt_slide").qposadr[0]
            self.belt_v = m.joint("belt_slide").dofadr[0]
        self.obj_v = m.joint("object_free").dofadr[0]
        self.t0 = None

    def start(self, t):
        if self.t0 is None:
            self.t0 = t
            self.d.qvel[self.obj_v : self.obj_v + 3] = self.world.initial_object_velocity()

    def trial_t(self, t):
        """The task's time at emulated time `t` (None before the trial starts)."""
        return None if self.t0 is None else t - self.t0

    def before_step(self, t):
        if self.t0 is not None:
            self.world.before_step(t - self.t0)
        elif self.conveyor:
            self.d.qpos[self.belt_q] = 0.0
            self.d.qvel[self.belt_v] = 0.0
        else:
            self.world.before_step(0.0)


class Emulator:
    def __init__(self, args, model, model_bytes, params):
        """`params`: the trial (physics/trial.py's TrialParams: task, object, its motion, sensor settings)."""
        self.args, self.params = args, params
        # physics/'s scene and task for the trial (trial.build, world.TASKS), as physics/ runs it.
        m, d, bodies = trial.build(params)
        self.world = HeldWorld(TASKS[params.task](m, d, params), m, d)
        q0 = np.array(args.q0 if args.q0 else READY_Q_RAD)
        noise = EstimateNoise(force_offset_n=params.force_offset_max_n, force_noise_n=params.force_noise_n)
        self.robot = Robot(m, d, bodies, model, q0, seed=params.seed, noise=noise, world=self.world)
        self.m, self.d = m, d
        self.obj = m.body("object").id
        self.half_m = 0.5 * params.cube_size_m
        import mujoco

        mujoco.mj_forward(m, d)
        self.obstacle_mocap = m.body_mocapid[m.body("obstacle_body").id] if params.obstacle is not None else None
        self.model_bytes = model_bytes
        # physics/'s camera (sensors.Camera: occlusion by the robot, dropped frames, latency jitter, noise),
        # seeded as physics/'s trial seeds it, on the task's clock; the grasp target as the harness makes it.
        self.camera = Camera(m, d, np.random.default_rng(params.seed), self.obj, self.half_m,
                             self.robot.arm.robot_bodies, params.perception_hz, params.latency_s,
                             jitter_s=params.latency_jitter_s, drop_probability=params.drop_probability,
                             occlusion=params.occlusion, position_noise_m=params.position_noise_m,
                             orientation_noise_rad=params.orientation_noise_rad, dropout=params.dropout)
        on_support = params.task not in ("handover", "curve")
        self.grasp_dz = (max(0.0, trial.FINGERTIP_BELOW_TCP_M + trial.FINGERTIP_CLEARANCE_M - self.half_m)
                         if on_support else 0.0)
        self.ros = None
        ip = args.ip
        self.robot_tcp = self._listen(ip, P.ROBOT_PORT)
        self.gripper_tcp = self._listen(ip, P.GRIPPER_PORT)
        self.robot_udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.robot_udp.bind((ip, 0))
        self.robot_udp.setblocking(False)
        self.gripper_udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.gripper_udp.bind((ip, 0))
        self.robot_client = self.gripper_client = None
        self.robot_dest = self.gripper_dest = None
        self.move_id = None
        self.commands_started = False
        self.answered = True
        self.gripper_msg = 0
        self.cmd_buf = np.zeros((), dtype=P.ROBOT_COMMAND)
        self.stats = dict(states=0, commands=0, lost=0, motions=0, moves_rejected=0, recoveries=0,
                          gripper_commands=[])
        # The object's support once the hand holds it (world.on_hold: the handover's person lets go then).
        self.support_z = None
        self.held_since = None  # since when the hand holds the object (is_grasped), continuously
        self.lifted_since = None
        self.lifted = False
        self.max_height_m = -1.0
        self.log = []

    @staticmethod
    def _listen(ip, port):
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind((ip, port))
        s.listen(2)
        return s

    def say(self, text):
        line = f"[franka_emulator t={self.robot.t:.3f}] {text}"
        self.log.append(line)
        print(line, flush=True)

    # --- robot TCP ---
    def _robot_request(self, c, cmd, cid, payload):
        r = self.robot
        ok = struct.pack("<B", 0)
        if cmd == P.CONNECT:
            version, udp_port = struct.unpack_from("<HH", payload)
            self.robot_dest = (c.addr[0], udp_port)
            status = 0 if version == P.ROBOT_VERSION else 1
            self._send(c, P.robot_response(cmd, cid, struct.pack("<BH", status, P.ROBOT_VERSION)))
            self.say(f"robot: Connect (version {version}, udp {udp_port})")
        elif cmd == P.SET_COLLISION_BEHAVIOR:
            from .robot import CollisionBehavior

            r.collision = CollisionBehavior.from_request(payload)
            self._send(c, P.robot_response(cmd, cid, ok))
            self.say(f"robot: SetCollisionBehavior upper torque {r.collision.upper_torque.tolist()} "
                     f"upper force {r.collision.upper_force.tolist()}")
        elif cmd == P.LOAD_MODEL_LIBRARY:
            arch, system = struct.unpack_from("<BB", payload)
            good = arch == 0 and system == 0
            body = ok + self.model_bytes if good else struct.pack("<B", 1)
            self._send(c, P.robot_response(cmd, cid, body))
            self.say(f"robot: LoadModelLibrary (architecture {arch}, system {system}): {len(self.model_bytes)} bytes")
        elif cmd == P.MOVE:
            ctrl, mg = struct.unpack_from("<II", payload)
            if mg != P.MOVE_MG_JOINT_VELOCITY or ctrl not in (P.MOVE_CTRL_JOINT_IMPEDANCE,):
                self._send(c, P.robot_response(cmd, cid, struct.pack("<B", P.MOVE_REJECTED)))
                self.stats["moves_rejected"] += 1
                self.say(f"robot: Move rejected (controller mode {ctrl}, motion generator {mg}: only joint "
                         "velocity with the joint impedance controller is emulated)")
            elif not r.start_motion():
                self._send(c, P.robot_response(cmd, cid, struct.pack("<B", P.MOVE_REJECTED)))
                self.stats["moves_rejected"] += 1
                self.say("robot: Move rejected (errors pending or a motion running)")
            else:
                self.move_id = cid
                self.commands_started = False
                self.world.start(r.t)
                self.stats["motions"] += 1
                self._send(c, P.robot_response(cmd, cid, struct.pack("<B", P.MOVE_MOTION_STARTED)))
                self.say("robot: Move (joint velocity, joint impedance) started")
        elif cmd == P.STOP_MOVE:
            if r.mg != P.MG_IDLE:
                r.end_motion()
                r.arm.q_d = r.arm.q().copy()
                if self.move_id is not None:
                    self._send(c, P.robot_response(P.MOVE, self.move_id, struct.pack("<B", P.MOVE_PREEMPTED)))
                    self.move_id = None
            self._send(c, P.robot_response(cmd, cid, ok))
            self.say("robot: StopMove")
        elif cmd == P.AUTOMATIC_ERROR_RECOVERY:
            done = r.recover()
            if done:
                self.stats["recoveries"] += 1
                if self.args.obstacle_until_recovery and self.obstacle_mocap is not None:
                    self.d.mocap_pos[self.obstacle_mocap] = scene.PARKED_M
                    self.say("obstacle removed")
            self._send(c, P.robot_response(cmd, cid, struct.pack("<B", 0 if done else 1)))
            self.say(f"robot: AutomaticErrorRecovery ({'recovered' if done else 'rejected: moving'})")
        elif cmd in (P.SET_JOINT_IMPEDANCE, P.SET_CARTESIAN_IMPEDANCE, P.SET_GUIDING_MODE, P.SET_FILTERS):
            self._send(c, P.robot_response(cmd, cid, ok))
            self.say(f"robot: command {cmd} accepted (no effect in the emulator)")
        elif cmd == P.SET_EE_TO_K:
            r.state["EE_T_K"][:] = np.frombuffer(payload, "<f8", 16)
            self._send(c, P.robot_response(cmd, cid, ok))
        elif cmd == P.SET_NE_TO_EE:
            ne = np.frombuffer(payload, "<f8", 16).reshape(4, 4, order="F")
            r.state["NE_T_EE"][:] = ne.reshape(16, order="F")
            f_t_ee = r.state["F_T_NE"].reshape(4, 4, order="F") @ ne
            r.F_T_EE_cm[:] = f_t_ee.reshape(16, order="F")
            r.state["F_T_EE"][:] = r.F_T_EE_cm
            self._send(c, P.robot_response(cmd, cid, ok))
        elif cmd == P.SET_LOAD:
            v = np.frombuffer(payload, "<f8", 13)
            r.state["m_load"][0] = v[0]
            r.state["F_x_Cload"][:] = v[1:4]
            r.state["I_load"][:] = v[4:13]
            self._send(c, P.robot_response(cmd, cid, ok))
        else:
            self._send(c, P.robot_response(cmd, cid, struct.pack("<B", 1)))
            self.say(f"robot: command {cmd} rejected (not emulated)")

    # --- gripper TCP ---
    def _gripper_request(self, c, cmd, cid, payload):
        hand, t = self.robot.hand, self.robot.t
        if cmd == P.G_CONNECT:
            version, udp_port = struct.unpack_from("<HH", payload)
            self.gripper_dest = (c.addr[0], udp_port)
            status = 0 if version == P.GRIPPER_VERSION else 1
            self._send(c, P.gripper_response(cmd, cid, struct.pack("<HH", status, P.GRIPPER_VERSION)))
            self.say(f"gripper: Connect (version {version}, udp {udp_port})")
            return
        if cmd == P.G_STOP:
            done = hand.stop()
            if done:
                self._send(c, P.gripper_response(self.pending_kind(done[0]), done[0], struct.pack("<H", done[1])))
            self._send(c, P.gripper_response(cmd, cid, struct.pack("<H", P.G_SUCCESS)))
            self.stats["gripper_commands"].append(("stop", t))
            return
        if cmd == P.G_HOMING:
            req = ()
        elif cmd == P.G_MOVE:
            req = struct.unpack_from("<dd", payload)
        elif cmd == P.G_GRASP:
            req = struct.unpack_from("<ddddd", payload)
        else:
            self._send(c, P.gripper_response(cmd, cid, struct.pack("<H", P.G_FAIL)))
            return
        self._kinds = getattr(self, "_kinds", {})
        self._kinds[cid] = cmd
        pre = hand.start(cmd, cid, req, t)
        if pre:
            self._send(c, P.gripper_response(self.pending_kind(pre[0]), pre[0], struct.pack("<H", pre[1])))
        name = {P.G_HOMING: "homing", P.G_MOVE: "move", P.G_GRASP: "grasp"}[cmd]
        self.stats["gripper_commands"].append((name, t) + tuple(req))
        self.say(f"gripper: {name} {['%.4f' % v for v in req]}")

    def pending_kind(self, cid):
        return getattr(self, "_kinds", {}).get(cid, P.G_MOVE)

    def _send(self, c, data):
        try:
            c.sock.sendall(data)
        except OSError as e:
            self.say(f"send failed: {e}")

    # --- sockets ---
    def poll(self, timeout):
        """Serves every readable socket; returns when something was read or the timeout passed."""
        socks = [self.robot_tcp, self.gripper_tcp, self.robot_udp]
        for c in (self.robot_client, self.gripper_client):
            if c is not None:
                socks.append(c.sock)
        readable, _, _ = select.select(socks, [], [], max(timeout, 0.0))
        for s in readable:
            if s is self.robot_tcp or s is self.gripper_tcp:
                conn, _ = s.accept()
                conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                if s is self.robot_tcp:
                    self.robot_client = Client(conn, P.ROBOT_HEADER)
                    self.say("robot: client connected")
                else:
                    self.gripper_client = Client(conn, P.GRIPPER_HEADER)
                    self.say("gripper: client connected")
            elif s is self.robot_udp:
                self._read_commands()
            else:
                c = self.robot_client if self.robot_client and s is self.robot_client.sock else self.gripper_client
                data = s.recv(65536)
                if not data:
                    self.say(("robot" if c is self.robot_client else "gripper") + ": client disconnected")
                    if c is self.robot_client:
                        self.robot_client, self.robot_dest = None, None
                        if self.robot.mg != P.MG_IDLE:
                            self.robot.end_motion()
                            self.robot.arm.q_d = self.robot.arm.q().copy()
                    else:
                        self.gripper_client, self.gripper_dest = None, None
                    s.close()
                    continue
                handler = self._robot_request if c is self.robot_client else self._gripper_request
                for cmd, cid, payload in c.framer.feed(data):
                    handler(c, cmd, cid, payload)
        return bool(readable)

    def _read_commands(self):
        r = self.robot
        while True:
            try:
                data = self.robot_udp.recv(4096)
            except BlockingIOError:
                return
            if len(data) != P.ROBOT_COMMAND.itemsize:
                self.say(f"robot: command of {len(data)} bytes ignored")
                continue
            cmd = np.frombuffer(data, dtype=P.ROBOT_COMMAND)[0]
            self.stats["commands"] += 1
            if int(cmd["message_id"]) != r.k + 1 or self.answered:
                continue  # an old state's answer: the robot uses the newest only
            self.answered = True
            self.commands_started = True
            r.lost = 0
            if r.mg == P.MG_IDLE:
                continue
            result = r.command(cmd["dq_c"], bool(cmd["motion_generation_finished"]))
            if result == "finished":
                self._move_done(P.MOVE_SUCCESS)
                self.say("robot: motion finished")
            elif result:
                self._move_done(P.MOVE_REFLEX_ABORTED)
                self.say(f"robot: command stream error: {', '.join(result)} ({r.check.detail}); motion aborted")

    def _move_done(self, status):
        if self.move_id is not None and self.robot_client is not None:
            self._send(self.robot_client, P.robot_response(P.MOVE, self.move_id, struct.pack("<B", status)))
        self.move_id = None
        self.commands_started = False

    # --- the loop ---
    def run(self, duration_s=math.inf, ros=None):
        self.ros = ros
        r = self.robot
        wall0 = time.monotonic()
        k0 = r.k
        last_report = -1.0
        while r.t < duration_s and (ros is None or not ros.is_shutdown()):
            if self.args.exit_when_done and self.outcome() is not None:
                self.say(f"trial over: {self.outcome()}")
                break
            # Wait for the answer to the last state while a motion runs (lockstep), else just serve sockets.
            in_motion = r.mg != P.MG_IDLE and self.commands_started and self.robot_dest is not None
            if in_motion and not self.answered:
                deadline = time.monotonic() + COMMAND_WAIT_S
                while not self.answered and r.mg != P.MG_IDLE:
                    left = deadline - time.monotonic()
                    if left <= 0:
                        break
                    self.poll(left)
                if not self.answered and r.mg != P.MG_IDLE:
                    self.stats["lost"] += 1
                    if r.lost_command():
                        self._move_done(P.MOVE_REFLEX_ABORTED)
                        self.say("robot: communication_constraints_violation; motion aborted")
            else:
                self.poll(0.0)
            was_reflex = r.mode == P.MODE_REFLEX
            r.step(commanded=self.answered or r.mg == P.MG_IDLE)
            if r.mode == P.MODE_REFLEX and not was_reflex:
                what = [n for n, e in zip(P.ERRORS, r.errors) if e]
                self.say(f"robot: reflex ({', '.join(what)}); {self.contact_text()}")
                self._move_done(P.MOVE_REFLEX_ABORTED)
            done = r.hand.step(r.t)
            if done and self.gripper_client is not None:
                cid, status = done
                self._send(self.gripper_client, P.gripper_response(self.pending_kind(cid), cid, struct.pack("<H", status)))
                self.say(f"gripper: command {cid} done, status {status}, width {r.hand.width_m() * 1e3:.1f} mm, "
                         f"grasped {r.hand.is_grasped()}")
            self._object()
            if self.robot_dest is not None:
                self.robot_udp.sendto(r.pack_state(), self.robot_dest)
                self.stats["states"] += 1
                self.answered = False
            if self.gripper_dest is not None and r.k % 10 == 0:
                self.gripper_msg += 1
                self.gripper_udp.sendto(P.GRIPPER_STATE.pack(self.gripper_msg, r.hand.width_m(), 0.08,
                                                             r.hand.is_grasped(), 30), self.gripper_dest)
            if ros is not None:
                if r.k % CLOCK_EVERY == 0:
                    ros.tick(r.t)
                self._perceive(ros)
                if r.t - last_report >= 0.1 - 1e-9:
                    last_report = r.t
                    ros.report(self.report())
            # Never ahead of the wall clock; behind it (a loaded machine), catch up without bursts.
            ahead = (r.k - k0) * 1e-3 - (time.monotonic() - wall0)
            if ahead > 0:
                time.sleep(ahead)
            elif ahead < -0.05:
                wall0, k0 = time.monotonic(), r.k

    def _perceive(self, ros):
        tt = self.world.trial_t(self.robot.t)
        if tt is None:
            return
        p_obj, r_obj = self.d.xpos[self.obj], self.d.xmat[self.obj].reshape(3, 3)
        self.camera.capture(tt, lambda: (p_obj.copy(), r_obj.copy()))
        for stamp, pos, rot in self.camera.deliver(tt):
            ros.target((stamp + self.world.t0, pos + [0.0, 0.0, self.grasp_dz], self.world.world.grasp_quat_xyzw(rot)))

    def grasping(self):
        """The hand grasps or holds (a Grasp running or succeeded): the task's deadline no longer applies."""
        hand = self.robot.hand
        return hand.is_grasped() or (hand.pending is not None and hand.pending[0] == P.G_GRASP)

    def outcome(self):
        """A trial's end (--exit-when-done): lifted (the harness's success: 5 cm above its support for 1 s,
        held), the task's deadline passed while the hand was not grasping (physics/world.py's missed: the
        photocell, 15 s to a grasp), or the object on the floor."""
        if self.lifted:
            return "lifted"
        p = self.d.xpos[self.obj]
        if p[2] < 0.0:
            return "dropped"
        if self.held_since is not None and self.robot.t - self.held_since >= HELD_NOT_LIFTED_S:
            return f"held, not lifted within {HELD_NOT_LIFTED_S:g} s of the grasp"
        tt = self.world.trial_t(self.robot.t)
        if tt is not None and not self.grasping() and self.max_height_m < trial.LIFT_SUCCESS_M:
            missed = self.world.world.missed(tt, p)
            if missed:
                return f"deadline: {missed}"
        return None

    def contact_text(self):
        names = []
        for body, geom, f, _ in self.robot.contacts:
            names.append(f"{self.m.body(body).name}-{self.m.geom(geom).name} {np.linalg.norm(f):.1f} N")
        return "contacts: " + (", ".join(sorted(set(names))) or "none")

    def _object(self):
        held = self.robot.hand.is_grasped()
        self.held_since = (self.held_since if self.held_since is not None else self.robot.t) if held else None
        if self.support_z is None:
            if not held:
                return
            self.support_z = self.world.world.on_hold()
        h = self.height_m()
        self.max_height_m = max(self.max_height_m, h)
        if h >= trial.LIFT_SUCCESS_M and held:
            self.lifted_since = self.robot.t if self.lifted_since is None else self.lifted_since
            if self.robot.t - self.lifted_since >= trial.HOLD_S:
                self.lifted = True
        else:
            self.lifted_since = None

    def height_m(self):
        """The object's bottom above its support (the task's until the hand holds it)."""
        support = self.world.world.support_z_m if self.support_z is None else self.support_z
        return float(self.world.world.height_above_support_m(self.d.xpos[self.obj], support))

    def report(self):
        r = self.robot
        p = self.d.xpos[self.obj]
        stream = [e for e in r.error_log if any("motion_generator" in n or "communication" in n for n in e[1])]
        return dict(
            t_s=round(r.t, 4), trial_t_s=None if self.world.t0 is None else round(r.t - self.world.t0, 4),
            object_xyz_m=[round(float(v), 5) for v in p],
            task=self.params.task, object_height_m=round(self.height_m(), 5),
            max_height_m=round(self.max_height_m, 5), lifted=self.lifted,
            finger_width_m=round(r.hand.width_m(), 5), is_grasped=r.hand.is_grasped(),
            robot_mode=int(r.mode), motion=int(r.mg), reflexes=r.reflexes,
            errors=[[round(t, 3), n] for t, n in r.error_log], stream_errors=len(stream),
            peak_force_n=round(r.peak_force_n, 2), q_rad=[round(float(v), 4) for v in r.arm.q()],
            states=self.stats["states"], commands=self.stats["commands"], lost=self.stats["lost"],
            motions=self.stats["motions"], recoveries=self.stats["recoveries"],
            moves_rejected=self.stats["moves_rejected"],
            belt_y_m=round(float(p[1]), 4), outcome=self.outcome(),
        )

    def summary_json(self):
        rep = self.report()
        rep["gripper_commands"] = self.stats["gripper_commands"]
        # The wall clock at the end (the first stamp of a ROS log line: what happened after the trial).
        rep["wall_end_s"] = time.time()
        return json.dumps(rep)
