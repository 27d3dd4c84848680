"""The served model library against the MuJoCo scene of physics/ (an independent implementation of the same
URDF: MuJoCo's own kinematics, composite-rigid-body mass matrix and bias forces) and finite differences."""

import mujoco
import numpy as np
import pytest

from franka_emulator import model_library as ml
from franka_emulator.robot import F_T_EE, load_scene
from physics import scene


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    return ml.Model(ml.build(tmp_path_factory.mktemp("model")))


@pytest.fixture(scope="module")
def sim():
    m, d, _ = load_scene(scene.SceneOptions())
    qa = np.array([m.joint(n).qposadr[0] for n in scene.ARM_JOINTS])
    va = np.array([m.joint(n).dofadr[0] for n in scene.ARM_JOINTS])
    fq = [m.joint(n).qposadr[0] for n in scene.FINGER_JOINTS]
    return m, d, qa, va, fq


def _at(sim, q, dq=None):
    m, d, qa, va, fq = sim
    d.qpos[:] = m.qpos0
    d.qvel[:] = 0.0
    d.qpos[qa] = q
    d.qpos[fq] = 0.04  # the library's hand has its fingers at the open width
    if dq is not None:
        d.qvel[va] = dq
    mujoco.mj_forward(m, d)
    return m, d, va


CONFIGS = [np.random.default_rng(seed).uniform(-1.5, 1.5, 7) for seed in (1, 2, 3)]


def test_exports_the_30_functions(lib):
    names = [f"{p}{k}" for p in ("O_T_J", "O_J_J", "Ji_J_J") for k in range(1, 10)] + ["M_NE", "c_NE", "g_NE"]
    assert len(names) == 30
    for n in names:
        assert hasattr(lib.lib, n), n


@pytest.mark.parametrize("q", CONFIGS)
def test_frames_equal_mujoco_bodies(lib, sim, q):
    m, d, _ = _at(sim, q)
    for k in range(1, 9):
        b = m.body(f"panda_link{k}").id
        t = lib.pose(k, q)
        np.testing.assert_allclose(t[:3, 3], d.xpos[b], atol=1e-12)
        np.testing.assert_allclose(t[:3, :3], d.xmat[b].reshape(3, 3), atol=1e-12)
        np.testing.assert_allclose(t[3], [0, 0, 0, 1])
    tcp = m.site(scene.TCP_SITE).id
    t = lib.pose(9, q, F_T_EE)
    np.testing.assert_allclose(t[:3, 3], d.site_xpos[tcp], atol=1e-12)
    np.testing.assert_allclose(t[:3, :3], d.site_xmat[tcp].reshape(3, 3), atol=1e-12)


@pytest.mark.parametrize("q", CONFIGS)
def test_jacobians_equal_finite_differences_and_body_frame(lib, q):
    for k in range(1, 10):
        j = lib.jacobian(k, q, F_T_EE)
        jb = lib.jacobian(k, q, F_T_EE, body=True)
        r = lib.pose(k, q, F_T_EE)[:3, :3]
        np.testing.assert_allclose(jb[:3], r.T @ j[:3], atol=1e-12)
        np.testing.assert_allclose(jb[3:], r.T @ j[3:], atol=1e-12)
        h = 1e-6
        for i in range(7):
            e = np.zeros(7)
            e[i] = h
            tp, tm = lib.pose(k, q + e, F_T_EE), lib.pose(k, q - e, F_T_EE)
            dp = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
            dr = (tp[:3, :3] - tm[:3, :3]) / (2 * h) @ lib.pose(k, q, F_T_EE)[:3, :3].T
            w = np.array([dr[2, 1], dr[0, 2], dr[1, 0]])
            np.testing.assert_allclose(j[:3, i], dp, atol=1e-8)
            np.testing.assert_allclose(j[3:, i], w, atol=1e-8)
            if i >= min(k, 7):
                assert not j[:, i].any(), f"frame {k} moves with joint {i + 1}"


@pytest.mark.parametrize("q", CONFIGS)
def test_dynamics_equal_mujoco(lib, sim, q):
    m, d, va = _at(sim, q)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    # MuJoCo's mass matrix carries the drives' armature (physics/scene.py); the robot's model does not.
    np.testing.assert_allclose(lib.mass(q), full[np.ix_(va, va)] - scene.ARMATURE_KG_M2 * np.eye(7), atol=1e-12)
    g = lib.gravity(q)
    np.testing.assert_allclose(g, d.qfrc_bias[va], atol=1e-11)
    dq = np.random.default_rng(int(1e3 * q[0]) % 97).uniform(-1, 1, 7)
    m, d, va = _at(sim, q, dq)
    np.testing.assert_allclose(lib.coriolis(q, dq), d.qfrc_bias[va] - g, atol=1e-11)


def test_load_adds_a_point_mass_at_the_flange(lib):
    q = CONFIGS[0]
    c_f = np.array([0.01, -0.02, 0.05])
    t8 = lib.pose(8, q)
    p = t8[:3, :3] @ c_f + t8[:3, 3]
    j8 = lib.jacobian(8, q)
    jp = j8[:3] + np.cross(j8[3:].T, p - t8[:3, 3]).T  # the point's linear Jacobian
    dg = lib.gravity(q, m_load=0.5, F_x_Cload=c_f) - lib.gravity(q)
    np.testing.assert_allclose(dg, jp.T @ np.array([0, 0, 9.81 * 0.5]), atol=1e-12)
    dm = lib.mass(q, m_load=0.5, F_x_Cload=c_f) - lib.mass(q)
    np.testing.assert_allclose(dm, 0.5 * jp.T @ jp, atol=1e-12)
