#include "reactive_grasp_ros/status.h"

#include <cmath>
#include <cstdio>

#include "reactive_grasp_ros/conversions.h"
#include "reactive_grasp_ros/gripper.h"
#include "reactive_grasp_ros/octomap_clearance.h"
#include "reactive_grasp_ros/realtime_stream.h"

namespace reactive_grasp_ros {

// Status.msg restates the ABI's values by hand (a .msg cannot include a C header): each constant
// must be the core's, or the build fails here. (Compared as integers: they are different enums.)
constexpr bool same_value(long long msg, long long abi) { return msg == abi; }
#define RG_CHECK_MSG_CONSTANT(msg, abi) \
  static_assert(same_value(Status::msg, abi), "Status.msg " #msg " differs from reactive_grasp.h " #abi)
RG_CHECK_MSG_CONSTANT(PHASE_IDLE, RG_PHASE_IDLE);
RG_CHECK_MSG_CONSTANT(PHASE_APPROACHING, RG_PHASE_APPROACHING);
RG_CHECK_MSG_CONSTANT(PHASE_GRASP_READY, RG_PHASE_GRASP_READY);
RG_CHECK_MSG_CONSTANT(PHASE_STOPPING, RG_PHASE_STOPPING);
RG_CHECK_MSG_CONSTANT(PHASE_DESCENDING, RG_PHASE_DESCENDING);
RG_CHECK_MSG_CONSTANT(PHASE_CLOSING, RG_PHASE_CLOSING);
RG_CHECK_MSG_CONSTANT(PHASE_LIFTING, RG_PHASE_LIFTING);
RG_CHECK_MSG_CONSTANT(PHASE_DONE, RG_PHASE_DONE);
RG_CHECK_MSG_CONSTANT(PHASE_RETREATING, RG_PHASE_RETREATING);
RG_CHECK_MSG_CONSTANT(PHASE_FAILED, RG_PHASE_FAILED);
RG_CHECK_MSG_CONSTANT(STOP_NONE, RG_STOP_NONE);
RG_CHECK_MSG_CONSTANT(STOP_NO_TARGET, RG_STOP_NO_TARGET);
RG_CHECK_MSG_CONSTANT(STOP_TARGET_STALE, RG_STOP_TARGET_STALE);
RG_CHECK_MSG_CONSTANT(STOP_OBSTACLE_ON_PATH, RG_STOP_OBSTACLE_ON_PATH);
RG_CHECK_MSG_CONSTANT(STOP_CLEARANCE_QUERY_FAILED, RG_STOP_CLEARANCE_QUERY_FAILED);
RG_CHECK_MSG_CONSTANT(STOP_REQUESTED, RG_STOP_REQUESTED);
RG_CHECK_MSG_CONSTANT(STOP_PICK_DONE, RG_STOP_PICK_DONE);
RG_CHECK_MSG_CONSTANT(STOP_PICK_FAILED, RG_STOP_PICK_FAILED);
RG_CHECK_MSG_CONSTANT(STOP_PICK_GRIPPER_TIMEOUT, RG_STOP_PICK_GRIPPER_TIMEOUT);
RG_CHECK_MSG_CONSTANT(STOP_PICK_APPROACH_TIMEOUT, RG_STOP_PICK_APPROACH_TIMEOUT);
RG_CHECK_MSG_CONSTANT(STOP_PICK_DESCENT_TIMEOUT, RG_STOP_PICK_DESCENT_TIMEOUT);
RG_CHECK_MSG_CONSTANT(STOP_PICK_LIFT_TIMEOUT, RG_STOP_PICK_LIFT_TIMEOUT);
RG_CHECK_MSG_CONSTANT(STOP_PICK_RETREAT_TIMEOUT, RG_STOP_PICK_RETREAT_TIMEOUT);
RG_CHECK_MSG_CONSTANT(STREAM_TRACKING, RG_STREAM_TRACKING);
RG_CHECK_MSG_CONSTANT(STREAM_RAMPING_DOWN, RG_STREAM_RAMPING_DOWN);
RG_CHECK_MSG_CONSTANT(STREAM_STOPPED, RG_STREAM_STOPPED);
RG_CHECK_MSG_CONSTANT(FLAG_JOINT_VELOCITY_SATURATED, RG_FLAG_JOINT_VELOCITY_SATURATED);
RG_CHECK_MSG_CONSTANT(FLAG_STEP_LIMITED, RG_FLAG_STEP_LIMITED);
RG_CHECK_MSG_CONSTANT(FLAG_POSITION_BRAKING, RG_FLAG_POSITION_BRAKING);
RG_CHECK_MSG_CONSTANT(FLAG_OUT_OF_REACH, RG_FLAG_OUT_OF_REACH);
RG_CHECK_MSG_CONSTANT(FLAG_NEAR_SINGULARITY, RG_FLAG_NEAR_SINGULARITY);
RG_CHECK_MSG_CONSTANT(FLAG_FIT_FALLBACK, RG_FLAG_FIT_FALLBACK);
RG_CHECK_MSG_CONSTANT(FLAG_CARTESIAN_SPEED_CAPPED, RG_FLAG_CARTESIAN_SPEED_CAPPED);
#undef RG_CHECK_MSG_CONSTANT

namespace {

double finite_or(double v, double fallback) { return std::isfinite(v) ? v : fallback; }

}  // namespace

const char* phase_name(rg_phase phase) {
  switch (phase) {
    case RG_PHASE_IDLE: return "idle";
    case RG_PHASE_APPROACHING: return "approaching";
    case RG_PHASE_GRASP_READY: return "grasp_ready";
    case RG_PHASE_STOPPING: return "stopping";
    case RG_PHASE_DESCENDING: return "descending";
    case RG_PHASE_CLOSING: return "closing";
    case RG_PHASE_LIFTING: return "lifting";
    case RG_PHASE_DONE: return "done";
    case RG_PHASE_RETREATING: return "retreating";
    case RG_PHASE_FAILED: return "failed";
  }
  return "unknown";
}

std::string stop_reason_text(const rg_planner_output& out) {
  switch (out.stop_reason) {
    case RG_STOP_NONE: return "";
    case RG_STOP_NO_TARGET: return "no target received yet";
    case RG_STOP_TARGET_STALE: return "target older than target_timeout_s";
    case RG_STOP_OBSTACLE_ON_PATH: {
      char buf[192];
      std::snprintf(buf, sizeof buf, "obstacle on the path: waypoint (%.3f, %.3f, %.3f) blocked %.3f m ahead",
                    out.blocked_waypoint_m[0], out.blocked_waypoint_m[1], out.blocked_waypoint_m[2],
                    out.distance_to_blocked_m);
      return buf;
    }
    case RG_STOP_CLEARANCE_QUERY_FAILED: return "clearance query failed";
    case RG_STOP_REQUESTED: return "stop requested";
    case RG_STOP_PICK_DONE: return "pick done: the object is in the hand";
    case RG_STOP_PICK_FAILED: return "pick failed: attempts exhausted";
    case RG_STOP_PICK_GRIPPER_TIMEOUT: return "pick failed: the gripper did not report within gripper_timeout_s";
    case RG_STOP_PICK_APPROACH_TIMEOUT: return "pick failed: the pre-grasp not reached within pick_approach_timeout_s";
    case RG_STOP_PICK_DESCENT_TIMEOUT: return "pick failed: the descent did not end within pick_descent_timeout_s";
    case RG_STOP_PICK_LIFT_TIMEOUT: return "pick failed: the lift did not arrive within pick_lift_timeout_s";
    case RG_STOP_PICK_RETREAT_TIMEOUT: return "pick failed: the retreat did not end within pick_retreat_timeout_s";
  }
  return "unknown stop reason";
}

void fill_from_output(const rg_planner_output& out, Status& status) {
  status.phase = static_cast<std::uint8_t>(out.phase);
  status.phase_name = phase_name(out.phase);
  status.stop_reason = static_cast<std::uint8_t>(out.stop_reason);
  status.stop_reason_text = stop_reason_text(out);
  status.alpha = out.alpha_m_s;
  status.velocity_scale = out.velocity_scale;
  status.distance_to_target = finite_or(out.distance_to_target_m, -1.0);
  status.orientation_error = finite_or(out.orientation_error_rad, -1.0);
  status.blocked = out.blocked;
  status.blocked_waypoint = to_point(out.blocked_waypoint_m);
  status.distance_to_blocked = finite_or(out.distance_to_blocked_m, -1.0);
  status.min_clearance = finite_or(out.min_clearance_m, -1.0);
  status.manipulability = out.manipulability;
  status.damping = out.damping;
  status.flags = out.flags;
  status.tool_position = to_point(out.base_T_tool_position_m);
  status.tool_orientation.x = out.base_T_tool_quat_xyzw[0];
  status.tool_orientation.y = out.base_T_tool_quat_xyzw[1];
  status.tool_orientation.z = out.base_T_tool_quat_xyzw[2];
  status.tool_orientation.w = out.base_T_tool_quat_xyzw[3];
  status.target_velocity.x = out.target_velocity_m_s[0];
  status.target_velocity.y = out.target_velocity_m_s[1];
  status.target_velocity.z = out.target_velocity_m_s[2];
  status.attempt = out.attempt;
  status.gripper_command = gripper_command_from_output(out).command;
}

void fill_held(rg_phase phase, const std::string& why, Status& status) {
  status.phase = static_cast<std::uint8_t>(phase);
  status.phase_name = phase_name(phase);
  status.stop_reason = Status::STOP_REQUESTED;
  status.stop_reason_text = why;
}

void fill_stream(const RealtimeStream& stream, std::uint64_t overruns, Status& status) {
  status.stream_state = static_cast<std::uint8_t>(stream.state());
  status.stream_samples = stream.samples();
  status.stream_overruns = overruns;
}

void fill_map(const ClearanceMap* map, Status& status) {
  status.map_occupied_cells = map ? static_cast<std::uint32_t>(map->occupied_leaf_count()) : 0;
  status.map_clouds = map ? map->insertions() : 0;
  status.map_cells_forgotten = map ? map->forgotten_cells() : 0;
}

}  // namespace reactive_grasp_ros
