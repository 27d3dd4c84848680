#!/usr/bin/env bash
# Measured rows through the whole stack: launch/franka.launch (the real franka_control_node, franka_hw,
# libfranka, franka_state_controller, franka_gripper_node, the plugin, franka_gripper_bridge) against the
# emulated Panda, one trial per run of the emulator (--exit-when-done: lifted, the task's deadline, or the
# time cap). ROWS: conveyor:V (the conveyor sweep at V m/min), tabletop (Table 1's task 2: the cube pushed
# 2-3 times), handover (Table 1's task 3: the object in a person's drifting hand); trials 0..TRIALS-1 of
# each as physics/bench.py draws them under base seed SEED (franka_emulator/trials.py), the task's controller
# parameters handed to the launch (franka_emulated.launch task_config). Writes OUT/trials.jsonl (one emulator
# report per trial) and OUT/franka.md (the rows of docs/RESULTS.md); then the same trials in physics/
# alone (OUT/physics.jsonl, OUT/physics.md) unless RG_FRANKA_BENCH_PHYSICS=0.
#
#   scripts/franka_bench.sh OUT "conveyor:2 conveyor:5 conveyor:8 conveyor:11 tabletop handover" 10 [SEED [FIRST]]
#
# Needs the catkin workspace of scripts/ros_test.sh built with the Franka underlay, sourced
# (source <ws>/devel/setup.bash), and the physics venv (scripts/physics_env.sh). RG_FRANKA_IP as
# scripts/franka_test.sh (runs on different addresses, e.g. 127.0.0.2 and 127.0.0.3, do not meet).
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
out="$(mkdir -p "${1:?usage: franka_bench.sh OUT ROWS TRIALS [SEED [FIRST]]}" && cd "$1" && pwd)"
rows="${2:-conveyor:2 conveyor:5 conveyor:8 conveyor:11 tabletop handover}"
trials="${3:-10}"
base_seed="${4:-1}"
first="${5:-0}"  # the first trial index (a run continued elsewhere)
ip="${RG_FRANKA_IP:-127.0.0.1}"
python="$(cd "$repo" && bash scripts/physics_env.sh)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  pids=()
}
trap cleanup EXIT
: >"$out/trials.jsonl"
row_name() {
  case "$1" in
    conveyor:*) echo "conveyor ${1#conveyor:}" ;;
    tabletop) echo "task2 nominal" ;;
    handover) echo "task3 nominal" ;;
    *) echo "franka_bench.sh: unknown row '$1' (conveyor:V, tabletop, handover)" >&2; return 2 ;;
  esac
}
for token in $rows; do
  row="$(row_name "$token")"
  for index in $(seq "$first" $((trials - 1))); do
    start=$SECONDS
    port="$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
    export ROS_MASTER_URI="http://localhost:$port"
    roscore -p "$port" >"$out/roscore.log" 2>&1 &
    pids+=($!)
    for _ in $(seq 100); do rosparam list >/dev/null 2>&1 && break; sleep 0.2; done
    tag="${token/:/_}_${index}"
    rm -f "$out/ready_$tag"
    (cd "$repo" && exec "$python" -m franka_emulator --ros --ip "$ip" --row "$row" --index "$index" \
       --seed "$base_seed" --exit-when-done --duration-s 40 --ready-file "$out/ready_$tag" \
       --report "$out/report_$tag.json" --controller-config-out "$out/config_$tag.yaml" \
       __name:=franka_emulator) >"$out/emulator_$tag.log" 2>&1 &
    emu=$!
    pids+=($emu)
    for _ in $(seq 300); do [ -f "$out/ready_$tag" ] && break; sleep 0.1; done
    task_config="$out/config_$tag.yaml"
    grep -q reactive_grasp_controller "$task_config" 2>/dev/null || task_config=""
    roslaunch reactive_grasp_ros franka_emulated.launch "robot_ip:=$ip" "task_config:=$task_config" \
      >"$out/launch_$tag.log" 2>&1 &
    pids+=($!)
    wait "$emu" || true
    cleanup
    # ERROR lines of the launch up to the trial's end (the emulator's report has the wall clock then, a ROS
    # log line's first stamp); after it, the emulator is gone and libfranka's timeouts are the teardown's.
    /usr/bin/python3 - "$out/report_$tag.json" "$out/launch_$tag.log" "$row" "$index" "$base_seed" \
      "$((SECONDS - start))" >>"$out/trials.jsonl" <<'PY'
import json, re, sys
try:
    rep = json.load(open(sys.argv[1]))
except (OSError, ValueError):
    rep = {"outcome": "no report"}
end = rep.get("wall_end_s", float("inf"))
during, after = [], 0
for line in open(sys.argv[2], errors="replace"):
    if "ERROR" not in line:
        continue
    m = re.search(r"\[ERROR\] \[([0-9.]+)", line)
    if m and float(m.group(1)) > end:
        after += 1
    else:
        during.append(line.strip()[:300])
rep.update(launch_error_lines=len(during), launch_errors=during, teardown_error_lines=after, row=sys.argv[3],
           index=int(sys.argv[4]), base_seed=int(sys.argv[5]), wall_s=float(sys.argv[6]))
print(json.dumps(rep))
PY
    echo "$row trial $index: $(tail -1 "$out/trials.jsonl" | cut -c1-160)"
  done
done
if [ "${RG_FRANKA_BENCH_PHYSICS:-1}" != 0 ]; then
  names=()
  for token in $rows; do names+=("$(row_name "$token")"); done
  (cd "$repo" && nice -n 10 "$python" -m franka_emulator.trials "${names[@]}" --trials "$trials" --seed "$base_seed") \
    >"$out/physics.jsonl"
fi
(cd "$repo" && "$python" -m franka_emulator.rows "$out")
