"""The MuJoCo scene: franka_description's Panda (the URDF the library's built-in model is, with its inertias
and collision geometry) converted joint by joint into MJCF, plus the conveyor and the object.

Why a converter of our own instead of MuJoCo's URDF import: the import drops the URDF's fixed frames
(panda_hand_tcp, which the harness must compare with rg_model_forward_kinematics), cannot set armature,
friction loss or actuators, and resolves package:// URIs only through a mesh directory. The conversion
below is exact (the same joint origins, axes, inertials and collision shapes), so the harness's kinematics
equal the library's (physics/tests/test_scene.py checks it).
"""

import math
import os
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ARM_JOINTS = [f"panda_joint{i}" for i in range(1, 8)]
FINGER_JOINTS = ["panda_finger_joint1", "panda_finger_joint2"]
TCP_SITE = "panda_hand_tcp"

# Joint dynamics the URDF does not carry (it has damping 0.003 and friction 0): reflected rotor inertia of
# the Panda's drives as MuJoCo Menagerie's franka_emika_panda model uses (0.1 kg m^2), viscous damping and
# Coulomb friction of the order identified by Gaz et al., "Dynamic identification of the Franka Emika Panda
# robot with retrieval of feasible parameters using penalty-based optimization", RA-L 2019.
ARMATURE_KG_M2 = 0.1
DAMPING_NMS_RAD = [0.1] * 7
FRICTION_LOSS_NM = [0.5, 0.5, 0.5, 0.5, 0.2, 0.2, 0.2]

# Contact friction (sliding): rubber finger tips, a rubber belt, a plastic or wooden cube.
FINGER_FRICTION = 1.0
BELT_FRICTION = 0.6
OBJECT_FRICTION = 0.5
ROBOT_FRICTION = 0.5

# Conveyor geometry, as rgc's scenario (sim/src/scenario.rs): belt centre line at x = 0.55 m along +y,
# the object enters at y = -0.45 m and the photocell is at y = +0.45 m; the belt's surface at z = 0.025 m,
# so the 5 cm cube's centre (the grasp pose) is at rgc's z = 0.05 m.
BELT_X_M = 0.55
BELT_TOP_Z_M = 0.025
BELT_WIDTH_M = 0.3
BELT_LENGTH_M = 4.0
BELT_THICKNESS_M = 0.02
BELT_START_Y_M = -0.45
PHOTOCELL_Y_M = 0.45

# Tabletop (rgc's task 2): the 0.4 x 0.6 m working area x in [0.3, 0.7], y in [-0.3, 0.3] on a table whose
# top puts the 5 cm cube's centre at rgc's z = 0.03 m.
TABLE_TOP_Z_M = 0.005
TABLE_X_M = (0.25, 0.8)
TABLE_Y_M = (-0.4, 0.4)
# The person's pushing finger (a kinematic box) and the handover's holding hand (kinematic, invisible: a weld).
PUSHER_HALF_M = (0.01, 0.01, 0.02)
PARKED_M = (-1.0, -1.0, 1.0)

# Contact softness of the fingers and the object: stiffer than MuJoCo's default (a 0.02 s time constant lets
# a 40 N grasp sink the fingers 3-4 mm into a rigid cube); 2 ms is the stiffest a 1 ms step resolves.
HARD_SOLREF = "0.002 1"
HARD_SOLIMP = "0.95 0.99 0.001"

# Collision classes: robot geoms touch the world but not each other (the Panda's own self-collision
# avoidance is not part of these experiments; its convex hulls overlap at adjacent and next-adjacent links).
ROBOT_CONTYPE, ROBOT_CONAFFINITY = 1, 2
WORLD_CONTYPE, WORLD_CONAFFINITY = 2, 3


def example_robot_data_dir():
    """The share/example-robot-data folder of the installed PyPI package `example-robot-data`."""
    env = os.environ.get("RG_EXAMPLE_ROBOT_DATA")
    if env:
        return Path(env)
    for entry in sys.path:
        p = Path(entry) / "cmeel.prefix" / "share" / "example-robot-data"
        if p.is_dir():
            return p
    raise FileNotFoundError("example-robot-data is not installed: run scripts/physics_env.sh")


def panda_urdf_path():
    """The Panda URDF: RG_PANDA_URDF if set, else franka_description's as example-robot-data ships it (the
    file the library's built-in model was made from)."""
    env = os.environ.get("RG_PANDA_URDF")
    if env:
        return Path(env)
    return example_robot_data_dir() / "robots" / "panda_description" / "urdf" / "panda.urdf"


def _resolve(uri):
    prefix = "package://example-robot-data/"
    if uri.startswith(prefix):
        return example_robot_data_dir() / uri[len(prefix) :]
    return Path(uri)


def _floats(s, default):
    return [float(v) for v in s.split()] if s else list(default)


def rpy_to_quat_wxyz(rpy):
    """URDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) as a MuJoCo quaternion (w, x, y, z)."""
    r, p, y = (0.5 * a for a in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ]


def _fmt(values):
    return " ".join(repr(float(v)) for v in values)


def _origin(el):
    o = el.find("origin") if el is not None else None
    if o is None:
        return [0.0] * 3, [0.0] * 3
    return _floats(o.get("xyz"), [0, 0, 0]), _floats(o.get("rpy"), [0, 0, 0])


@dataclass
class SceneOptions:
    cube_size_m: float = 0.05
    cube_mass_kg: float = 0.2
    # Where the object's centre starts (x across the belt, y along it).
    object_x_m: float = BELT_X_M
    object_y_m: float = BELT_START_Y_M
    object_yaw_rad: float = 0.0
    # "conveyor", "tabletop", "handover" or "curve".
    task: str = "conveyor"
    # Handover and curve: the object's centre height and orientation (w, x, y, z) (else it rests on its support).
    object_z_m: float = None
    object_quat_wxyz: tuple = None
    # A box fixed in the world (centre, half sizes), e.g. to provoke a collision in a test.
    obstacle: tuple = None
    # The belt's friction coefficient (None: BELT_FRICTION); it governs the belt-object contact (priority).
    belt_friction: float = None
    # Conveyor: a person's pushing finger (parked until world.Conveyor nudges the cube with it).
    pusher: bool = False


def panda_mjcf_body(urdf_path):
    """The Panda's kinematic tree as an MJCF <body> element (panda_link0 downwards), the mesh assets and
    the names of the robot's bodies."""
    robot = ET.parse(urdf_path).getroot()
    links = {l.get("name"): l for l in robot.findall("link")}
    children = {}
    for j in robot.findall("joint"):
        children.setdefault(j.find("parent").get("link"), []).append(j)
    assets = {}
    bodies = []

    def add_link(body_el, link_name):
        bodies.append(link_name)
        link = links[link_name]
        inertial = link.find("inertial")
        if inertial is not None:
            mass = float(inertial.find("mass").get("value"))
            if mass > 0:
                xyz, rpy = _origin(inertial)
                a = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
                inertia = np.array(
                    [[a["ixx"], a["ixy"], a["ixz"]], [a["ixy"], a["iyy"], a["iyz"]], [a["ixz"], a["iyz"], a["izz"]]]
                )
                # MJCF takes a full inertia only in the body frame: rotate the URDF's inertial frame into it.
                r = quat_wxyz_to_matrix(rpy_to_quat_wxyz(rpy))
                inertia = r @ inertia @ r.T
                ET.SubElement(
                    body_el,
                    "inertial",
                    pos=_fmt(xyz),
                    mass=repr(mass),
                    fullinertia=_fmt([inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]),
                )
        friction = FINGER_FRICTION if "finger" in link_name else ROBOT_FRICTION
        for k, col in enumerate(link.findall("collision")):
            xyz, rpy = _origin(col)
            geom = col.find("geometry")[0]
            attrs = dict(
                name=f"{link_name}_collision{k}",
                pos=_fmt(xyz),
                quat=_fmt(rpy_to_quat_wxyz(rpy)),
                contype=str(ROBOT_CONTYPE),
                conaffinity=str(ROBOT_CONAFFINITY),
                friction=f"{friction} 0.005 0.0001",
                condim="4" if "finger" in link_name else "3",
            )
            if "finger" in link_name:
                attrs.update(solref=HARD_SOLREF, solimp=HARD_SOLIMP)
            if geom.tag == "mesh":
                path = _resolve(geom.get("filename"))
                assets.setdefault(path.stem, path)
                ET.SubElement(body_el, "geom", type="mesh", mesh=path.stem, **attrs)
            elif geom.tag == "box":
                size = _floats(geom.get("size"), [])
                ET.SubElement(body_el, "geom", type="box", size=_fmt([0.5 * s for s in size]), **attrs)
            else:
                raise ValueError(f"unsupported collision geometry {geom.tag} in {link_name}")
        for j in children.get(link_name, []):
            xyz, rpy = _origin(j)
            child = j.find("child").get("link")
            kind = j.get("type")
            if kind == "fixed" and child == TCP_SITE:
                ET.SubElement(body_el, "site", name=TCP_SITE, pos=_fmt(xyz), quat=_fmt(rpy_to_quat_wxyz(rpy)))
                continue
            cb = ET.SubElement(body_el, "body", name=child, pos=_fmt(xyz), quat=_fmt(rpy_to_quat_wxyz(rpy)))
            if kind in ("revolute", "prismatic"):
                lim = j.find("limit")
                axis = _floats(j.find("axis").get("xyz") if j.find("axis") is not None else None, [1, 0, 0])
                jattrs = dict(
                    name=j.get("name"),
                    type="hinge" if kind == "revolute" else "slide",
                    axis=_fmt(axis),
                    range=f"{float(lim.get('lower'))} {float(lim.get('upper'))}",
                    limited="true",
                )
                if kind == "revolute":
                    idx = ARM_JOINTS.index(j.get("name"))
                    jattrs.update(
                        armature=repr(ARMATURE_KG_M2),
                        damping=repr(DAMPING_NMS_RAD[idx]),
                        frictionloss=repr(FRICTION_LOSS_NM[idx]),
                    )
                else:
                    dyn = j.find("dynamics")
                    jattrs.update(damping=dyn.get("damping", "0") if dyn is not None else "0", armature="0.01")
                ET.SubElement(cb, "joint", **jattrs)
            elif kind != "fixed":
                raise ValueError(f"unsupported joint type {kind}")
            add_link(cb, child)

    root = ET.Element("body", name="panda_link0", pos="0 0 0")
    add_link(root, "panda_link0")
    return root, assets, bodies


def scene_xml(options=None, urdf_path=None):
    """The whole MJCF document (1 ms steps) and the robot's body names."""
    o = options or SceneOptions()
    mj = ET.Element("mujoco", model="reactive_grasp_physics")
    ET.SubElement(mj, "compiler", angle="radian", autolimits="true")
    ET.SubElement(mj, "option", timestep="0.001", integrator="implicitfast", cone="elliptic", impratio="10")
    # Exact sizes: nothing may be rescaled, or the kinematics would differ from the URDF's.
    arm, assets, robot_bodies = panda_mjcf_body(urdf_path or panda_urdf_path())
    asset = ET.SubElement(mj, "asset")
    for name, path in assets.items():
        ET.SubElement(asset, "mesh", name=name, file=str(path))
    world = ET.SubElement(mj, "worldbody")
    world.append(arm)
    world_geom = dict(contype=str(WORLD_CONTYPE), conaffinity=str(WORLD_CONAFFINITY))
    if o.task == "conveyor":
        belt = ET.SubElement(world, "body", name="belt", pos=f"{BELT_X_M} 0 {BELT_TOP_Z_M - 0.5 * BELT_THICKNESS_M}")
        ET.SubElement(belt, "joint", name="belt_slide", type="slide", axis="0 1 0", damping="0")
        mu = BELT_FRICTION if o.belt_friction is None else o.belt_friction
        ET.SubElement(
            belt,
            "geom",
            name="belt_surface",
            type="box",
            size=_fmt([0.5 * BELT_WIDTH_M, 0.5 * BELT_LENGTH_M, 0.5 * BELT_THICKNESS_M]),
            mass="10",
            friction=f"{mu} 0.005 0.0001",
            # MuJoCo combines two geoms' friction by their maximum; the higher priority's wins instead.
            priority="1",
            **world_geom,
        )
        if o.pusher:
            pusher = ET.SubElement(world, "body", name="pusher", mocap="true", pos=_fmt(PARKED_M))
            ET.SubElement(pusher, "geom", name="pusher_finger", type="box", size=_fmt(PUSHER_HALF_M), **world_geom)
    elif o.task == "tabletop":
        ET.SubElement(
            world,
            "geom",
            name="table_surface",
            type="box",
            pos=_fmt([0.5 * sum(TABLE_X_M), 0.5 * sum(TABLE_Y_M), TABLE_TOP_Z_M - 0.01]),
            size=_fmt([0.5 * (TABLE_X_M[1] - TABLE_X_M[0]), 0.5 * (TABLE_Y_M[1] - TABLE_Y_M[0]), 0.01]),
            friction=f"{BELT_FRICTION} 0.005 0.0001",
            **world_geom,
        )
        pusher = ET.SubElement(world, "body", name="pusher", mocap="true", pos=_fmt(PARKED_M))
        ET.SubElement(pusher, "geom", name="pusher_finger", type="box", size=_fmt(PUSHER_HALF_M), **world_geom)
    elif o.task == "handover":
        ET.SubElement(world, "body", name="human_hand", mocap="true", pos=_fmt([o.object_x_m, o.object_y_m, o.object_z_m]),
                      quat=_fmt(o.object_quat_wxyz))
    elif o.task == "curve":
        ET.SubElement(world, "body", name="carrier", mocap="true", pos=_fmt([o.object_x_m, o.object_y_m, o.object_z_m]),
                      quat=_fmt(rpy_to_quat_wxyz([0, 0, o.object_yaw_rad])))
    else:
        raise ValueError(f"unknown task {o.task}")
    h = 0.5 * o.cube_size_m
    support = TABLE_TOP_Z_M if o.task == "tabletop" else BELT_TOP_Z_M
    z = o.object_z_m if o.object_z_m is not None else support + h
    quat = o.object_quat_wxyz if o.object_quat_wxyz is not None else rpy_to_quat_wxyz([0, 0, o.object_yaw_rad])
    obj = ET.SubElement(world, "body", name="object", pos=_fmt([o.object_x_m, o.object_y_m, z]), quat=_fmt(quat))
    ET.SubElement(obj, "freejoint", name="object_free")
    ET.SubElement(
        obj,
        "geom",
        name="object_box",
        type="box",
        size=_fmt([h, h, h]),
        mass=repr(o.cube_mass_kg),
        friction=f"{OBJECT_FRICTION} 0.005 0.0001",
        condim="4",
        solref=HARD_SOLREF,
        solimp=HARD_SOLIMP,
        **world_geom,
    )
    if o.obstacle is not None:
        # A kinematic (mocap) box: trial.py moves it in and out for an obstacle crossing the path.
        center, half = o.obstacle
        ob = ET.SubElement(world, "body", name="obstacle_body", mocap="true", pos=_fmt(center))
        ET.SubElement(ob, "geom", name="obstacle", type="box", size=_fmt(half), **world_geom)
    act = ET.SubElement(mj, "actuator")
    for name, tau in zip(ARM_JOINTS, [87, 87, 87, 87, 12, 12, 12]):
        ET.SubElement(act, "motor", name=f"{name}_motor", joint=name, ctrlrange=f"{-tau} {tau}")
    for name in FINGER_JOINTS:
        ET.SubElement(act, "motor", name=f"{name}_motor", joint=name, ctrlrange="-100 100")
    # The fingers are coupled (one drive and a rack in the Franka Hand).
    eq = ET.SubElement(mj, "equality")
    ET.SubElement(eq, "joint", joint1=FINGER_JOINTS[0], joint2=FINGER_JOINTS[1], polycoef="0 1 0 0 0")
    if o.task == "handover":
        # The person holds the object until the gripper does (trial.py deactivates this weld).
        ET.SubElement(eq, "weld", name="human_grip", body1="human_hand", body2="object")
    if o.task == "curve":
        # The carrier holds the object on its path until the gripper does (world.Curve releases it).
        # Stiffer than the default weld (0.02 s), so the object follows the path within a millimetre.
        ET.SubElement(eq, "weld", name="carrier_grip", body1="carrier", body2="object", solref="0.004 1")
    return ET.tostring(mj, encoding="unicode"), robot_bodies


def quat_wxyz_to_matrix(q):
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
