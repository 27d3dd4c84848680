"""The emulated robot's checks and motion against closed forms: the commanded stream's rules as the limits
table states them (a step in the command is an acceleration of step/1 ms and a jerk of step/(1 ms)^2), and a
constant commanded velocity integrating into the desired and the measured joint motion."""

import math

import numpy as np
import pytest

from franka_emulator import model_library as ml
from franka_emulator import protocol as P
from franka_emulator.robot import (DT_S, QD_MAX_RAD_S, QDD_MAX_RAD_S2, QDDD_MAX_RAD_S3, Q_MAX_RAD, Robot,
                                   StreamCheck, load_scene)
from physics import scene

READY = np.array([0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4])


def fresh_check(q=READY):
    c = StreamCheck()
    c.start(q, np.zeros(7), np.zeros(7))
    return c


@pytest.mark.parametrize("joint", range(7))
def test_a_step_trips_the_jerk_rule_exactly_at_the_table_value(joint):
    # From rest a step s gives jerk s / dt^2: the table's jerk limit times dt^2 is the largest step accepted.
    s_max = QDDD_MAX_RAD_S3[joint] * DT_S**2
    for factor, expected in ((0.999, []), (1.001, ["joint_motion_generator_acceleration_discontinuity"])):
        cmd = np.zeros(7)
        cmd[joint] = factor * s_max
        assert fresh_check().check(cmd) == expected, (joint, factor)
    # A step whose acceleration s / dt exceeds the acceleration limit is also a velocity discontinuity.
    cmd = np.zeros(7)
    cmd[joint] = 1.001 * QDD_MAX_RAD_S2[joint] * DT_S
    assert fresh_check().check(cmd) == ["joint_motion_generator_velocity_discontinuity",
                                        "joint_motion_generator_acceleration_discontinuity"]


def test_a_ramp_at_the_acceleration_limit_passes_and_one_beyond_trips():
    joint = 1
    a = QDD_MAX_RAD_S2[joint]
    # Reaching acceleration a needs a jerk-limited start: raise it by the jerk limit per sample.
    c = fresh_check()
    v, acc = np.zeros(7), 0.0
    a_in = 0.9999 * a  # the rule is strict (> the limit) and a difference of doubles rounds
    while acc < a_in:
        acc = min(a_in, acc + QDDD_MAX_RAD_S3[joint] * DT_S * 0.999)
        v[joint] += acc * DT_S
        assert c.check(v.copy()) == []
    for _ in range(20):
        v[joint] += a_in * DT_S
        assert c.check(v.copy()) == []
    over = v.copy()
    over[joint] += 1.001 * a * DT_S  # acceleration 1.001 a; jerk 0.0011 a / 1 ms, far inside its limit
    assert c.check(over) == ["joint_motion_generator_velocity_discontinuity"]


def test_velocity_and_position_limits():
    c = fresh_check()
    c.prev = QD_MAX_RAD_S.copy()  # already at the velocity limit
    assert c.check(QD_MAX_RAD_S * 1.0000001) == ["joint_motion_generator_velocity_limits_violation"]
    q = READY.copy()
    q[0] = Q_MAX_RAD[0] - 0.5e-4
    c = StreamCheck()
    v = np.zeros(7)
    v[0] = 0.1
    c.start(q, v, np.zeros(7))
    assert c.check(v) == ["joint_motion_generator_position_limits_violation"]  # q + 0.1 * 1 ms > q_max


def test_a_rejected_command_is_not_taken_as_the_previous():
    c = fresh_check()
    bad = np.zeros(7)
    bad[0] = 1.0
    assert c.check(bad)
    assert c.check(np.zeros(7)) == []


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    return ml.Model(ml.build(tmp_path_factory.mktemp("model")))


def make_robot(model):
    m, d, bodies = load_scene(scene.SceneOptions(object_y_m=-1.5))  # the cube far from the arm
    return Robot(m, d, bodies, model, READY, seed=1)


def test_constant_commanded_velocity_integrates_to_the_closed_form(model):
    r = make_robot(model)
    assert r.start_motion()
    v, n_ramp, n_hold = 0.2, 200, 800
    joint = 0
    for k in range(1, n_ramp + n_hold + 1):
        cmd = np.zeros(7)
        cmd[joint] = v * min(1.0, k / n_ramp)  # acceleration 1 rad/s^2, jerk 1000 rad/s^3 at the ends
        assert r.command(cmd, False) is None
        r.step()
    # q_d = q0 + dt * sum(dq_c): the ramp contributes v dt (N + 1) / 2, the hold v dt per sample.
    expected = READY[joint] + v * DT_S * ((n_ramp + 1) / 2 + n_hold)
    assert r.arm.q_d[joint] == pytest.approx(expected, abs=1e-12)
    assert np.all(r.arm.q_d[1:] == READY[1:])
    # The joint impedance controller tracks it (friction and damping leave a small lag).
    assert r.arm.q()[joint] == pytest.approx(expected, abs=2e-3)
    assert r.arm.qd()[joint] == pytest.approx(v, abs=5e-3)
    assert not r.errors.any() and r.mode == P.MODE_MOVE


def test_a_step_in_the_command_aborts_the_motion_with_the_flag(model):
    r = make_robot(model)
    assert r.start_motion()
    cmd = np.zeros(7)
    cmd[3] = 0.01  # jerk 10000 rad/s^3 > 6250 on joint 4, acceleration 10 rad/s^2 < 12.5
    assert r.command(cmd, False) == ["joint_motion_generator_acceleration_discontinuity"]
    assert r.mode == P.MODE_REFLEX and r.mg == P.MG_IDLE
    assert r.errors[P.ERROR_INDEX["joint_motion_generator_acceleration_discontinuity"]]
    assert r.errors.sum() == 1
    q_before = r.arm.q().copy()
    for _ in range(300):
        r.step()
    assert np.abs(r.arm.q() - q_before).max() < 1e-3  # held where it stopped, no jump
    assert not r.start_motion()  # errors pending: Move is rejected until recovery
    assert r.recover() and r.mode == P.MODE_IDLE and not r.errors.any()
    # last_motion_errors (the state's reflex_reason) still says what stopped the motion, until the next one.
    assert r.reflex_reason[P.ERROR_INDEX["joint_motion_generator_acceleration_discontinuity"]]
    assert r.reflex_reason.sum() == 1
    assert r.start_motion()
    assert not r.reflex_reason.any()


def test_finishing_while_moving_is_refused_and_at_rest_is_accepted(model):
    r = make_robot(model)
    assert r.start_motion()
    v = np.zeros(7)
    for k in range(1, 101):
        v[0] = 0.1 * k / 100
        assert r.command(v.copy(), False) is None
        r.step()
    assert r.command(v.copy(), True) == ["joint_motion_generator_velocity_discontinuity"]
    r = make_robot(model)
    assert r.start_motion()
    assert r.command(np.zeros(7), True) == "finished"
    assert r.mode == P.MODE_IDLE and r.mg == P.MG_IDLE


def test_state_datagram_layout(model):
    r = make_robot(model)
    r.step()
    raw = r.pack_state()
    assert len(raw) == 2373
    s = np.frombuffer(bytes(raw), dtype=P.ROBOT_STATE)[0]
    np.testing.assert_array_equal(np.frombuffer(raw[1184:1240], "<f8"), r.arm.q())
    o_t_ee = s["O_T_EE"].reshape(4, 4, order="F")
    tcp = r.arm.tool_pose()
    np.testing.assert_allclose(o_t_ee[:3, 3], tcp[0], atol=1e-12)
    np.testing.assert_allclose(o_t_ee[:3, :3], tcp[1], atol=1e-12)
    assert s["robot_mode"] == P.MODE_IDLE and s["message_id"] == 2
