# Parameters of reactive_grasp_node (loaded into its private namespace by the launch files).
# Every rg_config field may be given by its name (see README.md); those not given keep the core's
# defaults (rg_config_init). dynamic_reconfigure (cfg/ReactiveGrasp.cfg) changes alpha_max_m_s,
# the gains, the speed caps and d_min_m / d_max_m at run time.

# Chain (robot_description is read from the global parameter of that name).
base_link: panda_link0
tip_link: panda_hand_tcp

# Acceleration and jerk limits per actuated joint (a URDF carries only position and velocity
# limits). Defaults: franka_limits.md (Franka Control Interface).
joint_limits:
  panda_joint1: {max_acceleration: 15.0, max_jerk: 7500.0}
  panda_joint2: {max_acceleration: 7.5, max_jerk: 3750.0}
  panda_joint3: {max_acceleration: 10.0, max_jerk: 5000.0}
  panda_joint4: {max_acceleration: 12.5, max_jerk: 6250.0}
  panda_joint5: {max_acceleration: 15.0, max_jerk: 7500.0}
  panda_joint6: {max_acceleration: 20.0, max_jerk: 10000.0}
  panda_joint7: {max_acceleration: 20.0, max_jerk: 10000.0}

# Topics and timing.
joint_state_topic: /joint_states
joint_state_timeout: 0.1          # [s] older joint state -> output ramps to zero
command_topic: /joint_group_velocity_controller/command
publish_stream_diagnostics: true  # ~stream: every sample with its index
planner_rate: 60.0                # [Hz] = 1 / rg_config.setpoint_period_s
tf_timeout: 0.05                  # [s] waiting for a target's / cloud's transform
autostart: true                   # track as soon as a target comes (else call ~start)
realtime_priority: 0              # > 0: SCHED_FIFO priority of the 1 kHz thread
max_catch_up: 10                  # samples emitted back to back after a late wake-up
marker_rate: 10.0                 # [Hz] EE-, EE+, blocked waypoint
map_marker_rate: 2.0              # [Hz] occupied voxels

# Core (rg_config) parameters; the rest keep their defaults.
alpha_max_m_s: 0.3
d_min_m: 0.05
d_max_m: 0.25
target_timeout_s: 0.5

# Obstacle map (OctoMap, base frame).
map:
  enabled: true
  resolution: 0.02        # [m]
  max_range: 3.0          # [m] sensor rays are clipped (and clear free space) at this range
  clearance_margin: 0.05  # [m] the neighbourhood search radius is d_max_m + this
  file: ""                # a .bt / .ot file to start from
  backend: octree         # octree: bounded neighbourhood search over occupied leaves;
                          # edt: DynamicEDT3D distance transform of the box below (faster
                          # queries, distances capped at the start-up d_max_m + clearance_margin)
  edt_min: [-0.5, -1.0, -0.3]
  edt_max: [1.2, 1.0, 1.3]

# Interaction area (§4.3): the speed scales down near an upright cylinder (static, or following
# the operator's hand on ~operator_hand).
interaction:
  enabled: false
  center: [0.5, 0.5, 0.0]   # base centre [m], base frame
  radius: 0.3
  height: 2.0
  slow_distance: 0.5        # scale 1 beyond this distance from the cylinder
  min_scale: 0.0            # scale at its boundary
  hand_timeout: 1.0         # [s] without a hand message the static cylinder (if enabled) applies
