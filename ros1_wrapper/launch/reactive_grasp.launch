<?xml version="1.0"?>
<!-- The reactive grasp node alone, for a real cell WITHOUT ros_control: robot_description,
     /joint_states and the velocity controller come from the robot's own launch. Its 1 kHz command
     topic is not real time (ROS delivery jitter reaches the joints, docs/PERFORMANCE.md): on a
     Franka use franka.launch (the ros_control plugin), the default for a robot. With
     franka_gripper_bridge:=true (where the package built it: franka_gripper found) the bridge maps
     ~gripper_command to franka_gripper's Move/Grasp actions and the node takes the gripper's state
     (holding from the grasp result) from it; otherwise the node reads the finger joints of
     /joint_states and judges holding by its rule (README "The gripper"). command_mode:=trajectory
     sends timestamped trajectories to a joint_trajectory_controller on command_topic instead
     (README "The command path"): delivery delays up to trajectory/lead reach no joint. -->
<launch>
  <arg name="config" default="$(find reactive_grasp_ros)/config/controller.yaml"/>
  <arg name="command_topic" default="/joint_group_velocity_controller/command"/>
  <arg name="command_mode" default="velocity" doc="velocity | trajectory"/>
  <arg name="target_topic" default="/grasp_target"/>
  <arg name="cloud_topic" default="/camera/depth/points"/>
  <arg name="franka_gripper_bridge" default="false"/>
  <node name="reactive_grasp" pkg="reactive_grasp_ros" type="reactive_grasp_node" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="command_topic" value="$(arg command_topic)"/>
    <param name="command_mode" value="$(arg command_mode)"/>
    <param if="$(arg franka_gripper_bridge)" name="gripper/state_source" value="topic"/>
    <remap from="~target" to="$(arg target_topic)"/>
    <remap from="~cloud" to="$(arg cloud_topic)"/>
    <remap from="~gripper_state" to="/franka_gripper_bridge/gripper_state"/>
  </node>
  <node if="$(arg franka_gripper_bridge)" name="franka_gripper_bridge" pkg="reactive_grasp_ros"
        type="franka_gripper_bridge" output="screen">
    <remap from="~gripper_command" to="/reactive_grasp/gripper_command"/>
  </node>
</launch>
