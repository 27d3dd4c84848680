<?xml version="1.0"?>
<!-- The whole loop without a robot: the simulated Panda (velocity integration with a first-order
     lag, /joint_states, TF) with its Franka Hand (the node's ~gripper_command closes it; it stalls
     on the conveyor's 5 cm cube when the tool is within it), a conveyor target at 5 m/min, a
     camera frame for point clouds, the reactive grasp node and, optionally, RViz. pick_enabled
     false: the paper's behaviour (no pick phases, the hand stays open). -->
<launch>
  <arg name="urdf" default="$(find reactive_grasp_ros)/urdf/panda.urdf"/>
  <arg name="config" default="$(find reactive_grasp_ros)/config/controller.yaml"/>
  <arg name="rviz" default="false"/>
  <arg name="conveyor" default="true"/>
  <arg name="speed_m_min" default="5.0"/>
  <arg name="target_rate" default="30.0"/>
  <arg name="start_y" default="-0.45"/>
  <arg name="start_delay" default="1.0"/>
  <arg name="target_frame" default="conveyor"/>
  <arg name="lag" default="0.005"/>
  <arg name="command_topic" default="/joint_group_velocity_controller/command"/>
  <arg name="map_backend" default="octree"/>
  <arg name="pick_enabled" default="true"/>
  <arg name="external_force_topic" default="" doc="geometry_msgs/WrenchStamped on the tool (empty: none)"/>
  <arg name="external_force_sign" default="1" doc="+1: the force on the robot; -1: the force the robot exerts"/>
  <arg name="use_sim_time" default="false"
       doc="true: every node runs on the simulated robot's clock (sim_robot_node publishes /clock)"/>

  <!-- Set either way, so that a /use_sim_time left on the master by another simulation does not
       freeze the nodes waiting for a /clock nobody publishes. -->
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <param name="robot_description" textfile="$(arg urdf)"/>

  <node name="sim_robot" pkg="reactive_grasp_ros" type="sim_robot_node" output="screen" required="true">
    <param name="lag" value="$(arg lag)"/>
    <param name="command_topic" value="$(arg command_topic)"/>
  </node>

  <!-- The belt's frame: 0.55 m in front of the robot, its y along the robot's y. -->
  <node if="$(arg conveyor)" name="conveyor_target" pkg="reactive_grasp_ros" type="conveyor_target_node"
        output="screen">
    <param name="speed_m_min" value="$(arg speed_m_min)"/>
    <param name="rate" value="$(arg target_rate)"/>
    <param name="start_y" value="$(arg start_y)"/>
    <param name="start_delay" value="$(arg start_delay)"/>
    <param name="frame_id" value="$(arg target_frame)"/>
    <rosparam param="frame_xyz">[0.55, 0.0, 0.0]</rosparam>
    <rosparam param="frame_rpy">[0.0, 0.0, 0.0]</rosparam>
    <remap from="~target" to="/grasp_target"/>
  </node>

  <!-- A depth camera above the belt, looking down (clouds on /camera/depth/points). -->
  <node name="camera_frame" pkg="reactive_grasp_ros" type="static_frame_publisher">
    <param name="parent" value="panda_link0"/>
    <param name="child" value="camera_link"/>
    <rosparam param="xyz">[0.5, -0.1, 1.2]</rosparam>
    <rosparam param="rpy">[0.0, 1.5707963, 0.0]</rosparam>
  </node>

  <node name="reactive_grasp" pkg="reactive_grasp_ros" type="reactive_grasp_node" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="command_topic" value="$(arg command_topic)"/>
    <param name="map/backend" value="$(arg map_backend)"/>
    <param name="pick_enabled" value="$(arg pick_enabled)"/>
    <param name="external_force/topic" value="$(arg external_force_topic)"/>
    <param name="external_force/sign" value="$(arg external_force_sign)"/>
    <remap from="~target" to="/grasp_target"/>
    <remap from="~cloud" to="/camera/depth/points"/>
  </node>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz"
        args="-d $(find reactive_grasp_ros)/rviz/reactive_grasp.rviz"/>
</launch>
