#!/usr/bin/env bash
# Installs the Debian 12 packages the tests need (scripts/test.sh runs this first; so does CI,
# through .ci/run -> scripts/test.sh). Installs only what is missing: on a machine that has
# everything it does nothing and needs no privileges. Otherwise it runs apt-get as root (or
# through sudo); without either it lists the missing packages and fails.
set -euo pipefail

# fonts-dejavu-core: the PNG plot test (plotters renders text with a TTF at run time).
# The rest: the C/C++ side (CMake build, gtest suites, URDF/KDL comparisons, benchmarks) and ROS 1.
packages=(
  fonts-dejavu-core
  cmake g++ pkg-config git
  libgtest-dev libeigen3-dev liburdfdom-dev liborocos-kdl-dev libkdl-parser-dev nlohmann-json3-dev
  libbenchmark-dev
  # scripts/check_format.sh: one .clang-format for all C/C++.
  clang-format
  # The ROS 1 wrapper (scripts/ros_test.sh): Debian 12's own ROS 1 packages (no /opt/ros).
  catkin ros-core-dev ros-base-dev rosbash python3-roslaunch python3-rostest librostest-dev libroscpp-dev
  libstd-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev libvisualization-msgs-dev libstd-srvs-dev
  libtf2-ros-dev libtf2-geometry-msgs-dev python3-tf2-ros liburdf-dev liboctomap-dev libdynamicedt3d-dev
  libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure pluginlib-dev
  # The ~pick action: actionlib's server and the generation of action messages.
  libactionlib-dev libactionlib-msgs-dev python3-actionlib-msgs
  # The RViz test: the shipped .rviz configuration in RViz on a virtual X server, a screenshot.
  rviz xvfb x11-apps x11-utils python3-visualization-msgs
  # catkin_tools: scripts/ros_test.sh builds and tests with `catkin build` / `catkin test`.
  catkin-tools
  # ros_control's vendored sources (built by scripts/ros_control_underlay.sh): velocity_controllers;
  # joint_trajectory_controller (and the node's trajectory command path: trajectory_msgs).
  libangles-dev libtrajectory-msgs-dev libactionlib-dev
  # The vendored Franka stack (libfranka 0.9.2, franka_ros 0.10.1; scripts/franka_underlay.sh builds it):
  # Poco for libfranka, tf/tf2_msgs for franka_control, actionlib for franka_gripper/franka_control, and
  # the two nodes franka_control.launch starts beside franka_control_node (launch/franka.launch, franka_e2e).
  libpoco-dev libtf-dev libtf2-msgs-dev libactionlib-msgs-dev
  ros-robot-state-publisher joint-state-publisher
  # franka_e2e's test node and the emulator (rospy): the message modules they import.
  python3-std-srvs python3-actionlib python3-geometry-msgs python3-rosgraph-msgs python3-std-msgs
  # The Python binding and the MuJoCo harness (scripts/physics_env.sh makes a venv from PyPI pins).
  python3-venv
)
if ! command -v dpkg-query >/dev/null; then
  echo "install_deps.sh: not a Debian system (no dpkg-query): install the equivalents of ${packages[*]} yourself" >&2
  exit 0
fi
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install_deps.sh: all ${#packages[@]} Debian packages are installed"
  exit 0
fi
if [ "$(id -u)" -eq 0 ]; then
  sudo=()
elif command -v sudo >/dev/null; then
  sudo=(sudo)
else
  echo "install_deps.sh: missing ${missing[*]}; run as root (or install sudo)" >&2
  exit 1
fi
echo "== apt-get install ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
