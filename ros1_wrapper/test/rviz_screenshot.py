#!/usr/bin/env python3
"""The shipped RViz configuration (rviz/reactive_grasp.rviz) opened in RViz on a virtual X server (Xvfb) beside
the running simulation (sim_rviz.test), then judged by a screenshot: RViz is still running with the
configuration's window, and its 3-D view shows the grasp target (the Pose display's axes: red x) and the
end-effector paths (the node's green EE+ / blue EE- line strips). The screenshot is kept as rviz_screenshot.png in
ROS_TEST_RESULTS_DIR (else ~/.ros) for a person to look at."""

import os
import subprocess
import sys
import tempfile
import time
import unittest

import rospy
import rostest
from visualization_msgs.msg import MarkerArray

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import xwd_image  # noqa: E402

PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG = os.path.join(PACKAGE_DIR, "rviz", "reactive_grasp.rviz")
SCREEN = (1280, 800)
PANEL_WIDTH_PX = 370  # RViz's Displays / Views panels on the left; the 3-D view is right of them


def count(rows, pred, x0):
    return sum(1 for row in rows for px in row[x0:] if pred(px))


class RvizScreenshot(unittest.TestCase):
    def setUp(self):
        self.procs = []
        self.tmp = tempfile.mkdtemp(prefix="rg-rviz-")

    def tearDown(self):
        for p in reversed(self.procs):
            p.terminate()
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                p.kill()

    def start(self, args, env=None):
        log = open(os.path.join(self.tmp, os.path.basename(args[0]) + ".log"), "w")
        p = subprocess.Popen(args, env=env, stdout=log, stderr=subprocess.STDOUT)
        self.procs.append(p)
        return p

    def test_the_shipped_config_shows_the_target_and_the_paths(self):
        paths = {"ee_plus": 0, "ee_minus": 0}

        def on_markers(msg):
            for m in msg.markers:
                if m.ns in paths:
                    paths[m.ns] = max(paths[m.ns], len(m.points))

        rospy.Subscriber("/reactive_grasp/markers", MarkerArray, on_markers)
        display = ":%d" % (50 + os.getpid() % 200)
        self.start(["Xvfb", display, "-screen", "0", "%dx%dx24" % SCREEN, "-nolisten", "tcp"])
        time.sleep(2.0)
        env = dict(os.environ, DISPLAY=display, LIBGL_ALWAYS_SOFTWARE="1")
        rviz = self.start(["rviz", "-d", CONFIG], env=env)
        # The node publishes the paths once it tracks the conveyor's object and RViz subscribes.
        deadline = time.time() + 60.0
        while time.time() < deadline and not (paths["ee_plus"] >= 2 and paths["ee_minus"] >= 10):
            time.sleep(0.2)
        self.assertGreaterEqual(paths["ee_plus"], 2, "no EE+ path on /reactive_grasp/markers (is RViz subscribed?)")
        time.sleep(3.0)  # a few frames with the paths
        self.assertIsNone(rviz.poll(), "RViz exited: see %s" % self.tmp)
        tree = subprocess.run(["xwininfo", "-root", "-tree", "-display", display], capture_output=True, text=True)
        self.assertIn('"reactive_grasp.rviz - RViz"', tree.stdout, "no RViz window with the shipped configuration")
        shot = os.path.join(self.tmp, "screen.xwd")
        subprocess.run(["xwd", "-root", "-display", display, "-out", shot], check=True)
        width, height, rows = xwd_image.read_xwd(shot)
        out_dir = os.environ.get("ROS_TEST_RESULTS_DIR", os.path.expanduser("~/.ros"))
        os.makedirs(out_dir, exist_ok=True)
        png = os.path.join(out_dir, "rviz_screenshot.png")
        xwd_image.write_png(png, width, height, rows)
        print("rviz screenshot: %s" % png)
        self.assertEqual((width, height), SCREEN)
        # The 3-D view: the Pose display's axes (its x axis red) and the paths (EE+ green, EE- blue).
        red = count(rows, lambda p: p[0] > 150 and p[1] < 90 and p[2] < 90, PANEL_WIDTH_PX)
        green = count(rows, lambda p: p[1] > 150 and p[0] < 120 and p[2] < 120, PANEL_WIDTH_PX)
        blue = count(rows, lambda p: p[2] > 180 and p[0] < 130 and p[1] < 170, PANEL_WIDTH_PX)
        print("3-D view pixels: target (red) %d, EE+ (green) %d, EE- (blue) %d" % (red, green, blue))
        self.assertGreater(red, 50, "no grasp target in the 3-D view (%s)" % png)
        self.assertGreater(green + blue, 30, "no end-effector path in the 3-D view (%s)" % png)


if __name__ == "__main__":
    rospy.init_node("rviz_screenshot")
    rostest.rosrun("reactive_grasp_ros", "rviz_screenshot", RvizScreenshot)
