<?xml version="1.0"?>
<!-- launch/franka.launch against the emulated Panda (franka_emulator/, started before this: it must answer on
     robot_ip when franka_control_node connects): the grasp target from the emulator's perception, ROS time
     from the emulator's /clock, franka_control without a real-time kernel (realtime_config ignore). Used by
     scripts/franka_bench.sh (the measured rows of docs/RESULTS.md); the rostest franka_e2e adds its test.
     task_config: a YAML of controller parameters a task sets beyond config/franka_control.yaml (the
     emulator writes it: its option controller-config-out), loaded after it. -->
<launch>
  <arg name="robot_ip" default="127.0.0.1"/>
  <arg name="task_config" default=""/>
  <param name="/use_sim_time" value="true"/>
  <include file="$(find reactive_grasp_ros)/launch/franka.launch">
    <arg name="robot_ip" value="$(arg robot_ip)"/>
    <arg name="target_topic" value="/franka_emulator/target"/>
  </include>
  <param name="franka_control/realtime_config" value="ignore"/>
  <rosparam if="$(eval task_config != '')" command="load" file="$(arg task_config)"/>
</launch>
