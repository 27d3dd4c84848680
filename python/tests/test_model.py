import math

import numpy as np
import pytest

import reactive_grasp as rg


def test_forward_kinematics_equals_pinocchio(pinocchio_reference):
    model = rg.Model.panda()
    assert model.dof == 7
    cases = pinocchio_reference["cases"]
    assert len(cases) >= 10
    for case in cases:
        ref = case["frames"]["panda_hand_tcp"]
        fk = model.forward_kinematics(case["q_rad"])
        np.testing.assert_allclose(fk.base_T_tool[:3, 3], ref["position_m"], atol=1e-9)
        np.testing.assert_allclose(fk.base_T_tool[:3, :3].reshape(-1), ref["rotation_row_major"], atol=1e-9)
        np.testing.assert_allclose(fk.base_T_tool[3], [0, 0, 0, 1])
        np.testing.assert_allclose(fk.jacobian, np.array(ref["jacobian_world_aligned_rows_vx_vy_vz_wx_wy_wz"]), atol=1e-9)
        assert fk.jacobian.shape == (6, 7)
        # The quaternion is the same rotation as the matrix (up to sign).
        q = rg.quaternion_from_rotation(fk.base_T_tool[:3, :3])
        assert min(np.linalg.norm(q - fk.quat_xyzw), np.linalg.norm(q + fk.quat_xyzw)) < 1e-9


def test_jacobian_is_the_derivative_of_the_position():
    model = rg.Model.panda()
    q = model.q_ready() + np.array([0.1, -0.2, 0.3, 0.2, -0.1, 0.2, 0.4])
    jac = model.forward_kinematics(q).jacobian
    h = 1e-6
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = h
        dp = (model.forward_kinematics(q + dq).position_m - model.forward_kinematics(q - dq).position_m) / (2 * h)
        np.testing.assert_allclose(dp, jac[:3, i], atol=1e-7)


def test_limits_are_the_franka_table():
    lim = rg.Model.panda().limits()
    np.testing.assert_allclose(lim.q_max_rad, [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
    np.testing.assert_allclose(lim.qd_max_rad_s, [2.175] * 4 + [2.61] * 3)


def test_wrong_length_raises_with_the_abi_message():
    model = rg.Model.panda()
    with pytest.raises(rg.Error) as e:
        model.forward_kinematics(np.zeros(6))
    assert e.value.status == rg.Status.ERR_WRONG_LENGTH
    assert e.value.message and e.value.message in str(e.value)
    assert e.value.function == "rg_model_forward_kinematics"


def test_non_finite_raises():
    q = rg.Model.q_ready()
    q[3] = math.nan
    with pytest.raises(rg.Error) as e:
        rg.Model.panda().forward_kinematics(q)
    assert e.value.status == rg.Status.ERR_NON_FINITE
    assert e.value.message


def test_non_orthonormal_rotation_raises_through_the_global_error():
    with pytest.raises(rg.Error) as e:
        rg.quaternion_from_rotation(np.diag([1.0, 1.0, 2.0]))
    assert e.value.status != rg.Status.OK and e.value.message


def test_a_joint_beyond_its_limit_is_named_with_its_range():
    model = rg.Model.panda()
    lim = model.limits()
    q = model.q_ready()
    q[3] = 5.0  # joint 4 of the Panda: [-3.0718, -0.0698] rad
    model.forward_kinematics(q)  # kinematics is defined everywhere; the controller and the stream check
    ctl = rg.Controller(model)
    with pytest.raises(rg.Error) as e:
        ctl.update(0.0, q)
    assert e.value.status == rg.Status.ERR_OUT_OF_RANGE
    # The library's message: the joint, its value and the joint's limits, once.
    assert f"q_rad[3] = 5 is out of range [{lim.q_min_rad[3]:g}, {lim.q_max_rad[3]:g}] rad" in str(e.value)
    assert str(e.value).count("q_rad[3]") == 1
    for other in (0, 1, 2, 4, 5, 6):
        assert f"q_rad[{other}]" not in str(e.value)
    with pytest.raises(rg.Error, match=r"q_rad\[3\] = 5 is out of range \["):
        rg.Interpolator(model, q)
