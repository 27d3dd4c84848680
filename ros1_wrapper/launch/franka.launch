<?xml version="1.0"?>
<!-- The default for a robot: the ros_control plugin reactive_grasp_ros/JointVelocityController in
     franka_control's controller_manager, the real-time path (update() runs in franka_hw's 1 kHz
     loop: no topic, no lock, no allocation between the stream and the joints). Targets on
     /reactive_grasp_controller/target (remap target_topic), clouds on
     /reactive_grasp_controller/cloud (cloud_topic).
     The pick (pick_enabled, default: with the hand, load_gripper): franka_control.launch starts
     franka_gripper_node (/franka_gripper: Move and Grasp actions, its finger joints on
     /franka_gripper/joint_states); franka_gripper_bridge here maps the controller's
     /reactive_grasp_controller/gripper_command to those actions and reports the hand back on the
     controller's ~gripper_state (gripper/state_source topic, set here): holding is the Grasp action's
     result (libfranka's epsilon rule: the fingers stopped within width -epsilon_inner/+epsilon_outer)
     while the width stays in that band.
     The compliant closure's force: built with franka_hw, the plugin reads franka_hw's
     FrankaStateInterface in update(), O_F_ext_hat_K at 1 kHz (the force the robot exerts, base frame:
     config/franka_control.yaml's external_force/sign -1), and the robot's error state; built without
     it, /franka_state_controller/F_ext (30 Hz, in panda_K) as config/franka_control.yaml names it.
     Needs franka_ros: run end to end in CI against the emulated Panda (franka_emulator/, rostest
     franka_e2e: scripts/franka_test.sh), the only change being robot_ip and franka_control's
     realtime_config (ignore: no real-time kernel there).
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
  <!-- The hand's state from the bridge (the Grasp action's result), not the bare finger joints. -->
  <param if="$(arg pick_enabled)" name="reactive_grasp_controller/gripper/state_source" value="topic"/>
  <node name="reactive_grasp_spawner" pkg="controller_manager" type="spawner" args="reactive_grasp_controller"
        respawn="false" output="screen"/>
  <node if="$(arg pick_enabled)" name="franka_gripper_bridge" pkg="reactive_grasp_ros" type="franka_gripper_bridge"
        output="screen">
    <param name="action_ns" value="/franka_gripper"/>
    <remap from="~gripper_command" to="/reactive_grasp_controller/gripper_command"/>
    <remap from="~gripper_state" to="/reactive_grasp_controller/gripper_state"/>
  </node>
</launch>
