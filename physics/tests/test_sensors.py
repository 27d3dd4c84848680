"""The sensor models (physics/sensors.py) against their closed forms: the force estimate's offset and noise
statistics, its rates and latencies; franka_gripper_node's cadence and the wrapper's holding rule; the
camera's rate, latency bounds, dropouts and occlusion by the hand; the object motions of the world."""

import math

import mujoco
import numpy as np
import pytest
from test_harness import ik

import reactive_grasp as rg
from physics import franka, scene, sensors, trial, world

MS = 0.001


def ticks(t_end_s):
    return [k * MS for k in range(int(round(t_end_s / MS)) + 1)]


def test_the_force_offset_is_uniform_per_axis_and_fixed_per_trial():
    # U(-a, a) per axis: mean 0, variance a^2 / 3. 4000 trials: the standard error of the mean is
    # a / sqrt(3 * 4000); the bounds below are 5 standard errors (a fixed seed: deterministic).
    a, n = 4.0, 4000
    rng = np.random.default_rng(20)
    offsets = np.array([sensors.ForceReport(rng, "state", offset_max_n=a, noise_n=0.0).offset_n for _ in range(n)])
    assert np.all(np.abs(offsets) <= a)
    sem = a / math.sqrt(3.0 * n)
    np.testing.assert_allclose(offsets.mean(axis=0), 0.0, atol=5 * sem)
    # Var of the sample variance of U(-a, a): (a^4 / 5 - a^4 / 9) / n.
    np.testing.assert_allclose(offsets.var(axis=0), a * a / 3.0, atol=5 * math.sqrt((a**4 / 5 - a**4 / 9) / n))
    # Within one trial the offset does not change: without noise every report is the true force + offset.
    f = sensors.ForceReport(np.random.default_rng(3), "state", offset_max_n=a, noise_n=0.0)
    reports = [f.poll(t, [1.0, -2.0, 3.0]) for t in ticks(0.05)]
    for _, force in reports:
        np.testing.assert_array_equal(force, np.array([1.0, -2.0, 3.0]) + f.offset_n)


def test_the_force_noise_has_the_given_deviation():
    sigma, n = 1.5, 20000
    f = sensors.ForceReport(np.random.default_rng(21), "state", offset_max_n=0.0, noise_n=sigma)
    samples = np.array([f.poll(t, np.zeros(3))[1] for t in ticks((n - 1) * MS)])
    assert samples.shape == (n, 3)
    np.testing.assert_allclose(samples.mean(axis=0), 0.0, atol=5 * sigma / math.sqrt(n))
    # The sample deviation of n Gaussian draws: standard error sigma / sqrt(2 n).
    np.testing.assert_allclose(samples.std(axis=0), sigma, atol=5 * sigma / math.sqrt(2 * n))


def test_the_force_topic_samples_at_30_hz_and_arrives_its_latency_later():
    latency = 0.03
    f = sensors.ForceReport(np.random.default_rng(1), "topic", offset_max_n=0.0, noise_n=0.0, latency_s=latency)
    got = []
    for t in ticks(1.0):
        r = f.poll(t, [t, 0.0, 0.0])  # the true force is the clock: the report says when it was sampled
        if r is not None:
            got.append((t, r[0], r[1][0]))
    stamps = np.array([s for _, s, _ in got])
    # Sampled at the first 1 ms tick at or after k/30 s, stamped with it, delivered latency later.
    expected = [math.ceil(k / 30.0 / MS - 1e-6) * MS for k in range(30) if math.ceil(k / 30.0 / MS - 1e-6) * MS <= 1.0 - latency]
    np.testing.assert_allclose(stamps, expected, atol=1e-12)
    for t, s, value in got:
        assert value == pytest.approx(s, abs=1e-12)
        assert t == pytest.approx(s + latency, abs=1e-9)
    # State mode: every 1 ms tick, undelayed.
    g = sensors.ForceReport(np.random.default_rng(1), "state", offset_max_n=0.0, noise_n=0.0)
    for t in ticks(0.1):
        stamp, force = g.poll(t, [t, 0.0, 0.0])
        assert stamp == pytest.approx(t, abs=1e-12) and force[0] == pytest.approx(t, abs=1e-12)
    with pytest.raises(ValueError):
        sensors.ForceReport(np.random.default_rng(1), "fast")


@pytest.mark.parametrize("read_phase,publish_phase", [(0.0, 0.0), (0.0437, 0.0123)])
def test_the_gripper_widths_are_read_at_10_hz_and_published_at_30_hz(read_phase, publish_phase):
    g = sensors.GripperReport(read_phase_s=read_phase, publish_phase_s=publish_phase)
    pubs = []
    for t in ticks(1.0):
        r = g.poll(t, 0.08 - 0.05 * t)  # the fingers closing
        if r is not None:
            pubs.append((t, r))
    # Stamped at publish_phase + k/30 s exactly, delivered at the first tick at or after; the width is the
    # last 10 Hz reading (taken at the first tick at or after read_phase + k/10 s).
    stamps = np.array([r[0] for _, r in pubs])
    k0 = 0 if read_phase <= publish_phase else math.ceil((read_phase - publish_phase) * 30.0 - 1e-9)
    n = math.floor((1.0 - publish_phase) * 30.0 + 1e-9) + 1
    np.testing.assert_allclose(stamps, [publish_phase + k / 30.0 for k in range(k0, n)], atol=1e-12)
    for t, (stamp, width, _, _) in pubs:
        assert stamp <= t + 1e-12 < stamp + MS
        read_k = math.floor((stamp - read_phase) * 10.0 + 1e-9)
        read_tick = math.ceil((read_phase + read_k / 10.0) / MS - 1e-6) * MS
        assert width == pytest.approx(0.08 - 0.05 * read_tick, abs=1e-12)


def test_holding_follows_the_wrapper_s_width_rule():
    rule = sensors.HoldingRule()
    g = sensors.GripperReport(rule)
    g.command(rg.GripperCommand.CLOSE)
    stop_s, object_w = 0.5, 0.05

    def width(t):  # closing from 80 mm at 0.1 m/s until the object (50 mm) stops the fingers at 0.3 s
        return max(object_w, 0.08 - 0.1 * t)

    pubs = [r for t in ticks(stop_s + 1.0) if (r := g.poll(t, width(t))) is not None]
    # The last reading that differs from 50 mm is at 0.2 s (60 mm); the first at 50 mm is at 0.3 s: the stall
    # time (0.3 s) runs from the first publication carrying it, so holding from 0.6 s on, never before.
    first_stalled = min(p[0] for p in pubs if p[1] == object_w)
    assert first_stalled == pytest.approx(0.3, abs=1e-9)
    for stamp, w, moving, holding in pubs:
        assert holding == (stamp - first_stalled >= rule.stall_time_s - 1e-12), stamp
        assert moving == (not holding)
    # Fingers that met: an empty closure is never holding; an OPEN is never holding.
    e = sensors.GripperReport(rule)
    e.command(rg.GripperCommand.CLOSE)
    assert not any(r[3] for t in ticks(2.0) if (r := e.poll(t, max(0.0, 0.08 - 0.1 * t))) is not None)
    o = sensors.GripperReport(rule)
    o.command(rg.GripperCommand.OPEN, 0.08)
    assert not any(r[3] for t in ticks(1.0) if (r := o.poll(t, 0.05)) is not None)


def camera_scene(q=None):
    p = trial.TrialParams(speed_m_min=0.0)
    m, d, bodies = trial.build(p)
    arm = franka.Panda(m, d, bodies, trial.DT_S)
    arm.reset(q if q is not None else rg.Model.q_ready())
    mujoco.mj_forward(m, d)
    return m, d, arm


def test_the_camera_s_rate_latency_jitter_and_dropouts():
    m, d, arm = camera_scene()
    obj = m.body("object").id
    rate, latency, jitter, drop = 30.0, 0.02, 0.03, 0.2
    cam = sensors.Camera(m, d, np.random.default_rng(5), obj, 0.025, arm.robot_bodies, rate, latency, jitter_s=jitter,
                         drop_probability=drop, occlusion=True)
    got = []
    t_end = 60.0
    for t in ticks(t_end):
        cam.capture(t, lambda: (d.xpos[obj].copy(), np.eye(3)))
        got += [(t, s) for s, _, _ in cam.deliver(t)]
    assert cam.frames == int(t_end * rate) + 1 and cam.occluded == 0  # nothing hides the cube here
    n = cam.frames
    assert abs(cam.dropped - drop * n) <= 5 * math.sqrt(n * drop * (1 - drop))
    assert len(got) + len(cam.queue) == n - cam.dropped  # (the last frames are still under way)
    stamps = [s for _, s in got]
    assert stamps == sorted(stamps)
    late = np.array([t - s for t, s in got])
    # Delivered at the first tick at or after capture + latency + jitter (in order: never before the previous).
    assert late.min() >= latency - 1e-9 and late.max() < latency + jitter + MS + 1e-9
    # The jitter spreads over its whole range.
    assert late.min() < latency + 0.2 * jitter and late.max() > latency + 0.8 * jitter


def test_the_hand_over_the_cube_hides_it_from_the_camera_above():
    model = rg.Model.panda()
    c = np.array([scene.BELT_X_M, scene.BELT_START_Y_M, scene.BELT_TOP_Z_M + 0.025])
    r_des = np.diag([1.0, -1.0, -1.0])
    for height, hidden in ((0.30, False), (0.0, True)):  # far above; at the grasp pose
        q = ik(model, c + [0.0, 0.0, height], r_des, rg.Model.q_ready())
        m, d, arm = camera_scene(q)
        cam = sensors.Camera(m, d, np.random.default_rng(1), m.body("object").id, 0.025, arm.robot_bodies, 30.0, 0.0)
        fraction = cam.visible_fraction()
        assert (fraction < sensors.VISIBLE_FRACTION_MIN) == hidden, (height, fraction)


def step_world(p, seconds, q=None):
    m, d, bodies = trial.build(p)
    arm = franka.Panda(m, d, bodies, trial.DT_S)
    arm.reset(q if q is not None else rg.Model.q_ready())
    w = world.TASKS[p.task](m, d, p)
    obj = m.body("object").id
    v = m.joint("object_free").dofadr[0]
    d.qvel[v : v + 3] = w.initial_object_velocity()
    track = []
    for k in range(int(round(seconds / trial.DT_S))):
        w.before_step(k * trial.DT_S)
        mujoco.mj_step1(m, d)
        arm.command_velocity(np.zeros(7))
        arm.hand_control()
        mujoco.mj_step2(m, d)
        track.append(d.xpos[obj].copy())
    return w, np.array(track)


def test_a_slippery_belt_lets_the_cube_slide_on_by_v2_over_2_mu_g_when_it_stops():
    v, mu = 8.0 / 60.0, 0.1
    p = trial.TrialParams(speed_m_min=8.0, pauses=((1.0, 5.0),), belt_friction=mu)
    _, track = step_world(p, 2.0)
    belt_y = scene.BELT_START_Y_M + v * 1.0
    slide = track[-1][1] - belt_y
    assert slide == pytest.approx(v * v / (2 * mu * 9.81), rel=0.1)
    # On the default belt the same stop leaves (almost) no slide.
    _, grippy = step_world(trial.TrialParams(speed_m_min=8.0, pauses=((1.0, 5.0),)), 2.0)
    assert grippy[-1][1] - belt_y < 0.25 * slide


def test_a_nudge_pushes_the_cube_by_its_displacement_once_the_tool_is_over_it():
    model = rg.Model.panda()
    c = np.array([scene.BELT_X_M, scene.BELT_START_Y_M, scene.BELT_TOP_Z_M + 0.025])
    q = ik(model, c + [0.0, 0.0, 0.025 + 0.06], np.diag([1.0, -1.0, -1.0]), rg.Model.q_ready())
    p = trial.TrialParams(speed_m_min=0.0, nudge=(0.08, 0.1, 0.15, 0.0, 0.02))
    w, track = step_world(p, 1.5, q)
    assert w.nudge_s == pytest.approx(0.1, abs=2e-3)  # triggered at once: the tool is 6 cm above the top
    np.testing.assert_allclose(track[-1][:2] - c[:2], [0.0, 0.02], atol=0.004)
    # Tool far above: no trigger, the cube stays.
    p_far = trial.TrialParams(speed_m_min=0.0, nudge=(0.08, 0.1, 0.15, 0.0, 0.02))
    w, track = step_world(p_far, 0.5)
    assert w.nudge_s is None and np.abs(track[-1][:2] - c[:2]).max() < 1e-3


def test_the_carrier_moves_the_object_on_its_circle():
    curve = (0.42, 0.0, 0.1, 0.22, -0.5 * math.pi, 1.0)
    p = trial.TrialParams(task="curve", speed_m_min=5.0, curve=curve, object_xyz_m=world.curve_start(curve))
    w, track = step_world(p, 2.0)
    for k in (0, 999, 1999):
        np.testing.assert_allclose(track[k], w.state(k * trial.DT_S)[0], atol=2e-3)
    r = np.linalg.norm(track[:, :2] - [0.42, 0.0], axis=1)
    np.testing.assert_allclose(r, 0.22, atol=2e-3)
    assert w.missed(math.pi * 0.22 / (5.0 / 60.0) + 0.01, None) and not w.missed(1.0, None)


def test_sensor_models_are_the_default_and_exact_sensing_is_the_option():
    assert not trial.TrialParams().exact_sensing and trial.TrialParams().force_mode == "topic"
    p = trial.TrialParams(speed_m_min=5.0, seed=11, mass_kg=0.3)
    a = trial.run(p)
    assert a.frames > 0 and a.frames_occluded > 0  # the hand hid the cube over the last centimetres
    b = trial.run(trial.TrialParams(speed_m_min=5.0, seed=11, mass_kg=0.3, exact_sensing=True))
    assert b.frames_occluded == 0 and b.frames_dropped == 0
    assert a.limit_violations == 0 and b.limit_violations == 0
