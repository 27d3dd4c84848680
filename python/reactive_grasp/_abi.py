"""ctypes declarations of include/reactive_grasp.h (the C ABI, version RG_ABI_VERSION).

The constants, flags, enums and every struct but rg_config are generated (_abi_generated.py, written by
tools/rg-header from the header and the tables it is generated from; its `--check` fails on drift). rg_config's
fields come from the loaded library's own parameter table (rg_config_param_info: name, kind, offset) when it is
loaded, so that the binding follows the library's table without a copy of it; python/tests/test_abi_layout.py
parses the header and checks every struct (names, order, types, array lengths, sizeof). Booleans are the ABI's
C-safe uint8_t (0 or 1). Functions are declared with their exact argument and result types so ctypes converts
and checks every call.
"""

import ctypes
import os
from ctypes import POINTER, c_char_p, c_double, c_int32, c_size_t, c_uint8, c_uint32, c_void_p
from pathlib import Path

from ._abi_generated import *  # noqa: F401,F403 (the generated constants, enums and structs)
from ._abi_generated import (
    GENERATED_STRUCTS,
    RG_ABI_VERSION,
    RG_PARAM_BOOL,
    RG_PARAM_ENUM,
    RG_PARAM_INTEGER,
    RG_PARAM_REAL,
    rg_cycle_input,
    rg_external_force,
    rg_gripper_state,
    rg_interaction_cylinder,
    rg_joint_desc,
    rg_joint_limits,
    rg_param_info,
    rg_planner_output,
    rg_status,
    rg_stream_state,
)


class rg_config(ctypes.Structure):
    """The parameters (one field per row of the library's table): its _fields_ are set by load() from
    rg_config_param_info, the library's own table (see config_fields)."""


# The ctypes type of an rg_config field of each rg_param_kind.
_KIND_CTYPES = {RG_PARAM_REAL: c_double, RG_PARAM_INTEGER: c_size_t, RG_PARAM_BOOL: c_uint8, RG_PARAM_ENUM: c_int32}


def config_fields(lib):
    """rg_config's fields from the library's parameter table: (name, ctypes type, kind, offset) per row, in
    table order, after struct_size."""
    rows = []
    for i in range(lib.rg_config_param_count()):
        info = rg_param_info()
        if lib.rg_config_param_info(i, ctypes.byref(info)) != 0:
            raise OSError(f"rg_config_param_info({i}) failed")
        if info.kind not in _KIND_CTYPES:
            raise OSError(f"parameter {info.name!r}: unknown rg_param_kind {info.kind}")
        rows.append((info.name.decode(), _KIND_CTYPES[info.kind], info.kind, info.offset))
    return rows


def _declare_config(lib):
    """Sets rg_config's fields from the library's table once, checking every offset against the library's."""
    rows = config_fields(lib)
    if "_fields_" not in rg_config.__dict__:
        rg_config._fields_ = [("struct_size", c_size_t)] + [(name, ctype) for name, ctype, _, _ in rows]
    declared = [f for f, _ in rg_config._fields_[1:]]
    if declared != [name for name, *_ in rows]:
        raise OSError("rg_config was declared from another library's table: load one library per process")
    for name, _, _, offset in rows:
        if getattr(rg_config, name).offset != offset:
            raise OSError(f"rg_config.{name}: ctypes offset {getattr(rg_config, name).offset}, library {offset}")
    probe = (ctypes.c_uint8 * (ctypes.sizeof(rg_config) + 4096))()
    if lib.rg_config_init(ctypes.cast(probe, POINTER(rg_config))) != 0:
        raise OSError("rg_config_init failed")
    if c_size_t.from_buffer(probe).value != ctypes.sizeof(rg_config):
        raise OSError("sizeof(rg_config) differs from the library's struct_size")
    return rows


# Every struct the header declares with fields (opaque handles are void pointers here).
STRUCTS = {cls.__name__: cls for cls in (rg_config, *GENERATED_STRUCTS)}

rg_clearance_fn = ctypes.CFUNCTYPE(c_int32, c_void_p, POINTER(c_double), c_size_t, POINTER(c_double))

_dp = POINTER(c_double)
_handle = c_void_p

# name: (result type, argument types)
FUNCTIONS = {
    "rg_last_error": (c_char_p, []),
    "rg_abi_version": (c_uint32, []),
    "rg_status_str": (c_char_p, [c_int32]),
    "rg_panda_q_ready": (rg_status, [_dp, c_size_t]),
    "rg_config_init": (rg_status, [POINTER(rg_config)]),
    "rg_config_param_count": (c_size_t, []),
    "rg_config_param_info": (rg_status, [c_size_t, POINTER(rg_param_info)]),
    "rg_config_param_index": (rg_status, [c_char_p, POINTER(c_size_t)]),
    "rg_config_get_param": (rg_status, [POINTER(rg_config), c_char_p, POINTER(c_double)]),
    "rg_config_set_param": (rg_status, [POINTER(rg_config), c_char_p, c_double]),
    "rg_config_validate": (rg_status, [POINTER(rg_config)]),
    "rg_model_new_panda": (rg_status, [POINTER(_handle)]),
    "rg_model_new_from_joints": (rg_status, [POINTER(rg_joint_desc), c_size_t, POINTER(_handle)]),
    "rg_model_free": (None, [_handle]),
    "rg_model_dof": (rg_status, [_handle, POINTER(c_size_t)]),
    "rg_model_limits": (rg_status, [_handle, POINTER(rg_joint_limits)]),
    "rg_model_set_tool": (rg_status, [_handle, _dp, _dp]),
    "rg_model_forward_kinematics": (rg_status, [_handle, _dp, c_size_t, _dp, _dp, _dp, _dp, c_size_t]),
    "rg_controller_new": (rg_status, [_handle, POINTER(rg_config), POINTER(_handle)]),
    "rg_controller_free": (None, [_handle]),
    "rg_controller_last_error": (c_char_p, [_handle]),
    "rg_model_last_error": (c_char_p, [_handle]),
    "rg_controller_dof": (rg_status, [_handle, POINTER(c_size_t)]),
    "rg_controller_set_config": (rg_status, [_handle, POINTER(rg_config)]),
    "rg_controller_get_config": (rg_status, [_handle, POINTER(rg_config)]),
    "rg_controller_set_base_frame_name": (rg_status, [_handle, c_char_p]),
    "rg_controller_add_frame": (rg_status, [_handle, c_char_p, _dp, _dp, POINTER(c_size_t)]),
    "rg_controller_frame_id": (rg_status, [_handle, c_char_p, POINTER(c_size_t)]),
    "rg_controller_set_target": (rg_status, [_handle, c_double, c_size_t, _dp, _dp]),
    "rg_controller_clear_target": (rg_status, [_handle]),
    "rg_controller_set_gripper_state": (rg_status, [_handle, POINTER(rg_gripper_state)]),
    "rg_controller_set_external_force": (rg_status, [_handle, POINTER(rg_external_force)]),
    "rg_controller_set_speed_scale": (rg_status, [_handle, c_double]),
    "rg_controller_request_stop": (rg_status, [_handle]),
    "rg_controller_resume": (rg_status, [_handle]),
    "rg_controller_set_clearance_callback": (rg_status, [_handle, rg_clearance_fn, c_void_p]),
    "rg_controller_update": (
        rg_status,
        [_handle, c_double, _dp, c_size_t, _dp, c_size_t, POINTER(rg_planner_output)],
    ),
    "rg_cycle_input_init": (rg_status, [POINTER(rg_cycle_input)]),
    "rg_controller_step": (rg_status, [_handle, POINTER(rg_cycle_input), POINTER(rg_planner_output)]),
    "rg_controller_path_plus": (rg_status, [_handle, _dp, c_size_t, POINTER(c_size_t)]),
    "rg_controller_path_minus": (rg_status, [_handle, _dp, c_size_t, POINTER(c_size_t)]),
    "rg_interpolator_new": (rg_status, [_handle, POINTER(rg_config), _dp, c_size_t, POINTER(_handle)]),
    "rg_interpolator_free": (None, [_handle]),
    "rg_interpolator_last_error": (c_char_p, [_handle]),
    "rg_interpolator_set_setpoint": (rg_status, [_handle, _dp, c_size_t, _dp, c_size_t]),
    "rg_interpolator_sample": (rg_status, [_handle, _dp, c_size_t, POINTER(rg_stream_state)]),
    "rg_interpolator_dof": (rg_status, [_handle, POINTER(c_size_t)]),
    "rg_interpolator_request_stop": (rg_status, [_handle]),
    "rg_interpolator_restart": (rg_status, [_handle, _dp, c_size_t, _dp, c_size_t]),
    "rg_interpolator_preview": (rg_status, [_handle, _dp, c_size_t, POINTER(c_size_t), POINTER(rg_stream_state)]),
    "rg_interpolator_position_estimate": (rg_status, [_handle, _dp, c_size_t]),
    "rg_interaction_cylinder_speed_scale": (
        rg_status,
        [POINTER(rg_interaction_cylinder), _dp, c_double, c_double, _dp],
    ),
    "rg_rotation_to_quaternion": (rg_status, [_dp, _dp]),
}

LIBRARY_ENV = "REACTIVE_GRASP_LIBRARY"
_LIB_NAMES = ("libreactive_grasp.so", "libreactive_grasp.dylib", "reactive_grasp.dll")


def candidate_paths():
    """Where the library is looked for, in order (see README.md, "Which library is loaded")."""
    env = os.environ.get(LIBRARY_ENV)
    if env:
        yield Path(env)
    here = Path(__file__).resolve().parent
    for name in _LIB_NAMES:
        yield here / name
    seen = set()
    for start in (here, Path.cwd().resolve()):
        for d in (start, *start.parents):
            if d in seen:
                continue
            seen.add(d)
            if (d / "Cargo.toml").is_file():
                for name in _LIB_NAMES:
                    yield d / "target" / "release" / name


def find_library():
    env = os.environ.get(LIBRARY_ENV)
    if env and not Path(env).is_file():
        raise OSError(f"{LIBRARY_ENV}={env} is not a file")
    for p in candidate_paths():
        if p.is_file():
            return p
    raise OSError(
        "libreactive_grasp not found: build it with `cargo build --release -p reactive_grasp_c` "
        f"or set {LIBRARY_ENV} to its path"
    )


def load(path=None):
    """Loads the library and declares every function of FUNCTIONS on it."""
    lib = ctypes.CDLL(str(path or find_library()))
    for name, (restype, argtypes) in FUNCTIONS.items():
        fn = getattr(lib, name)
        fn.restype = restype
        fn.argtypes = argtypes
    version = lib.rg_abi_version()
    if version != RG_ABI_VERSION:
        raise OSError(f"library ABI version {version}, this binding speaks {RG_ABI_VERSION}")
    lib.config_rows = _declare_config(lib)
    return lib
