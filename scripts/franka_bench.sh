#!/usr/bin/env bash
# The conveyor through the whole stack: launch/franka.launch (the real franka_control_node, franka_hw,
# libfranka, franka_state_controller, franka_gripper_node, the plugin, franka_gripper_bridge) against the
# emulated Panda, one trial per run of the emulator (--exit-when-done: lifted, or past the photocell, or
# the time cap), seeds 1..TRIALS per belt speed. Writes OUT/trials.jsonl (one emulator report per trial) and
# OUT/franka.md (the rows of docs/RESULTS.md).
#
#   scripts/franka_bench.sh OUT "2 5 8 11" 10
#
# Needs the catkin workspace of scripts/ros_test.sh built with the Franka underlay, sourced
# (source <ws>/devel/setup.bash), and the physics venv (scripts/physics_env.sh). RG_FRANKA_IP as
# scripts/franka_test.sh.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
out="$(mkdir -p "${1:?usage: franka_bench.sh OUT SPEEDS TRIALS}" && cd "$1" && pwd)"
speeds="${2:-2 5 8 11}"
trials="${3:-10}"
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
for speed in $speeds; do
  for seed in $(seq 1 "$trials"); do
    start=$SECONDS
    port="$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
    export ROS_MASTER_URI="http://localhost:$port"
    roscore -p "$port" >"$out/roscore.log" 2>&1 &
    pids+=($!)
    for _ in $(seq 100); do rosparam list >/dev/null 2>&1 && break; sleep 0.2; done
    tag="${speed}_${seed}"
    rm -f "$out/ready_$tag"
    (cd "$repo" && exec "$python" -m franka_emulator --ros --ip "$ip" --speed-m-min "$speed" --seed "$seed" \
       --exit-when-done --duration-s 40 --ready-file "$out/ready_$tag" --report "$out/report_$tag.json" \
       __name:=franka_emulator) >"$out/emulator_$tag.log" 2>&1 &
    emu=$!
    pids+=($emu)
    for _ in $(seq 300); do [ -f "$out/ready_$tag" ] && break; sleep 0.1; done
    roslaunch reactive_grasp_ros franka_emulated.launch "robot_ip:=$ip" >"$out/launch_$tag.log" 2>&1 &
    pids+=($!)
    wait "$emu" || true
    cleanup
    errors="$(grep -c "ERROR" "$out/launch_$tag.log" || true)"
    /usr/bin/python3 - "$out/report_$tag.json" "$errors" "$speed" "$seed" "$((SECONDS - start))" >>"$out/trials.jsonl" <<'PY'
import json, sys
try:
    rep = json.load(open(sys.argv[1]))
except (OSError, ValueError):
    rep = {"outcome": "no report"}
rep.update(launch_error_lines=int(sys.argv[2]), speed_m_min=float(sys.argv[3]), seed=int(sys.argv[4]),
           wall_s=float(sys.argv[5]))
print(json.dumps(rep))
PY
    echo "speed $speed seed $seed: $(tail -1 "$out/trials.jsonl" | cut -c1-160)"
  done
done
/usr/bin/python3 - "$out" <<'PY'
import json, sys
by = {}
for line in open(sys.argv[1] + "/trials.jsonl"):
    rep = json.loads(line)
    by.setdefault(rep["speed_m_min"], []).append(rep)
lines = ["| belt [m/min] | trials | lifted | reflexes | robot errors (stream-caused) | franka_control ERROR lines | "
         "peak tool force [N] (median / max) | trial s to lifted (median) | wall s per trial (median) | other outcomes |",
         "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
med = lambda v: v[len(v) // 2] if v else float("nan")
for speed in sorted(by):
    reps = by[speed]
    ok = [r for r in reps if r.get("lifted")]
    peaks = sorted(r.get("peak_force_n", float("nan")) for r in reps)
    ts = sorted(r["trial_t_s"] for r in ok if r.get("trial_t_s") is not None)
    other = sorted({r.get("outcome") or "none" for r in reps if not r.get("lifted")})
    lines.append(f"| {speed:g} | {len(reps)} | {len(ok)}/{len(reps)} | {sum(r.get('reflexes', 0) for r in reps)} | "
                 f"{sum(len(r.get('errors', [])) for r in reps)} ({sum(r.get('stream_errors', 0) for r in reps)}) | "
                 f"{sum(r.get('launch_error_lines', 0) for r in reps)} | {med(peaks):.1f} / {peaks[-1]:.1f} | "
                 f"{med(ts):.2f} | {med(sorted(r['wall_s'] for r in reps)):.0f} | {', '.join(other) or '-'} |")
open(sys.argv[1] + "/franka.md", "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
