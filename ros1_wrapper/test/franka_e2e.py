#!/usr/bin/env python3
"""rostest franka_e2e: launch/franka.launch as a robot owner runs it (the real franka_control_node with
franka_hw and libfranka, franka_state_controller, franka_gripper_node, the plugin, franka_gripper_bridge)
against the emulated Panda (franka_emulator, started by scripts/franka_test.sh before the launch), which
steps physics/'s MuJoCo scene and publishes its perception on /franka_emulator/target and a report of the
scene (object height, reflexes, the robot's errors) on /franka_emulator/report.

Scenarios (the first argument):
- pick: the 5 cm cube on the belt at 5 m/min is picked (APPROACHING ... CLOSING, LIFTING, DONE) and lifted
  in the physics (its bottom 5 cm above the belt for 1 s); then a stop/start through controller_manager
  (~stop, the stream at rest, switch off, switch on: the libfranka motion ends and a new one starts); zero
  robot errors and no reflex in the whole run.
- collision: a wall the controller does not know stands between the arm and the belt: the arm touches it,
  the robot's reflex stops the motion (cartesian/joint reflex, franka_control logs libfranka's error),
  the error_recovery action recovers (the emulator takes the wall away then), franka_control restarts the
  motion and the plugin continues from rest: no stream-caused error, no further reflex.
"""

import json
import sys
import threading
import time
import unittest

import actionlib
import rospy
import rostest
from controller_manager_msgs.srv import ListControllers, SwitchController, SwitchControllerRequest
from franka_msgs.msg import ErrorRecoveryAction, ErrorRecoveryGoal, FrankaState
from rosgraph_msgs.msg import Log
from std_msgs.msg import String
from std_srvs.srv import Trigger

from reactive_grasp_ros.msg import Status

CONTROLLER = "reactive_grasp_controller"
STREAM_ERRORS = ("joint_motion_generator", "communication_constraints")


class Watch:
    """Everything the test reads, collected by the subscribers."""

    def __init__(self):
        self.lock = threading.Lock()
        self.phases = []
        self.status = None
        self.report = None
        self.state = None
        self.franka_errors = []  # franka_control's and franka_gripper's ERROR log lines
        self.robot_modes = set()
        rospy.Subscriber(f"/{CONTROLLER}/status", Status, self.on_status, queue_size=50)
        rospy.Subscriber("/franka_emulator/report", String, self.on_report, queue_size=10)
        rospy.Subscriber("/franka_state_controller/franka_states", FrankaState, self.on_state, queue_size=10)
        rospy.Subscriber("/rosout_agg", Log, self.on_log, queue_size=200)

    def on_status(self, msg):
        with self.lock:
            self.status = msg
            if not self.phases or self.phases[-1] != msg.phase_name:
                self.phases.append(msg.phase_name)

    def on_report(self, msg):
        with self.lock:
            self.report = json.loads(msg.data)

    def on_state(self, msg):
        with self.lock:
            self.state = msg
            self.robot_modes.add(msg.robot_mode)

    def on_log(self, msg):
        if msg.level >= Log.ERROR and msg.name in ("/franka_control", "/franka_gripper"):
            with self.lock:
                self.franka_errors.append(msg.msg)

    def wait(self, what, predicate, timeout_s):
        end = time.monotonic() + timeout_s
        while time.monotonic() < end and not rospy.is_shutdown():
            with self.lock:
                if predicate(self):
                    return True
            time.sleep(0.05)
        with self.lock:
            return predicate(self)

    def snapshot(self):
        with self.lock:
            return dict(phases=list(self.phases), report=self.report, franka_errors=list(self.franka_errors),
                        status=None if self.status is None else (self.status.phase_name, self.status.stop_reason_text))


def stream_errors(report):
    return [e for e in report["errors"] if any(s in n for n in e[1] for s in STREAM_ERRORS)]


def switch(start, stop):
    rospy.wait_for_service("/controller_manager/switch_controller", 20)
    req = SwitchControllerRequest(start_controllers=start, stop_controllers=stop,
                                  strictness=SwitchControllerRequest.STRICT, start_asap=False, timeout=5.0)
    return rospy.ServiceProxy("/controller_manager/switch_controller", SwitchController)(req).ok


def controller_state(name):
    rospy.wait_for_service("/controller_manager/list_controllers", 20)
    for c in rospy.ServiceProxy("/controller_manager/list_controllers", ListControllers)().controller:
        if c.name == name:
            return c.state
    return None


class FrankaE2E(unittest.TestCase):
    watch = None

    def setUp(self):
        if FrankaE2E.watch is None:
            FrankaE2E.watch = Watch()
        self.w = FrankaE2E.watch
        self.assertTrue(self.w.wait("controller running", lambda w: w.status is not None and w.report is not None,
                                    120.0), f"no status or emulator report: {self.w.snapshot()}")

    def test_scenario(self):
        getattr(self, f"scenario_{SCENARIO}")()

    def assert_no_stream_errors(self):
        snap = self.w.snapshot()
        rep = snap["report"]
        self.assertEqual(stream_errors(rep), [], f"the robot refused the command stream: {rep['errors']}")
        self.assertEqual(rep["lost"], 0, f"states without a command during a motion: {rep}")
        self.assertEqual(rep["moves_rejected"], 0, rep)

    def scenario_pick(self):
        w = self.w
        ok = w.wait("lifted", lambda w: w.report["lifted"] and w.status.phase == Status.PHASE_DONE, 150.0)
        snap = w.snapshot()
        self.assertTrue(ok, f"not picked and lifted: {snap}")
        phases = snap["phases"]
        for p in ("approaching", "closing", "lifting", "done"):
            self.assertIn(p, phases, phases)
        order = [phases.index(p) for p in ("approaching", "closing", "lifting", "done")]
        self.assertEqual(order, sorted(order), phases)
        rep = snap["report"]
        self.assertEqual(rep["reflexes"], 0, rep)
        self.assertEqual(rep["errors"], [], rep)
        self.assertTrue(rep["is_grasped"], rep)  # libfranka's epsilon rule, as the gripper reports it
        self.assertEqual(snap["franka_errors"], [])
        self.assert_no_stream_errors()

        # Stop / start through controller_manager: ~stop ramps the stream to rest, then switch off and on.
        motions = rep["motions"]
        rospy.wait_for_service(f"/{CONTROLLER}/stop", 10)
        rospy.ServiceProxy(f"/{CONTROLLER}/stop", Trigger)()
        self.assertTrue(w.wait("at rest", lambda w: max(abs(v) for v in w.state.dq) < 1e-3, 10.0))
        time.sleep(0.5)
        self.assertTrue(switch([], [CONTROLLER]))
        self.assertEqual(controller_state(CONTROLLER), "stopped")
        self.assertTrue(w.wait("motion ended", lambda w: w.report["motion"] == 0 and w.state.robot_mode == 1, 10.0),
                        w.snapshot())
        self.assertTrue(switch([CONTROLLER], []))
        self.assertEqual(controller_state(CONTROLLER), "running")
        rospy.ServiceProxy(f"/{CONTROLLER}/start", Trigger)()
        self.assertTrue(w.wait("new motion", lambda w: w.report["motions"] == motions + 1 and w.state.robot_mode == 2,
                               10.0), w.snapshot())
        time.sleep(2.0)
        snap = w.snapshot()
        rep = snap["report"]
        self.assertEqual(rep["errors"], [], rep)
        self.assertTrue(rep["is_grasped"], rep)
        self.assertEqual(snap["franka_errors"], [])
        self.assert_no_stream_errors()

    def scenario_collision(self):
        w = self.w
        ok = w.wait("reflex", lambda w: w.report["reflexes"] >= 1, 60.0)
        snap = w.snapshot()
        self.assertTrue(ok, f"the arm never touched the wall: {snap}")
        rep = snap["report"]
        names = rep["errors"][0][1]
        self.assertTrue(set(names) <= {"cartesian_reflex", "joint_reflex"} and names, rep["errors"])
        # franka_control reports libfranka's ControlException (the Move aborted by the reflex).
        self.assertTrue(w.wait("franka_control error", lambda w: any("reflex" in e for e in w.franka_errors), 10.0),
                        w.snapshot())
        self.assertTrue(w.wait("reflex mode", lambda w: w.state.robot_mode == 4, 5.0))
        self.assertTrue(any(w.state.current_errors.cartesian_reflex or w.state.current_errors.joint_reflex
                            for _ in [0]))
        # The plugin's ~status says why it holds: the robot's mode and its errors, as libfranka names them.
        self.assertTrue(w.wait("reflex in ~status", lambda w: w.status.robot_mode == 4 and w.status.robot_mode_name ==
                               "reflex" and any(n in w.status.robot_current_errors for n in names), 10.0),
                        w.snapshot())
        self.assertTrue(any(n in w.status.robot_last_motion_errors for n in names), w.status.robot_last_motion_errors)
        motions = rep["motions"]
        client = actionlib.SimpleActionClient("/franka_control/error_recovery", ErrorRecoveryAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(10)))
        client.send_goal(ErrorRecoveryGoal())
        self.assertTrue(client.wait_for_result(rospy.Duration(10)))
        self.assertEqual(client.get_state(), actionlib.GoalStatus.SUCCEEDED)
        # franka_control starts a new motion for the running controller (reset: starting() from rest).
        self.assertTrue(w.wait("restarted", lambda w: w.report["motions"] == motions + 1 and w.state.robot_mode == 2,
                               10.0), w.snapshot())
        self.assertTrue(w.wait("moving again", lambda w: max(abs(v) for v in w.state.dq) > 0.01, 10.0), w.snapshot())
        time.sleep(3.0)
        snap = w.snapshot()
        rep = snap["report"]
        self.assertEqual(rep["reflexes"], 1, rep["errors"])
        self.assertFalse(any(w.state.current_errors.__getattribute__(s) for s in w.state.current_errors.__slots__))
        self.assertEqual((w.status.robot_mode, w.status.robot_current_errors), (2, "[]"))
        self.assert_no_stream_errors()
        # The documented procedure before the launch goes down: ~stop, at rest. (Shut down while the arm moves,
        # franka_hw finishes the motion with the last command and the robot refuses it: not the stream's fault.)
        rospy.ServiceProxy(f"/{CONTROLLER}/stop", Trigger)()
        self.assertTrue(w.wait("at rest", lambda w: max(abs(v) for v in w.state.dq) < 1e-3, 10.0))


SCENARIO = "pick"

if __name__ == "__main__":
    args = [a for a in rospy.myargv(sys.argv)[1:] if not a.startswith("--gtest")]
    SCENARIO = args[0] if args else "pick"
    rospy.init_node("franka_e2e")
    rostest.rosrun("reactive_grasp_ros", f"franka_e2e_{SCENARIO}", FrankaE2E, sys.argv)
