<?xml version="1.0"?>
<!-- Benchmark of the topic path (docs/PERFORMANCE.md): sim.launch (node, simulated robot,
     conveyor) and topic_jitter sampling the node's command topic at 1 kHz as a robot would; ends
     when topic_jitter has printed its figures (~duration s after a ~warmup). -->
<launch>
  <arg name="duration" default="20"/>
  <arg name="realtime_priority" default="0"/>
  <include file="$(find reactive_grasp_ros)/launch/sim.launch"/>
  <param name="/reactive_grasp/realtime_priority" value="$(arg realtime_priority)"/>
  <node name="topic_jitter" pkg="reactive_grasp_ros" type="topic_jitter" output="screen" required="true">
    <param name="duration" value="$(arg duration)"/>
    <param name="realtime_priority" value="$(arg realtime_priority)"/>
    <remap from="command" to="/joint_group_velocity_controller/command"/>
  </node>
</launch>
