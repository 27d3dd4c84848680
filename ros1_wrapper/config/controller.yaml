# Parameters of reactive_grasp_node and of the ros_control plugin JointVelocityController, with
# their defaults: loading this file changes nothing; copy it to change values (a parameter
# not given keeps its default).
#
# GENERATED from the two parameter tables (the core's rg_config table, rg_config_param_info;
# the wrapper's, src/parameters.cpp): do not edit. Regenerate with
#   devel/lib/reactive_grasp_ros/rg_param_table --write <repo>/ros1_wrapper
# (test_parameters fails when this file differs from what the tables give.)
# Each comment: documentation; valid range and unit.

# --- the wrapper (chain, topics, timing, tf, obstacle map, interaction area, gripper, external force) ---
robot_description_param: "robot_description"  # global parameter holding the URDF
base_link: "panda_link0"  # first link of the chain: the base frame of targets, clouds and ~status
tip_link: "panda_hand_tcp"  # last link of the chain: the tool frame
joint_state_topic: "/joint_states"  # sensor_msgs/JointState input (the plugin reads only the finger joints from it, when gripper/joint_state_topic is "")
joint_state_timeout: 0.1  # an older joint state holds the output at zero; (0, inf) s
command_topic: "/joint_group_velocity_controller/command"  # std_msgs/Float64MultiArray joint velocities at 1 kHz (node only)
publish_stream_diagnostics: true  # publish ~stream (every sample with its index) (node only)
tf_timeout: 0.05  # wait for a target's, cloud's or hand's transform at its stamp; [0, 10] s
tf_tolerance: 0.5  # else use the newest transform if it is at most this far from the stamp; [0, inf) s
autostart: true  # track as soon as a target comes (false: hold still until ~start)
realtime_priority: 0  # > 0: SCHED_FIFO priority of the 1 kHz thread; [0, 99] (node only)
max_catch_up: 10  # samples emitted back to back after a late wake-up, then resynchronise; [1, 1000] (node only)
command_mode: "velocity"  # velocity: std_msgs/Float64MultiArray per sample (JointGroupVelocityController; delivery jitter reaches the joints); trajectory: trajectory_msgs/JointTrajectory (joint_trajectory_controller), samples stamped trajectory/lead ahead, each message ending at rest; one of velocity|trajectory (node only)
trajectory:
  lead: 0.1  # command_mode trajectory: samples are stamped this far ahead of their computation (delivery delays up to it reach no joint; it adds as much latency); [0.001, 10] s (node only)
  overlap: 0.05  # command_mode trajectory: each message starts this far before its newest sample, with the samples since (joint_trajectory_controller drops a message that the next one overtakes: the next still starts where the one it follows agrees with the stream, for drops within this span); below trajectory/lead; [0.001, 10] s (node only)
  horizon: 3  # command_mode trajectory: the longest future a message carries (the stream's ramp to rest must fit); [0.1, 10] s (node only)
marker_rate: 10  # ~markers: EE-, EE+, blocked waypoint, interaction cylinder; (0, 1000] Hz (node only)
map_marker_rate: 2  # ~markers: occupied voxels (0: never); [0, 1000] Hz (node only)
map:
  enabled: true  # answer the clearance query from the OctoMap
  resolution: 0.02  # voxel size; (0.001, 1) m
  max_range: 3  # sensor rays are clipped (and clear free space) at this range; (0, inf) m
  forget_after: 10  # an occupied cell no point of the last this many clouds fell in is freed, seen through or not (0: only rays through it free it); [0, 100000] clouds
  clearance_margin: 0.05  # the neighbourhood search radius is d_max_m + this; [0, inf) m
  file: ""  # a .bt / .ot map to start from ("": empty)
  backend: "octree"  # octree: bounded search over occupied leaves; edt: DynamicEDT3D of the box below; one of octree|edt
  edt_min: [-0.5, -1, -0.3]  # lower corner of the distance transform's box, base frame; m
  edt_max: [1.2, 1, 1.3]  # upper corner of the distance transform's box, base frame; m
interaction:
  enabled: false  # a static interaction cylinder (else only one following ~operator_hand)
  center: [0.5, 0.5, 0]  # centre of the cylinder's base, base frame; m
  radius: 0.3  # cylinder radius; [0, inf) m
  height: 2  # cylinder height; [0, inf) m
  slow_distance: 0.5  # speed scale 1 beyond this distance from the cylinder; (0, inf) m
  min_scale: 0  # speed scale at the cylinder's surface; [0, 1]
  hand_timeout: 1  # without a hand message for this long the static cylinder (if enabled) applies; [0, inf) s
gripper:
  enabled: true  # publish ~gripper_command (reactive_grasp_ros/GripperCommand) and report the gripper's state to the core
  state_source: "joint_states"  # joint_states: the finger joints of gripper/joint_state_topic, holding by the rule (README); topic: reactive_grasp_ros/GripperState on ~gripper_state; one of joint_states|topic
  joint_state_topic: ""  # sensor_msgs/JointState with the finger joints (state_source joint_states; "": joint_state_topic; franka_gripper: /franka_gripper/joint_states)
  finger_joint1: "panda_finger_joint1"  # first finger joint (the width is the sum of the two positions)
  finger_joint2: "panda_finger_joint2"  # second finger joint
  min_width: 0.002  # holding needs a stalled width above this (below: the fingers met, empty); [0, 1) m
  open_margin: 0.003  # ... and below the open width (the last OPEN's) minus this; [0, 1) m
  stall_time: 0.1  # the width within stall_tolerance this long: stalled (not moving); (0, inf) s
  stall_tolerance: 0.0005  # width change that counts as moving; [0, 1) m
  max_width: 0.08  # the open width before any OPEN command (Franka Hand: 80 mm); (0, 1] m
external_force:
  topic: ""  # geometry_msgs/WrenchStamped, the force on the tool for the pick's compliant closure (rg_controller_set_external_force), any tf2 frame ("": no reports, the closure without force feedback; franka_ros: /franka_state_controller/F_ext)
  sign: 1  # +1: the message is the force the environment exerts on the robot (a wrist sensor's convention); -1: the force the robot exerts (franka_ros' F_ext); [-1, 1]
# Acceleration and jerk limits per actuated joint (a URDF carries only position and velocity
# limits): franka_limits.md (Franka Control Interface). Joints of another robot are added here.
joint_limits:
  panda_joint1: {max_acceleration: 15, max_jerk: 7500}
  panda_joint2: {max_acceleration: 7.5, max_jerk: 3750}
  panda_joint3: {max_acceleration: 10, max_jerk: 5000}
  panda_joint4: {max_acceleration: 12.5, max_jerk: 6250}
  panda_joint5: {max_acceleration: 15, max_jerk: 7500}
  panda_joint6: {max_acceleration: 20, max_jerk: 10000}
  panda_joint7: {max_acceleration: 20, max_jerk: 10000}

# --- the core's configuration (rg_config, one parameter per field) ---
sample_period_s: 0.001  # Output period of the stream (1 ms for the Franka FCI); (0, inf) s
setpoint_period_s: 0.016666666666666666  # Nominal period T_p of the planner's setpoints, at least sample_period_s; the planner runs at this period; (0, inf) s
rise_fraction: 0.8  # Rise time T_c of a setpoint transition as a fraction of T_p (the paper uses 80 %); (0, 1]
limit_margin: 0.9  # Fraction of the velocity, acceleration and jerk limits that the stream may use; (0, 1]
position_margin_rad: 0.02  # Distance kept from each joint position limit; [0, inf) rad
stale_after_s: 0.05  # Without a new setpoint for this long (at least setpoint_period_s), the stream ramps down to zero; (0, inf) s
waypoint_spacing_m: 0.01  # δ, spacing of the waypoints of EE⁺ (§3.2); (0, inf) m
window_half_size: 5  # L, waypoints on each side of w_ee in the local fit (§3.3); [1, 16] (integer)
polynomial_degree: 3  # D, degree of the local polynomials (§3.3); [1, 4] (integer)
reanchor_distance_m: 0.05  # Restart the line from the tool when it is this far from its waypoint (pushed away); (0, inf) m
trace_gain_per_s: 4  # ξ of Eq. (10), the position weight of K in Eq. (20); [0, inf) 1/s
orientation_gain_per_s: 3  # K_R of Eq. (14), the orientation weight of K in Eq. (20); [0, inf) 1/s
orientation_ki_per_s2: 2.25  # Integral gain on the orientation error within alpha_integral_zone_m of the goal (tracks a turning target without the lag of Eq. 14); [0, inf) 1/s^2
alpha_max_m_s: 0.3  # Cap of ours' advancing speed α along the line (§5); (0, inf) m/s
alpha_kp_per_s: 4  # Proportional gain of the PI that sets α from the remaining distance (§5); [0, inf) 1/s
alpha_ki_per_s2: 4  # Integral gain of the PI that sets α (§5); [0, inf) 1/s^2
alpha_integral_zone_m: 0.06  # The PI of α integrates only within this remaining distance; [0, inf) m
terminal_distance_m: 0.015  # Within this distance of the goal the line law blends into a direct servo; [0, inf) m
linear_speed_max_m_s: 0.3  # Cap of the end-effector's linear speed, the same for every law (§5.1: the same maximum controlled velocity); the baselines' PI is capped at it too; (0, inf) m/s
angular_speed_max_rad_s: 1.5  # Cap of the end-effector's angular speed, the same for every law; (0, inf) rad/s
d_min_m: 0.05  # Eq. (25): full stop at this distance from the first blocked waypoint (less than d_max_m); [0, inf) m
d_max_m: 0.25  # Eq. (25): full speed from this distance to the first blocked waypoint on; (0, inf) m
manipulability_threshold: 0.01  # Damping of the pseudo-inverse grows below this manipulability sqrt(det(J J^T)); [0, inf)
damping_max: 0.05  # Largest damping of the pseudo-inverse (at zero manipulability); (0, inf)
nullspace_gain_per_s: 1  # Gain of the joint-limit task in the null space; [0, inf) 1/s
posture_gain_per_s: 0.5  # Gain of the posture task in the null space (pulls the redundant degree of freedom toward the rest posture); [0, inf) 1/s
grasp_position_tolerance_m: 0.01  # Grasp event: largest distance of the tool from the goal; (0, inf) m
grasp_orientation_tolerance_rad: 0.1  # Grasp event: largest orientation error of the tool; (0, inf) rad
grasp_velocity_tolerance_m_s: 0.05  # Grasp event: largest speed of the tool relative to the target; (0, inf) m/s
target_timeout_s: 0.5  # A target older than this brings the arm to a smooth stop; (0, inf) s
virtual_orientation: false  # Virtual orientation along EE⁺ (§4, tasks 2-3). With pick_enabled the pre-grasp on the grasp's approach axis takes its role, and in physics it caused every remaining tabletop and handover failure of the pick (docs/RESULTS.md): leave it off with the pick
virtual_orientation_blend_m: 0.3  # Distance at which the virtual orientation has fully handed over to the grasp one; (0, inf) m
target_velocity_filter_s: 0.1  # Time constant of the target-velocity estimate used by the grasp event; (0, inf) s
target_filter_s: 0.03  # Time constant of the low-pass on the perceived target pose (0: none); [0, inf) s
target_prediction_max_s: 0.3  # Predict the target to the current time from its estimated velocity up to this horizon (0: no prediction, the paper's behaviour); [0, inf) s
law: 0  # The control law (rg_control_law): 0 ours (§3), 1 PIJ as a closed-loop servo, 2 VS, 3 the paper's open-loop PIJ (the §5.1 baselines: same estimate, PI, speed caps, resolution with the null-space tasks, grasp trigger and pick phases; no line, no obstacle regulation); [0, 3] (integer)
obstacle_distance: 0  # Eq. (25)'s distance d (rg_obstacle_distance): 0 the arc from the end-effector to the first blocked waypoint w_o (the paper's), 1 the free arc before w_o plus its clearance above d_min_m; [0, 1] (integer)
pick_enabled: true  # Pick phases: pre-grasp, descent, closure, lift and retry over the control law (false: the paper's behaviour, phases 0-3 only)
pick_standoff_m: 0.05  # Pick: distance of the pre-grasp from the grasp pose, back along the approach axis (the grasp's tool z); [0, 0.5] m
pick_lateral_tolerance_m: 0.005  # Pick: the descent starts when the tool is this close to the pre-grasp across the approach axis; (0, inf) m
pick_pregrasp_tolerance_m: 0.01  # Pick: the descent starts when the tool is this close to the pre-grasp (and retreating ends); (0, inf) m
pick_match_velocity_tolerance_m_s: 0.03  # Pick: the descent starts when the tool moves with the object to within this speed; (0, inf) m/s
pick_abort_lateral_m: 0.015  # Pick: a descent whose lateral error grows beyond this goes back to the pre-grasp (same attempt); (0, inf) m
pick_descent_speed_m_s: 0.1  # Pick: cap of the advancing speed while descending and closing; (0, inf) m/s
pick_axial_velocity_tolerance_m_s: 0.01  # Pick: the grasp event needs the relative speed along the approach axis under this (besides grasp_velocity_tolerance_m_s); (0, inf) m/s
pick_lift_height_m: 0.1  # Pick: lift height once the gripper holds; [0, 1] m
pick_lift_direction_x: 0  # Pick: lift direction, x component (base frame; the direction is normalised, its norm must be at least 0.5); (-inf, inf)
pick_lift_direction_y: 0  # Pick: lift direction, y component (base frame); (-inf, inf)
pick_lift_direction_z: 1  # Pick: lift direction, z component (base frame; default straight up); (-inf, inf)
pick_lift_speed_m_s: 0.1  # Pick: cap of the advancing speed while lifting; (0, inf) m/s
pick_lift_carry_s: 0.3  # Pick: the lift carries on with the object's velocity (across the lift direction) ramped down to zero over this time, so the object leaves its support moving with it; [0, inf) s
pick_max_attempts: 3  # Pick: attempts before the pick fails (an empty closure or a slip starts the next one); [1, 100] (integer)
gripper_width_m: 0.08  # Pick: gripper opening commanded while approaching and retreating; (0, inf) m
gripper_grasp_width_m: 0.05  # Pick: expected object width sent with the close command (a hint, e.g. franka_gripper's grasp width); [0, inf) m
gripper_speed_m_s: 0.05  # Pick: speed of the gripper commands, the rate of the opening between the fingers (franka_gripper's Move and Grasp speed; each finger at half); (0, inf) m/s
gripper_force_n: 20  # Pick: grasp force of the close command; (0, inf) N
gripper_timeout_s: 3  # Pick: a closure without a settled gripper report for this long counts as empty (after the last attempt: RG_STOP_PICK_GRIPPER_TIMEOUT); a gripper commanded open that has not reported open this long after the approach or the retreat began fails the pick (RG_STOP_PICK_GRIPPER_TIMEOUT); (0, inf) s
pick_closing_compliance_m_s_per_n: 0.002  # Pick: while closing, once the reported external force on the tool exceeds pick_contact_force_n, the tool yields to it at this velocity per newton beyond that force (an admittance: the object held by the fingers and by its support or a person's hand cannot load the joint impedance up to the collision reflex); 0 = no yielding; [0, inf) m/s/N
pick_closing_force_integral_m_s2_per_n: 0.02  # Pick: while closing in contact, the integral (the velocity the tool moves with) learns the velocity of the object's holder from the force beyond pick_contact_force_n at this rate per newton (with the compliance, a PI on the force: a holder that speeds up leaves no lasting force); 0 = the integral held at contact; [0, inf) m/s^2/N
pick_contact_force_n: 3  # Pick: the external force above which the closing tool is in contact (the correction toward the perceived object stops; the tool yields to the force beyond it and its integral learns from it); also the dead band of the force estimate; (0, inf) N
pick_closing_axis_tolerance_m: 0.003  # Pick: the grasp event needs the tool centred on the object along the fingers' closing axis (the tool's y) within this: off-centre, one finger touches first and pushes the object with up to the grasp force, which a held object passes on to the arm; (0, inf) m
external_force_timeout_s: 0.1  # An external force report older than this (controller clock) is not used; (0, inf) s
pick_approach_timeout_s: 60  # Pick: an attempt that has not started its descent this long after it began (pre-grasp reached, moving with the object, gripper open) fails the pick (RG_STOP_PICK_APPROACH_TIMEOUT); (0, inf) s
pick_descent_timeout_s: 10  # Pick: a descent that has not met the grasp tolerances after this long fails the pick (RG_STOP_PICK_DESCENT_TIMEOUT); (0, inf) s
pick_lift_timeout_s: 10  # Pick: a lift that has not arrived this long after the gripper reported holding fails the pick, the gripper kept closed (RG_STOP_PICK_LIFT_TIMEOUT); more than pick_lift_carry_s; (0, inf) s
pick_retreat_timeout_s: 10  # Pick: a retreat that has not reached the pre-grasp with the gripper open after this long fails the pick (RG_STOP_PICK_RETREAT_TIMEOUT); (0, inf) s
pick_occlusion_timeout_s: 1  # Pick: in the descent (and backing off from it) the hand hides the object from a camera over the last centimetres: the target may be this old there before the arm stops (RG_STOP_TARGET_STALE), the grasp pose predicted over the whole age at the estimated velocity; the closure moves on what the pick learned of the object's motion and on the force, without perception; elsewhere target_timeout_s; (0, inf) s
pick_disagreement_m: 0.005  # Pick: a perception farther than this (and than pick_disagreement_sigmas of its noise) across the approach axis from where the previous one, moved on at the estimated velocity, said the object would be (the object changed its motion) stops the descent at once: the tool backs off along the approach axis to the pre-grasp, then approaches again (same attempt). A fresh perception's disagreement along the closing axis also counts against the grasp event's centring; (0, inf) m
pick_force_tare_s: 0.2  # Pick: time constant of the force reference (tare) taken while approaching, before any contact is possible, and subtracted from every external force report after it (a constant offset of the robot's estimate removed exactly); 0 = no tare; [0, inf) s
vs_axis_speed_fraction: 0.5773502691896258  # VS: each camera-frame axis of the twist capped at this fraction of linear_speed_max_m_s (and of angular_speed_max_rad_s); 1/sqrt(3), the default, keeps the norm within the common cap (§5.1: the same maximum controlled velocity); 1 is VS's sensitivity row; (0, 1]
acceleration_feedforward: true  # Feed the target's estimated acceleration forward into the integrals that learn its velocity (the PI of α of every law within alpha_integral_zone_m, the pick's servo and hold), until the next perception is due: no steady lag behind an object that accelerates (carried on a curve: v²/r); false: a lag of acceleration / alpha_ki_per_s2
target_acceleration_filter_s: 0.2  # Time constant of the target-acceleration estimate (a low-pass of the change of the velocity estimate between perceptions); (0, inf) s
grasp_symmetry_order: 1  # Order of the object's symmetry about the grasp's approach axis (a cube grasped from above: 4; 1: none): of the equivalent grasp poses (turned about the tool z by 360°/order) the one nearest the current estimate is kept, so an object that turns is followed continuously whatever equivalent the detector reports; [1, 360] (integer)
grasp_symmetry_hysteresis_rad: 0.3  # Before the descent (approaching, retreating) the grasp moves to the symmetric equivalent nearest the tool when it is nearer the tool than the kept one by more than this (the first perception takes the nearest); [0, inf) rad
target_acceleration_max_m_s2: 0.1  # The acceleration fed forward (acceleration_feedforward) is capped at this norm: the integrals follow a smooth motion (a carrier's curve, v²/r of a few cm/s²); an abrupt change (a belt that stops, a push, a cube sliding) is the descent's disagreement check's, and its estimate, late by the filters, would overshoot; [0, inf) m/s^2
target_position_noise_m: 0.001  # The perception's position noise, its standard deviation per axis (e.g. a camera's 1 mm): with target_velocity_filter_s it gives the noise of the innovation and of the velocity estimate of an object that keeps its motion, against which pick_disagreement_sigmas judges them; 0 = exact perception; [0, inf) m
pick_disagreement_sigmas: 4.5  # Pick: the descent backs off once a perception after its start disagrees with the estimate by more than this many standard deviations of its noise (target_position_noise_m), and no less than pick_disagreement_m, across the approach axis, once the velocity estimate changed since the descent began by more than this many standard deviations of its change, or once a perception lies off the least-squares line through the descent's earlier perceptions but the last two by more than this many standard deviations of its residual (4.5: a false back-off once in about 8 000 perceptions of an object that keeps its motion, the three tests together); (0, inf)
pick_descent_contact_force_n: 8  # Pick: a fresh external force report (the tare removed) above this during the descent means a finger met the object (it moved where the hand hid it): the descent backs off along the approach axis at once; above the force estimate's noise (about 1 N per axis), below franka_ros's collision reflex (20 N); (0, inf) N
grasp_across_motion: false  # Of a symmetric object's equivalent grasps (grasp_symmetry_order > 1), while it moves, the one whose fingers close most nearly across its motion (measured against the tool turned so; a cube: within 45° of across): what the estimate gets wrong along the motion (its lag, a belt that stops or restarts while the hand hides the object) moves the object along the open fingers instead of into one; an object at rest keeps the grasp chosen. For a camera that sees between the fingers (overhead): one beside the belt, with the fingers closing toward it, loses the object behind the near finger from 10 cm above. false: the equivalent nearest the tool
grasp_across_motion_speed_m_s: 0.025  # The object's speed across the approach axis from which it has a direction of motion for grasp_across_motion (above the velocity estimate's noise at rest, about 1.4 × 9 mm/s at 30 Hz and 1 mm noise, below a slow belt's 2 m/min); (0, inf) m/s
pick_descent_kp_per_s: 4  # Pick: the descent's proportional gain along the approach axis (across it alpha_kp_per_s), its speed capped at pick_descent_speed_m_s: the exponential tail from e₀ to e₁ lasts ln(e₀/e₁)/gain, and the hand hides the object over it (the object dead-reckoned on its estimated velocity, a change of its motion unseen); the grasp event's axial speed tolerance is met at pick_axial_velocity_tolerance_m_s / gain from the grasp pose; (0, inf) 1/s
