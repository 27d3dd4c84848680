# State of the reactive grasp node, published on ~status at the planner rate (60 Hz).
std_msgs/Header header

# Controller phase (rg_phase).
uint8 PHASE_IDLE=0
uint8 PHASE_APPROACHING=1
uint8 PHASE_GRASP_READY=2
uint8 PHASE_STOPPING=3
uint8 phase
string phase_name

# Why the output is (ramping) to zero: the core's rg_stop_reason, or one of the node's own.
uint8 STOP_NONE=0
uint8 STOP_NO_TARGET=1
uint8 STOP_TARGET_STALE=2
uint8 STOP_OBSTACLE_ON_PATH=3
uint8 STOP_CLEARANCE_QUERY_FAILED=4
uint8 STOP_REQUESTED=5
uint8 STOP_JOINT_STATE=100      # missing, malformed, non-finite or stale joint state
uint8 STOP_PLANNER_ERROR=101    # rg_controller_update failed (the stream ramps down by itself)
uint8 STOP_NOT_STARTED=102      # waiting for the first joint state, or stopped by ~stop / ~abort
uint8 stop_reason
string stop_reason_text         # human-readable reason ("" when moving)

float64 alpha                   # advancing speed after all scales [m/s]
float64 velocity_scale          # Eq. (25) regulation x external speed scale
float64 speed_scale             # the external (interaction-cylinder) speed scale in [0, 1]
float64 distance_to_target      # [m]
float64 orientation_error       # [rad]
bool blocked                    # EE+ has a waypoint closer than d_min to an obstacle
geometry_msgs/Point blocked_waypoint   # first blocked waypoint, base frame (valid when blocked)
float64 distance_to_blocked     # along EE+ [m]
float64 min_clearance           # smallest clearance of EE+ [m]
float64 manipulability
geometry_msgs/Point tool_position      # base_T_tool at the measured joint state

# rg_planner_output.flags bits (RG_FLAG_*).
uint32 FLAG_JOINT_VELOCITY_SATURATED=1
uint32 FLAG_STEP_LIMITED=2
uint32 FLAG_POSITION_BRAKING=4
uint32 FLAG_OUT_OF_REACH=8
uint32 FLAG_NEAR_SINGULARITY=16
uint32 FLAG_FIT_FALLBACK=32
uint32 FLAG_CARTESIAN_SPEED_CAPPED=64
uint32 flags

bool joint_state_ok
bool target_ok                  # the last target message was accepted
string last_target_error        # why the last rejected target was rejected
bool grasped                    # a grasp event happened for the current target

# The 1 kHz stream (rg_stream_state).
uint8 STREAM_TRACKING=0
uint8 STREAM_RAMPING_DOWN=1
uint8 STREAM_STOPPED=2
uint8 stream_state
uint64 stream_samples           # samples emitted since start
uint64 stream_overruns          # wake-ups more than max_catch_up samples late
