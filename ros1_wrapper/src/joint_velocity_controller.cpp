#include "reactive_grasp_ros/joint_velocity_controller.h"

#include <chrono>
#include <cmath>
#include <exception>

#include <pluginlib/class_list_macros.hpp>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <std_msgs/Empty.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include "reactive_grasp_ros/Status.h"
#include "reactive_grasp_ros/pose_checks.h"
#include "reactive_grasp_ros/urdf_chain.h"

namespace rg = reactive_grasp;

namespace reactive_grasp_ros {

JointVelocityController::JointVelocityController() = default;

JointVelocityController::~JointVelocityController() {
  running_.store(false);
  if (planner_thread_.joinable()) planner_thread_.join();
}

bool JointVelocityController::init(hardware_interface::VelocityJointInterface* hw, ros::NodeHandle& root_nh,
                                   ros::NodeHandle& nh) {
  try {
    // The chain from the URDF, as reactive_grasp_node does.
    std::string urdf_xml, tip_link;
    if (!root_nh.getParam("robot_description", urdf_xml)) {
      ROS_ERROR("JointVelocityController: no robot_description parameter");
      return false;
    }
    nh.param<std::string>("base_link", base_link_, "panda_link0");
    nh.param<std::string>("tip_link", tip_link, "panda_hand_tcp");
    ExtraLimitsMap extra = franka_extra_limits();
    for (auto& kv : extra) {
      nh.param("joint_limits/" + kv.first + "/max_acceleration", kv.second.qdd_max, kv.second.qdd_max);
      nh.param("joint_limits/" + kv.first + "/max_jerk", kv.second.qddd_max, kv.second.qddd_max);
    }
    const Chain chain = walk_chain_string(urdf_xml, base_link_, tip_link, extra);
    model_ = std::make_unique<rg::Model>(rg::Model::from_joints(chain.joints));
    dof_ = model_->dof();

    // The hardware's joints, in the chain's order (or the order of ~joints if given).
    std::vector<std::string> names = chain.actuated_names;
    std::vector<std::string> configured;
    if (nh.getParam("joints", configured) && configured != names) {
      ROS_ERROR("JointVelocityController: ~joints must be the chain's actuated joints in order");
      return false;
    }
    for (const std::string& n : names) joints_.push_back(hw->getHandle(n));  // throws if unknown

    rg::Config config;
    double planner_rate = 60.0;
    nh.param("planner_rate", planner_rate, planner_rate);
    config.setpoint_period_s = 1.0 / planner_rate;
    nh.param("alpha_max_m_s", config.alpha_max_m_s, config.alpha_max_m_s);
    nh.param("d_min_m", config.d_min_m, config.d_min_m);
    nh.param("d_max_m", config.d_max_m, config.d_max_m);
    nh.param("target_timeout_s", config.target_timeout_s, config.target_timeout_s);
    controller_ = std::make_unique<rg::Controller>(*model_, config);
    controller_->set_base_frame_name(base_link_);
    config_ = controller_->config();

    double resolution = 0.02, margin = 0.05;
    nh.param("map/resolution", resolution, resolution);
    nh.param("map/clearance_margin", margin, margin);
    nh.param("map/max_range", max_range_m_, max_range_m_);
    clearance_radius_m_ = config_.d_max_m + margin;
    map_ = std::make_unique<ClearanceMap>(resolution);
    controller_->set_clearance([this](const double* p, std::size_t n, double* c) -> int {
      return map_->query(p, n, c, clearance_radius_m_);
    });

    // Two streams at rest at the current position: starting() takes one without allocating.
    std::array<double, RG_MAX_DOF> q{};
    for (std::size_t i = 0; i < dof_; ++i) q[i] = joints_[i].getPosition();
    for (StreamSlot& s : slots_) {
      s.stream = std::make_unique<RealtimeStream>(*model_, config_, rg::Span<const double>(q.data(), dof_));
      s.fresh.store(true);
    }

    t0_ = ros::Time::now();  // the controller's clock origin, before the callbacks can use it
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(10.0));
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
    target_sub_ = nh.subscribe("target", 20, &JointVelocityController::on_target, this);
    cloud_sub_ = nh.subscribe("cloud", 2, &JointVelocityController::on_cloud, this);
    status_pub_ = nh.advertise<Status>("status", 10);
    grasp_pub_ = nh.advertise<std_msgs::Empty>("grasp", 10);
    running_.store(true);
    planner_thread_ = std::thread(&JointVelocityController::planner_loop, this);
    ROS_INFO("JointVelocityController: %zu joints %s -> %s, planner %.0f Hz", dof_, base_link_.c_str(),
             tip_link.c_str(), planner_rate);
    return true;
  } catch (const std::exception& e) {
    ROS_ERROR("JointVelocityController: cannot initialise: %s", e.what());
    return false;
  }
}

void JointVelocityController::starting(const ros::Time&) {
  // Real-time thread: take a stream at rest (prepared by the planner thread), no allocation.
  for (int i = 0; i < 2; ++i) {
    if (i != active_.load() && slots_[i].fresh.load()) {
      slots_[i].fresh.store(false);
      active_.store(i);
      return;
    }
  }
  // None ready (a switch right after the previous one): keep the current stream.
}

void JointVelocityController::update(const ros::Time& time, const ros::Duration&) {
  Measured& m = measured_.write_buffer();
  m.stamp_s = time.toSec();
  m.tick = ++tick_;
  for (std::size_t i = 0; i < dof_; ++i) {
    m.q[i] = joints_[i].getPosition();
    m.qd[i] = joints_[i].getVelocity();
  }
  measured_.publish();
  const int a = active_.load(std::memory_order_acquire);
  if (a < 0) {
    for (auto& j : joints_) j.setCommand(0.0);
    return;
  }
  slots_[a].stream->tick(command_.data());
  for (std::size_t i = 0; i < dof_; ++i) joints_[i].setCommand(command_[i]);
}

void JointVelocityController::stopping(const ros::Time&) {}

void JointVelocityController::prepare_spare_stream(const double* q) {
  // Planner thread: re-create the slot that is neither active nor fresh (used and released).
  const int a = active_.load();
  for (int i = 0; i < 2; ++i) {
    if (i == a || slots_[i].fresh.load()) continue;
    slots_[i].stream = std::make_unique<RealtimeStream>(*model_, config_, rg::Span<const double>(q, dof_));
    slots_[i].fresh.store(true);
  }
}

void JointVelocityController::on_target(const geometry_msgs::PoseStamped::ConstPtr& msg) {
  const std::string bad = check_pose(msg->pose);
  if (!bad.empty() || msg->header.frame_id.empty()) {
    ROS_WARN_THROTTLE(1.0, "JointVelocityController: target rejected: %s",
                      bad.empty() ? "empty frame_id" : bad.c_str());
    return;
  }
  geometry_msgs::Pose base_pose = msg->pose;
  ros::Time stamp = msg->header.stamp.isZero() ? ros::Time::now() : msg->header.stamp;
  if (stamp > ros::Time::now()) stamp = ros::Time::now();
  if (msg->header.frame_id != base_link_) {
    try {
      const auto tf = tf_buffer_->lookupTransform(base_link_, msg->header.frame_id, stamp, ros::Duration(0.05));
      tf2::doTransform(msg->pose, base_pose, tf);
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(1.0, "JointVelocityController: target rejected: %s", e.what());
      return;
    }
  }
  rg::Pose goal;
  goal.position_m = {{base_pose.position.x, base_pose.position.y, base_pose.position.z}};
  const auto& o = base_pose.orientation;
  const double norm = std::sqrt(o.x * o.x + o.y * o.y + o.z * o.z + o.w * o.w);
  goal.quat_xyzw = {{o.x / norm, o.y / norm, o.z / norm, o.w / norm}};
  std::lock_guard<std::mutex> lock(controller_mutex_);
  const rg::Status s = controller_->try_set_target((stamp - t0_).toSec(), rg::base_frame, goal);
  if (!s.ok()) ROS_WARN_THROTTLE(1.0, "JointVelocityController: target rejected: %s", s.message());
}

void JointVelocityController::on_cloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  tf2::Transform base_T_sensor = tf2::Transform::getIdentity();
  if (msg->header.frame_id != base_link_) {
    try {
      const auto tf =
          tf_buffer_->lookupTransform(base_link_, msg->header.frame_id, msg->header.stamp, ros::Duration(0.05));
      tf2::fromMsg(tf.transform, base_T_sensor);
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(1.0, "JointVelocityController: cloud dropped: %s", e.what());
      return;
    }
  }
  std::vector<float> pts;
  pts.reserve(3 * static_cast<std::size_t>(msg->width) * msg->height);
  try {
    sensor_msgs::PointCloud2ConstIterator<float> x(*msg, "x"), y(*msg, "y"), z(*msg, "z");
    for (; x != x.end(); ++x, ++y, ++z) {
      const tf2::Vector3 p = base_T_sensor * tf2::Vector3(*x, *y, *z);
      pts.push_back(static_cast<float>(p.x()));
      pts.push_back(static_cast<float>(p.y()));
      pts.push_back(static_cast<float>(p.z()));
    }
  } catch (const std::exception& e) {
    ROS_WARN_THROTTLE(1.0, "JointVelocityController: cloud without float x/y/z dropped: %s", e.what());
    return;
  }
  const tf2::Vector3 o = base_T_sensor.getOrigin();
  const double origin[3] = {o.x(), o.y(), o.z()};
  map_->insert_cloud(pts.data(), pts.size() / 3, origin, max_range_m_);
}

void JointVelocityController::planner_loop() {
  using Clock = std::chrono::steady_clock;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config_.setpoint_period_s));
  auto next = Clock::now();
  Measured last{};
  auto last_fresh = Clock::now();
  bool stopped_for_state = false;
  rg::PlannerOutput out;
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
    RealtimeStream& stream = *slots_[a].stream;
    const double age = std::chrono::duration<double>(Clock::now() - last_fresh).count();
    if (age > measured_timeout_s_) {
      if (!stopped_for_state) stream.send_stop();
      stopped_for_state = true;
      continue;
    }
    stopped_for_state = false;
    rg::Status s;
    {
      std::lock_guard<std::mutex> lock(controller_mutex_);
      s = controller_->try_update((ros::Time::now() - t0_).toSec(), rg::Span<const double>(last.q.data(), dof_),
                                  rg::Span<const double>(last.qd.data(), dof_), out);
    }
    if (!s.ok()) {
      ROS_ERROR_THROTTLE(1.0, "JointVelocityController: rg_controller_update failed: %s", s.message());
      continue;  // the stream ramps down by itself if this persists
    }
    stream.send_setpoint(out.qd_setpoint_rad_s, last.q.data());
    if (out.grasp_event) grasp_pub_.publish(std_msgs::Empty());
    Status st;
    st.header.stamp = ros::Time::now();
    st.header.frame_id = base_link_;
    st.phase = static_cast<uint8_t>(out.phase);
    st.stop_reason = static_cast<uint8_t>(out.stop_reason);
    st.alpha = out.alpha_m_s;
    st.velocity_scale = out.velocity_scale;
    st.distance_to_target = std::isfinite(out.distance_to_target_m) ? out.distance_to_target_m : -1.0;
    st.blocked = out.blocked;
    st.blocked_waypoint.x = out.blocked_waypoint_m[0];
    st.blocked_waypoint.y = out.blocked_waypoint_m[1];
    st.blocked_waypoint.z = out.blocked_waypoint_m[2];
    st.flags = out.flags;
    st.tool_position.x = out.base_T_tool_position_m[0];
    st.tool_position.y = out.base_T_tool_position_m[1];
    st.tool_position.z = out.base_T_tool_position_m[2];
    st.joint_state_ok = true;
    st.stream_state = static_cast<uint8_t>(stream.state());
    st.stream_samples = stream.samples();
    status_pub_.publish(st);
    // Last: it may replace the stream `stream` refers to (if starting() switched away from it).
    prepare_spare_stream(last.q.data());
  }
}

}  // namespace reactive_grasp_ros

PLUGINLIB_EXPORT_CLASS(reactive_grasp_ros::JointVelocityController, controller_interface::ControllerBase)
