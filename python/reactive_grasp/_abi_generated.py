"""ctypes declarations generated from include/reactive_grasp.h and the tables it is generated from
(tools/rg-header): do not edit; regenerate with `cargo run -p rg-header -- --write`."""

import ctypes
import enum
from ctypes import POINTER, c_char_p, c_double, c_int32, c_size_t, c_uint8, c_uint32

RG_ABI_VERSION = 3
RG_MAX_DOF = 7
RG_ERROR_CAPACITY = 256

# Bits of rg_planner_output.flags.
RG_FLAG_JOINT_VELOCITY_SATURATED = 1
RG_FLAG_STEP_LIMITED = 2
RG_FLAG_POSITION_BRAKING = 4
RG_FLAG_OUT_OF_REACH = 8
RG_FLAG_NEAR_SINGULARITY = 16
RG_FLAG_FIT_FALLBACK = 32
RG_FLAG_CARTESIAN_SPEED_CAPPED = 64

rg_status = c_int32
RG_OK = 0
RG_ERR_NULL_POINTER = 1
RG_ERR_WRONG_LENGTH = 2
RG_ERR_NON_FINITE = 3
RG_ERR_NON_UNIT_QUATERNION = 4
RG_ERR_UNKNOWN_FRAME = 5
RG_ERR_INVALID_CONFIG = 6
RG_ERR_INVALID_MODEL = 7
RG_ERR_OUT_OF_RANGE = 8
RG_ERR_INVALID_ENUM = 9
RG_ERR_UNSUPPORTED_DOF = 10
RG_ERR_INVALID_UTF8 = 11
RG_ERR_BUFFER_TOO_SMALL = 12
RG_ERR_INCOMPATIBLE_STRUCT = 13
RG_ERR_POISONED = 14
RG_ERR_PANIC = 15
RG_ERR_UNKNOWN_PARAMETER = 16


class Status(enum.IntEnum):
    """Status of every call (`rg_status`)."""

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


rg_phase = c_int32
RG_PHASE_IDLE = 0
RG_PHASE_APPROACHING = 1
RG_PHASE_GRASP_READY = 2
RG_PHASE_STOPPING = 3
RG_PHASE_DESCENDING = 4
RG_PHASE_CLOSING = 5
RG_PHASE_LIFTING = 6
RG_PHASE_DONE = 7
RG_PHASE_RETREATING = 8
RG_PHASE_FAILED = 9


class Phase(enum.IntEnum):
    """Controller phase, in the planner output. Values are stable (the ABI carries them): never renumber."""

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


rg_stop_reason = c_int32
RG_STOP_NONE = 0
RG_STOP_NO_TARGET = 1
RG_STOP_TARGET_STALE = 2
RG_STOP_OBSTACLE_ON_PATH = 3
RG_STOP_CLEARANCE_QUERY_FAILED = 4
RG_STOP_REQUESTED = 5
RG_STOP_PICK_DONE = 6
RG_STOP_PICK_FAILED = 7
RG_STOP_PICK_GRIPPER_TIMEOUT = 8
RG_STOP_PICK_APPROACH_TIMEOUT = 9
RG_STOP_PICK_DESCENT_TIMEOUT = 10
RG_STOP_PICK_LIFT_TIMEOUT = 11
RG_STOP_PICK_RETREAT_TIMEOUT = 12


class StopReason(enum.IntEnum):
    """Why the command is (ramping) to zero, in the planner output. Values are
    stable (the ABI carries them): never renumber."""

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


rg_stream_state = c_int32
RG_STREAM_TRACKING = 0
RG_STREAM_RAMPING_DOWN = 1
RG_STREAM_STOPPED = 2


class StreamState(enum.IntEnum):
    """State of the 1 kHz output stream. Values are stable (the ABI carries them): never renumber."""

    TRACKING = 0
    RAMPING_DOWN = 1
    STOPPED = 2


rg_joint_kind = c_int32
RG_JOINT_REVOLUTE = 0
RG_JOINT_PRISMATIC = 1
RG_JOINT_FIXED = 2
RG_JOINT_CONTINUOUS = 3


class JointKind(enum.IntEnum):
    """Joint type of a joint description. Values are stable (the ABI carries them): never renumber."""

    REVOLUTE = 0
    PRISMATIC = 1
    FIXED = 2
    CONTINUOUS = 3


rg_param_kind = c_int32
RG_PARAM_REAL = 0
RG_PARAM_INTEGER = 1
RG_PARAM_BOOL = 2
RG_PARAM_ENUM = 3


class ParamKind(enum.IntEnum):
    """Kind of a parameter's value (explicit values, never renumbered)."""

    REAL = 0
    INTEGER = 1
    BOOL = 2
    ENUM = 3


rg_control_law = c_int32
RG_LAW_OURS = 0
RG_LAW_PIJ = 1
RG_LAW_VS = 2
RG_LAW_PIJ_OPEN_LOOP = 3


class ControlLaw(enum.IntEnum):
    """The control law that plans the setpoints (parameter `law`; explicit values, never
    renumbered). The baselines of §5.1 share the controller's target estimate, PI, orientation
    gains, resolution into joint velocities (damped pseudo-inverse, null-space tasks, braking
    before position limits), speed caps, limit shaping and grasp trigger
    (rust-core/src/baseline.rs) and run under the same pick phases; they have no line, no trace
    term and no obstacle regulation."""

    OURS = 0
    PIJ = 1
    VS = 2
    PIJ_OPEN_LOOP = 3


rg_obstacle_distance = c_int32
RG_OBSTACLE_DISTANCE_WAYPOINT = 0
RG_OBSTACLE_DISTANCE_FREE_ARC = 1


class ObstacleDistance(enum.IntEnum):
    """Which distance `d` Eq. (25) regulates on (parameter `obstacle_distance`; explicit values,
    never renumbered)."""

    WAYPOINT = 0
    FREE_ARC = 1


rg_gripper_command = c_int32
RG_GRIPPER_NONE = 0
RG_GRIPPER_OPEN = 1
RG_GRIPPER_CLOSE = 2


class GripperCommand(enum.IntEnum):
    """What the caller should do with the gripper, in the planner output
    (a level, repeated every cycle). Values are stable (the ABI carries them): never renumber."""

    NONE = 0
    OPEN = 1
    CLOSE = 2


class rg_gripper_state(ctypes.Structure):
    _fields_ = [
        ("stamp_s", c_double),
        ("width_m", c_double),
        ("moving", c_uint8),
        ("holding", c_uint8),
    ]


class rg_external_force(ctypes.Structure):
    _fields_ = [
        ("stamp_s", c_double),
        ("base_force_n", c_double * 3),
    ]


class rg_planner_output(ctypes.Structure):
    _fields_ = [
        ("dof", c_size_t),
        ("qd_setpoint_rad_s", c_double * RG_MAX_DOF),
        ("phase", rg_phase),
        ("stop_reason", rg_stop_reason),
        ("grasp_event", c_uint8),
        ("alpha_m_s", c_double),
        ("velocity_scale", c_double),
        ("distance_to_target_m", c_double),
        ("orientation_error_rad", c_double),
        ("blocked", c_uint8),
        ("blocked_waypoint_m", c_double * 3),
        ("distance_to_blocked_m", c_double),
        ("min_clearance_m", c_double),
        ("manipulability", c_double),
        ("damping", c_double),
        ("flags", c_uint32),
        ("base_T_tool_position_m", c_double * 3),
        ("base_T_tool_quat_xyzw", c_double * 4),
        ("target_velocity_m_s", c_double * 3),
        ("gripper_command", c_int32),
        ("gripper_width_m", c_double),
        ("gripper_speed_m_s", c_double),
        ("gripper_force_n", c_double),
        ("attempt", c_uint32),
    ]


class rg_joint_desc(ctypes.Structure):
    _fields_ = [
        ("kind", c_int32),
        ("origin_xyz_m", c_double * 3),
        ("origin_rpy_rad", c_double * 3),
        ("axis", c_double * 3),
        ("q_min", c_double),
        ("q_max", c_double),
        ("qd_max", c_double),
        ("qdd_max", c_double),
        ("qddd_max", c_double),
    ]


class rg_joint_limits(ctypes.Structure):
    _fields_ = [
        ("dof", c_size_t),
        ("q_min_rad", c_double * RG_MAX_DOF),
        ("q_max_rad", c_double * RG_MAX_DOF),
        ("qd_max_rad_s", c_double * RG_MAX_DOF),
        ("qdd_max_rad_s2", c_double * RG_MAX_DOF),
        ("qddd_max_rad_s3", c_double * RG_MAX_DOF),
    ]


class rg_interaction_cylinder(ctypes.Structure):
    _fields_ = [
        ("base_center_m", c_double * 3),
        ("radius_m", c_double),
        ("height_m", c_double),
    ]


class rg_param_info(ctypes.Structure):
    _fields_ = [
        ("name", c_char_p),
        ("unit", c_char_p),
        ("doc", c_char_p),
        ("kind", c_int32),
        ("default_value", c_double),
        ("min_value", c_double),
        ("max_value", c_double),
        ("min_exclusive", c_uint8),
        ("max_exclusive", c_uint8),
        ("offset", c_size_t),
    ]


class rg_cycle_input(ctypes.Structure):
    _fields_ = [
        ("struct_size", c_size_t),
        ("t_s", c_double),
        ("q_rad", POINTER(c_double)),
        ("n_q", c_size_t),
        ("qd_rad_s", POINTER(c_double)),
        ("n_qd", c_size_t),
        ("has_target", c_uint8),
        ("target_stamp_s", c_double),
        ("target_frame_id", c_size_t),
        ("target_frame_T_goal_position_m", c_double * 3),
        ("target_frame_T_goal_quat_xyzw", c_double * 4),
        ("has_gripper_state", c_uint8),
        ("gripper_state", rg_gripper_state),
        ("has_external_force", c_uint8),
        ("external_force", rg_external_force),
        ("has_speed_scale", c_uint8),
        ("speed_scale", c_double),
    ]


# The structs above, in header order (rg_config is the binding's, from the library's table).
GENERATED_STRUCTS = (
    rg_gripper_state,
    rg_external_force,
    rg_planner_output,
    rg_joint_desc,
    rg_joint_limits,
    rg_interaction_cylinder,
    rg_param_info,
    rg_cycle_input,
)
