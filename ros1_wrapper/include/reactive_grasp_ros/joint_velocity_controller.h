// reactive_grasp_ros/JointVelocityController: the reactive grasp controller as a ros_control
// plugin on a hardware_interface::VelocityJointInterface (franka_hw exposes one for the Panda).
//
// update() (the hardware's 1 kHz real-time loop) writes the measured joint state into a triple
// buffer for the planner and commands the joints with RealtimeStream::tick (the core's
// interpolator): no lock, no allocation, no ROS call. The planner runs in a non-real-time thread at
// the planner rate: rg_controller_update on the latest measured state, setpoints handed to the
// stream through its triple buffer, the status, grasp event and gripper command published from
// there. Targets (geometry_msgs/PoseStamped, any tf2 frame), point clouds (the OctoMap clearance),
// the operator's hand (geometry_msgs/PointStamped, the interaction area of §4.3), the gripper's
// state (the finger joints of a JointState topic, or GripperState) and the external force on the
// tool (geometry_msgs/WrenchStamped, external_force/topic; the planner hands it to the core) come
// in through the
// controller's node handle, on the controller_manager's spinner threads, never update()'s.
// Parameters, conversions, the tf fallback, the start/stop/abort state machine with its services,
// the planner cycle, ~status, the interaction area's speed scale and the gripper of the pick
// phases (~gripper_command out, its state to the core) and the external force are the package
// library's (parameters.h, conversions.h, grasp_session.h, status.h, interaction.h, gripper_link.h,
// force_link.h), shared with
// reactive_grasp_node: the two cannot drift.
//
// Switching: starting() activates a stream that the planner thread prepared beforehand (two
// RealtimeStream objects alternate, so the real-time thread never allocates) and restarts it at the
// measured joint positions and velocities (rg_interpolator_restart), so a joint that still moves is
// taken over at its velocity. stopping() cannot ramp (ros_control calls it once, then no update()):
// the hardware keeps the last command or stops by itself; stop with ~stop before switching
// (README "Switching").
//
// Built only where controller_interface, hardware_interface and pluginlib are found (Noetic with
// ros_control / franka_ros); the logic it relies on (RealtimeStream, TripleBuffer, ClearanceMap,
// the URDF walker) is built and tested everywhere.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <controller_interface/controller.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <hardware_interface/joint_command_interface.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#ifdef REACTIVE_GRASP_ROS_HAVE_FRANKA_HW
#include <controller_interface/multi_interface_controller.h>
#include <franka_hw/franka_state_interface.h>
#endif

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/conversions.h"
#include "reactive_grasp_ros/force_link.h"
#include "reactive_grasp_ros/grasp_session.h"
#include "reactive_grasp_ros/gripper_link.h"
#include "reactive_grasp_ros/interaction.h"
#include "reactive_grasp_ros/octomap_clearance.h"
#include "reactive_grasp_ros/parameters.h"
#include "reactive_grasp_ros/realtime_stream.h"
#include "reactive_grasp_ros/triple_buffer.h"

namespace reactive_grasp_ros {

// Built with franka_hw (franka_ros), the controller also takes franka_hw::FrankaStateInterface where
// the hardware offers it (optional: another RobotHW has only the velocity joints): update() then
// reads the robot's own external force estimate O_F_ext_hat_K and its error state at 1 kHz
// (README "On franka_hw").
#ifdef REACTIVE_GRASP_ROS_HAVE_FRANKA_HW
using JointVelocityControllerBase =
    controller_interface::MultiInterfaceController<hardware_interface::VelocityJointInterface,
                                                   franka_hw::FrankaStateInterface>;
#else
using JointVelocityControllerBase = controller_interface::Controller<hardware_interface::VelocityJointInterface>;
#endif

class JointVelocityController : public JointVelocityControllerBase {
 public:
  JointVelocityController();
  ~JointVelocityController() override;

#ifdef REACTIVE_GRASP_ROS_HAVE_FRANKA_HW
  bool init(hardware_interface::RobotHW* robot_hw, ros::NodeHandle& root_nh, ros::NodeHandle& controller_nh) override;
#else
  bool init(hardware_interface::VelocityJointInterface* hw, ros::NodeHandle& root_nh,
            ros::NodeHandle& controller_nh) override;
#endif
  void starting(const ros::Time& time) override;
  void update(const ros::Time& time, const ros::Duration& period) override;
  void stopping(const ros::Time& time) override;

 private:
  struct Measured {
    double stamp_s = 0.0;
    std::uint64_t tick = 0;
    std::array<double, RG_MAX_DOF> q{};
    std::array<double, RG_MAX_DOF> qd{};
    // From franka_hw's FrankaStateInterface (when the hardware has it).
    bool have_robot_state = false;
    std::array<double, 6> O_F_ext_hat_K{};  ///< the wrench the robot exerts, base frame, at K
    int robot_mode = -1;                    ///< franka::RobotMode
    bool robot_errors = false;              ///< franka::RobotState::current_errors has any flag
    // franka::Errors' flags (in franka::Error's order): the robot's errors now, and what stopped the
    // last motion (franka::Errors itself is not trivially copyable: it holds references to its flags).
    std::array<bool, 41> current_errors{};
    std::array<bool, 41> last_motion_errors{};
  };
  struct StreamSlot {
    std::unique_ptr<RealtimeStream> stream;
    std::atomic<bool> fresh{false};  ///< at rest, never ticked: starting() may take it
  };

  bool init_velocity(hardware_interface::VelocityJointInterface* hw, ros::NodeHandle& root_nh, ros::NodeHandle& nh);
  void planner_loop();
  /// The robot's state of a fresh sample: its force estimate to the session, its error to `joint`.
  void take_robot_state(const Measured& m, JointInput* joint);
  /// The robot's own state into ~status (robot_mode, its errors, the last motion's errors).
  static void fill_robot_state(const Measured& m, Status* status);
  void prepare_spare_stream(const double* q);
  void on_target(const geometry_msgs::PoseStamped::ConstPtr& msg);
  void on_cloud(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void on_hand(const geometry_msgs::PointStamped::ConstPtr& msg);

  std::vector<hardware_interface::JointHandle> joints_;
  std::size_t dof_ = 0;
  Parameters params_;
  std::unique_ptr<reactive_grasp::Model> model_;
  rg_config config_{};

  // Real-time side.
  std::array<StreamSlot, 2> slots_;
  std::atomic<int> active_{-1};
  std::atomic<bool> restart_refused_{false};  ///< starting() could not continue from the measured state
  TripleBuffer<Measured> measured_;
  std::uint64_t tick_ = 0;
  std::array<double, RG_MAX_DOF> command_{};
#ifdef REACTIVE_GRASP_ROS_HAVE_FRANKA_HW
  std::unique_ptr<franka_hw::FrankaStateHandle> robot_state_;  ///< null: the hardware has no FrankaStateInterface
#endif
  std::string robot_base_frame_;  ///< the robot's base frame O (<arm_id>_link0), with robot_state_
  bool robot_error_logged_ = false;

  // Non-real-time side.
  std::unique_ptr<GraspSession> session_;
  std::unique_ptr<ClearanceMap> map_;
  double clearance_radius_m_ = 0.3;
  std::unique_ptr<InteractionArea> interaction_;
  std::unique_ptr<GripperLink> gripper_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<FrameResolver> frames_;
  std::unique_ptr<ExternalForceLink> force_;  // after frames_ and session_: destroyed before them
  ros::Subscriber target_sub_, cloud_sub_, hand_sub_;
  ros::Publisher status_pub_, grasp_pub_;
  std::vector<ros::ServiceServer> services_;  // ~start, ~stop, ~abort, ~clear_target
  std::atomic<bool> running_{false};
  std::thread planner_thread_;
};

}  // namespace reactive_grasp_ros
