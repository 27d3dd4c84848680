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
  # The plugin has no gripper interface (README "Not done"): the paper's behaviour, ending at the
  # grasp event. The pick phases run through reactive_grasp_node (its ~gripper_command).
  pick_enabled: false
