# State of the reactive grasp node (and of the ros_control plugin), published on ~status at the
# planner rate (60 Hz). Filled by reactive_grasp_ros::StatusBuilder (include/reactive_grasp_ros/status.h)
# from the core's rg_planner_output; every constant below is checked against reactive_grasp.h at
# compile time (static_assert in src/status.cpp).
std_msgs/Header header

# Controller phase (rg_phase).
uint8 PHASE_IDLE=0
uint8 PHASE_APPROACHING=1
uint8 PHASE_GRASP_READY=2
uint8 PHASE_STOPPING=3
# The pick (only with the core's pick_enabled): APPROACHING (to the pre-grasp) ->
# DESCENDING -> CLOSING -> LIFTING -> DONE; an empty closure or a slip: RETREATING, then
# APPROACHING again (the next attempt); attempts exhausted: FAILED.
uint8 PHASE_DESCENDING=4
uint8 PHASE_CLOSING=5
uint8 PHASE_LIFTING=6
uint8 PHASE_DONE=7
uint8 PHASE_RETREATING=8
uint8 PHASE_FAILED=9
uint8 phase
string phase_name

# Why the output is (ramping) to zero: the core's rg_stop_reason. When the wrapper itself stops
# the output (no usable joint state, ~stop, ~abort, a failed rg_controller_update) the reason is
# STOP_REQUESTED, the text says which, and joint_state_ok / started / aborted / planner_ok below
# tell the cases apart.
uint8 STOP_NONE=0
uint8 STOP_NO_TARGET=1
uint8 STOP_TARGET_STALE=2
uint8 STOP_OBSTACLE_ON_PATH=3
uint8 STOP_CLEARANCE_QUERY_FAILED=4
uint8 STOP_REQUESTED=5
uint8 STOP_PICK_DONE=6          # the pick finished: the arm holds the object
uint8 STOP_PICK_FAILED=7        # attempts exhausted
uint8 STOP_PICK_GRIPPER_TIMEOUT=8   # the gripper did not report the opening (or a closure) in time
uint8 STOP_PICK_APPROACH_TIMEOUT=9  # the pre-grasp was not reached in time
uint8 STOP_PICK_DESCENT_TIMEOUT=10  # the descent did not end in time
uint8 STOP_PICK_LIFT_TIMEOUT=11     # the lift did not arrive in time (gripper kept closed)
uint8 STOP_PICK_RETREAT_TIMEOUT=12  # the retreat did not end in time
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
float64 damping                 # damped least squares factor used this cycle
geometry_msgs/Point tool_position      # base_T_tool at the measured joint state
geometry_msgs/Quaternion tool_orientation
geometry_msgs/Vector3 target_velocity  # the core's estimate of the target's velocity [m/s], base frame

# rg_planner_output.flags bits (RG_FLAG_*).
uint32 FLAG_JOINT_VELOCITY_SATURATED=1
uint32 FLAG_STEP_LIMITED=2
uint32 FLAG_POSITION_BRAKING=4
uint32 FLAG_OUT_OF_REACH=8
uint32 FLAG_NEAR_SINGULARITY=16
uint32 FLAG_FIT_FALLBACK=32
uint32 FLAG_CARTESIAN_SPEED_CAPPED=64
uint32 flags

bool joint_state_ok             # the last joint state is complete, finite and fresh
bool started                    # false after ~stop / ~abort until ~start (and before it, if autostart is false)
bool aborted                    # ~abort: no setpoint reaches the stream until ~start
bool planner_ok                 # the last rg_controller_update succeeded
bool target_ok                  # the last target message was accepted
string last_target_error        # why the last rejected target was rejected
uint64 targets_accepted
uint64 targets_rejected
bool grasped                    # a grasp event happened for the current target

# The 1 kHz stream (rg_stream_state).
uint8 STREAM_TRACKING=0
uint8 STREAM_RAMPING_DOWN=1
uint8 STREAM_STOPPED=2
uint8 stream_state
uint64 stream_samples           # samples emitted since start
uint64 stream_overruns          # wake-ups more than max_catch_up samples late

# The node's 1 kHz loop (always 0 in the ros_control plugin, whose loop is controller_manager's).
uint64 stream_late_wakeups      # wake-ups a sample period or more behind the deadline (the due samples then go back to back)
uint64 stream_samples_skipped   # samples never emitted: dropped when resynchronising after an overrun
float64 stream_max_wakeup_latency  # the largest delay of a wake-up behind its deadline so far [s]

# The obstacle map (0 when map/enabled is false).
uint32 map_occupied_cells       # occupied leaves (a pruned leaf counts once)
uint64 map_clouds               # point clouds inserted
uint64 map_cells_forgotten      # occupied cells freed because no point of the last map/forget_after clouds fell in them

# The pick's gripper (gripper.h; attempt 0, NONE, -1 while the pick is disabled or nothing came).
uint32 attempt                  # 1-based attempt of the current pick (0: no target yet)
uint8 gripper_command           # what the core asks: GripperCommand NONE / OPEN / CLOSE (~gripper_command)
float64 gripper_width           # [m] the gripper state last reported to the core (-1: none yet)
bool gripper_moving
bool gripper_holding            # holding, as reported to the core (the rule or the driver's flag)
uint64 gripper_states_rejected  # gripper states the node or the core refused (the reason is logged)

# The external force on the tool (external_force/topic; the pick's compliant closure):
# the last report handed to the core (rg_controller_set_external_force), rotated from its frame
# into the base frame (header.frame_id) and multiplied by external_force/sign: the force the
# environment exerts on the robot [N]. To check frame and sign on the robot: push the hand down
# (z < 0 here), then toward +x of the base (x > 0).
geometry_msgs/Vector3 external_force   # (0, 0, 0) until one came
float64 external_force_age      # this cycle's controller time minus the report's stamp [s] (-1: none yet)
bool external_force_fresh       # within the core's external_force_timeout_s: the core uses it
uint64 external_forces_accepted  # reports the core took (one per planner cycle at most: a newer one replaces one still waiting)
uint64 external_forces_rejected  # reports dropped: unknown frame, not finite, beyond 1e4 N, or refused by the core
string last_external_force_error # why the last dropped report was dropped

# The robot's own state (the ros_control plugin on franka_hw: franka::RobotState at the last cycle;
# robot_mode -1 and "" when the hardware has no FrankaStateInterface; reactive_grasp_node leaves
# them 0 and ""): why the arm holds after a reflex or a refused command stream, until
# franka_control's error_recovery action clears it.
int8 robot_mode                  # franka::RobotMode: 0 other, 1 idle, 2 move, 3 guiding, 4 reflex, 5 user stopped, 6 automatic error recovery
string robot_mode_name           # "idle", "move", "reflex", ...
string robot_current_errors      # current_errors as libfranka prints them: ["joint_reflex", ...] ([]: none)
string robot_last_motion_errors  # last_motion_errors: what stopped the last motion ([]: nothing)
