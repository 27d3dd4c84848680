# shellcheck shell=bash
# Sourced (not run) by scripts/ros_test.sh: makes ros_control available to the catkin build of
# ros1_wrapper/, or says why it is not.
#
#   source scripts/ros_control_underlay.sh [SRC_DIR]
#
# SRC_DIR (or $RG_ROS_CONTROL_SRC) is a directory with ros_control's release sources and their
# build.sh (the vendored tarballs: ros_control, realtime_tools, ros_controllers, control_toolbox,
# control_msgs). They are built once into <repo>/build/ros_control_ws (reused while the sources
# are the same: a checksum of SRC_DIR's files is kept beside the install space) and its install
# space is sourced, as an underlay of the project's workspace. Without SRC_DIR an installed
# ros_control (ROS Noetic's ros-noetic-ros-control, found by rospack) is used.
#
# Sets RG_ROS_CONTROL=1 when controller_manager and controller_interface are found, otherwise
# RG_ROS_CONTROL=0 and prints the reason: the caller skips the plugin's build and tests.
# Source it after unsetting CMAKE_PREFIX_PATH (an underlay's setup.bash extends it).
rg_underlay_repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rg_underlay_src="${1:-${RG_ROS_CONTROL_SRC:-}}"
RG_ROS_CONTROL=0
if [ -n "$rg_underlay_src" ]; then
  if [ ! -x "$rg_underlay_src/build.sh" ]; then
    echo "ros_control_underlay: no build.sh in '$rg_underlay_src' (RG_ROS_CONTROL_SRC): the ros_control plugin is skipped"
  else
    rg_underlay_ws="$rg_underlay_repo/build/ros_control_ws"
    rg_underlay_sum="$(cd "$rg_underlay_src" && find . -maxdepth 1 -type f -print0 | sort -z | xargs -0 sha256sum | sha256sum)"
    if [ -f "$rg_underlay_ws/install/setup.bash" ] && [ "$(cat "$rg_underlay_ws/sources.sha256" 2>/dev/null)" = "$rg_underlay_sum" ]; then
      echo "ros_control_underlay: reusing $rg_underlay_ws (same sources)"
    else
      echo "ros_control_underlay: building $rg_underlay_src into $rg_underlay_ws"
      rm -f "$rg_underlay_ws/sources.sha256"
      if JOBS="${RG_JOBS:-2}" "$rg_underlay_src/build.sh" "$rg_underlay_src" "$rg_underlay_ws"; then
        echo "$rg_underlay_sum" >"$rg_underlay_ws/sources.sha256"
      else
        echo "ros_control_underlay: build.sh failed" >&2
        return 1
      fi
    fi
    set +u
    # shellcheck disable=SC1091
    source "$rg_underlay_ws/install/setup.bash"
    set -u
  fi
fi
if rospack find controller_manager >/dev/null 2>&1 && rospack find controller_interface >/dev/null 2>&1; then
  RG_ROS_CONTROL=1
  echo "ros_control_underlay: controller_manager at $(rospack find controller_manager)"
elif [ -z "$rg_underlay_src" ]; then
  echo "ros_control_underlay: RG_ROS_CONTROL_SRC is not set and no ros_control is installed: the ros_control plugin and its tests are skipped"
fi
export RG_ROS_CONTROL
unset rg_underlay_repo rg_underlay_src rg_underlay_ws rg_underlay_sum
