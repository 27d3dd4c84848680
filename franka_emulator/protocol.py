"""The wire formats of libfranka 0.9.2's research interface (robot version 5, gripper version 3):
packed little-endian structs, as libfranka-common's rbk_types.h, service_types.h and gripper/types.h
declare them. numpy structured dtypes give the offsets; tests check the sizes libfranka checks."""

import struct

import numpy as np

ROBOT_PORT = 1337
GRIPPER_PORT = 1338
ROBOT_VERSION = 5
GRIPPER_VERSION = 3


def _f(name, n=None, kind="<f8"):
    return (name, kind, (n,)) if n else (name, kind)


ROBOT_STATE = np.dtype(
    [
        _f("message_id", None, "<u8"),
        _f("O_T_EE", 16), _f("O_T_EE_d", 16), _f("F_T_EE", 16), _f("EE_T_K", 16), _f("F_T_NE", 16),
        _f("NE_T_EE", 16),
        _f("m_ee"), _f("I_ee", 9), _f("F_x_Cee", 3), _f("m_load"), _f("I_load", 9), _f("F_x_Cload", 3),
        _f("elbow", 2), _f("elbow_d", 2),
        _f("tau_J", 7), _f("tau_J_d", 7), _f("dtau_J", 7), _f("q", 7), _f("q_d", 7), _f("dq", 7), _f("dq_d", 7),
        _f("ddq_d", 7), _f("joint_contact", 7), _f("cartesian_contact", 6), _f("joint_collision", 7),
        _f("cartesian_collision", 6), _f("tau_ext_hat_filtered", 7), _f("O_F_ext_hat_K", 6), _f("K_F_ext_hat_K", 6),
        _f("O_dP_EE_d", 6), _f("O_ddP_O", 3), _f("elbow_c", 2), _f("delbow_c", 2), _f("ddelbow_c", 2),
        _f("O_T_EE_c", 16), _f("O_dP_EE_c", 6), _f("O_ddP_EE_c", 6), _f("theta", 7), _f("dtheta", 7),
        _f("motion_generator_mode", None, "u1"), _f("controller_mode", None, "u1"),
        _f("errors", 41, "u1"), _f("reflex_reason", 41, "u1"), _f("robot_mode", None, "u1"),
        _f("control_command_success_rate"),
    ]
)

ROBOT_COMMAND = np.dtype(
    [
        _f("message_id", None, "<u8"),
        _f("q_c", 7), _f("dq_c", 7), _f("O_T_EE_c", 16), _f("O_dP_EE_c", 6), _f("elbow_c", 2),
        _f("valid_elbow", None, "u1"), _f("motion_generation_finished", None, "u1"),
        _f("tau_J_d", 7),
    ]
)

GRIPPER_STATE = struct.Struct("<IddBH")

# Robot commands (service_types.h) and their request payloads after the 12-byte header.
CONNECT, MOVE, STOP_MOVE, GET_CARTESIAN_LIMIT, SET_COLLISION_BEHAVIOR, SET_JOINT_IMPEDANCE = 0, 1, 2, 3, 4, 5
SET_CARTESIAN_IMPEDANCE, SET_GUIDING_MODE, SET_EE_TO_K, SET_NE_TO_EE, SET_LOAD, SET_FILTERS = 6, 7, 8, 9, 10, 11
AUTOMATIC_ERROR_RECOVERY, LOAD_MODEL_LIBRARY = 12, 13
ROBOT_HEADER = struct.Struct("<III")

# Move statuses.
MOVE_SUCCESS, MOVE_MOTION_STARTED, MOVE_PREEMPTED, MOVE_REJECTED = 0, 1, 2, 3
MOVE_REFLEX_ABORTED, MOVE_ABORTED = 6, 9

# Modes (rbk_types.h).
MG_IDLE, MG_JOINT_VELOCITY = 0, 2
CTRL_JOINT_IMPEDANCE, CTRL_OTHER = 0, 3
MODE_OTHER, MODE_IDLE, MODE_MOVE, MODE_REFLEX = 0, 1, 2, 4
# Move's own enums (service_types.h).
MOVE_CTRL_JOINT_IMPEDANCE, MOVE_CTRL_CARTESIAN_IMPEDANCE, MOVE_CTRL_EXTERNAL = 0, 1, 2
MOVE_MG_JOINT_POSITION, MOVE_MG_JOINT_VELOCITY = 0, 1

# The robot's error flags (errors / reflex_reason), in libfranka-common's error.h order.
ERRORS = (
    "joint_position_limits_violation", "cartesian_position_limits_violation", "self_collision_avoidance_violation",
    "joint_velocity_violation", "cartesian_velocity_violation", "force_control_safety_violation", "joint_reflex",
    "cartesian_reflex", "max_goal_pose_deviation_violation", "max_path_pose_deviation_violation",
    "cartesian_velocity_profile_safety_violation", "joint_position_motion_generator_start_pose_invalid",
    "joint_motion_generator_position_limits_violation", "joint_motion_generator_velocity_limits_violation",
    "joint_motion_generator_velocity_discontinuity", "joint_motion_generator_acceleration_discontinuity",
    "cartesian_position_motion_generator_start_pose_invalid", "cartesian_motion_generator_elbow_limit_violation",
    "cartesian_motion_generator_velocity_limits_violation", "cartesian_motion_generator_velocity_discontinuity",
    "cartesian_motion_generator_acceleration_discontinuity", "cartesian_motion_generator_elbow_sign_inconsistent",
    "cartesian_motion_generator_start_elbow_invalid", "force_controller_desired_force_tolerance_violation",
    "start_elbow_sign_inconsistent", "communication_constraints_violation", "power_limit_violation",
    "cartesian_motion_generator_joint_position_limits_violation",
    "cartesian_motion_generator_joint_velocity_limits_violation",
    "cartesian_motion_generator_joint_velocity_discontinuity",
    "cartesian_motion_generator_joint_acceleration_discontinuity",
    "cartesian_position_motion_generator_invalid_frame", "controller_torque_discontinuity",
    "joint_p2p_insufficient_torque_for_planning", "tau_j_range_violation", "instability_detection",
    "joint_move_in_wrong_direction", "cartesian_spline_violation", "joint_via_plan_limit_violation",
    "base_acceleration_initialization_timeout", "base_acceleration_invalid_reading",
)
ERROR_INDEX = {name: i for i, name in enumerate(ERRORS)}

# Gripper (gripper/types.h): header {uint16 command; uint32 command_id; uint32 size}.
GRIPPER_HEADER = struct.Struct("<HII")
G_CONNECT, G_HOMING, G_GRASP, G_MOVE, G_STOP = 0, 1, 2, 3, 4
G_SUCCESS, G_FAIL, G_UNSUCCESSFUL, G_ABORTED = 0, 1, 2, 3

assert ROBOT_STATE.itemsize == 2373 and ROBOT_STATE.fields["O_F_ext_hat_K"][1] == 1728
assert ROBOT_STATE.fields["tau_ext_hat_filtered"][1] == 1672 and ROBOT_STATE.fields["robot_mode"][1] == 2364
assert ROBOT_COMMAND.itemsize == 370 and ROBOT_COMMAND.fields["dq_c"][1] == 64
assert ROBOT_COMMAND.fields["motion_generation_finished"][1] == 313 and GRIPPER_STATE.size == 23


def robot_response(command, command_id, payload=b""):
    return ROBOT_HEADER.pack(command, command_id, ROBOT_HEADER.size + len(payload)) + payload


def gripper_response(command, command_id, payload=b""):
    return GRIPPER_HEADER.pack(command, command_id, GRIPPER_HEADER.size + len(payload)) + payload


class Framer:
    """Splits a TCP byte stream into whole messages by the header's size field."""

    def __init__(self, header):
        self.header, self.buf = header, bytearray()

    def feed(self, data):
        self.buf += data
        out = []
        while len(self.buf) >= self.header.size:
            fields = self.header.unpack_from(self.buf)
            size = fields[2]
            if size < self.header.size:
                raise ValueError(f"message size {size} below the header's {self.header.size}")
            if len(self.buf) < size:
                break
            out.append((fields[0], fields[1], bytes(self.buf[self.header.size : size])))
            del self.buf[:size]
        return out
