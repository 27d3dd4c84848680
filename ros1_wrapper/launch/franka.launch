<?xml version="1.0"?>
<!-- The default for a robot: the ros_control plugin reactive_grasp_ros/JointVelocityController in
     franka_control's controller_manager, the real-time path (update() runs in franka_hw's 1 kHz
     loop: no topic, no lock, no allocation between the stream and the joints). Targets on
     /reactive_grasp_controller/target (remap target_topic), clouds on
     /reactive_grasp_controller/cloud. Needs franka_ros (not on the Debian CI machine: this file is
     not run there; config/franka_control.yaml is, by the rostest sim_ros_control).
     reactive_grasp.launch (the node and its 1 kHz command topic) is for a robot without
     ros_control only: ROS delivery jitter reaches the joints on that path (docs/PERFORMANCE.md). -->
<launch>
  <arg name="robot_ip"/>
  <arg name="load_gripper" default="true"/>
  <arg name="controller_config" default="$(find reactive_grasp_ros)/config/franka_control.yaml"/>
  <arg name="target_topic" default="/grasp_target"/>
  <arg name="cloud_topic" default="/camera/depth/points"/>
  <include file="$(find franka_control)/launch/franka_control.launch">
    <arg name="robot_ip" value="$(arg robot_ip)"/>
    <arg name="load_gripper" value="$(arg load_gripper)"/>
  </include>
  <rosparam command="load" file="$(arg controller_config)"/>
  <remap from="/reactive_grasp_controller/target" to="$(arg target_topic)"/>
  <remap from="/reactive_grasp_controller/cloud" to="$(arg cloud_topic)"/>
  <node name="reactive_grasp_spawner" pkg="controller_manager" type="spawner" args="reactive_grasp_controller"
        respawn="false" output="screen"/>
</launch>
