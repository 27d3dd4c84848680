<?xml version="1.0"?>
<!-- The default for a robot: the ros_control plugin reactive_grasp_ros/JointVelocityController in
     franka_control's controller_manager, the real-time path (update() runs in franka_hw's 1 kHz
     loop: no topic, no lock, no allocation between the stream and the joints). Targets on
     /reactive_grasp_controller/target (remap target_topic), clouds on
     /reactive_grasp_controller/cloud (cloud_topic).
     The pick (pick_enabled, default: with the hand, load_gripper): franka_control.launch starts
     franka_gripper_node (/franka_gripper: Move and Grasp actions, its finger joints on
     /franka_gripper/joint_states, which the controller reads: config/franka_control.yaml);
     franka_gripper_bridge here maps the controller's /reactive_grasp_controller/gripper_command to
     those actions. Without the hand the controller runs the paper's behaviour (pick_enabled false).
     The compliant closure's force: franka_control.launch's franka_state_controller publishes
     /franka_state_controller/F_ext (in panda_K, also on tf), which config/franka_control.yaml has
     the controller read with external_force/sign -1 (F_ext is the force the robot exerts).
     Needs franka_ros (not on the Debian CI machine: this file is not run there; the same
     configuration and wiring is, on the simulated RobotHW: sim_ros_control.launch, rostests
     sim_ros_control and sim_ros_control_pick).
     reactive_grasp.launch (the node and its 1 kHz command topic) is for a robot without
     ros_control only: ROS delivery jitter reaches the joints on that path (docs/PERFORMANCE.md). -->
<launch>
  <arg name="robot_ip"/>
  <arg name="load_gripper" default="true"/>
  <arg name="pick_enabled" default="$(arg load_gripper)"/>
  <arg name="controller_config" default="$(find reactive_grasp_ros)/config/franka_control.yaml"/>
  <arg name="target_topic" default="/grasp_target"/>
  <arg name="cloud_topic" default="/camera/depth/points"/>
  <!-- Before the include: a remap applies only to the nodes declared after it, and the controller
       subscribes from franka_control_node's process (declared in franka_control.launch). -->
  <remap from="/reactive_grasp_controller/target" to="$(arg target_topic)"/>
  <remap from="/reactive_grasp_controller/cloud" to="$(arg cloud_topic)"/>
  <include file="$(find franka_control)/launch/franka_control.launch">
    <arg name="robot_ip" value="$(arg robot_ip)"/>
    <arg name="load_gripper" value="$(arg load_gripper)"/>
  </include>
  <rosparam command="load" file="$(arg controller_config)"/>
  <param name="reactive_grasp_controller/pick_enabled" value="$(arg pick_enabled)"/>
  <node name="reactive_grasp_spawner" pkg="controller_manager" type="spawner" args="reactive_grasp_controller"
        respawn="false" output="screen"/>
  <node if="$(arg pick_enabled)" name="franka_gripper_bridge" pkg="reactive_grasp_ros" type="franka_gripper_bridge"
        output="screen">
    <param name="action_ns" value="/franka_gripper"/>
    <remap from="~gripper_command" to="/reactive_grasp_controller/gripper_command"/>
  </node>
</launch>
