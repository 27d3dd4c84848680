import numpy as np
import pytest

import reactive_grasp as rg

DOWN_XYZW = np.array([1.0, 0.0, 0.0, 0.0])  # tool z down: the ready pose's orientation


def closed_loop(ctl, interp, model, q, target_p, seconds, t0=0.0):
    """Ideal joint-velocity tracking (q += qd dt at 1 kHz), the planner at its period. Returns the
    final q, the outputs and the commanded stream."""
    cfg = ctl.config
    dt, period = cfg.sample_period_s, cfg.setpoint_period_s
    next_plan, outs, stream = t0, [], []
    for k in range(int(seconds / dt)):
        t = t0 + k * dt
        if t + 1e-12 >= next_plan:
            next_plan += period
            ctl.set_target(t, target_p, DOWN_XYZW)
            out = ctl.update(t, q, stream[-1] if stream else np.zeros(7))
            outs.append(out)
            interp.set_setpoint(out.qd_setpoint_rad_s, q)
        qd = interp.sample()
        stream.append(qd)
        q = q + qd * dt
    return q, outs, np.array(stream)


def test_a_short_closed_loop_converges_within_the_limits():
    model = rg.Model.panda()
    q0 = model.q_ready()
    ctl = rg.Controller(model, rg.Config(pick_enabled=False))  # the paper's grasp event
    interp = rg.Interpolator(model, q0, ctl.config)
    start = model.forward_kinematics(q0).position_m
    goal = start + np.array([0.05, 0.12, -0.15])
    q, outs, stream = closed_loop(ctl, interp, model, q0, goal, 4.0)
    assert any(o.grasp_event for o in outs)
    assert np.linalg.norm(model.forward_kinematics(q).position_m - goal) < ctl.config.grasp_position_tolerance_m
    assert outs[-1].phase == rg.Phase.GRASP_READY
    # The stream stays inside the Franka limits (finite differences of the 1 kHz samples).
    lim = model.limits()
    dt = ctl.config.sample_period_s
    assert np.all(np.abs(stream) <= lim.qd_max_rad_s + 1e-9)
    acc = np.diff(stream, axis=0, prepend=np.zeros((1, 7))) / dt
    assert np.all(np.abs(acc) <= lim.qdd_max_rad_s2 * (1 + 1e-9))
    jerk = np.diff(acc, axis=0) / dt
    assert np.all(np.abs(jerk) <= lim.qddd_max_rad_s3 * (1 + 1e-9))


def test_config_round_trips_and_an_invalid_one_raises():
    model = rg.Model.panda()
    cfg = rg.Config(alpha_max_m_s=0.2)
    ctl = rg.Controller(model, cfg)
    assert ctl.config.alpha_max_m_s == 0.2
    bad = cfg.copy()
    bad.alpha_max_m_s = -1.0
    assert cfg.alpha_max_m_s == 0.2
    with pytest.raises(rg.Error) as e:
        rg.Controller(model, bad)
    assert e.value.status == rg.Status.ERR_INVALID_CONFIG and e.value.message
    with pytest.raises(rg.Error) as e:
        ctl.config = bad
    assert e.value.status == rg.Status.ERR_INVALID_CONFIG and "alpha" in e.value.message
    with pytest.raises(AttributeError):
        cfg.no_such_field = 1.0


def test_frames_and_target_errors():
    ctl = rg.Controller(rg.Model.panda())
    ctl.set_base_frame_name("panda_link0")
    fid = ctl.add_frame("belt", [0.5, 0.0, 0.1], [0, 0, 0, 1])
    assert ctl.frame_id("belt") == fid and ctl.frame_id("panda_link0") == 0
    ctl.set_target(0.0, [0.0, 0.0, 0.0], DOWN_XYZW, frame_id=fid)
    with pytest.raises(rg.Error) as e:
        ctl.frame_id("nowhere")
    assert e.value.status == rg.Status.ERR_UNKNOWN_FRAME and e.value.message
    with pytest.raises(rg.Error) as e:
        ctl.set_target(0.0, [0.4, 0, 0.3], [0, 0, 0, 2.0])
    assert e.value.status == rg.Status.ERR_NON_UNIT_QUATERNION
    ctl.clear_target()
    out = ctl.update(0.0, rg.Model.q_ready(), np.zeros(7))
    assert out.stop_reason == rg.StopReason.NO_TARGET
    np.testing.assert_array_equal(out.qd_setpoint_rad_s, np.zeros(7))


def test_clearance_callback_blocks_and_a_raising_one_stops():
    model = rg.Model.panda()
    q0 = model.q_ready()
    goal = model.forward_kinematics(q0).position_m + np.array([0.0, 0.3, -0.1])
    asked = []

    def wall(points):
        asked.append(len(points))
        return np.zeros(len(points))  # every waypoint touches an obstacle

    ctl = rg.Controller(model)
    ctl.set_clearance_callback(wall)
    interp = rg.Interpolator(model, q0, ctl.config)
    q, outs, _ = closed_loop(ctl, interp, model, q0, goal, 0.5)
    assert asked and outs[-1].blocked and outs[-1].stop_reason == rg.StopReason.OBSTACLE_ON_PATH
    assert np.linalg.norm(model.forward_kinematics(q).position_m - goal) > 0.25

    def broken(points):
        raise RuntimeError("sensor offline")

    ctl = rg.Controller(model)
    ctl.set_clearance_callback(broken)
    ctl.set_target(0.0, goal, DOWN_XYZW)
    assert ctl.update(0.0, q0, np.zeros(7)).stop_reason == rg.StopReason.CLEARANCE_QUERY_FAILED
    ctl.set_clearance_callback(None)
    assert ctl.update(0.02, q0, np.zeros(7)).stop_reason == rg.StopReason.NONE
    assert len(ctl.path_plus()) >= 2 and ctl.path_plus().shape[1] == 3


def test_interpolator_errors_and_stop():
    model = rg.Model.panda()
    interp = rg.Interpolator(model, model.q_ready())
    with pytest.raises(rg.Error) as e:
        interp.set_setpoint(np.zeros(3))
    assert e.value.status == rg.Status.ERR_WRONG_LENGTH and e.value.message
    with pytest.raises(rg.Error) as e:
        rg.Interpolator(model, np.zeros(5))
    assert e.value.status == rg.Status.ERR_WRONG_LENGTH and e.value.message
    interp.set_setpoint(np.full(7, 0.1))
    for _ in range(50):
        interp.sample()
    interp.request_stop()
    for _ in range(2000):
        qd = interp.sample()
    np.testing.assert_array_equal(qd, np.zeros(7))
    assert interp.state == rg.StreamState.STOPPED
    np.testing.assert_allclose(interp.position_estimate().shape, (7,))


def test_interpolator_restart_continues_from_the_measured_velocity_and_ramps_down_within_limits():
    model = rg.Model.panda()
    q0 = model.q_ready()
    qd0 = np.array([0.5, 0.0, 0.0, -0.3, 0.0, 0.0, 0.2])
    interp = rg.Interpolator(model, q0)
    interp.restart(q0, qd0)
    stream = [qd0] + [interp.sample() for _ in range(3000)]
    np.testing.assert_array_equal(stream[-1], np.zeros(7))
    assert interp.state == rg.StreamState.STOPPED
    # The finite differences from the measured velocity on (as the robot checks them, 1 ms) stay
    # inside the limits of reference/franka_limits.md (acceleration 15/7.5/10/12.5/15/20/20 rad/s^2).
    acc = np.diff(np.array(stream), axis=0) / 1e-3
    qdd_max = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])
    assert np.all(np.abs(acc) <= qdd_max + 1e-9)
    with pytest.raises(rg.Error) as e:
        interp.restart(q0, np.full(7, 10.0))  # beyond every joint's velocity limit
    assert e.value.status == rg.Status.ERR_OUT_OF_RANGE and e.value.message


def test_interaction_cylinder_speed_scale_is_linear_between_the_boundary_and_the_slow_distance():
    area = ([0.5, 0.0, 0.0], 0.1, 0.9)
    assert rg.interaction_cylinder_speed_scale(*area, [1.5, 0.0, 0.4], 0.3, 0.5) == 1.0
    assert rg.interaction_cylinder_speed_scale(*area, [0.6, 0.0, 0.4], 0.3, 0.5) == pytest.approx(0.5)
    # Halfway through the 0.3 m band: halfway between 0.5 and 1.
    assert rg.interaction_cylinder_speed_scale(*area, [0.75, 0.0, 0.4], 0.3, 0.5) == pytest.approx(0.75)
    with pytest.raises(rg.Error) as e:
        rg.interaction_cylinder_speed_scale(*area, [0.75, 0.0, 0.4], 0.3, 2.0)
    assert e.value.message


def test_the_pick_phases_report_the_gripper_and_validate_its_state():
    model = rg.Model.panda()
    q0 = model.q_ready()
    ctl = rg.Controller(model)
    assert ctl.config.pick_enabled
    p = model.forward_kinematics(q0).position_m
    ctl.set_target(0.0, p + [0.1, 0.0, -0.2], [1.0, 0.0, 0.0, 0.0])
    out = ctl.update(0.0, q0)
    assert out.phase == rg.Phase.APPROACHING and out.attempt == 1
    assert out.gripper_command == rg.GripperCommand.OPEN
    assert out.gripper_width_m == ctl.config.gripper_width_m
    ctl.set_gripper_state(0.0, 0.08, False, False)
    with pytest.raises(rg.Error) as e:
        ctl.set_gripper_state(0.0, -0.01, False, False)
    assert e.value.status == rg.Status.ERR_OUT_OF_RANGE
    with pytest.raises(rg.Error):
        ctl.set_gripper_state(float("nan"), 0.08, False, False)


def test_the_external_force_is_validated_and_takes_three_components():
    ctl = rg.Controller(rg.Model.panda())
    ctl.set_external_force(0.0, [0.0, 0.0, 4.0])
    with pytest.raises(rg.Error) as e:
        ctl.set_external_force(0.0, [0.0, float("nan"), 0.0])
    assert e.value.status == rg.Status.ERR_NON_FINITE
    with pytest.raises(rg.Error) as e:
        ctl.set_external_force(0.0, [2e4, 0.0, 0.0])
    assert e.value.status == rg.Status.ERR_OUT_OF_RANGE
    with pytest.raises(ValueError):
        ctl.set_external_force(0.0, [1.0, 2.0])


def test_one_step_per_cycle_equals_the_setters_then_an_update():
    model = rg.Model.panda()
    q = model.q_ready()
    stepped, set_then_update = rg.Controller(model), rg.Controller(model)
    p0 = model.forward_kinematics(q).position_m
    for k in range(90):
        t = k / 60.0
        goal = p0 + [0.1, -0.1 + 0.05 * t, -0.2]
        grip = (t, 0.08, False, False)
        force = (t, [0.0, 0.0, -0.5])
        a = stepped.step(
            t, q, target=(t, goal, DOWN_XYZW), gripper_state=grip, external_force=force, speed_scale=0.75
        )
        set_then_update.set_target(t, goal, DOWN_XYZW)
        set_then_update.set_gripper_state(*grip)
        set_then_update.set_external_force(*force)
        set_then_update.set_speed_scale(0.75)
        b = set_then_update.update(t, q)
        assert np.array_equal(a.qd_setpoint_rad_s, b.qd_setpoint_rad_s), k
        assert (a.phase, a.gripper_command, a.attempt) == (b.phase, b.gripper_command, b.attempt), k
        q = q + a.qd_setpoint_rad_s / 60.0
    assert a.phase != rg.Phase.IDLE and a.velocity_scale <= 0.75


def test_a_refused_step_applies_none_of_its_inputs():
    model = rg.Model.panda()
    q = model.q_ready()
    ctl = rg.Controller(model)
    goal = model.forward_kinematics(q).position_m + [0.1, 0.0, -0.2]
    target = (1.0, goal, DOWN_XYZW)
    for kwargs, status in [
        (dict(external_force=(1.0, [0.0, float("nan"), 0.0])), rg.Status.ERR_NON_FINITE),
        (dict(speed_scale=1.5), rg.Status.ERR_OUT_OF_RANGE),
        (dict(gripper_state=(1.0, -0.01, False, False)), rg.Status.ERR_OUT_OF_RANGE),
    ]:
        with pytest.raises(rg.Error) as e:
            ctl.step(1.0, q, target=target, **kwargs)
        assert e.value.status == status and e.value.function == "rg_controller_step"
    with pytest.raises(rg.Error) as e:
        ctl.step(1.0, q, target=(1.0, goal, DOWN_XYZW, 3))
    assert e.value.status == rg.Status.ERR_UNKNOWN_FRAME
    with pytest.raises(rg.Error) as e:
        ctl.step(1.0, q[:6], target=target)
    assert e.value.status == rg.Status.ERR_WRONG_LENGTH
    with pytest.raises(ValueError):
        ctl.step(1.0, q, target=(1.0, goal, DOWN_XYZW, 0, 0))
    # No target was applied and the clock did not advance: an earlier cycle is accepted, idle.
    out = ctl.step(0.5, q)
    assert out.phase == rg.Phase.IDLE and out.stop_reason == rg.StopReason.NO_TARGET
    assert ctl.step(1.0, q, target=target).phase == rg.Phase.APPROACHING
