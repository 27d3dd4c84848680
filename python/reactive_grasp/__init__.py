"""reactive_grasp: the reactive grasp controller's C ABI from Python (ctypes, NumPy in and out).

Model (kinematics), Controller (the planner, one update per planner period), Interpolator (the 1 kHz
joint-velocity stream). Every failed call raises Error with the ABI's status and the message of
rg_*_last_error / rg_last_error. See README.md.
"""

import ctypes
import enum
from ctypes import byref, c_double, c_size_t
from dataclasses import dataclass

import numpy as np

from . import _abi

__all__ = [
    "Config",
    "Controller",
    "Error",
    "GripperCommand",
    "ForwardKinematics",
    "Interpolator",
    "Model",
    "ParamInfo",
    "ParamKind",
    "ControlLaw",
    "ObstacleDistance",
    "Phase",
    "PlannerOutput",
    "Status",
    "StopReason",
    "StreamState",
    "library",
    "interaction_cylinder_speed_scale",
    "quaternion_from_rotation",
]

_lib = None


def library():
    """The loaded ctypes library (loaded on first use)."""
    global _lib
    if _lib is None:
        _lib = _abi.load()
    return _lib


class Status(enum.IntEnum):
    OK = 0
    ERR_NULL_POINTER = 1
    ERR_WRONG_LENGTH = 2
    ERR_NON_FINITE = 3
    ERR_NON_UNIT_QUATERNION = 4
    ERR_UNKNOWN_FRAME = 5
    ERR_INVALID_CONFIG = 6
    ERR_INVALID_MODEL = 7
    ERR_OUT_OF_RANGE = 8
    ERR_INVALID_ENUM = 9
    ERR_UNSUPPORTED_DOF = 10
    ERR_INVALID_UTF8 = 11
    ERR_BUFFER_TOO_SMALL = 12
    ERR_INCOMPATIBLE_STRUCT = 13
    ERR_POISONED = 14
    ERR_PANIC = 15
    ERR_UNKNOWN_PARAMETER = 16


class Phase(enum.IntEnum):
    IDLE = 0
    APPROACHING = 1
    GRASP_READY = 2
    STOPPING = 3
    DESCENDING = 4
    CLOSING = 5
    LIFTING = 6
    DONE = 7
    RETREATING = 8
    FAILED = 9


class StopReason(enum.IntEnum):
    NONE = 0
    NO_TARGET = 1
    TARGET_STALE = 2
    OBSTACLE_ON_PATH = 3
    CLEARANCE_QUERY_FAILED = 4
    REQUESTED = 5
    PICK_DONE = 6
    PICK_FAILED = 7
    PICK_GRIPPER_TIMEOUT = 8
    PICK_APPROACH_TIMEOUT = 9
    PICK_DESCENT_TIMEOUT = 10
    PICK_LIFT_TIMEOUT = 11
    PICK_RETREAT_TIMEOUT = 12


class GripperCommand(enum.IntEnum):
    NONE = 0
    OPEN = 1
    CLOSE = 2


class ParamKind(enum.IntEnum):
    REAL = 0
    INTEGER = 1
    BOOL = 2
    ENUM = 3


class ControlLaw(enum.IntEnum):
    """The parameter `law` (rg_control_law): ours (§3, the default) or a §5.1 baseline (PIJ: the
    closed-loop servo; PIJ_OPEN_LOOP: the paper's open-loop PIJ)."""

    OURS = 0
    PIJ = 1
    VS = 2
    PIJ_OPEN_LOOP = 3


class ObstacleDistance(enum.IntEnum):
    """The parameter `obstacle_distance` (rg_obstacle_distance): Eq. (25)'s d."""

    WAYPOINT = 0
    FREE_ARC = 1


# The enum parameters and their Python enums (Config.set accepts a member or its name).
_ENUM_PARAMS = {"law": ControlLaw, "obstacle_distance": ObstacleDistance}
# The C-safe booleans (uint8_t 0/1) of rg_planner_output, read as bool.
_OUTPUT_BOOLS = {"grasp_event", "blocked"}


class StreamState(enum.IntEnum):
    TRACKING = 0
    RAMPING_DOWN = 1
    STOPPED = 2


def _enum_or_int(cls, value):
    try:
        return cls(value)
    except ValueError:
        return int(value)


class Error(Exception):
    """A failed ABI call: `status` (Status, or the raw int for a value this binding does not know), the
    library's `message`, and the C function that failed."""

    def __init__(self, status, message, function):
        self.status = _enum_or_int(Status, status)
        self.message = message
        self.function = function
        name = self.status.name if isinstance(self.status, Status) else str(self.status)
        super().__init__(f"{function}: {name}: {message}")

    def with_detail(self, detail):
        """The same error with `detail` appended to its message."""
        return Error(self.status, f"{self.message}; {detail}", self.function)


def _check(status, function, last_error):
    if status != 0:
        raw = last_error()
        raise Error(status, raw.decode("utf-8", "replace") if raw else "", function)


def _joints_out_of_range(q, limits, name="q_rad"):
    """Which joints of `q` lie outside the model's position limits, as text ("" if none), for an
    out-of-range message of a library that names the array and the value but not the joint."""
    n = min(q.size, limits.q_min_rad.size)
    return ", ".join(
        f"{name}[{i}] = {q[i]:g} is outside the model's range [{limits.q_min_rad[i]:g}, {limits.q_max_rad[i]:g}] rad"
        for i in range(n)
        if not limits.q_min_rad[i] <= q[i] <= limits.q_max_rad[i]
    )


def _call_with_joints(call, q, limits, name="q_rad"):
    """Runs `call()`; an ERR_OUT_OF_RANGE it raises whose message does not name a joint of `q` (the
    library names the first one outside its range, with the range) gets the joint index and range of
    every joint of `q` outside the model's limits appended."""
    try:
        return call()
    except Error as e:
        named = f"{name}[" in e.message
        detail = _joints_out_of_range(q, limits, name) if e.status == Status.ERR_OUT_OF_RANGE and not named else ""
        if not detail:
            raise
        raise e.with_detail(detail) from None


def _enum_value(name, value):
    """An enum parameter's value from its member, its name (any case) or its number."""
    if not isinstance(value, str):
        return value
    members = _ENUM_PARAMS[name]
    try:
        return members[value.upper()]
    except KeyError:
        valid = ", ".join(f"{m.name.lower()!r} ({m.value})" for m in members)
        raise ValueError(f"{name} has no value {value!r}: the valid values are {valid}") from None


def _global_error():
    return library().rg_last_error()


def _vec(values, name):
    """A contiguous float64 1-D array (the ABI checks the length and finiteness itself)."""
    a = np.ascontiguousarray(values, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {a.shape}")
    return a


def _pose(position_m, quat_xyzw):
    """A position (3) and an xyzw quaternion (4) as float64 arrays."""
    p, r = _vec(position_m, "position_m"), _vec(quat_xyzw, "quat_xyzw")
    if p.size != 3 or r.size != 4:
        raise ValueError(f"a pose needs 3 position values and 4 quaternion values, got {p.size} and {r.size}")
    return p, r


def _ptr(a):
    return a.ctypes.data_as(ctypes.POINTER(c_double))


def _gripper_state(stamp_s, width_m, moving, holding):
    """An rg_gripper_state (`moving`, `holding` by their truth value)."""
    return _abi.rg_gripper_state(float(stamp_s), float(width_m), int(bool(moving)), int(bool(holding)))


def _external_force(stamp_s, base_force_n):
    """An rg_external_force (N, base frame)."""
    a = _vec(base_force_n, "base_force_n")
    if a.size != 3:
        raise ValueError(f"base_force_n needs 3 values, got {a.size}")
    return _abi.rg_external_force(float(stamp_s), (c_double * 3)(*a))


def _optional(values, name):
    """(array or None, pointer or NULL, length) of an optional array argument; keep the array alive
    until the call returns."""
    if values is None:
        return None, None, 0
    a = _vec(values, name)
    return a, _ptr(a), a.size


@dataclass(frozen=True)
class ParamInfo:
    """One row of the configuration table (rg_param_info): the rg_config field's name, unit, doc, kind,
    default and valid range (an exclusive bound must be passed strictly)."""

    name: str
    unit: str
    doc: str
    kind: ParamKind
    default_value: float
    min_value: float
    max_value: float
    min_exclusive: bool
    max_exclusive: bool

    @classmethod
    def from_c(cls, c):
        return cls(
            name=c.name.decode(),
            unit=c.unit.decode(),
            doc=c.doc.decode(),
            kind=_enum_or_int(ParamKind, c.kind),
            default_value=c.default_value,
            min_value=c.min_value,
            max_value=c.max_value,
            min_exclusive=bool(c.min_exclusive),
            max_exclusive=bool(c.max_exclusive),
        )


class Config:
    """The parameters of the planner and of the 1 kHz stream (rg_config), initialised by rg_config_init
    to the paper's setup. Fields are attributes with the C names (units in the names)."""

    __slots__ = ("_c",)

    @staticmethod
    def fields():
        """The field names, in the library's table order (read from the library when it is loaded)."""
        return tuple(name for name, *_ in library().config_rows)

    @staticmethod
    def _bool_fields():
        return {name for name, _, kind, _ in library().config_rows if kind == _abi.RG_PARAM_BOOL}

    def __init__(self, **fields):
        # The library declares rg_config's fields when it loads: load it before the first instance
        # (ctypes makes a Structure's fields final once one exists).
        lib = library()
        object.__setattr__(self, "_c", _abi.rg_config())
        _check(lib.rg_config_init(byref(self._c)), "rg_config_init", _global_error)
        for k, v in fields.items():
            setattr(self, k, v)

    def __getattr__(self, name):
        if name in Config.fields():
            v = getattr(self._c, name)
            # A C-safe boolean (uint8_t 0/1) reads as a bool; another byte is left as it is, for
            # the library's check to refuse.
            return bool(v) if name in Config._bool_fields() and v in (0, 1) else v
        raise AttributeError(f"rg_config has no field {name!r}")

    def __setattr__(self, name, value):
        if name not in Config.fields():
            raise AttributeError(f"rg_config has no field {name!r}")
        if name in _ENUM_PARAMS:
            value = _enum_value(name, value)
        elif name in Config._bool_fields():
            if value not in (0, 1):  # True, False, 0, 1 (and 0.0, 1.0)
                raise ValueError(f"rg_config.{name} is a boolean: {value!r} is not True, False, 0 or 1")
            value = int(value)
        setattr(self._c, name, value)

    def as_dict(self):
        return {k: getattr(self, k) for k in Config.fields()}

    # --- the configuration table (rg_config_param_*) ---
    @staticmethod
    def params():
        """Every parameter's ParamInfo, in the table's (the fields') order."""
        lib = library()
        out = []
        for i in range(lib.rg_config_param_count()):
            info = _abi.rg_param_info()
            _check(lib.rg_config_param_info(i, byref(info)), "rg_config_param_info", _global_error)
            out.append(ParamInfo.from_c(info))
        return out

    @staticmethod
    def param(name):
        """The ParamInfo of `name` (Error with RG_ERR_UNKNOWN_PARAMETER for a name not in the table)."""
        lib = library()
        index = c_size_t()
        _check(lib.rg_config_param_index(name.encode(), byref(index)), "rg_config_param_index", _global_error)
        info = _abi.rg_param_info()
        _check(lib.rg_config_param_info(index.value, byref(info)), "rg_config_param_info", _global_error)
        return ParamInfo.from_c(info)

    def get(self, name):
        """The value of parameter `name` as a float (an integer or a bool as 0.0 / 1.0)."""
        v = c_double()
        _check(library().rg_config_get_param(byref(self._c), name.encode(), byref(v)), "rg_config_get_param", _global_error)
        return v.value

    def set(self, name, value):
        """Sets parameter `name` after the library checks its kind and range; on error (raised, naming the
        parameter) the configuration is unchanged. An enum parameter also takes its member's name,
        e.g. `cfg.set("law", "pij")`."""
        if name in _ENUM_PARAMS:
            value = _enum_value(name, value)
        _check(
            library().rg_config_set_param(byref(self._c), name.encode(), float(value)), "rg_config_set_param", _global_error
        )

    def validate(self):
        """Every range and the checks between parameters (d_min_m < d_max_m, the periods)."""
        _check(library().rg_config_validate(byref(self._c)), "rg_config_validate", _global_error)

    def copy(self):
        c = Config()
        ctypes.pointer(c._c)[0] = self._c
        return c

    def __repr__(self):
        return "Config(" + ", ".join(f"{k}={v!r}" for k, v in self.as_dict().items()) + ")"


@dataclass(frozen=True)
class ForwardKinematics:
    base_T_tool: np.ndarray  # 4x4 homogeneous transform
    jacobian: np.ndarray  # 6xn geometric Jacobian in the base frame, linear rows first
    position_m: np.ndarray
    quat_xyzw: np.ndarray


@dataclass(frozen=True)
class JointLimits:
    q_min_rad: np.ndarray
    q_max_rad: np.ndarray
    qd_max_rad_s: np.ndarray
    qdd_max_rad_s2: np.ndarray
    qddd_max_rad_s3: np.ndarray


class _Handle:
    """Owns one ABI handle and frees it exactly once."""

    _free = None
    _last_error = None

    def __init__(self, handle):
        self._h = handle

    def _error(self):
        return getattr(library(), self._last_error)(self._h)

    def _call(self, name, *args):
        _check(getattr(library(), name)(self._h, *args), name, self._error)

    def close(self):
        if getattr(self, "_h", None):
            getattr(library(), self._free)(self._h)
            self._h = None

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown: the process frees everything anyway
            pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _new(name, *args):
    out = ctypes.c_void_p()
    _check(getattr(library(), name)(*args, byref(out)), name, _global_error)
    return out


class Model(_Handle):
    """A serial-chain robot model with its kinematics workspace."""

    _free = "rg_model_free"
    _last_error = "rg_model_last_error"

    @classmethod
    def panda(cls):
        """The built-in Franka Panda (base panda_link0, tool panda_hand_tcp) with the FCI limits."""
        return cls(_new("rg_model_new_panda"))

    @classmethod
    def from_joints(cls, joints):
        """From a sequence of rg_joint_desc (fixed joints allowed), base to tip."""
        arr = (_abi.rg_joint_desc * len(joints))(*joints)
        return cls(_new("rg_model_new_from_joints", arr, len(joints)))

    @property
    def dof(self):
        n = c_size_t()
        self._call("rg_model_dof", byref(n))
        return n.value

    def limits(self):
        lim = _abi.rg_joint_limits()
        self._call("rg_model_limits", byref(lim))
        n = lim.dof
        return JointLimits(*(np.array(getattr(lim, f)[:n]) for f, _ in _abi.rg_joint_limits._fields_[1:]))

    def set_tool(self, position_m, quat_xyzw):
        p, r = _pose(position_m, quat_xyzw)
        self._call("rg_model_set_tool", _ptr(p), _ptr(r))

    @staticmethod
    def q_ready():
        """The Panda's ready configuration (franka_ros home)."""
        q = np.zeros(7)
        _check(library().rg_panda_q_ready(_ptr(q), 7), "rg_panda_q_ready", _global_error)
        return q

    def forward_kinematics(self, q_rad):
        q = _vec(q_rad, "q_rad")
        p, quat, rot = np.zeros(3), np.zeros(4), np.zeros(9)
        jac = np.zeros(6 * q.size)
        self._call("rg_model_forward_kinematics", _ptr(q), q.size, _ptr(p), _ptr(quat), _ptr(rot), _ptr(jac), jac.size)
        t = np.eye(4)
        t[:3, :3] = rot.reshape(3, 3)
        t[:3, 3] = p
        return ForwardKinematics(t, jac.reshape(6, q.size), p, quat)


@dataclass(frozen=True)
class PlannerOutput:
    """One planner cycle's result (rg_planner_output); arrays hold `dof` entries."""

    qd_setpoint_rad_s: np.ndarray
    phase: Phase
    stop_reason: StopReason
    grasp_event: bool
    alpha_m_s: float
    velocity_scale: float
    distance_to_target_m: float
    orientation_error_rad: float
    blocked: bool
    blocked_waypoint_m: np.ndarray
    distance_to_blocked_m: float
    min_clearance_m: float
    manipulability: float
    damping: float
    flags: int
    base_T_tool_position_m: np.ndarray
    base_T_tool_quat_xyzw: np.ndarray
    target_velocity_m_s: np.ndarray
    gripper_command: GripperCommand
    gripper_width_m: float
    gripper_speed_m_s: float
    gripper_force_n: float
    attempt: int

    @classmethod
    def from_c(cls, o):
        n = o.dof
        values = {}
        for name, ctype in _abi.rg_planner_output._fields_:
            v = getattr(o, name)
            if issubclass(ctype, ctypes.Array):
                v = np.array(v[:n] if ctype._length_ == _abi.RG_MAX_DOF else v[:])
            elif name in _OUTPUT_BOOLS:
                v = bool(v)
            values[name] = v
        del values["dof"]
        values["phase"] = _enum_or_int(Phase, values["phase"])
        values["stop_reason"] = _enum_or_int(StopReason, values["stop_reason"])
        values["gripper_command"] = _enum_or_int(GripperCommand, values["gripper_command"])
        return cls(**values)


class Controller(_Handle):
    """The planner for a model (copied), with a Config (None: defaults)."""

    _free = "rg_controller_free"
    _last_error = "rg_controller_last_error"

    def __init__(self, model, config=None):
        cfg = byref(config._c) if config is not None else None
        super().__init__(_new("rg_controller_new", model._h, cfg))
        self._limits = model.limits()  # for the joint index and range of an out-of-range error
        self._callback = None  # keeps the ctypes trampoline alive while the library holds it
        self._out = _abi.rg_planner_output()
        self._input = _abi.rg_cycle_input()  # reused by step (rg_cycle_input_init before each)

    @property
    def dof(self):
        n = c_size_t()
        self._call("rg_controller_dof", byref(n))
        return n.value

    @property
    def config(self):
        c = Config()
        self._call("rg_controller_get_config", byref(c._c))
        return c

    @config.setter
    def config(self, config):
        self._call("rg_controller_set_config", byref(config._c))

    def set_base_frame_name(self, name):
        self._call("rg_controller_set_base_frame_name", name.encode())

    def add_frame(self, name, base_T_frame_position_m, base_T_frame_quat_xyzw):
        """Registers a frame targets may be expressed in; returns its id."""
        p, r = _pose(base_T_frame_position_m, base_T_frame_quat_xyzw)
        fid = c_size_t()
        self._call("rg_controller_add_frame", name.encode(), _ptr(p), _ptr(r), byref(fid))
        return fid.value

    def frame_id(self, name):
        fid = c_size_t()
        self._call("rg_controller_frame_id", name.encode(), byref(fid))
        return fid.value

    def set_target(self, stamp_s, position_m, quat_xyzw, frame_id=0):
        """The desired tool pose `frame_T_goal` perceived at `stamp_s` (controller clock); the same as a
        `step` with only this target."""
        p, r = _pose(position_m, quat_xyzw)
        self._call("rg_controller_set_target", float(stamp_s), int(frame_id), _ptr(p), _ptr(r))

    def clear_target(self):
        self._call("rg_controller_clear_target")

    def set_gripper_state(self, stamp_s, width_m, moving, holding):
        """The gripper as measured (the pick phases' feedback): opening, fingers moving, holding an object;
        the same as a `step` with only this report."""
        s = _gripper_state(stamp_s, width_m, moving, holding)
        self._call("rg_controller_set_gripper_state", byref(s))

    def set_external_force(self, stamp_s, base_force_n):
        """The external force on the tool (N, base frame, what the environment exerts on the robot: franka_ros'
        F_ext negated): the pick's compliant closure yields to it once in contact. The same as a `step` with
        only this report."""
        f = _external_force(stamp_s, base_force_n)
        self._call("rg_controller_set_external_force", byref(f))

    def set_speed_scale(self, scale):
        """External speed scale in [0, 1]; the same as a `step` with only this scale."""
        self._call("rg_controller_set_speed_scale", float(scale))

    def step(
        self,
        t_s,
        q_rad,
        qd_rad_s=None,
        *,
        target=None,
        gripper_state=None,
        external_force=None,
        speed_scale=None,
    ):
        """One planner cycle with everything that arrived since the previous one (the per-cycle call):
        the measured joint state and, each if not None, `target` = (stamp_s, position_m, quat_xyzw[,
        frame_id]), `gripper_state` = (stamp_s, width_m, moving, holding), `external_force` = (stamp_s,
        base_force_n) and `speed_scale`. Every part is validated before any is applied: on an error
        nothing changes."""
        c = self._input
        _check(library().rg_cycle_input_init(byref(c)), "rg_cycle_input_init", library().rg_last_error)
        q = _vec(q_rad, "q_rad")
        qd, qd_p, n_qd = _optional(qd_rad_s, "qd_rad_s")
        c.t_s, c.q_rad, c.n_q, c.qd_rad_s, c.n_qd = float(t_s), _ptr(q), q.size, qd_p, n_qd
        if target is not None:
            stamp_s, position_m, quat_xyzw, *frame = target
            if len(frame) > 1:
                raise ValueError("target is (stamp_s, position_m, quat_xyzw[, frame_id])")
            p, r = _pose(position_m, quat_xyzw)
            c.has_target, c.target_stamp_s, c.target_frame_id = 1, float(stamp_s), int(frame[0]) if frame else 0
            c.target_frame_T_goal_position_m[:] = p
            c.target_frame_T_goal_quat_xyzw[:] = r
        if gripper_state is not None:
            c.has_gripper_state, c.gripper_state = 1, _gripper_state(*gripper_state)
        if external_force is not None:
            c.has_external_force, c.external_force = 1, _external_force(*external_force)
        if speed_scale is not None:
            c.has_speed_scale, c.speed_scale = 1, float(speed_scale)
        _call_with_joints(lambda: self._call("rg_controller_step", byref(c), byref(self._out)), q, self._limits)
        del qd  # kept alive until the call returned
        return PlannerOutput.from_c(self._out)

    def request_stop(self):
        self._call("rg_controller_request_stop")

    def resume(self):
        self._call("rg_controller_resume")

    def set_clearance_callback(self, fn):
        """`fn(points_xyz_m: (n, 3) array) -> n clearances [m]`, or None for no obstacles. An exception
        or a wrong-sized answer makes the controller treat the path as blocked (a smooth stop)."""
        if fn is None:
            self._call("rg_controller_set_clearance_callback", _abi.rg_clearance_fn(), None)
            self._callback = None
            return

        def trampoline(_user, points, n, clearance):
            try:
                pts = np.ctypeslib.as_array(points, shape=(n * 3,)).reshape(n, 3).copy() if n else np.zeros((0, 3))
                c = np.asarray(fn(pts), dtype=np.float64).reshape(-1)
                if c.size != n:
                    return 1
                for k in range(n):
                    clearance[k] = c[k]
                return 0
            except Exception:  # never unwind through the library
                return 1

        cb = _abi.rg_clearance_fn(trampoline)
        self._call("rg_controller_set_clearance_callback", cb, None)
        self._callback = cb

    def update(self, t_s, q_rad, qd_rad_s=None):
        """One planner cycle at controller time `t_s` with the measured joint state."""
        q = _vec(q_rad, "q_rad")
        _qd, qd_p, n_qd = _optional(qd_rad_s, "qd_rad_s")
        _call_with_joints(
            lambda: self._call("rg_controller_update", float(t_s), _ptr(q), q.size, qd_p, n_qd, byref(self._out)),
            q,
            self._limits,
        )
        return PlannerOutput.from_c(self._out)

    def _path(self, name):
        n = c_size_t()
        st = getattr(library(), name)(self._h, None, 0, byref(n))
        if st not in (Status.OK, Status.ERR_BUFFER_TOO_SMALL):
            _check(st, name, self._error)
        buf = np.zeros(3 * max(n.value, 1))
        self._call(name, _ptr(buf), n.value, byref(n))
        return buf[: 3 * n.value].reshape(n.value, 3)

    def path_plus(self):
        """EE⁺: waypoints from the current one to the goal, (n, 3)."""
        return self._path("rg_controller_path_plus")

    def path_minus(self):
        """EE⁻: executed waypoints, oldest first, (n, 3)."""
        return self._path("rg_controller_path_minus")


class Interpolator(_Handle):
    """The 1 kHz joint-velocity stream, at rest at `q_rad`, with the stream parameters of `config`."""

    _free = "rg_interpolator_free"
    _last_error = "rg_interpolator_last_error"

    def __init__(self, model, q_rad, config=None):
        q = _vec(q_rad, "q_rad")
        cfg = byref(config._c) if config is not None else None
        self._limits = model.limits()
        super().__init__(
            _call_with_joints(lambda: _new("rg_interpolator_new", model._h, cfg, _ptr(q), q.size), q, self._limits)
        )
        self._n = q.size
        self._state = _abi.rg_stream_state()

    def set_setpoint(self, qd_rad_s, q_measured_rad=None):
        qd = _vec(qd_rad_s, "qd_rad_s")
        _qm, qm_p, n_q = _optional(q_measured_rad, "q_measured_rad")
        call = lambda: self._call("rg_interpolator_set_setpoint", _ptr(qd), qd.size, qm_p, n_q)  # noqa: E731
        if _qm is None:
            call()
        else:
            _call_with_joints(call, _qm, self._limits, "q_measured_rad")

    def sample(self):
        """The next 1 kHz sample (joint velocities); the stream state is in `.state` after the call."""
        out = np.zeros(self._n)
        self._call("rg_interpolator_sample", _ptr(out), self._n, byref(self._state))
        return out

    @property
    def state(self):
        return _enum_or_int(StreamState, self._state.value)

    def request_stop(self):
        self._call("rg_interpolator_request_stop")

    def restart(self, q_rad, qd_rad_s):
        """Restarts at `q_rad` with the joints moving at `qd_rad_s` (taking over a moving robot): the
        stream continues from that velocity and ramps down inside the limits until the next setpoint."""
        q = _vec(q_rad, "q_rad")
        qd = _vec(qd_rad_s, "qd_rad_s")
        _call_with_joints(lambda: self._call("rg_interpolator_restart", _ptr(q), q.size, _ptr(qd), qd.size), q, self._limits)

    def position_estimate(self):
        q = np.zeros(self._n)
        self._call("rg_interpolator_position_estimate", _ptr(q), self._n)
        return q


def quaternion_from_rotation(rotation):
    """A row-major or 3x3 rotation matrix to an (x, y, z, w) quaternion (orthonormal within 1e-6)."""
    r = _vec(np.asarray(rotation, dtype=np.float64).reshape(-1), "rotation")
    if r.size != 9:
        raise ValueError("a rotation needs 9 values")
    q = np.zeros(4)
    _check(library().rg_rotation_to_quaternion(_ptr(r), _ptr(q)), "rg_rotation_to_quaternion", _global_error)
    return q


def interaction_cylinder_speed_scale(base_center_m, radius_m, height_m, p_m, slow_distance_m, min_scale):
    """Speed scale in [min_scale, 1] for a tool at `p_m` near the operator's area (an upright cylinder in the
    base frame, §4.3): 1 beyond `slow_distance_m` from it, falling linearly to `min_scale` at its boundary."""
    c = _abi.rg_interaction_cylinder()
    c.base_center_m[:] = [float(v) for v in _vec(base_center_m, "base_center_m")[:3]]
    c.radius_m, c.height_m = float(radius_m), float(height_m)
    p = _vec(p_m, "p_m")
    if p.size != 3:
        raise ValueError("p_m needs 3 values")
    out = c_double()
    _check(
        library().rg_interaction_cylinder_speed_scale(byref(c), _ptr(p), float(slow_distance_m), float(min_scale), byref(out)),
        "rg_interaction_cylinder_speed_scale",
        _global_error,
    )
    return out.value
