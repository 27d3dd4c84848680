"""python -m franka_emulator: a Panda with a Franka Hand behind libfranka 0.9.2's network protocol, over the
physics/ scene (the conveyor with a cube). With --ros it is also a ROS node: the perceived grasp target
(physics/'s perception model) on ~target (geometry_msgs/PoseStamped, panda_link0) and a JSON report of the
scene on ~report (std_msgs/String, 10 Hz: object height, lifted, reflexes, the robot's errors, peak force).
Run from the repository root with the physics venv's python (scripts/physics_env.sh)."""

import argparse
import dataclasses
import json
import signal
import sys
from pathlib import Path

from . import model_library
from .trials import ROWS_HELP, controller_parameters, trial_params

CLOCK_ORIGIN_S = 1000.0


def _floats(n):
    def parse(s):
        v = [float(x) for x in s.split(",")]
        if len(v) != n:
            raise argparse.ArgumentTypeError(f"expected {n} comma-separated numbers, got {len(v)}")
        return v

    return parse


def parse_args(argv):
    p = argparse.ArgumentParser(prog="python -m franka_emulator", description=__doc__)
    p.add_argument("--ip", default="127.0.0.1", help="address to serve on (franka_control's robot_ip)")
    p.add_argument("--speed-m-min", type=float, default=5.0, help="belt speed [m/min]")
    p.add_argument("--cube-size-m", type=float, default=0.05)
    p.add_argument("--mass-kg", type=float, default=0.2)
    p.add_argument("--start-offset-m", type=float, default=0.0, help="cube start along the belt from y = -0.45 m")
    p.add_argument("--seed", type=int, default=1, help="estimate offset/noise and perception noise")
    p.add_argument("--row", default=None,
                   help="a measured row's trial instead (franka_emulator/trials.py: " + ROWS_HELP + "; "
                        "--index and --seed choose the trial as physics/bench.py draws it)")
    p.add_argument("--index", type=int, default=0, help="trial index within --row")
    p.add_argument("--controller-config-out", default=None,
                   help="write the controller parameters the trial's task sets (YAML, for roslaunch)")
    p.add_argument("--obstacle", type=_floats(6), default=None, help="box cx,cy,cz,hx,hy,hz [m] in the scene")
    p.add_argument("--obstacle-until-recovery", action="store_true",
                   help="the obstacle is taken away at the first AutomaticErrorRecovery")
    p.add_argument("--q0", type=_floats(7), default=None, help="start configuration (default: the ready pose)")
    p.add_argument("--duration-s", type=float, default=float("inf"), help="emulated time to run")
    p.add_argument("--model-dir", default="build/franka_emulator", help="where the model library is built")
    p.add_argument("--report", default=None, help="write the final report (JSON) here")
    p.add_argument("--ros", action="store_true", help="publish ~target and ~report (needs rospy)")
    p.add_argument("--exit-when-done", action="store_true",
                   help="end once the object is lifted (5 cm for 1 s) or past the photocell (a trial)")
    p.add_argument("--ready-file", default=None, help="written once the servers listen (for scripts)")
    args, _ = p.parse_known_args(argv)  # roslaunch appends __name:= and __log:=
    if args.obstacle is not None:
        args.obstacle = (tuple(args.obstacle[:3]), tuple(args.obstacle[3:]))
    return args


class RosLink:
    """The emulator's ROS side (rospy from the system's ROS, appended to the path after the venv's packages)."""

    def __init__(self):
        try:
            import rospy  # noqa: F401
        except ImportError:
            sys.path.append("/usr/lib/python3/dist-packages")
        import rospy
        from geometry_msgs.msg import PoseStamped
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import String

        rospy.init_node("franka_emulator", disable_signals=True)
        self.rospy, self.PoseStamped, self.String = rospy, PoseStamped, String
        self.target_pub = rospy.Publisher("~target", PoseStamped, queue_size=10)
        self.report_pub = rospy.Publisher("~report", String, queue_size=10, latch=True)
        # The emulated robot is the cell's clock: ROS time = CLOCK_ORIGIN_S + emulated time, on /clock every
        # cycle (nodes with /use_sim_time; a zero ROS time means "no time yet" to them, hence the origin).
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10, tcp_nodelay=True)
        self.clock = Clock()

    def is_shutdown(self):
        return self.rospy.is_shutdown()

    def tick(self, t_s):
        self.clock.clock = self.rospy.Time.from_sec(CLOCK_ORIGIN_S + t_s)
        self.clock_pub.publish(self.clock)

    def target(self, target):
        stamp_s, pos, quat = target
        msg = self.PoseStamped()
        # Stamped when it was measured (it arrives the latency later), in the emulator's clock.
        msg.header.stamp = self.rospy.Time.from_sec(CLOCK_ORIGIN_S + stamp_s)
        msg.header.frame_id = "panda_link0"
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (float(v) for v in pos)
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = (float(v) for v in quat)
        self.target_pub.publish(msg)

    def report(self, rep):
        self.report_pub.publish(self.String(data=json.dumps(rep)))


def trial_for(args):
    """The trial (physics/trial.py's TrialParams): a measured row's, or the conveyor with the options'
    cube, speed and placement (the sensor models physics/'s defaults)."""
    from physics import trial

    if args.row is not None:
        p = trial_params(args.row, args.index, args.seed)
    else:
        p = trial.TrialParams(speed_m_min=args.speed_m_min, cube_size_m=args.cube_size_m, mass_kg=args.mass_kg,
                              start_offset_m=args.start_offset_m, seed=args.seed)
    return dataclasses.replace(p, obstacle=args.obstacle)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    from .model_library import Model
    from .server import Emulator

    lib = model_library.build(args.model_dir)
    model = Model(lib)
    emu = Emulator(args, model, Path(lib).read_bytes(), trial_for(args))
    if args.controller_config_out:
        values = controller_parameters(emu.params, emu.world.world)
        # YAML (JSON is YAML): rosparam loads it.
        Path(args.controller_config_out).write_text(json.dumps({"reactive_grasp_controller": values} if values else {}))
    ros = RosLink() if args.ros else None

    def on_term(*_):
        raise KeyboardInterrupt  # SIGTERM (a script's kill, roslaunch): end the loop, write the report

    signal.signal(signal.SIGTERM, on_term)
    emu.say(f"serving robot on {args.ip}:1337, gripper on {args.ip}:1338; model library {lib}")
    if args.ready_file:
        Path(args.ready_file).write_text("ready\n")
    try:
        emu.run(args.duration_s, ros)
    except KeyboardInterrupt:
        pass
    finally:
        if args.report:
            Path(args.report).write_text(emu.summary_json())
        if ros is not None:
            ros.report(emu.report())
    return 0


if __name__ == "__main__":
    sys.exit(main())
