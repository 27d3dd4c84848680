# shellcheck shell=bash
# Sourced (not run) by scripts/ros_test.sh after scripts/ros_control_underlay.sh: makes the Franka stack
# (libfranka 0.9.2, franka_ros 0.10.1: franka_hw, franka_control, franka_gripper, franka_msgs,
# franka_description, and xacro) available to the catkin build of ros1_wrapper/ and to the franka_e2e
# rostest, or says why it is not.
#
#   RG_FRANKA_SRC     the vendored release tarballs with their build.sh: built once into
#                     <repo>/build/franka on top of the ros_control underlay (<repo>/build/ros_control_ws/install),
#                     reused while the sources are the same (a checksum of RG_FRANKA_SRC's files is kept)
#   RG_FRANKA_PREFIX  instead: a prefix that build.sh has already built (its setup.bash is sourced)
#
# Neither: an installed franka_ros (ROS Noetic's ros-noetic-franka-ros, found by rospack) is used if any.
# Sets RG_FRANKA=1 when franka_control_node, franka_gripper_node and xacro are found, otherwise RG_FRANKA=0
# and prints the reason: the caller skips what needs them.
rg_franka_repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
RG_FRANKA=0
rg_franka_prefix="${RG_FRANKA_PREFIX:-}"
if [ -z "$rg_franka_prefix" ] && [ -n "${RG_FRANKA_SRC:-}" ]; then
  if [ ! -x "$RG_FRANKA_SRC/build.sh" ]; then
    echo "franka_underlay: no build.sh in '$RG_FRANKA_SRC' (RG_FRANKA_SRC): the Franka stack is skipped"
  else
    rg_franka_prefix="$rg_franka_repo/build/franka"
    rg_franka_sum="$(cd "$RG_FRANKA_SRC" && find . -maxdepth 1 -type f -print0 | sort -z | xargs -0 sha256sum | sha256sum)"
    if [ -f "$rg_franka_prefix/setup.bash" ] && [ "$(cat "$rg_franka_prefix/sources.sha256" 2>/dev/null)" = "$rg_franka_sum" ]; then
      echo "franka_underlay: reusing $rg_franka_prefix (same sources)"
    else
      rg_franka_underlay=()
      if [ -f "$rg_franka_repo/build/ros_control_ws/install/setup.bash" ]; then
        rg_franka_underlay=("$rg_franka_repo/build/ros_control_ws/install")
      fi
      echo "franka_underlay: building $RG_FRANKA_SRC into $rg_franka_prefix (on ${rg_franka_underlay[*]:-its own ros_control})"
      rm -f "$rg_franka_prefix/sources.sha256"
      if JOBS="${RG_JOBS:-2}" "$RG_FRANKA_SRC/build.sh" "$RG_FRANKA_SRC" "$rg_franka_prefix" "${rg_franka_underlay[@]}"; then
        echo "$rg_franka_sum" >"$rg_franka_prefix/sources.sha256"
      else
        echo "franka_underlay: build.sh failed" >&2
        return 1
      fi
    fi
  fi
fi
if [ -n "$rg_franka_prefix" ]; then
  if [ ! -f "$rg_franka_prefix/setup.bash" ]; then
    echo "franka_underlay: no setup.bash in '$rg_franka_prefix' (RG_FRANKA_PREFIX)" >&2
    return 1
  fi
  set +u
  # shellcheck disable=SC1091
  source "$rg_franka_prefix/setup.bash"
  set -u
fi
# A Franka prefix brings the ros_control underlay it was built on.
if [ "${RG_ROS_CONTROL:-0}" = 0 ] && rospack find controller_manager >/dev/null 2>&1 &&
   rospack find controller_interface >/dev/null 2>&1; then
  RG_ROS_CONTROL=1
  export RG_ROS_CONTROL
  echo "franka_underlay: ros_control from the Franka prefix's underlay at $(rospack find controller_manager)"
fi
if rospack find franka_control >/dev/null 2>&1 && rospack find franka_gripper >/dev/null 2>&1 &&
   rospack find xacro >/dev/null 2>&1; then
  RG_FRANKA=1
  echo "franka_underlay: franka_control at $(rospack find franka_control)"
elif [ -z "$rg_franka_prefix" ]; then
  echo "franka_underlay: neither RG_FRANKA_SRC nor RG_FRANKA_PREFIX is set and no franka_ros is installed: franka_e2e and the plugin's franka_hw path are skipped"
else
  echo "franka_underlay: franka_control/franka_gripper/xacro not found after sourcing $rg_franka_prefix" >&2
  return 1
fi
export RG_FRANKA
unset rg_franka_repo rg_franka_prefix rg_franka_sum rg_franka_underlay
