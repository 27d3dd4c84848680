<?xml version="1.0"?>
<!-- The reactive grasp node alone, for a real cell WITHOUT ros_control: robot_description,
     /joint_states and the velocity controller come from the robot's own launch. Its 1 kHz command
     topic is not real time (ROS delivery jitter reaches the joints, docs/PERFORMANCE.md): on a
     Franka use franka.launch (the ros_control plugin), the default for a robot. -->
<launch>
  <arg name="config" default="$(find reactive_grasp_ros)/config/controller.yaml"/>
  <arg name="command_topic" default="/joint_group_velocity_controller/command"/>
  <arg name="target_topic" default="/grasp_target"/>
  <arg name="cloud_topic" default="/camera/depth/points"/>
  <node name="reactive_grasp" pkg="reactive_grasp_ros" type="reactive_grasp_node" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="command_topic" value="$(arg command_topic)"/>
    <remap from="~target" to="$(arg target_topic)"/>
    <remap from="~cloud" to="$(arg cloud_topic)"/>
  </node>
</launch>
