#!/usr/bin/env bash
# The franka_e2e rostest: launch/franka.launch (the real franka_control_node, franka_state_controller,
# franka_gripper_node, the plugin, franka_gripper_bridge) against the emulated Panda of franka_emulator/
# (robot and gripper behind libfranka 0.9.2's protocol, physics/'s MuJoCo scene), one scenario at a time:
# for each, a roscore of its own, the emulator (before the launch: franka_control_node exits when nothing
# answers on robot_ip), then `rostest --reuse-master reactive_grasp_ros franka_e2e_<scenario>.test`.
# Then the emulator's own tests (pytest franka_emulator/tests).
#
#   scripts/franka_test.sh RESULTS_DIR
#
# Called by scripts/ros_test.sh with the catkin workspace's setup sourced (the Franka underlay included,
# scripts/franka_underlay.sh). Results (JUnit XML) go to RESULTS_DIR/reactive_grasp_ros/; the emulator's
# logs and reports to <repo>/build/franka_e2e/. Environment: RG_FRANKA_IP (default 127.0.0.1: the address
# the emulator serves and franka.launch's robot_ip), RG_FRANKA_SCENARIOS (default "pick collision").
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
results="$(mkdir -p "${1:?usage: franka_test.sh RESULTS_DIR}" && cd "$1" && pwd)"  # absolute: used from $repo too
ip="${RG_FRANKA_IP:-127.0.0.1}"
logs="$repo/build/franka_e2e"
mkdir -p "$logs"
SECONDS=0
python="$(cd "$repo" && bash scripts/physics_env.sh)"

echo "== franka_emulator: pytest franka_emulator/tests"
(cd "$repo" && "$python" -m pytest -q -p no:cacheprovider --junitxml="$results/reactive_grasp_ros/franka_emulator-pytest.xml" \
  franka_emulator/tests)

pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  pids=()
}
trap cleanup EXIT

free_port() {
  /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

rc=0
for scenario in ${RG_FRANKA_SCENARIOS:-pick collision}; do
  echo "== franka_e2e: $scenario (at ${SECONDS}s)"
  port="$(free_port)"
  export ROS_MASTER_URI="http://localhost:$port"
  roscore -p "$port" >"$logs/roscore_$scenario.log" 2>&1 &
  pids+=($!)
  for _ in $(seq 100); do rosparam list >/dev/null 2>&1 && break; sleep 0.2; done
  case "$scenario" in
    # A wall across the way from the ready pose to the belt (x 0.43-0.47 m, y -0.6..0.3 m, z 0.1-0.7 m),
    # which the controller is not told about.
    collision) extra=(--obstacle 0.45,-0.15,0.4,0.02,0.45,0.3 --obstacle-until-recovery) ;;
    *) extra=() ;;
  esac
  rm -f "$logs/ready_$scenario"
  (cd "$repo" && exec "$python" -m franka_emulator --ros --ip "$ip" --speed-m-min 5 --seed 1 "${extra[@]}" \
     --ready-file "$logs/ready_$scenario" --report "$logs/report_$scenario.json" \
     __name:=franka_emulator) >"$logs/emulator_$scenario.log" 2>&1 &
  pids+=($!)
  for _ in $(seq 300); do [ -f "$logs/ready_$scenario" ] && break; sleep 0.1; done
  if [ ! -f "$logs/ready_$scenario" ]; then
    echo "franka_test.sh: the emulator did not start (log: $logs/emulator_$scenario.log)" >&2
    tail -20 "$logs/emulator_$scenario.log" >&2
    rc=1
    cleanup
    continue
  fi
  if ! rostest --reuse-master --results-base-dir="$results" reactive_grasp_ros "franka_e2e_$scenario.test" \
       "robot_ip:=$ip" >"$logs/rostest_$scenario.log" 2>&1; then
    rc=1
    echo "franka_test.sh: franka_e2e_$scenario failed (log: $logs/rostest_$scenario.log)" >&2
    grep -E "FAIL|Error|error|assert" "$logs/rostest_$scenario.log" | tail -30 >&2 || true
    tail -30 "$logs/emulator_$scenario.log" >&2
  fi
  tail -1 "$logs/rostest_$scenario.log"
  cleanup
  echo "emulator report ($scenario): $(cat "$logs/report_$scenario.json" 2>/dev/null | head -c 600)"
done
echo "== franka_test.sh done in ${SECONDS}s (exit $rc)"
exit "$rc"
