// ~status (reactive_grasp_ros/Status) from the core's output: one implementation for the node
// and the ros_control plugin, so the two publish the same, complete message. The message's
// constants are the core's enums (checked at compile time in src/status.cpp).
#pragma once

#include <cstdint>
#include <string>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/Status.h"

namespace reactive_grasp_ros {

class ClearanceMap;
class RealtimeStream;

/// "idle", "approaching", "grasp_ready", "stopping", and the pick's "descending", "closing",
/// "lifting", "done", "retreating", "failed".
const char* phase_name(rg_phase phase);

/// Why the output of this cycle is (ramping) to zero, in words ("" for RG_STOP_NONE); an
/// obstacle names the blocked waypoint and its distance.
std::string stop_reason_text(const rg_planner_output& out);

/// Every field of `status` that the core's output carries: phase, stop reason (code and text),
/// alpha, scales, distances, blocked waypoint, clearance, manipulability, damping, flags, the
/// tool's pose, the target's velocity estimate, the pick's attempt and gripper command.
/// Non-finite distances (no target, nothing blocked) become -1.
void fill_from_output(const rg_planner_output& out, Status& status);

/// A cycle in which the wrapper holds the output at zero itself (no usable joint state, a failed
/// update, ~stop or ~abort): phase STOPPING (or IDLE before the first cycle), stop reason
/// STOP_REQUESTED, `why` as the text.
void fill_held(rg_phase phase, const std::string& why, Status& status);

/// The stream's state, its sample count and the overrun counter of the loop that ticks it.
void fill_stream(const RealtimeStream& stream, std::uint64_t overruns, Status& status);

/// The map's occupied cells, inserted clouds and forgotten cells (all 0 for nullptr: no map).
void fill_map(const ClearanceMap* map, Status& status);

}  // namespace reactive_grasp_ros
