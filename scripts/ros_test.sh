#!/usr/bin/env bash
# Builds and tests the ROS 1 wrapper (ros1_wrapper/, catkin package reactive_grasp_ros) in a
# catkin workspace of its own, with Debian 12's ROS 1 packages (no /opt/ros; see
# docs/ROS_BUILD_NOTES.md). It installs nothing. The packages it needs:
#
#   apt-get install -y --no-install-recommends catkin catkin-tools ros-core-dev ros-base-dev rosbash python3-roslaunch python3-rostest librostest-dev libroscpp-dev libstd-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev libvisualization-msgs-dev libstd-srvs-dev libtf2-ros-dev libtf2-geometry-msgs-dev python3-tf2-ros liburdf-dev liburdfdom-dev liboctomap-dev libdynamicedt3d-dev libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure pluginlib-dev libactionlib-dev libactionlib-msgs-dev python3-actionlib-msgs libgtest-dev libbenchmark-dev cmake g++
#
# plus the Rust toolchain (cargo) that builds the core, as for scripts/test.sh.
#
# What it does: a workspace in $RG_ROS_WS (default <repo>/build-catkin-tools, or <repo>/build-ros
# with catkin_make) with src/reactive_grasp_ros a symbolic link to <repo>/ros1_wrapper; catkin
# build + catkin test (catkin_tools, package catkin-tools) or catkin_make, tests, run_tests
# (Release; Debian's python3 even where pyenv comes first on PATH; the gtests, then each rostest
# under its own master); the exit code is catkin_test_results' (neither `catkin test` nor
# catkin_make run_tests says reliably whether tests failed). The last line is "ros: N passed, N failed" (test cases, counted once).
#
# Environment: RG_ROS_BUILD_TOOL (catkin_tools, the default where installed, or catkin_make),
# RG_ROS_WS (workspace dir, reused between runs: incremental), RG_JOBS (default 2),
# RG_PANDA_URDF (default <repo>/ros1_wrapper/urdf/panda.urdf, the package's own), RG_ROS_CONTROL_SRC (ros_control's
# release sources with their build.sh: built once into <repo>/build/ros_control_ws and sourced as an
# underlay, see scripts/ros_control_underlay.sh; unset: an installed ros_control, or the plugin is
# skipped with the reason printed), RG_FRANKA_SRC / RG_FRANKA_PREFIX (the Franka stack: libfranka,
# franka_ros, xacro, see scripts/franka_underlay.sh; with it the plugin's franka_hw path and
# franka_gripper_bridge are built and scripts/franka_test.sh runs the franka_e2e rostest). Its first argument, if given, overrides RG_ROS_CONTROL_SRC.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
# The build tool: catkin_tools (`catkin build`, the user's tool; Debian package catkin-tools) when
# installed, else catkin_make; RG_ROS_BUILD_TOOL=catkin_make|catkin_tools chooses. Each has its
# own workspace (their build spaces differ).
tool="${RG_ROS_BUILD_TOOL:-}"
if [ -z "$tool" ]; then
  if command -v catkin >/dev/null && catkin build --help >/dev/null 2>&1; then tool=catkin_tools; else tool=catkin_make; fi
fi
case "$tool" in
  catkin_tools) ws="${RG_ROS_WS:-$repo/build-catkin-tools}" ;;
  catkin_make) ws="${RG_ROS_WS:-$repo/build-ros}" ;;
  *) echo "ros_test.sh: RG_ROS_BUILD_TOOL must be catkin_make or catkin_tools, not '$tool'" >&2; exit 2 ;;
esac
jobs="${RG_JOBS:-2}"
SECONDS=0
stage() { printf '== %s (at %ds)\n' "$1" "$SECONDS"; }

# Debian's python3 first (pyenv's lacks catkin_pkg, rospkg, ...), and a hostname that resolves.
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
export ROS_HOSTNAME=localhost
unset ROS_MASTER_URI ROS_IP ROS_PACKAGE_PATH CMAKE_PREFIX_PATH 2>/dev/null || true
export ROS_LOG_DIR="$ws/log"
if [ ! -x "$(command -v cargo || true)" ] && [ -x "$HOME/.cargo/bin/cargo" ]; then
  export PATH="$PATH:$HOME/.cargo/bin"
fi
for t in catkin_make catkin_test_results rostest cargo; do
  command -v "$t" >/dev/null || { echo "ros_test.sh: '$t' not found (see the apt-get line at the top)" >&2; exit 2; }
done

stage "ros_control (underlay)"
# shellcheck source=scripts/ros_control_underlay.sh
source "$repo/scripts/ros_control_underlay.sh" "${1:-${RG_ROS_CONTROL_SRC:-}}"

stage "Franka stack: libfranka, franka_ros, xacro (underlay)"
# shellcheck source=scripts/franka_underlay.sh
source "$repo/scripts/franka_underlay.sh"

urdf="${RG_PANDA_URDF:-$repo/ros1_wrapper/urdf/panda.urdf}"
if [ ! -f "$urdf" ]; then
  echo "ros_test.sh: panda.urdf not found at $urdf (set RG_PANDA_URDF)" >&2
  exit 2
fi
urdf="$(cd "$(dirname "$urdf")" && pwd)/$(basename "$urdf")"

stage "package.xml: ros_control is a dependency whatever ROS_DISTRO says (catkin orders by it)"
env -u ROS_DISTRO /usr/bin/python3 - "$repo/ros1_wrapper" <<'EOF'
import os, sys
from catkin_pkg.package import parse_package
p = parse_package(sys.argv[1])
p.evaluate_conditions(os.environ)
for kind in ("build_depends", "exec_depends"):
    have = {d.name for d in getattr(p, kind) if d.evaluated_condition}
    missing = {"pluginlib", "controller_interface", "hardware_interface"} - have
    if missing:
        sys.exit(f"package.xml: {sorted(missing)} dropped from {kind} without ROS_DISTRO")
EOF

stage "workspace $ws ($tool)"
mkdir -p "$ws/src" "$ROS_LOG_DIR"
ln -sfn "$repo/ros1_wrapper" "$ws/src/reactive_grasp_ros"
cd "$ws"
cmake_flags=(-DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3
             -DCMAKE_BUILD_TYPE=Release "-DRG_PANDA_URDF=$urdf" "-DRG_REQUIRE_ROS_CONTROL=$RG_ROS_CONTROL"
             "-DRG_REQUIRE_FRANKA_GRIPPER=$RG_FRANKA" "-DRG_REQUIRE_FRANKA_HW=$RG_FRANKA")

if [ "$tool" = catkin_tools ]; then
  # What the README's Noetic instructions run: catkin init / config / build / test.
  [ -d .catkin_tools ] || catkin init >/dev/null
  catkin config --cmake-args "${cmake_flags[@]}" >/dev/null
  stage "catkin build (the Rust core through cmake/ReactiveGraspCargo.cmake, the package)"
  catkin build -j"$jobs" --no-status --no-notify reactive_grasp_ros
  set +u
  # shellcheck disable=SC1091
  source devel/setup.bash
  set -u
  results=build/reactive_grasp_ros/test_results
  rm -rf "$results"
  stage "catkin test (gtests, then rostests with their own masters)"
  catkin test -j1 --no-status --no-notify reactive_grasp_ros ||
    echo "ros_test.sh: catkin test exited $? (results are checked below)"
else
  stage "catkin_make (the Rust core through cmake/ReactiveGraspCargo.cmake, the package)"
  catkin_make "${cmake_flags[@]}" -j"$jobs"
  stage "catkin_make tests"
  catkin_make tests -j"$jobs"
  set +u
  # shellcheck disable=SC1091
  source devel/setup.bash
  set -u
  results=build/test_results
  rm -rf "$results"
  stage "catkin_make run_tests (gtests, then rostests with their own masters)"
  # Its exit code says nothing about the tests (it is 0 when tests fail): catkin_test_results does.
  catkin_make run_tests -j1 || echo "ros_test.sh: catkin_make run_tests exited $? (results are checked below)"
fi

franka_rc=0
if [ "$RG_FRANKA" = 1 ] && [ "$RG_ROS_CONTROL" = 1 ]; then
  stage "franka_e2e: franka.launch against the emulated Panda (scripts/franka_test.sh)"
  bash "$repo/scripts/franka_test.sh" "$results" || franka_rc=$?
else
  echo "ros_test.sh: franka_e2e skipped (needs the Franka stack and ros_control: RG_FRANKA=$RG_FRANKA, RG_ROS_CONTROL=$RG_ROS_CONTROL)"
fi

stage "results"
rc=0
catkin_test_results "$results" || rc=$?
# catkin_test_results counts gtest 1.12 files twice and rostest's wrapper files too: count the
# test cases once (the rosunit-*.xml / gtest-*.xml files, not the rostest-* wrappers).
/usr/bin/python3 - "$results" <<'EOF'
import glob, sys, xml.etree.ElementTree as ET
t = f = 0
for p in sorted(glob.glob(sys.argv[1] + "/**/*.xml", recursive=True)):
    if "/rostest-" in p:
        continue
    try:
        r = ET.parse(p).getroot()
    except ET.ParseError:
        print(f"unreadable result file {p}")
        f += 1
        continue
    if r.tag == "testsuites" or r.tag == "testsuite":
        t += int(r.get("tests", 0))
        f += int(r.get("failures", 0)) + int(r.get("errors", 0))
print(f"ros: {t - f} passed, {f} failed")
EOF
if [ "$franka_rc" -ne 0 ]; then
  echo "ros_test.sh: scripts/franka_test.sh exited $franka_rc" >&2
  rc=1
fi
if [ "$rc" -eq 0 ] && ! ls "$results"/reactive_grasp_ros/*.xml >/dev/null 2>&1; then
  echo "ros_test.sh: no test results were written" >&2
  rc=1
fi
stage "done (exit $rc)"
exit "$rc"
