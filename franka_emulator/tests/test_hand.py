"""The emulated Franka Hand's Grasp and Move against libfranka's rule: a grasp succeeds, and is_grasped holds,
when the fingers stop with width - epsilon_inner <= measured width <= width + epsilon_outer."""

import mujoco
import numpy as np
import pytest

from franka_emulator import model_library as ml
from franka_emulator import protocol as P
from franka_emulator.robot import F_T_EE, Robot, load_scene
from franka_emulator.server import READY_Q_RAD
from physics import scene

CUBE_M = 0.05


@pytest.fixture()
def robot(tmp_path_factory):
    model = ml.Model(ml.build(tmp_path_factory.mktemp("model")))
    q0 = np.array(READY_Q_RAD)
    t = model.pose(9, q0, F_T_EE)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, t[:3, :3].reshape(9))
    # A 5 cm cube held still between the open fingers (the handover scene's person holds it there).
    opts = scene.SceneOptions(task="handover", cube_size_m=CUBE_M, object_x_m=t[0, 3], object_y_m=t[1, 3],
                              object_z_m=t[2, 3] - 0.01, object_quat_wxyz=tuple(quat))
    m, d, bodies = load_scene(opts)
    return Robot(m, d, bodies, model, q0, seed=1)


def run_command(r, kind, request, max_s=5.0):
    r.hand.start(kind, 7, request, r.t)
    for _ in range(int(max_s / 1e-3)):
        r.step()
        done = r.hand.step(r.t)
        if done:
            return done
    raise AssertionError("the hand command did not finish")


def test_grasp_within_epsilon_succeeds_and_is_grasped(robot):
    cid, status = run_command(robot, P.G_GRASP, (CUBE_M, 0.005, 0.005, 0.1, 40.0))
    assert cid == 7 and status == P.G_SUCCESS
    w = robot.hand.width_m()
    assert CUBE_M - 0.005 <= w <= CUBE_M + 0.005
    assert robot.hand.is_grasped()
    assert not robot.errors.any()  # the grip force is internal to hand and cube: no reflex


def test_grasp_outside_epsilon_is_unsuccessful(robot):
    # Expecting a 7 cm object: the fingers stop on the 5 cm cube, outside 7 cm -5/+5 mm.
    _, status = run_command(robot, P.G_GRASP, (0.07, 0.005, 0.005, 0.1, 40.0))
    assert status == P.G_UNSUCCESSFUL
    assert not robot.hand.is_grasped()


def test_move_reaches_the_width_and_a_blocked_move_fails(robot):
    _, status = run_command(robot, P.G_MOVE, (0.07, 0.1))
    assert status == P.G_SUCCESS
    assert robot.hand.width_m() == pytest.approx(0.07, abs=1e-3)
    _, status = run_command(robot, P.G_MOVE, (0.02, 0.1))  # the cube is in the way
    assert status == P.G_UNSUCCESSFUL
    assert robot.hand.width_m() == pytest.approx(CUBE_M, abs=3e-3)
