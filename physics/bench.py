"""The physics suite: `python -m physics.bench {conveyor-sweep,table2,table1,table3,obstacle,ci,all} --out DIR`.

Every suite runs each trial with the three control laws (the core's `law` parameter: ours, PIJ, VS; the
same seeds, so the same objects, for each) with the pick phases off (`pick_enabled=0`: ours is the paper's
law, the harness doing closure and lift for all three), and with ours and the library's pick phases
(`pick`, the library's default configuration). Every trial is a pure function of its parameters (seeded draws
below), so a command and a seed give the same CSV on one machine. Trials run in parallel
(multiprocessing, --workers, default 2), progress on stderr. Writes DIR/<suite>_trials.csv (every trial),
DIR/<suite>.md (the table with the failure causes) and DIR/<suite>.svg (lifted % per cell and method).
"""

import argparse
import csv
import dataclasses
import math
import multiprocessing
import os
import sys
import time

import numpy as np

import reactive_grasp as rg

from . import plot, scene, trial, world

SWEEP_SPEEDS_M_MIN = [2.0, 4.0, 6.0, 8.0, 11.0, 14.0, 16.0]
SWEEP_SMALL_SPEEDS_M_MIN = [2.0, 4.0, 6.0, 8.0]
TABLE3_SPEEDS_M_MIN = [3.0, 5.0, 8.0]
TABLE3_RATES_HZ = [30.0, 15.0, 10.0, 5.0]
# The paper's Table 3 (real Panda, ours), success %.
TABLE3_PAPER_PCT = {3.0: [100, 100, 100, 70], 5.0: [100, 100, 30, 0], 8.0: [100, 100, 0, 0]}

SUITE_IDS = {"conveyor-sweep": 1, "table1": 2, "table3": 3, "table2": 4, "obstacle": 5, "motions": 6, "ci": 9}
SUITES = ["conveyor-sweep", "table2", "table1", "table3", "obstacle", "motions"]
# Seeds: the report is on seeds 1-3 (nobody reruns their trials one by one to fix them); diagnosis and
# tuning use seed 7 and up.
REPORT_SEEDS = (1, 2, 3)
TUNING_SEEDS = (7, 8, 11, 13, 17)
# The methods compared: the control laws (rg_control_law values) with the pick phases off, as the paper
# compares them, and ours with the pick phases (the default configuration); the labels of the tables.
# Not in the default set: the paper's PIJ ("pij-open": the joint velocity computed at each perception and applied
# open loop until the next, rg_control_law 3; "pij" is a closed-loop Cartesian servo through the pseudo-inverse,
# stronger than the paper's) and VS's sensitivity row ("vs-cap": its per-axis cap, the common cap / sqrt(3) so
# that the norm stays within the common cap, raised to the common cap itself, vs_axis_speed_fraction = 1: the
# norm then reaches sqrt(3) x).
METHODS = (
    ("ours", (("law", 0), ("pick_enabled", 0)), "OURS"),
    ("pij", (("law", 1), ("pick_enabled", 0)), "PIJ servo"),
    ("vs", (("law", 2), ("pick_enabled", 0)), "VS"),
    ("pick", (("law", 0), ("pick_enabled", 1)), "OURS+PICK"),
    ("pij-open", (("law", 3), ("pick_enabled", 0)), "PIJ open loop"),
    ("vs-cap", (("law", 2), ("pick_enabled", 0), ("vs_axis_speed_fraction", 1.0)), "VS per-axis cap x sqrt3"),
)
LAWS = {name: config for name, config, _ in METHODS}
LABELS = {name: label for name, _, label in METHODS}
DEFAULT_METHODS = ("ours", "pij", "vs", "pick")
# Table 2 (§5.1): the target on linear paths at these speeds, perfect sensing ("all three methods can
# access the target's position directly"): 200 Hz, no latency, no noise. The paper's values are over all
# its rows (linear 2/5/8/11 m/min and a curve at 5): success %, time [s].
TABLE2_SPEEDS_M_MIN = [2.0, 5.0, 8.0, 11.0]
TABLE2_PAPER = {"ours": (72.727, 7.339), "pij": (math.nan, math.nan), "vs": (45.455, 8.800), "pick": (math.nan, math.nan),
                "pij-open": (45.455, 9.321), "vs-cap": (math.nan, math.nan)}
# Table 2's curved path (§5.1: "with the nominal speed of 5 m/min on curved paths"), rgc's curve: a half circle
# of radius 0.18-0.26 m about a centre near (0.42, 0, 0.05-0.2) m, either sense.
TABLE2_CURVE_SPEED_M_MIN = 5.0
# The object motions a cell sees: (condition, speed m/min); see motions_params.
MOTION_ROWS = [("belt stop 5 m/min", 5.0), ("belt stop 8 m/min", 8.0), ("nudge 5 m/min", 5.0),
               ("slide 8 m/min", 8.0)]
# Trials per cell (per method) of the full suite, chosen so that `all` (4 methods) fits 15 min on 2 cores.
DEFAULT_TRIALS = {"conveyor-sweep": 10, "table2": 10, "table1": 8, "table3": 6, "obstacle": 8, "motions": 10, "ci": 1}
# Table 1's task-1 rows: (condition, trials, the paper's success %, time [s], effort [rad]).
TABLE1_ROWS = [("task1 nominal", 15, 93.33, 4.65, 1.57), ("task1 perturbations", 30, 90.00, 5.31, 2.01),
               ("task1 velocities", 15, 93.33, 3.42, 2.25), ("task2 nominal", 30, 93.33, 8.35, 1.30),
               ("task3 nominal", 35, 94.28, 12.24, 0.13)]
TABLE1_YAWS_DEG = [-45.0, 30.0, 60.0, 90.0, 135.0]


def trial_seed(base, suite, group, index):
    """Seed of trial `index` of condition `group`: shared by the conditions that should see the same
    objects (the rates of one speed in Table 3)."""
    return (base * 1_000_003 + SUITE_IDS[suite] * 100_000 + group * 1_000 + index) % (2**63)


def draw_object(seed, offsets):
    """Mass in [0.1, 0.5] kg, with `offsets` the placement across (±0.1 m) and along (±0.1 m) the belt, and the
    cube's yaw on the belt, uniform over its distinct grasps (±45 deg), independent of the belt's direction
    (a grasp aligned with the path would put VS's per-axis caps on the path's axis in every trial)."""
    rng = np.random.default_rng([seed, 0x0B1EC7])
    mass = float(rng.uniform(0.1, 0.5))
    lateral, start = (float(rng.uniform(-0.1, 0.1)), float(rng.uniform(-0.1, 0.1))) if offsets else (0.0, 0.0)
    yaw = float(np.random.default_rng([seed, 0x7A3]).uniform(-0.25 * math.pi, 0.25 * math.pi))
    return mass, lateral, start, yaw


def conveyor_params(seed, speed, rate, cube, offsets):
    mass, lateral, start, yaw = draw_object(seed, offsets)
    return trial.TrialParams(
        object_yaw_rad=yaw,
        speed_m_min=speed,
        perception_hz=rate,
        latency_s=1.0 / rate,
        seed=seed,
        cube_size_m=cube,
        mass_kg=mass,
        lateral_offset_m=lateral,
        start_offset_m=start,
    )


def table1_params(seed, condition, index):
    """Task 1 as rgc's Table 1 (sim/src/bench.rs perturb / vary_speed), rgc's perception (60 Hz, 20 ms):
    nominal; perturbations (a third pause and restart the belt 1-3 times, a third start within 0.3 m of the
    nominal place, a third turn the cube by the paper's yaws); velocities (other constant speeds, or two
    on-the-fly changes, the cube placed across and along the belt)."""
    mass, _, _, yaw = draw_object(seed, False)
    p = trial.TrialParams(speed_m_min=5.0, perception_hz=60.0, latency_s=0.02, seed=seed, mass_kg=mass,
                          object_yaw_rad=yaw)
    rng = np.random.default_rng([seed, 0x7AB1E1])
    task, condition = condition.split()
    if task == "task2":
        return tabletop_params(p, rng)
    if task == "task3":
        return handover_params(p, rng)
    if condition == "perturbations":
        kind = index % 3
        if kind == 0:
            pauses, t = [], float(rng.uniform(0.3, 1.0))
            for _ in range(1 + int(rng.integers(0, 3))):
                dur = float(rng.uniform(0.5, 2.0))
                pauses.append((t, dur))
                t += dur + float(rng.uniform(0.3, 1.0))
            p = dataclasses.replace(p, pauses=tuple(pauses))
        elif kind == 1:
            p = dataclasses.replace(p, start_offset_m=float(rng.uniform(-0.3, 0.3)))
        else:
            p = dataclasses.replace(p, object_yaw_rad=yaw + math.radians(TABLE1_YAWS_DEG[(index // 3) % 5]))
    elif condition == "velocities":
        p = dataclasses.replace(p, lateral_offset_m=float(rng.uniform(-0.1, 0.1)),
                                start_offset_m=float(rng.uniform(-0.1, 0.1)))
        if index % 3 == 1:
            v0, t1, v1 = rng.uniform(2, 6), rng.uniform(0.8, 1.5), rng.uniform(2, 10)
            t2, v2 = t1 + rng.uniform(0.8, 1.5), rng.uniform(2, 10)
            prof = ((0.0, v0), (t1, v0), (t1 + 0.5, v1), (t2, v1), (t2 + 0.5, v2))
            p = dataclasses.replace(p, speed_m_min=float(v0), speed_profile=tuple((float(a), float(b)) for a, b in prof))
        else:
            p = dataclasses.replace(p, speed_m_min=[2.0, 3.0, 8.0, 10.0, 12.0][(index // 3) % 5])
    return p


def tabletop_params(p, rng):
    """rgc's tabletop (sim/src/scenario.rs): the cube in x 0.35-0.6, y +-0.2 m, yaw +-0.6 rad, pushed 2-3 times
    by 3-7 cm in a random direction (kept in the 0.4 x 0.6 m area) over 0.1-0.25 s, the first at 0.4-0.8 s,
    the others every 0.4-0.7 s."""
    start = np.array([rng.uniform(0.35, 0.6), rng.uniform(-0.2, 0.2)])
    yaw = float(rng.uniform(-0.6, 0.6))
    pushes, pos, t = [], start.copy(), float(rng.uniform(0.4, 0.8))
    for _ in range(2 + int(rng.integers(0, 2))):
        for attempt in range(20):
            ang, length = rng.uniform(-math.pi, math.pi), rng.uniform(0.03, 0.07)
            disp = length * np.array([math.cos(ang), math.sin(ang)])
            if 0.3 <= pos[0] + disp[0] <= 0.7 and -0.3 <= pos[1] + disp[1] <= 0.3:
                break
            if attempt == 19:
                mid = np.array([0.5, 0.0])
                disp = (mid - pos) / np.linalg.norm(mid - pos) * length
        pos = pos + disp
        pushes.append((t, float(rng.uniform(0.1, 0.25)), float(disp[0]), float(disp[1])))
        t += float(rng.uniform(0.4, 0.7))
    return dataclasses.replace(p, task="tabletop", speed_m_min=0.0, object_xyz_m=(float(start[0]), float(start[1]), 0.0),
                               object_yaw_rad=yaw, pushes=tuple(pushes))


def handover_params(p, rng):
    """rgc's handover: the object at x 0.5-0.62, y +-0.25, z 0.3-0.45 m, grasped along +x tilted 45 deg down and
    turned by +-0.3 rad, the hand drifting 1-3 / 2-5 / 2-4 cm at 0.05-0.2 Hz per axis."""
    start = (float(rng.uniform(0.5, 0.62)), float(rng.uniform(-0.25, 0.25)), float(rng.uniform(0.3, 0.45)))
    yaw = float(rng.uniform(-0.3, 0.3))
    amp = (float(rng.uniform(0.01, 0.03)), float(rng.uniform(0.02, 0.05)), float(rng.uniform(0.02, 0.04)))
    freq = tuple(float(rng.uniform(0.05, 0.2)) for _ in range(3))
    phase = tuple(float(rng.uniform(0.0, 6.3)) for _ in range(3))
    # Rz(yaw) Ry(-pi/4) Rx(pi) as a quaternion (w, x, y, z): the grasp's orientation is the object's.
    qz = np.array([math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw)])
    qy = np.array([math.cos(-math.pi / 8), 0.0, math.sin(-math.pi / 8), 0.0])
    qx = np.array([0.0, 1.0, 0.0, 0.0])
    quat = _qmul(_qmul(qz, qy), qx)
    return dataclasses.replace(p, task="handover", speed_m_min=0.0, object_xyz_m=start,
                               object_quat_wxyz=tuple(float(v) for v in quat), drift_amplitude_m=amp,
                               drift_frequency_hz=freq, drift_phase_rad=phase)


def _qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def obstacle_params(seed, speed):
    """The conveyor at `speed`, 30 Hz, and a 6 cm box crossing the tool's straight path to the object: it stands
    from 0.3 s to 2.5 s midway between the tool's start and where the cube is 1.5 s in, perceived by the
    controller's clearance query (ours regulates on it, Eq. 25; the baselines never ask)."""
    p = conveyor_params(seed, speed, 30.0, 0.05, offsets=True)
    tool = rg.Model.panda().forward_kinematics(rg.Model.q_ready()).base_T_tool[:3, 3]
    cube = np.array([scene.BELT_X_M + p.lateral_offset_m, scene.BELT_START_Y_M + p.start_offset_m + 1.5 * speed / 60.0,
                     scene.BELT_TOP_Z_M + 0.025])
    center = tuple(float(v) for v in 0.5 * (tool + cube))
    return dataclasses.replace(p, obstacle=(center, (0.03, 0.03, 0.03)), obstacle_window_s=(0.3, 2.5),
                               obstacle_perceived=True)


def motions_params(seed, condition, speed):
    """The conveyor at `speed`, 30 Hz, the object placed as the sweep's, and what changes its motion:
    belt stop: the belt stops at a moment drawn over the approach and descent (0.5-4 s) for 0.3-2.5 s, then
    restarts (its stop or its restart can fall in the descent); nudge: a person's finger pushes the cube by 1-3
    cm in a random direction over 0.1-0.2 s, 0-0.2 s after the tool comes within 8 cm above it; slide: a
    low-friction belt (mu 0.05-0.15) that stops as above (the cube slides on, then lags at the restart)."""
    p = conveyor_params(seed, speed, 30.0, 0.05, offsets=True)
    rng = np.random.default_rng([seed, 0x0B7])
    kind = condition.split()[0]
    if kind in ("belt", "slide"):
        p = dataclasses.replace(p, pauses=((float(rng.uniform(0.5, 4.0)), float(rng.uniform(0.3, 2.5))),))
    if kind == "slide":
        p = dataclasses.replace(p, belt_friction=float(rng.uniform(0.05, 0.15)))
    if kind == "nudge":
        ang, length = float(rng.uniform(-math.pi, math.pi)), float(rng.uniform(0.01, 0.03))
        p = dataclasses.replace(p, nudge=(0.08, float(rng.uniform(0.0, 0.2)), float(rng.uniform(0.1, 0.2)),
                                          length * math.cos(ang), length * math.sin(ang)))
    return p


def curve_params(seed, speed):
    """Table 2's curved path as rgc's curve with path variation (perfect sensing is set by the caller)."""
    mass, _, _, yaw = draw_object(seed, False)
    rng = np.random.default_rng([seed, 0xC0A7E])
    sense = 1.0 if rng.uniform() < 0.5 else -1.0
    curve = (float(rng.uniform(0.38, 0.46)), float(rng.uniform(-0.05, 0.05)), float(rng.uniform(0.05, 0.2)),
             float(rng.uniform(0.18, 0.26)), -sense * 0.5 * math.pi + float(rng.uniform(-0.3, 0.3)), sense)
    return trial.TrialParams(task="curve", speed_m_min=speed, seed=seed, mass_kg=mass, object_yaw_rad=yaw,
                             curve=curve, object_xyz_m=world.curve_start(curve))


def plan(suite, trials, seed, methods=DEFAULT_METHODS):
    """[(cell label dict, TrialParams)] of a suite: each base trial once per method (the same seed and object),
    the method's law and pick setting first in the trial's configuration."""
    out = []
    for cell, p in _plan_base(suite, trials, seed):
        for name in methods:
            out.append(({**cell, "method": name}, dataclasses.replace(p, config=LAWS[name] + p.config)))
    return out


def _plan_base(suite, trials, seed):
    out = []
    if suite in ("conveyor-sweep", "ci"):
        rows = [(0.05, v) for v in SWEEP_SPEEDS_M_MIN] + [(0.025, v) for v in SWEEP_SMALL_SPEEDS_M_MIN]
        if suite == "ci":
            rows = [(0.05, 5.0), (0.05, 11.0), (0.025, 4.0)]
        for g, (cube, v) in enumerate(rows):
            for i in range(trials):
                p = conveyor_params(trial_seed(seed, suite, g, i), v, 30.0, cube, offsets=True)
                out.append(({"condition": "", "cube_m": cube, "speed_m_min": v, "rate_hz": 30.0}, p))
    elif suite == "table2":
        # Perfect sensing, as the paper's comparison ("all three methods can access the target's position
        # directly"): 200 Hz, no latency, no noise, and the exact sensing option for the rest.
        perfect = dict(perception_hz=200.0, latency_s=0.0, position_noise_m=0.0, orientation_noise_rad=0.0,
                       exact_sensing=True)
        for g, v in enumerate(TABLE2_SPEEDS_M_MIN):
            for i in range(trials):
                p = conveyor_params(trial_seed(seed, suite, g, i), v, 200.0, 0.05, offsets=False)
                p = dataclasses.replace(p, **perfect)
                out.append(({"condition": f"linear {v:g} m/min", "cube_m": 0.05, "speed_m_min": v, "rate_hz": 200.0}, p))
        v = TABLE2_CURVE_SPEED_M_MIN
        for i in range(trials):
            p = dataclasses.replace(curve_params(trial_seed(seed, suite, len(TABLE2_SPEEDS_M_MIN), i), v), **perfect)
            out.append(({"condition": f"curve {v:g} m/min", "cube_m": 0.05, "speed_m_min": v, "rate_hz": 200.0}, p))
    elif suite == "motions":
        for g, (condition, v) in enumerate(MOTION_ROWS):
            for i in range(trials):
                p = motions_params(trial_seed(seed, suite, g, i), condition, v)
                out.append(({"condition": condition, "cube_m": 0.05, "speed_m_min": v, "rate_hz": 30.0}, p))
    elif suite == "obstacle":
        for g, v in enumerate([5.0]):
            for i in range(trials):
                p = obstacle_params(trial_seed(seed, suite, g, i), v)
                out.append(({"condition": f"obstacle {v:g} m/min", "cube_m": 0.05, "speed_m_min": v, "rate_hz": 30.0}, p))
    elif suite == "table1":
        for g, (condition, _n, *_paper) in enumerate(TABLE1_ROWS):
            for i in range(trials):
                p = table1_params(trial_seed(seed, suite, g, i), condition, i)
                out.append(({"condition": condition, "cube_m": 0.05, "speed_m_min": p.speed_m_min, "rate_hz": 60.0}, p))
    elif suite == "table3":
        for si, v in enumerate(TABLE3_SPEEDS_M_MIN):
            for rate in TABLE3_RATES_HZ:
                for i in range(trials):
                    # The same objects at every rate of a speed, nominal placement (as rgc's Table 3).
                    p = conveyor_params(trial_seed(seed, suite, si, i), v, rate, 0.05, offsets=False)
                    out.append(({"condition": "", "cube_m": 0.05, "speed_m_min": v, "rate_hz": rate}, p))
    else:
        raise ValueError(suite)
    return out


def _run(p):
    return dataclasses.asdict(trial.run(p))


def run_all(items, workers):
    params = [p for _, p in items]
    results = [None] * len(params)
    t0 = time.perf_counter()
    ctx = multiprocessing.get_context("fork" if sys.platform != "win32" else "spawn")
    with ctx.Pool(workers) as pool:
        for n, (i, r) in enumerate(pool.imap_unordered(_indexed, list(enumerate(params))), 1):
            results[i] = r
            el = time.perf_counter() - t0
            sys.stderr.write(f"\r[{n}/{len(params)}] {el:.0f} s elapsed, ~{el / n * (len(params) - n):.0f} s left ")
            sys.stderr.flush()
    sys.stderr.write("\n")
    return results, time.perf_counter() - t0


def _indexed(arg):
    i, p = arg
    return i, _run(p)


CSV_PARAMS = ["speed_m_min", "perception_hz", "latency_s", "seed", "cube_size_m", "mass_kg",
              "lateral_offset_m", "start_offset_m", "object_yaw_rad", "pauses", "speed_profile", "exact_sensing",
              "force_mode", "belt_friction"]
CSV_RESULTS = ["success", "cause", "detail", "time_s", "grasp_event_s", "lift_start_s", "closure_width_m",
               "pre_closure_contact", "peak_force_approach_n", "peak_force_closure_n", "peak_force_lift_n",
               "peak_force_raw_n", "peak_tau_fraction", "limit_violations", "rejected_targets", "effort_rad",
               "reach_s", "obstacle_clearance_m", "attempts", "frames", "frames_occluded", "frames_dropped"]


def write_csv(path, items, results):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["cell_method", "cell_condition", "cell_cube_m", "cell_speed_m_min", "cell_rate_hz"] + CSV_PARAMS
                   + CSV_RESULTS)
        for (cell, _), r in zip(items, results):
            row = [cell["method"], cell["condition"], cell["cube_m"], cell["speed_m_min"], cell["rate_hz"]]
            row += [_fmt_param(r["params"][k]) for k in CSV_PARAMS] + [_fmt_csv(r[k]) for k in CSV_RESULTS]
            w.writerow(row)


def _fmt_param(v):
    """Pauses and speed profiles as "a:b" pairs separated by spaces (start:duration s, t_s:m/min)."""
    if isinstance(v, (tuple, list)):
        return " ".join(f"{a:.3f}:{b:.3f}" for a, b in v)
    return "" if v is None else v


def _fmt_csv(v):
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.6g}"
    return v


def load_csv(path):
    """(items, results) back from a suite's CSV (the Markdown table is always made from it)."""
    items, results = [], []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            items.append(({"method": row["cell_method"], "condition": row["cell_condition"], "cube_m": float(row["cell_cube_m"]), "speed_m_min": float(row["cell_speed_m_min"]),
                           "rate_hz": float(row["cell_rate_hz"])}, None))
            r = {}
            for k in CSV_RESULTS:
                v = row.get(k, "")  # a column added later reads as missing (NaN)
                if k in ("success", "pre_closure_contact"):
                    r[k] = v == "True"
                elif k in ("cause", "detail"):
                    r[k] = v
                elif k in ("limit_violations", "rejected_targets", "attempts", "frames", "frames_occluded", "frames_dropped"):
                    r[k] = int(v) if v != "" else 0
                else:
                    r[k] = float(v) if v != "" else math.nan
            results.append(r)
    return items, results


def cells(items, results):
    """{(method, condition or (cube, speed, rate)): [results]}."""
    groups = {}
    for (cell, _), r in zip(items, results):
        key = (cell["method"], cell["condition"] or (cell["cube_m"], cell["speed_m_min"], cell["rate_hz"]))
        groups.setdefault(key, []).append(r)
    return groups


def _causes(rs):
    counts = {c: sum(1 for r in rs if r["cause"] == c) for c in trial.CAUSES}
    parts = []
    for c, n in counts.items():
        if not n:
            continue
        if c == "reflex":
            # The phase the reflex tripped in (the detail starts with it): approach = a finger met the
            # object, closure/lift = the object pressed into the belt or against the hand.
            phases = {}
            for r in rs:
                if r["cause"] == c:
                    ph = r["detail"].split(":", 1)[0].replace("hold", "lift")
                    phases[ph] = phases.get(ph, 0) + 1
            parts.append(f"reflex {n} (" + ", ".join(f"{k} {v}" for k, v in sorted(phases.items())) + ")")
        else:
            parts.append(f"{c} {n}")
    return ", ".join(parts) or "-"


def _stats(rs):
    n = len(rs)
    ok = [r for r in rs if r["success"]]
    f_all = [max(r["peak_force_approach_n"], r["peak_force_closure_n"], r["peak_force_lift_n"]) for r in rs]
    under20 = sum(1 for f in f_all if f < 20.0)
    t_grasp = np.mean([r["grasp_event_s"] for r in ok]) if ok else float("nan")
    return {
        "n": n,
        "pct": 100.0 * len(ok) / n,
        "causes": _causes(rs),
        "pre": sum(1 for r in rs if r["pre_closure_contact"]),
        "closure_median": float(
            np.median([r["peak_force_closure_n"] for r in rs if not math.isnan(r["grasp_event_s"])] or [math.nan])
        ),
        "under20": 100.0 * under20 / n,
        "tau": max(r["peak_tau_fraction"] for r in rs),
        "viol": sum(r["limit_violations"] for r in rs),
        "t_grasp": t_grasp,
        "reach_pct": 100.0 * sum(1 for r in rs if not math.isnan(r["reach_s"])) / n,
        "t_reach": float(np.mean([r["reach_s"] for r in rs if not math.isnan(r["reach_s"])] or [math.nan])),
        "peak_force": max(f_all),
    }


def _num(v, digits=1):
    return "-" if v != v else f"{v:.{digits}f}"


def _pct(s):
    return f"{s['pct']:.0f}"


def _reach_pct(s):
    return f"{s['reach_pct']:.0f}"


def _methods(g):
    return [name for name in LAWS if any(k[0] == name for k in g)]


def _per_method(g, key, fmt):
    """"ours / PIJ / VS" of one cell, `fmt(stats)` each."""
    return " / ".join(fmt(_stats(g[(m, key)])) for m in _methods(g))


def _cell_table(g, lines):
    lines.append(
        "| Method | Cell | Trials | Lifted % | Failure causes | Finger contact before closing | "
        "Median peak force in closure [N] | Peak contact force [N] | Peak force < 20 N [% trials] | "
        "Peak torque / limit | Stream limit violations | Mean grasp event [s] |"
    )
    lines.append("|---|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|")

    def order(kv):
        (m, key), _ = kv
        k = (0, key, 0, 0) if isinstance(key, str) else (1, -key[0], key[1], -key[2])
        return (k, list(LAWS).index(m))

    for (m, key), rs in sorted(g.items(), key=order):
        s = _stats(rs)
        label = key if isinstance(key, str) else f"{key[0] * 100:g} cm, {key[1]:g} m/min, {key[2]:g} Hz"
        lines.append(
            f"| {LABELS[m]} | {label} | {s['n']} | {s['pct']:.0f} | {s['causes']} | {s['pre']} | "
            f"{_num(s['closure_median'])} | {_num(s['peak_force'])} | {s['under20']:.0f} | {s['tau']:.2f} | {s['viol']} | "
            f"{_num(s['t_grasp'], 2)} |"
        )


def markdown(suite, items, results, command):
    g = cells(items, results)
    methods = _methods(g)
    names = " / ".join(LABELS[m] for m in methods)
    lines = []
    if suite == "table1":
        lines.append(f"## Physics Table 1, task rows (60 Hz perception, 20 ms latency; {names})\n")
        lines.append(f"`{command}` (the paper's real-Panda values, ours, in brackets; time and effort until the grasp "
                     "event, over the lifted trials)\n")
        lines.append(f"| Condition | Trials | Lifted % ({names}) | Time [s] | Effort [rad] |")
        lines.append("|---|---:|---:|---:|---:|")
        for condition, _n, pct, t_paper, e_paper in TABLE1_ROWS:
            n = _stats(g[(methods[0], condition)])["n"]

            def effort(m):
                ok = [r["effort_rad"] for r in g[(m, condition)] if r["success"]]
                return _num(float(np.mean(ok)) if ok else math.nan, 2)

            lines.append(
                f"| {condition} | {n} | {_per_method(g, condition, _pct)} ({pct:g}) | "
                f"{_per_method(g, condition, lambda s: _num(s['t_grasp'], 2))} ({t_paper:g}) | "
                f"{' / '.join(effort(m) for m in methods)} ({e_paper:g}) |"
            )
        lines.append("\nPer cell:\n")
    elif suite == "table2":
        lines.append(f"## Physics Table 2: the target on a linear path (the belt) and a curved one (a carrier), perfect sensing ({names})\n")
        lines.append(f"`{command}` (200 Hz, no latency, no noise. Reached: the tool within 2.5 cm and 0.3 rad of "
                     "the true grasp pose before the photocell, the paper's criterion; lifted: the harness's "
                     "closure and lift succeed. The paper's Gazebo values, over its linear and curved rows, in "
                     "brackets)\n")
        lines.append(f"| Path | Trials | Reached % ({names}) | Lifted % | Time to reach [s] |")
        lines.append("|---|---:|---:|---:|---:|")
        conds = [f"linear {v:g} m/min" for v in TABLE2_SPEEDS_M_MIN] + [f"curve {TABLE2_CURVE_SPEED_M_MIN:g} m/min"]
        for c in conds:
            n = _stats(g[(methods[0], c)])["n"]
            lines.append(
                f"| {c} | {n} | {_per_method(g, c, _reach_pct)} | "
                f"{_per_method(g, c, _pct)} | {_per_method(g, c, lambda s: _num(s['t_reach'], 2))} |"
            )
        alls = {m: _stats([r for c in conds for r in g[(m, c)]]) for m in methods}
        lines.append(
            f"| all | {alls[methods[0]]['n']} | "
            + " / ".join(f"{alls[m]['reach_pct']:.0f} ({_num(TABLE2_PAPER[m][0], 0)})" for m in methods) + " | "
            + " / ".join(f"{alls[m]['pct']:.0f}" for m in methods) + " | "
            + " / ".join(f"{_num(alls[m]['t_reach'], 2)} ({_num(TABLE2_PAPER[m][1], 2)})" for m in methods) + " |"
        )
        lines.append("\nPer cell:\n")
    elif suite == "table3":
        lines.append(f"## Physics Table 3: perception rate (lifted %, conveyor, 5 cm cube; {names})\n")
        lines.append(f"`{command}` (latency = 1/rate; the paper's real-Panda values, ours, in brackets)\n")
        lines.append("| Speed | 30 Hz | 15 Hz | 10 Hz | 5 Hz |")
        lines.append("|---|---:|---:|---:|---:|")
        for v in TABLE3_SPEEDS_M_MIN:
            row = [f"{v:g} m/min"]
            for ri, rate in enumerate(TABLE3_RATES_HZ):
                row.append(f"{_per_method(g, (0.05, v, rate), _pct)} ({TABLE3_PAPER_PCT[v][ri]})")
            lines.append("| " + " | ".join(row) + " |")
        lines.append("\nPer cell:\n")
    elif suite == "obstacle":
        lines.append(f"## Physics obstacle rows: a box crossing the path (conveyor, 30 Hz; {names})\n")
        lines.append(f"`{command}` (a 6 cm box midway on the tool's straight path from 0.3 s to 2.5 s, seen by the "
                     "controller's clearance query; a contact with it trips the reflex)\n")
        lines.append("| Method | Trials | Touched the obstacle | Smallest tool-obstacle clearance [m] | Median [m] |")
        lines.append("|---|---:|---:|---:|---:|")
        for m in methods:
            rs = [r for k, v in g.items() if k[0] == m for r in v]
            c = [r["obstacle_clearance_m"] for r in rs if not math.isnan(r["obstacle_clearance_m"])]
            touched = sum(1 for r in rs if "obstacle" in r["detail"])
            lines.append(f"| {LABELS[m]} | {len(rs)} | {touched} | {_num(min(c) if c else math.nan, 3)} | "
                         f"{_num(float(np.median(c)) if c else math.nan, 3)} |")
        lines.append("")
    elif suite == "motions":
        lines.append(f"## Physics object motions: the belt stops and restarts, a person nudges the cube, a slippery belt "
                     f"(conveyor, 30 Hz; {names})\n")
        lines.append(f"`{command}` (physics.bench.motions_params: what each row draws)\n")
    else:
        lines.append(f"## Physics conveyor sweep ({'CI subset' if suite == 'ci' else '30 Hz perception, latency 1/30 s'}; "
                     f"{names})\n")
        lines.append(f"`{command}`\n")
    _cell_table(g, lines)
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m physics.bench", description=__doc__.splitlines()[0])
    ap.add_argument("suite", choices=SUITES + ["ci", "all"])
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="a controller parameter by its rg_config name (repeatable), e.g. alpha_max_m_s=0.25")
    ap.add_argument("--report-only", action="store_true", help="remake the Markdown from the suite's CSV in --out")
    ap.add_argument("--out", default="docs/results/physics")
    ap.add_argument("--trials", type=int, default=None,
                    help=f"trials per cell and method (default: {DEFAULT_TRIALS})")
    ap.add_argument("--methods", default=",".join(DEFAULT_METHODS),
                    help=f"comma-separated subset of {','.join(LAWS)} (pij-open: the paper's open-loop PIJ; vs-cap: VS's cap sensitivity row)")
    ap.add_argument("--exact-sensing", action="store_true",
                    help="the physics' exact values instead of the sensor models (ideal sensing; Table 2 always has it)")
    ap.add_argument("--force-mode", choices=["topic", "state"], default="topic",
                    help="the external force from franka_state_controller's 30 Hz topic (the node) or the 1 kHz robot state")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    overrides = []
    for item in a.set:
        name, _, value = item.partition("=")
        try:
            rg.Config().set(name, float(value))  # fails here, naming the parameter, rather than in every trial
        except (rg.Error, ValueError) as e:
            ap.error(f"--set {item}: {e}")
        overrides.append((name, float(value)))
    overrides = tuple(overrides)
    methods = tuple(m for m in a.methods.split(",") if m)
    if not methods or any(m not in LAWS for m in methods):
        ap.error(f"--methods {a.methods}: a subset of {','.join(LAWS)}")
    suites = SUITES if a.suite == "all" else [a.suite]
    sensing = {"force_mode": a.force_mode}
    if a.exact_sensing:
        sensing["exact_sensing"] = True
    t_all = time.perf_counter()
    for suite in suites:
        n = a.trials or DEFAULT_TRIALS[suite]
        command = f"python -m physics.bench {suite} --seed {a.seed} --trials {n}"
        if methods != DEFAULT_METHODS:
            command += f" --methods {','.join(methods)}"
        if a.exact_sensing:
            command += " --exact-sensing"
        if a.force_mode != "topic":
            command += f" --force-mode {a.force_mode}"
        command += "".join(f" --set {name}={value:g}" for name, value in overrides)
        name = suite.replace("-", "_")
        csv_path = os.path.join(a.out, f"{name}_trials.csv")
        if not a.report_only:
            items = [(c, dataclasses.replace(p, config=p.config + overrides, **sensing)) for c, p in plan(suite, n, a.seed, methods)]
            sys.stderr.write(f"== {suite}: {len(items)} trials\n")
            results, elapsed = run_all(items, a.workers)
            write_csv(csv_path, items, results)
            wall = [r["wall_s"] for r in results]
            # Timing goes to stderr only: the committed tables stay byte-identical from run to run.
            sys.stderr.write(
                f"{suite}: {len(results)} trials in {elapsed:.0f} s with {a.workers} workers; per trial "
                f"{np.mean(wall):.2f} s mean, {np.max(wall):.2f} s max (one core)\n"
            )
        items, results = load_csv(csv_path)
        md = markdown(suite, items, results, command)
        with open(os.path.join(a.out, f"{name}.md"), "w") as f:
            f.write(md)
        with open(os.path.join(a.out, f"{name}.svg"), "w") as f:
            f.write(plot.lifted_bars(suite, cells(items, results), LABELS))
        sys.stdout.write(md + "\n")
    sys.stderr.write(f"physics.bench {a.suite}: {time.perf_counter() - t_all:.0f} s in all\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
