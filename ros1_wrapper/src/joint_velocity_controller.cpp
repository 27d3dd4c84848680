#include "reactive_grasp_ros/joint_velocity_controller.h"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>

#include <std_msgs/Empty.h>
#include <pluginlib/class_list_macros.hpp>

#include "reactive_grasp_ros/Status.h"
#include "reactive_grasp_ros/clearance_setup.h"
#include "reactive_grasp_ros/status.h"
#include "reactive_grasp_ros/urdf_chain.h"

namespace rg = reactive_grasp;

namespace reactive_grasp_ros {

#ifdef REACTIVE_GRASP_ROS_HAVE_FRANKA_HW
namespace {
// franka::Errors' flags as an array, without allocating: its public members are references to its
// array's elements in franka::Error's order, the first (joint_position_limits_violation) to element 0.
void copy_flags(const franka::Errors& e, std::array<bool, 41>* out) {
  const bool* flags = &e.joint_position_limits_violation;
  for (std::size_t i = 0; i < out->size(); ++i) (*out)[i] = flags[i];
}
}  // namespace

// The FrankaStateInterface is optional (allow_optional_interfaces): the plugin runs on any RobotHW
// with velocity joints.
JointVelocityController::JointVelocityController() : JointVelocityControllerBase(true) {}

bool JointVelocityController::init(hardware_interface::RobotHW* robot_hw, ros::NodeHandle& root_nh,
                                   ros::NodeHandle& nh) {
  auto* velocity = robot_hw->get<hardware_interface::VelocityJointInterface>();
  if (velocity == nullptr) {
    ROS_ERROR("JointVelocityController: the hardware has no VelocityJointInterface");
    return false;
  }
  auto* state = robot_hw->get<franka_hw::FrankaStateInterface>();
  if (state != nullptr) {
    // franka_hw names the handle <arm_id>_robot; the arm's joints are <arm_id>_joint1..7.
    std::vector<std::string> joints;
    nh.getParam("joints", joints);
    const std::string first = joints.empty() ? std::string("panda_joint1") : joints.front();
    const std::string arm_id = first.substr(0, first.rfind("_joint"));
    try {
      robot_state_ = std::make_unique<franka_hw::FrankaStateHandle>(state->getHandle(arm_id + "_robot"));
      robot_base_frame_ = arm_id + "_link0";
    } catch (const hardware_interface::HardwareInterfaceException& e) {
      ROS_ERROR("JointVelocityController: FrankaStateInterface without the handle %s_robot: %s", arm_id.c_str(),
                e.what());
      return false;
    }
  }
  return init_velocity(velocity, root_nh, nh);
}
#else
JointVelocityController::JointVelocityController() = default;

bool JointVelocityController::init(hardware_interface::VelocityJointInterface* hw, ros::NodeHandle& root_nh,
                                   ros::NodeHandle& nh) {
  return init_velocity(hw, root_nh, nh);
}
#endif

JointVelocityController::~JointVelocityController() {
  running_.store(false);
  if (planner_thread_.joinable()) planner_thread_.join();
}

bool JointVelocityController::init_velocity(hardware_interface::VelocityJointInterface* hw, ros::NodeHandle& root_nh,
                                            ros::NodeHandle& nh) {
  try {
    const ros::Time t0 = ros::Time::now();  // the controller's clock origin, before the callbacks can use it
    XmlRpc::XmlRpcValue ns;
    if (!nh.getParam(nh.getNamespace(), ns)) ns = XmlRpc::XmlRpcValue();
    params_ = load_parameters(ns, nh.getNamespace() + "/");
    for (const std::string& w : params_.warnings) ROS_WARN("JointVelocityController: %s", w.c_str());
    const WrapperParams& p = params_.wrapper;

    // The chain from the URDF, as reactive_grasp_node does.
    std::string urdf_xml;
    if (!root_nh.getParam(p.robot_description_param, urdf_xml)) {
      ROS_ERROR("JointVelocityController: no %s parameter (the URDF)", p.robot_description_param.c_str());
      return false;
    }
    const Chain chain = walk_chain_string(urdf_xml, p.base_link, p.tip_link, p.joint_limits);
    model_ = std::make_unique<rg::Model>(rg::Model::from_joints(chain.joints));
    dof_ = model_->dof();

    // The hardware's joints, in the chain's order (or the order of ~joints if given).
    const std::vector<std::string>& names = chain.actuated_names;
    std::vector<std::string> configured;
    if (nh.getParam("joints", configured) && configured != names) {
      ROS_ERROR("JointVelocityController: ~joints must be the chain's actuated joints in order");
      return false;
    }
    for (const std::string& n : names) joints_.push_back(hw->getHandle(n));  // throws if unknown

    rg::Controller controller(*model_, params_.core);
    controller.set_base_frame_name(p.base_link);
    session_ = std::make_unique<GraspSession>(std::move(controller), t0, p.autostart);
    config_ = session_->config();

    std::string log;
    map_ = make_clearance_map(p, config_.d_max_m, nh.getNamespace() + "/", &log);
    clearance_radius_m_ = config_.d_max_m + p.map_clearance_margin_m;
    if (p.map_enabled) {
      session_->set_clearance([this](const double* pts, std::size_t n, double* c) -> int {
        return map_->query(pts, n, c, clearance_radius_m_);
      });
    }

    interaction_ = std::make_unique<InteractionArea>(p);

    // The gripper of the pick phases: a configuration that cannot pick refuses the load (a
    // ParamError naming the parameter, caught below), as a bad core parameter does.
    gripper_ = std::make_unique<GripperLink>(p, config_, *session_, root_nh, nh, nh.getNamespace() + "/",
                                             "JointVelocityController");

    // Two streams at rest at the current position: starting() takes one without allocating.
    std::array<double, RG_MAX_DOF> q{};
    for (std::size_t i = 0; i < dof_; ++i) q[i] = joints_[i].getPosition();
    for (StreamSlot& s : slots_) {
      s.stream = std::make_unique<RealtimeStream>(*model_, config_, rg::Span<const double>(q.data(), dof_));
      s.fresh.store(true);
    }

    tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(10.0));
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
    frames_ = std::make_unique<FrameResolver>(*tf_buffer_, p.base_link, p.tf_timeout_s, p.tf_tolerance_s);
    std::string force_text;
    if (robot_base_frame_.empty()) {
      force_ = std::make_unique<ExternalForceLink>(p, *frames_, *session_, root_nh, "JointVelocityController");
      force_text = force_->description();
    } else {
      // On franka_hw the robot's own estimate comes with every state (1 kHz), not from the topic.
      WrapperParams no_topic = p;
      no_topic.external_force_topic.clear();
      force_ = std::make_unique<ExternalForceLink>(no_topic, *frames_, *session_, root_nh, "JointVelocityController");
      force_text = std::string("external force O_F_ext_hat_K from franka_hw's FrankaStateInterface (sign ") +
                   (p.external_force_sign > 0 ? "+1" : "-1") + ")";
    }
    target_sub_ = nh.subscribe("target", 20, &JointVelocityController::on_target, this);
    cloud_sub_ = nh.subscribe("cloud", 2, &JointVelocityController::on_cloud, this);
    hand_sub_ = nh.subscribe("operator_hand", 10, &JointVelocityController::on_hand, this);
    status_pub_ = nh.advertise<Status>("status", 10);
    grasp_pub_ = nh.advertise<std_msgs::Empty>("grasp", 10);
    services_ = advertise_session_services(nh, *session_);
    running_.store(true);
    planner_thread_ = std::thread(&JointVelocityController::planner_loop, this);
    ROS_INFO("JointVelocityController: %zu joints %s -> %s, planner %.0f Hz; %s; %s; %s", dof_, p.base_link.c_str(),
             p.tip_link.c_str(), 1.0 / config_.setpoint_period_s, log.c_str(), gripper_->description().c_str(),
             force_text.c_str());
    return true;
  } catch (const std::exception& e) {
    ROS_ERROR("JointVelocityController: cannot initialise: %s", e.what());
    return false;
  }
}

void JointVelocityController::starting(const ros::Time&) {
  // Real-time thread: take a stream prepared by the planner thread (no allocation) and restart it
  // at the measured joint state, so the first command continues from the velocity the joints have
  // (a velocity interface keeps the last command of the controller stopped before) instead of
  // dropping to zero in one cycle. No ready stream (a switch right after the previous one): the
  // current one is restarted.
  std::array<double, RG_MAX_DOF> q{}, qd{};
  for (std::size_t i = 0; i < dof_; ++i) {
    q[i] = joints_[i].getPosition();
    qd[i] = joints_[i].getVelocity();
  }
  int next = active_.load();
  for (int i = 0; i < 2; ++i) {
    if (i != next && slots_[i].fresh.load()) {
      slots_[i].fresh.store(false);
      next = i;
      break;
    }
  }
  if (next < 0) return;  // init() always prepares both; unreachable
  if (!slots_[next].stream->restart(q.data(), qd.data())) {
    // A measured state the stream refuses (non-finite, or beyond a velocity limit): start as
    // before, at rest; update() then commands the core's ramp from zero.
    restart_refused_.store(true);
  }
  active_.store(next);
}

void JointVelocityController::update(const ros::Time& time, const ros::Duration&) {
  Measured& m = measured_.write_buffer();
  m.stamp_s = time.toSec();
  m.tick = ++tick_;
  for (std::size_t i = 0; i < dof_; ++i) {
    m.q[i] = joints_[i].getPosition();
    m.qd[i] = joints_[i].getVelocity();
  }
#ifdef REACTIVE_GRASP_ROS_HAVE_FRANKA_HW
  if (robot_state_) {
    const franka::RobotState& s = robot_state_->getRobotState();
    m.have_robot_state = true;
    for (std::size_t i = 0; i < 6; ++i) m.O_F_ext_hat_K[i] = s.O_F_ext_hat_K[i];
    m.robot_mode = static_cast<int>(s.robot_mode);
    m.robot_errors = static_cast<bool>(s.current_errors);
    copy_flags(s.current_errors, &m.current_errors);
    copy_flags(s.last_motion_errors, &m.last_motion_errors);
  }
#endif
  measured_.publish();
  const int a = active_.load(std::memory_order_acquire);
  if (a < 0) {
    for (auto& j : joints_) j.setCommand(0.0);
    return;
  }
  slots_[a].stream->tick(command_.data());
  for (std::size_t i = 0; i < dof_; ++i) joints_[i].setCommand(command_[i]);
}

void JointVelocityController::stopping(const ros::Time&) {
  // ros_control calls stopping() once and update() never again, so no ramp can be commanded from
  // here: the hardware keeps the last command (VelocityJointInterface) or applies its own stop
  // (franka_hw: see README "Switching"). Stop smoothly first with ~stop and switch once ~status
  // reports the stream stopped; the next starting() continues from whatever velocity is measured.
}

void JointVelocityController::prepare_spare_stream(const double* q) {
  // Planner thread: re-create the slot that is neither active nor fresh (used and released).
  const int a = active_.load();
  for (int i = 0; i < 2; ++i) {
    if (i == a || slots_[i].fresh.load()) continue;
    slots_[i].stream = std::make_unique<RealtimeStream>(*model_, config_, rg::Span<const double>(q, dof_));
    slots_[i].fresh.store(true);
  }
}

void JointVelocityController::fill_robot_state(const Measured& m, Status* status) {
  status->robot_mode = static_cast<std::int8_t>(m.have_robot_state ? m.robot_mode : -1);
  static const char* const kModes[] = {
      "other", "idle", "move", "guiding", "reflex", "user stopped", "automatic error recovery"};
  status->robot_mode_name = m.robot_mode >= 0 && m.robot_mode < 7 ? kModes[m.robot_mode] : "";
#ifdef REACTIVE_GRASP_ROS_HAVE_FRANKA_HW
  if (m.have_robot_state) {
    status->robot_current_errors = std::string(franka::Errors(m.current_errors));
    status->robot_last_motion_errors = std::string(franka::Errors(m.last_motion_errors));
  }
#endif
}

void JointVelocityController::take_robot_state(const Measured& m, JointInput* joint) {
  // The robot's error (a reflex, a refused command stream, ...): libfranka has ended the motion and
  // franka_control waits for error_recovery; the planner holds (as for a stale joint state) until the
  // robot is clear, and starting() continues from the measured state when franka_control restarts.
  constexpr int kReflex = 4;  // franka::RobotMode::kReflex
  if (m.robot_errors || m.robot_mode == kReflex) {
    if (!robot_error_logged_) {
#ifdef REACTIVE_GRASP_ROS_HAVE_FRANKA_HW
      ROS_ERROR(
          "JointVelocityController: the robot reports an error (robot_mode %d, current errors %s, last motion "
          "errors %s): holding until error recovery",
          m.robot_mode, std::string(franka::Errors(m.current_errors)).c_str(),
          std::string(franka::Errors(m.last_motion_errors)).c_str());
#else
      ROS_ERROR("JointVelocityController: the robot reports an error (robot_mode %d): holding until error recovery",
                m.robot_mode);
#endif
      robot_error_logged_ = true;
    }
    if (joint->problem.empty()) joint->problem = "the robot reports an error (franka_control's error_recovery)";
  } else if (robot_error_logged_) {
    ROS_INFO("JointVelocityController: the robot's error is cleared");
    robot_error_logged_ = false;
  }
  // O_F_ext_hat_K: the wrench the robot exerts, in its base frame O, at 1 kHz; the session takes the
  // force on the robot in base_link (external_force/sign, -1 for franka_ros, as for the topic).
  ForceInBase f;
  f.stamp = ros::Time(m.stamp_s);
  const double sign = static_cast<double>(params_.wrapper.external_force_sign);
  tf2::Vector3 v(m.O_F_ext_hat_K[0] * sign, m.O_F_ext_hat_K[1] * sign, m.O_F_ext_hat_K[2] * sign);
  if (!std::isfinite(v.x()) || !std::isfinite(v.y()) || !std::isfinite(v.z())) {
    f.error = "O_F_ext_hat_K is not finite";
  } else {
    tf2::Transform base_T_O;
    if (frames_->lookup(robot_base_frame_, f.stamp, &base_T_O, &f.error)) {
      v = base_T_O.getBasis() * v;
      f.base_force_n = {{v.x(), v.y(), v.z()}};
      f.ok = true;
    }
  }
  const std::string dropped = session_->set_external_force(f);
  if (!dropped.empty()) ROS_WARN_THROTTLE(1.0, "JointVelocityController: external force dropped: %s", dropped.c_str());
}

void JointVelocityController::on_target(const geometry_msgs::PoseStamped::ConstPtr& msg) {
  const std::string refused = session_->set_target(target_in_base(*msg, *frames_, ros::Time::now()));
  if (!refused.empty()) ROS_WARN_THROTTLE(1.0, "JointVelocityController: target rejected: %s", refused.c_str());
}

void JointVelocityController::on_cloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  if (!params_.wrapper.map_enabled) return;
  const CloudInBase cloud = cloud_in_base(*msg, *frames_);
  if (!cloud.ok) {
    ROS_WARN_THROTTLE(1.0, "JointVelocityController: cloud dropped: %s", cloud.error.c_str());
    return;
  }
  map_->insert_cloud(cloud.points_xyz_m.data(), cloud.points_xyz_m.size() / 3, cloud.sensor_origin_m.data(),
                     params_.wrapper.map_max_range_m);
}

void JointVelocityController::on_hand(const geometry_msgs::PointStamped::ConstPtr& msg) {
  const std::string error = interaction_->on_hand_message(*msg, *frames_, std::chrono::steady_clock::now());
  if (!error.empty()) ROS_WARN_THROTTLE(1.0, "JointVelocityController: operator hand dropped: %s", error.c_str());
}

void JointVelocityController::planner_loop() {
  using Clock = std::chrono::steady_clock;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config_.setpoint_period_s));
  auto next = Clock::now();
  Measured last{};
  auto last_fresh = Clock::now();
  rg::PlannerOutput out;
  std::array<double, 3> tool{{0.0, 0.0, 0.0}};  // the tool of the last planned cycle (base frame)
  bool have_tool = false;
  while (running_.load()) {
    next += period;
    std::this_thread::sleep_until(next);
    if (Clock::now() - next > 5 * period) next = Clock::now();
    if (measured_.update()) {
      last = measured_.read_buffer();
      last_fresh = Clock::now();
    }
    const int a = active_.load();
    if (last.tick == 0 || a < 0) {  // update() not running yet / controller not started
      if (last.tick != 0) prepare_spare_stream(last.q.data());
      continue;
    }
    JointInput joint;
    joint.q_rad = last.q.data();
    joint.qd_rad_s = last.qd.data();
    joint.problem = joint_state_age_problem(std::chrono::duration<double>(Clock::now() - last_fresh).count(),
                                            params_.wrapper.joint_state_timeout_s);
    if (last.have_robot_state) take_robot_state(last, &joint);
    Status status;
    status.header.stamp = ros::Time::now();
    status.header.frame_id = params_.wrapper.base_link;
    // The interaction area's scale (§4.3) at the last planned tool position, as the node applies it.
    double scale = 1.0;
    if (have_tool) {
      std::string error;
      scale = interaction_->speed_scale(tool, Clock::now(), &error);
      if (!error.empty()) ROS_WARN_THROTTLE(5.0, "JointVelocityController: interaction speed scale: %s", error.c_str());
    }
    const GraspSession::Cycle c =
        session_->cycle(session_->controller_time(ros::Time::now()), joint, scale, *slots_[a].stream, 0, status, out);
    if (joint.problem.empty() && status.planner_ok) {
      tool = {{out.base_T_tool_position_m[0], out.base_T_tool_position_m[1], out.base_T_tool_position_m[2]}};
      have_tool = c.planned;
    }
    if (restart_refused_.exchange(false)) {
      ROS_WARN(
          "JointVelocityController: started from rest: the measured joint state was not finite or beyond a "
          "velocity limit");
    }
    if (!status.planner_ok) {
      ROS_ERROR_THROTTLE(1.0, "JointVelocityController: %s", status.stop_reason_text.c_str());
    }
    if (c.planned) gripper_->on_planner_output(out);
    if (c.grasp_event) grasp_pub_.publish(std_msgs::Empty());
    fill_map(params_.wrapper.map_enabled ? map_.get() : nullptr, status);
    fill_robot_state(last, &status);
    status_pub_.publish(status);
    // Last: it may replace the stream the cycle used (if starting() switched away from it).
    prepare_spare_stream(last.q.data());
  }
}

}  // namespace reactive_grasp_ros

PLUGINLIB_EXPORT_CLASS(reactive_grasp_ros::JointVelocityController, controller_interface::ControllerBase)
