"""The trials the whole stack is measured on, as physics/'s benchmark draws them (physics/bench.py: the same
objects, placements, pushes, drifts and sensor settings for a seed), so that a row through franka.launch and
the emulator stands beside the same row in physics/ alone.

Rows: "conveyor V" (the conveyor sweep at V m/min: the 5 cm cube, 30 Hz perception, placement drawn across
and along the belt), "task2 nominal" (Table 1's tabletop: the cube pushed 2-3 times), "task3 nominal"
(Table 1's handover: the object in a person's drifting hand). Trial `index` of a row under base seed `seed`.

    python -m franka_emulator.trials ROW [ROW ...] --trials N --seed S   # physics/ alone, one JSON line a trial

physics/ alone runs with the force estimate as the plugin on franka_hw reads it (the 1 kHz robot state,
`force_mode` state) and the controller configuration of the pick (the paper's law with the pick phases)."""

import argparse
import dataclasses
import json
import math
import sys

from physics import bench, trial
from physics import world as world_mod

ROWS_HELP = '"conveyor V" (m/min), "task2 nominal" (tabletop), "task3 nominal" (handover)'


def trial_params(row, index, seed):
    """TrialParams of trial `index` of `row` (physics/bench.py's draws), with the pick's configuration."""
    kind, _, arg = row.partition(" ")
    if kind == "conveyor":
        speed = float(arg)
        # The conveyor sweep's group where physics/'s sweep has the speed (the same trials), else one past it.
        speeds = bench.SWEEP_SPEEDS_M_MIN
        group = speeds.index(speed) if speed in speeds else 100 + int(round(10 * speed))
        p = bench.conveyor_params(bench.trial_seed(seed, "conveyor-sweep", group, index), speed, 30.0, 0.05,
                                  offsets=True)
    elif row in ("task2 nominal", "task3 nominal"):
        group = [r[0] for r in bench.TABLE1_ROWS].index(row)
        p = bench.table1_params(bench.trial_seed(seed, "table1", group, index), row, index)
    else:
        raise ValueError(f"unknown row {row!r}: {ROWS_HELP}")
    return dataclasses.replace(p, config=bench.LAWS["pick"] + p.config)


class ConfigRecorder:
    """Stands in for rg.Config when a task configures the controller (world.World.configure): records the
    parameters set, which the stack's controller then gets by name from its ROS parameters."""

    def __init__(self):
        object.__setattr__(self, "values", {})

    def __setattr__(self, name, value):
        self.values[name] = value

    def set(self, name, value):
        self.values[name] = value


def controller_parameters(params, world):
    """{name: value} the task (`world`, a physics/world.py task) and the trial set on the controller beyond
    its defaults (the pick's law and pick_enabled are the launch's defaults already)."""
    rec = ConfigRecorder()
    world.configure(rec)
    for name, value in params.config:
        if name not in ("law", "pick_enabled"):
            rec.set(name, value)
    cylinder = getattr(world, "cylinder", None)
    if cylinder is not None:
        # The handover's interaction area (§4.3), which physics/ hands the library each cycle: the wrapper's
        # static interaction cylinder (its parameters interaction/*), the same scale law.
        base, radius, height = cylinder
        rec.set("interaction", dict(enabled=True, center=[float(v) for v in base], radius=float(radius),
                                    height=float(height), slow_distance=float(world_mod.HANDOVER_SLOW_DISTANCE_M),
                                    min_scale=float(world_mod.HANDOVER_MIN_SCALE)))
    return rec.values


def physics_row(row, trials, seed):
    """Runs `trials` trials of `row` in physics/ alone; yields one summary dict per trial."""
    for i in range(trials):
        p = dataclasses.replace(trial_params(row, i, seed), force_mode="state")
        r = trial.run(p)
        peak = max(r.peak_force_approach_n, r.peak_force_closure_n, r.peak_force_lift_n)
        yield dict(row=row, index=i, seed=p.seed, lifted=bool(r.success), cause=r.cause, detail=r.detail,
                   time_s=round(r.time_s, 3), grasp_event_s=None if math.isnan(r.grasp_event_s) else round(r.grasp_event_s, 3),
                   reflex=r.cause == "reflex", limit_violations=r.limit_violations, peak_force_n=round(peak, 2),
                   attempts=r.attempts, wall_s=round(r.wall_s, 1))


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m franka_emulator.trials", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("rows", nargs="+", help=ROWS_HELP)
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1, help="base seed (physics/bench.py's trial_seed)")
    args = ap.parse_args(argv)
    for row in args.rows:
        for rep in physics_row(row, args.trials, args.seed):
            print(json.dumps(rep), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
