<?xml version="1.0"?>
<!-- The plugin path without a robot: the simulated Panda as a ros_control RobotHW (sim_hw_node:
     joint states + VelocityJointInterface, the first-order model of sim_robot_node, a
     controller_manager at 1 kHz) and the conveyor target on /reactive_grasp_controller/target.
     The simulated Franka Hand is wired as franka.launch wires the real one: it takes the
     controller's ~gripper_command (franka_gripper_bridge's place) and publishes its finger joints
     on /franka_gripper/joint_states as franka_gripper_node does, which config/franka_control.yaml
     reads; its object is the conveyor's. pick_enabled (default true, as franka_control.yaml): the
     core's pick; false: the paper's behaviour. With spawn:=true the controller is loaded and
     started at once; otherwise use controller_manager's services (the rostests do). With
     use_sim_time:=true every node runs on sim_hw_node's clock (it publishes /clock, the time its
     controller_manager's cycles have). -->
<launch>
  <arg name="urdf" doc="path of the Panda URDF (panda.urdf)"/>
  <arg name="controller_config" default="$(find reactive_grasp_ros)/config/franka_control.yaml"/>
  <arg name="spawn" default="true"/>
  <arg name="pick_enabled" default="true"/>
  <arg name="speed_m_min" default="5.0"/>
  <arg name="start_delay" default="1.0"/>
  <arg name="lag" default="0.005"/>
  <arg name="use_sim_time" default="false"
       doc="true: every node runs on the simulated robot's clock (sim_hw_node publishes /clock)"/>

  <!-- Set either way, so that a /use_sim_time left on the master by another simulation does not
       freeze the nodes waiting for a /clock nobody publishes. -->
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>

  <param name="robot_description" textfile="$(arg urdf)"/>
  <rosparam command="load" file="$(arg controller_config)"/>
  <param name="reactive_grasp_controller/pick_enabled" value="$(arg pick_enabled)"/>

  <node name="sim_hw" pkg="reactive_grasp_ros" type="sim_hw_node" output="screen" required="true">
    <param name="lag" value="$(arg lag)"/>
    <param name="gripper_command_topic" value="/reactive_grasp_controller/gripper_command"/>
    <param name="object_topic" value="/reactive_grasp_controller/target"/>
    <param name="hand_joint_states_topic" value="/franka_gripper/joint_states"/>
  </node>

  <node name="conveyor_target" pkg="reactive_grasp_ros" type="conveyor_target_node" output="screen">
    <param name="speed_m_min" value="$(arg speed_m_min)"/>
    <param name="start_delay" value="$(arg start_delay)"/>
    <param name="frame_id" value="conveyor"/>
    <rosparam param="frame_xyz">[0.55, 0.0, 0.0]</rosparam>
    <rosparam param="frame_rpy">[0.0, 0.0, 0.0]</rosparam>
    <remap from="~target" to="/reactive_grasp_controller/target"/>
  </node>

  <node if="$(arg spawn)" name="spawner" pkg="controller_manager" type="spawner" output="screen"
        args="reactive_grasp_controller"/>
</launch>
