# reactive_grasp_ros/JointVelocityController for a Franka cell (franka_ros' franka_control): load
# it into franka_control's controller_manager next to the franka_state_controller that
# franka_control.launch starts itself (README "On a Noetic machine with franka_ros"). The same file
# configures the controller in the simulated RobotHW (launch/sim_ros_control.launch), which is how
# CI loads and runs it. Any parameter of config/controller.yaml may be added by name.
reactive_grasp_controller:
  type: reactive_grasp_ros/JointVelocityController
  base_link: panda_link0
  tip_link: panda_hand_tcp
  joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  # The core's pick (pre-grasp, descent, closure, lift, retries). The controller publishes
  # ~gripper_command (launch/franka.launch hands it to franka_gripper_bridge: Move / Grasp
  # actions of franka_gripper) and reads the hand's state from the finger joints franka_gripper_node
  # publishes itself (each at width / 2), holding by the rule (README "The gripper").
  pick_enabled: true
  gripper:
    enabled: true
    state_source: joint_states
    joint_state_topic: /franka_gripper/joint_states
    finger_joint1: panda_finger_joint1
    finger_joint2: panda_finger_joint2
    # franka_gripper_node reads the hand at 10 Hz and republishes the last reading at 30 Hz: one
    # width comes in up to four messages 0.1 s apart plus the loops' lateness while the fingers
    # move, which the default (0.1 s) would read as a stall (test_gripper, franka_gripper's
    # cadence). 0.3 s spans three readings.
    stall_time: 0.3
  # The compliant closure of the pick: franka_state_controller's estimate of the external wrench,
  # K_F_ext_hat_K in panda_K (franka_state_controller publishes that frame on tf), is the force the
  # robot exerts on the environment (as libfranka's and franka_ros's maintainers state): sign -1 makes it
  # the force on the robot the core expects; the controller rotates it into base_link with tf.
  external_force:
    topic: /franka_state_controller/F_ext
    sign: -1
