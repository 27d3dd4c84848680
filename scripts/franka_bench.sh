#!/usr/bin/env bash
# The conveyor through the whole stack: launch/franka.launch (the real franka_control_node, franka_hw,
# libfranka, franka_state_controller, franka_gripper_node, the plugin, franka_gripper_bridge) against the
# emulated Panda, one trial per run of the emulator (--exit-when-done: lifted, or past the photocell, or
# the time cap), seeds 1..TRIALS per belt speed. Writes OUT/trials.csv and OUT/franka.md (docs/RESULTS.md).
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
echo "speed_m_min,seed,wall_s,report" >"$out/trials.csv"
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
    /usr/bin/python3 - "$out/report_$tag.json" "$errors" "$speed" "$seed" "$((SECONDS - start))" >>"$out/trials.csv" <<'PY'
import json, sys
rep = json.load(open(sys.argv[1])) if open(sys.argv[1]).read().strip() else {}
rep["launch_error_lines"] = int(sys.argv[2])
print(f"{sys.argv[3]},{sys.argv[4]},{sys.argv[5]},\"{json.dumps(rep).replace(chr(34), chr(39))}\"")
PY
    echo "speed $speed seed $seed: $(tail -1 "$out/trials.csv" | cut -c1-200)"
  done
done
/usr/bin/python3 - "$out" <<'PY'
import ast, csv, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/trials.csv")))
by = {}
for r in rows:
    rep = ast.literal_eval(r["report"])
    by.setdefault(float(r["speed_m_min"]), []).append((rep, float(r["wall_s"])))
lines = ["| belt [m/min] | trials | lifted | reflexes | robot errors (stream-caused) | franka_control ERROR lines | peak force [N] (median / max) | emulated s per trial (median) | wall s per trial (median) |",
         "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
for speed in sorted(by):
    reps = by[speed]
    ok = sum(bool(r.get("lifted")) for r, _ in reps)
    refl = sum(r.get("reflexes", 0) for r, _ in reps)
    errs = sum(len(r.get("errors", [])) for r, _ in reps)
    stream = sum(r.get("stream_errors", 0) for r, _ in reps)
    lerr = sum(r.get("launch_error_lines", 0) for r, _ in reps)
    peaks = sorted(r.get("peak_force_n", float("nan")) for r, _ in reps)
    ts = sorted(r.get("t_s", float("nan")) for r, _ in reps)
    walls = sorted(w for _, w in reps)
    med = lambda v: v[len(v) // 2]
    lines.append(f"| {speed:g} | {len(reps)} | {ok}/{len(reps)} | {refl} | {errs} ({stream}) | {lerr} | "
                 f"{med(peaks):.1f} / {peaks[-1]:.1f} | {med(ts):.1f} | {med(walls):.0f} |")
open(sys.argv[1] + "/franka.md", "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
