<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>reactive_grasp_ros</name>
  <version>0.1.0</version>
  <description>
    ROS 1 wrapper of the reactive_grasp core: a roscpp node (URDF chain, joint states, tf2 targets,
    an OctoMap built from point clouds for the clearance query, a 1 kHz joint-velocity stream),
    a simulation loop (robot with a first-order lag, conveyor target) and, where ros_control is
    installed, the controller plugin reactive_grasp_ros/JointVelocityController.
  </description>
  <maintainer email="dev@reactive-grasp.invalid">reactive_grasp developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>std_srvs</depend>
  <depend>trajectory_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>urdf</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>octomap</depend>
  <depend>dynamic_edt_3d</depend>
  <!-- The ~pick action (action/Pick.action). -->
  <depend>actionlib_msgs</depend>
  <!-- ros_control: declared unconditionally, so that catkin orders them before this package in
       every ROS 1 workspace that builds them (ROS_DISTRO is unset on Debian at build time, where a
       condition on it dropped them). A workspace without them still builds: the build tools only
       order the packages they have, and CMakeLists.txt builds the plugin only where all three are
       found. -->
  <depend>pluginlib</depend>
  <depend>controller_interface</depend>
  <depend>hardware_interface</depend>
  <!-- actionlib: the ~pick action server (and franka_gripper_bridge's clients). franka_gripper
       (franka_ros): declared for ordering, as above; franka_gripper_bridge is built only where it is
       found (it is not packaged in Debian). -->
  <depend>actionlib</depend>
  <depend>franka_gripper</depend>
  <!-- control_msgs: declared for ordering too; where found, the gripper command is also published
       as control_msgs/GripperCommand. -->
  <depend>control_msgs</depend>

  <!-- The trajectory command path's rostest runs a real joint_trajectory_controller. -->
  <test_depend>joint_trajectory_controller</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>

  <export>
    <controller_interface plugin="${prefix}/controller_plugins.xml"/>
  </export>
</package>
