"""The measured rows' trials are physics/'s (the same draws for a seed), the task's clock starts with the
first motion, and the task's controller parameters reach the launch as YAML."""

import json

import mujoco
import numpy as np
import pytest

from franka_emulator.server import HeldWorld
from franka_emulator.trials import controller_parameters, trial_params
from physics import bench, scene, trial, world


@pytest.mark.parametrize("row", ["task2 nominal", "task3 nominal"])
def test_table1_rows_are_physics_table1_trials(row):
    # physics/bench.py's Table 1 plan for the pick: trial i of the row is the emulator's trial i.
    planned = [p for cell, p in bench.plan("table1", 3, 1, ("pick",)) if cell["condition"] == row]
    assert len(planned) == 3
    for i, p in enumerate(planned):
        assert trial_params(row, i, 1) == p


def test_conveyor_row_is_the_sweep_trial_where_the_sweep_has_the_speed():
    planned = [p for cell, p in bench.plan("conveyor-sweep", 2, 1, ("pick",))
               if cell["speed_m_min"] == 8.0 and cell["cube_m"] == 0.05]
    assert [trial_params("conveyor 8", i, 1) for i in range(2)] == planned
    # A speed the sweep lacks still draws distinct trials per index and seed.
    assert trial_params("conveyor 5", 0, 1).seed != trial_params("conveyor 5", 1, 1).seed
    assert trial_params("conveyor 5", 0, 1).speed_m_min == 5.0
    with pytest.raises(ValueError):
        trial_params("task1 nominal", 0, 1)


def test_task_parameters_are_the_tasks_own():
    p = trial_params("task3 nominal", 0, 1)
    m, d, _ = trial.build(p)
    w = world.Handover(m, d, p)
    values = controller_parameters(p, w)
    # Handover.configure's caps and its interaction cylinder, in the wrapper's parameter names.
    assert values["alpha_max_m_s"] == values["linear_speed_max_m_s"] == 0.25
    base, radius, height = w.cylinder
    cyl = json.loads(json.dumps(values))["interaction"]
    assert cyl["enabled"] is True and cyl["radius"] == radius and cyl["height"] == height
    assert cyl["center"] == [float(v) for v in base]
    assert cyl["slow_distance"] == world.HANDOVER_SLOW_DISTANCE_M and cyl["min_scale"] == world.HANDOVER_MIN_SCALE
    # The conveyor's own: only the cube's four equivalent grasps (World.configure).
    p = trial_params("conveyor 5", 0, 1)
    m, d, _ = trial.build(p)
    assert controller_parameters(p, world.Conveyor(m, d, p)) == {"grasp_symmetry_order": 4}


def test_tabletop_pushes_run_on_the_task_clock():
    p = trial_params("task2 nominal", 0, 1)
    m, d, _ = trial.build(p)
    held = HeldWorld(world.Tabletop(m, d, p), m, d)
    pusher = m.body_mocapid[m.body("pusher").id]
    t0_push, dur, dx, dy = p.pushes[0]
    # Held: at any emulated time before the first motion the finger stays parked.
    held.before_step(t0_push + 0.5 * dur)
    assert np.allclose(d.mocap_pos[pusher], scene.PARKED_M)
    mujoco.mj_forward(m, d)
    start_s = 3.0
    held.start(start_s)
    assert held.trial_t(start_s + 1.25) == pytest.approx(1.25)
    # Started: mid-push (task time t0 + dur/2) the finger is behind the cube, on the push's line.
    held.before_step(start_s + t0_push + 0.5 * dur)
    c = d.xpos[m.body("object").id]
    u = np.array([dx, dy]) / np.hypot(dx, dy)
    rel = d.mocap_pos[pusher][:2] - c[:2]
    assert abs(u[0] * rel[1] - u[1] * rel[0]) < 1e-9  # on the line through the cube's centre
    assert rel @ u < 0.0  # behind it
