"""Invariants of the physics harness: its kinematics are the library's, the collision reflex trips on a
collision, a hand-placed grasp lifts, a seed is deterministic, the stream stays inside the Franka limits."""

import dataclasses
import math

import mujoco
import numpy as np
import pytest

import reactive_grasp as rg
from physics import franka, scene, trial, world


def test_harness_kinematics_equal_rg_model_forward_kinematics():
    m, d, bodies = trial.build(trial.TrialParams())
    arm = franka.Panda(m, d, bodies, trial.DT_S)
    model = rg.Model.panda()
    lim = model.limits()
    rng = np.random.default_rng(7)
    for _ in range(50):
        q = rng.uniform(lim.q_min_rad, lim.q_max_rad)
        arm.reset(q)
        mujoco.mj_kinematics(m, d)
        p, r = arm.tool_pose()
        fk = model.forward_kinematics(q)
        np.testing.assert_allclose(p, fk.position_m, atol=1e-12)
        np.testing.assert_allclose(r, fk.base_T_tool[:3, :3], atol=1e-12)


def test_mass_matrix_diagonal_index_is_the_dense_one():
    m, d, bodies = trial.build(trial.TrialParams())
    arm = franka.Panda(m, d, bodies, trial.DT_S)
    arm.reset(rg.Model.q_ready() + 0.2)
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    np.testing.assert_allclose(d.M[arm._diag], np.diag(full)[arm.vadr])


def test_the_impedance_controller_holds_the_arm_under_gravity_within_the_torque_limits():
    m, d, bodies = trial.build(trial.TrialParams())
    arm = franka.Panda(m, d, bodies, trial.DT_S)
    q0 = rg.Model.q_ready() + np.array([0.3, 0.4, -0.2, 0.3, 0.2, -0.3, 0.1])
    arm.reset(q0)
    taus = []
    for _ in range(1000):
        mujoco.mj_step1(m, d)
        arm.command_velocity(np.zeros(7))
        arm.hand_control()
        mujoco.mj_step2(m, d)
        taus.append(arm.tau.copy())
    taus = np.array(taus)
    assert np.abs(arm.q() - q0).max() < 2e-3
    assert np.all(np.abs(taus) <= franka.TAU_MAX_NM + 1e-12)
    assert np.all(np.abs(np.diff(taus, axis=0)) <= franka.TAU_RATE_MAX_NM_S * trial.DT_S + 1e-12)
    # Gravity is really carried: joint 2 needs tens of N m in this pose.
    assert np.abs(taus[-1][1]) > 5.0


def test_a_deliberate_collision_triggers_the_reflex():
    # A fixed box between the tool and the (resting) cube: the controller has no clearance callback and
    # drives the hand into it.
    p = trial.TrialParams(speed_m_min=0.0, obstacle=((0.45, -0.2, 0.25), (0.08, 0.08, 0.02)))
    r = trial.run(p)
    assert not r.success and r.cause == "reflex", (r.cause, r.detail)
    assert "obstacle" in r.detail and r.limit_violations == 0


def test_the_reflex_estimate_excludes_the_hand_s_own_squeeze():
    # The reflex thresholds what the arm's joints feel (tau_ext = sum J^T f over the arm's joints): a squeeze
    # between the two fingers, equal and opposite along the line through its contact points, is internal
    # to the hand and gives zero (a real Franka's estimate does not see the grasp force either); the same
    # force on one finger alone (a rigid object pushing back) is external and shows in full.
    p = trial.TrialParams(speed_m_min=0.0)
    m, d, bodies = trial.build(p)
    arm = franka.Panda(m, d, bodies, trial.DT_S)
    arm.reset(rg.Model.q_ready(), finger_m=0.025)
    left, right = m.body("panda_leftfinger").id, m.body("panda_rightfinger").id
    p_l, p_r = d.xpos[left].copy(), d.xpos[right].copy()
    axis = (p_r - p_l) / np.linalg.norm(p_r - p_l)
    f = 20.0 * axis
    tau, wrench = arm.external_estimate([(left, 0, -f, p_l), (right, 0, f, p_r)])
    np.testing.assert_allclose(tau, 0.0, atol=1e-9)
    np.testing.assert_allclose(wrench, 0.0, atol=1e-9)
    tau, wrench = arm.external_estimate([(right, 0, f, p_r)])
    np.testing.assert_allclose(wrench[:3], f, atol=1e-6)
    assert np.linalg.norm(tau) > 1.0


def test_an_obstacle_window_parks_the_box_and_the_clearance_is_the_box_distance():
    center, half = np.array([0.5, 0.0, 0.3]), np.array([0.03, 0.02, 0.01])
    pts = np.array([[0.5, 0.0, 0.3], [0.6, 0.0, 0.3], [0.6, 0.1, 0.4]])
    np.testing.assert_allclose(trial.box_distance_m(pts, center, half),
                               [0.0, 0.07, math.sqrt(0.07**2 + 0.08**2 + 0.09**2)])
    # Outside its window the box is parked: the same collision as above does not happen.
    p = trial.TrialParams(speed_m_min=0.0, obstacle=((0.45, -0.2, 0.25), (0.08, 0.08, 0.02)),
                          obstacle_window_s=(100.0, 101.0))
    r = trial.run(p)
    assert "obstacle" not in r.detail and r.limit_violations == 0


def ik(model, p_des, r_des, q):
    """Damped least squares on the library's kinematics (test helper)."""
    for _ in range(200):
        fk = model.forward_kinematics(q)
        r = fk.base_T_tool[:3, :3]
        e = np.concatenate([p_des - fk.position_m, 0.5 * sum(np.cross(r[:, i], r_des[:, i]) for i in range(3))])
        if np.linalg.norm(e) < 1e-10:
            break
        j = fk.jacobian
        q = q + j.T @ np.linalg.solve(j @ j.T + 1e-6 * np.eye(6), e)
    return q


def hand_placed(size, mass, config):
    model = rg.Model.panda()
    center = np.array([scene.BELT_X_M, -0.1, scene.BELT_TOP_Z_M + max(0.5 * size, 0.0145)])
    r_des = np.diag([1.0, -1.0, -1.0])  # tool z down, yaw 0
    q = ik(model, center, r_des, rg.Model.q_ready())
    np.testing.assert_allclose(model.forward_kinematics(q).position_m, center, atol=1e-8)
    # Exact sensing: the grasp's mechanics (the hand starts over the cube, which hides it from the camera
    # above, so the sensor models would never see it; test_sensors covers them).
    return trial.TrialParams(
        speed_m_min=0.0, cube_size_m=size, mass_kg=mass, start_offset_m=0.35, start_q_rad=tuple(q), seed=3,
        config=config, exact_sensing=True,
    )


@pytest.mark.parametrize("size,mass", [(0.05, 0.5), (0.025, 0.1)])
def test_a_hand_placed_grasp_lifts(size, mass):
    # The harness's own closure and lift (the paper's controller, pick phases off).
    r = trial.run(hand_placed(size, mass, (("pick_enabled", 0.0),)))
    assert r.success, (r.cause, r.detail)
    assert r.grasp_event_s < 0.5  # already at the grasp pose
    assert r.reach_s == 0.0  # the reach criterion (Table 2) holds at the first planner cycle
    assert abs(r.closure_width_m - size) < 2e-3
    assert not r.pre_closure_contact and r.limit_violations == 0


@pytest.mark.parametrize("size,mass", [(0.05, 0.5), (0.025, 0.1)])
def test_the_pick_phases_lift_a_hand_placed_cube(size, mass):
    # The library's pick: up to the pre-grasp (the standoff above), down, close on the hand's report, lift.
    r = trial.run(hand_placed(size, mass, ()))
    assert r.success, (r.cause, r.detail)
    assert r.attempts == 1 and r.grasp_event_s < r.lift_start_s < r.time_s
    assert abs(r.closure_width_m - size) < 2e-3
    assert not r.pre_closure_contact and r.limit_violations == 0


def test_a_seed_is_deterministic():
    p = trial.TrialParams(speed_m_min=5.0, seed=11, mass_kg=0.3, lateral_offset_m=0.02)
    a, b = trial.run(p), trial.run(p)
    da, db = dataclasses.asdict(a), dataclasses.asdict(b)
    da.pop("wall_s"), db.pop("wall_s")
    assert repr(da) == repr(db)  # repr: NaN (no obstacle) equals itself
    other = dataclasses.asdict(trial.run(dataclasses.replace(p, seed=12)))
    other.pop("wall_s")
    assert other != da
    assert a.limit_violations == 0


def test_the_belt_carries_the_object_to_the_photocell_and_a_blind_controller_misses_it():
    # Perception drops out for the whole trial: the controller never gets a target and the arm stays put;
    # the belt's friction carries the cube at the belt's speed, so it reaches the photocell when a rigid
    # transport would (0.9 m at 0.2 m/s), and the trial fails by the deadline.
    p = trial.TrialParams(speed_m_min=12.0, dropout=(0.0, 1e9), seed=5)
    r = trial.run(p)
    assert r.cause == "deadline" and "photocell" in r.detail
    travel_s = (scene.PHOTOCELL_Y_M - scene.BELT_START_Y_M) / (12.0 / 60.0)
    assert abs(r.time_s - travel_s) < 0.01 * travel_s
    assert np.isnan(r.grasp_event_s) and not r.pre_closure_contact and r.peak_force_raw_n == 0.0


def test_the_person_s_finger_pushes_the_tabletop_cube_by_the_push():
    # Perception off: the arm stays put while the cube is pushed twice; it ends displaced by the pushes' sum
    # (within the slide after each push), and the trial fails by the task's deadline.
    pushes = ((0.3, 0.2, 0.05, 0.0), (1.0, 0.2, 0.0, -0.04))
    p = trial.TrialParams(task="tabletop", object_xyz_m=(0.5, 0.0, 0.0), pushes=pushes, dropout=(0.0, 1e9), seed=2)
    m, d, bodies = trial.build(p)
    arm = franka.Panda(m, d, bodies, trial.DT_S)
    arm.reset(rg.Model.q_ready())  # held still by the impedance controller
    w = world.Tabletop(m, d, p)
    obj = m.body("object").id
    start = d.xpos[obj].copy()
    for k in range(2000):
        w.before_step(k * trial.DT_S)
        mujoco.mj_step1(m, d)
        arm.command_velocity(np.zeros(7))
        arm.hand_control()
        mujoco.mj_step2(m, d)
    moved = d.xpos[obj] - start
    np.testing.assert_allclose(moved[:2], [0.05, -0.04], atol=0.01)
    assert abs(moved[2]) < 1e-3  # still on the table
    r = trial.run(p)
    assert r.cause == "deadline" and "15 s" in r.detail


def test_a_hand_placed_handover_grasp_is_let_go_and_lifts():
    model = rg.Model.panda()
    c = np.array([0.5, 0.05, 0.35])
    # Tool z along +x tilted 45 deg down: Ry(-pi/4) Rx(pi).
    s = np.sqrt(0.5)
    r_des = np.array([[s, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, s]]) @ np.diag([1.0, -1.0, -1.0])
    q = ik(model, c, r_des, rg.Model.q_ready())
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, r_des.reshape(-1))
    p = trial.TrialParams(task="handover", object_xyz_m=tuple(c), object_quat_wxyz=tuple(quat), mass_kg=0.3,
                          start_q_rad=tuple(q), seed=4)
    r = trial.run(p)
    assert r.success, (r.cause, r.detail)
    assert abs(r.closure_width_m - 0.05) < 2e-3 and not r.pre_closure_contact


def test_configuration_by_name_reaches_the_controller_and_is_checked():
    with pytest.raises(rg.Error) as e:
        trial.run(trial.TrialParams(config=(("alpha_max_m_s", -1.0),)))
    assert "alpha_max_m_s" in e.value.message
    # A stale-after shorter than the setpoint period is a cross-field error the controller refuses.
    with pytest.raises(rg.Error):
        trial.run(trial.TrialParams(config=(("stale_after_s", 0.005),)))
