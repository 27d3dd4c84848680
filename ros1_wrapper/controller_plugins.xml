<library path="lib/libreactive_grasp_ros_plugins">
  <class name="reactive_grasp_ros/JointVelocityController" type="reactive_grasp_ros::JointVelocityController"
         base_class_type="controller_interface::ControllerBase">
    <description>
      The reactive grasp controller inside ros_control: the 1 kHz interpolator runs in update()
      on a VelocityJointInterface, the planner in a non-real-time thread.
    </description>
  </class>
</library>
