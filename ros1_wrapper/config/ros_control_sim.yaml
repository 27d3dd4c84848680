# The plugin in the simulated RobotHW (launch/sim_ros_control.launch): every parameter of
# config/controller.yaml may be given here by name; the defaults are those of the node.
reactive_grasp_controller:
  type: reactive_grasp_ros/JointVelocityController
  base_link: panda_link0
  tip_link: panda_hand_tcp
