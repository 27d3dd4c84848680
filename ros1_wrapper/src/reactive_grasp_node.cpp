// reactive_grasp_node: the ROS 1 front end of the reactive_grasp core. It stays thin: every
// decision about motion is the core's (rg_controller_update, rg_interpolator_*); the node only
// converts messages, keeps the obstacle map and moves data between threads.
//
// Threads:
//   - ROS callbacks (AsyncSpinner): joint states, targets (tf2), point clouds (OctoMap), the
//     operator's hand, services, dynamic_reconfigure;
//   - the planner (rg_config.setpoint_period_s, 60 Hz): rg_controller_update with the latest
//     joint state, the clearance query answered from the map, status and markers;
//   - the stream (rg_config.sample_period_s, 1 kHz): RealtimeStream::tick (the interpolator),
//     then the command topic. The planner hands its setpoints to the stream through a lock-free
//     triple buffer (std::atomic only); the stream takes no lock of the node's.
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <atomic>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <std_msgs/Empty.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/Trigger.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <urdf/model.h>
#include <visualization_msgs/MarkerArray.h>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/ReactiveGraspConfig.h"
#include "reactive_grasp_ros/Status.h"
#include "reactive_grasp_ros/StreamSample.h"
#include "reactive_grasp_ros/joint_state_mapper.h"
#include "reactive_grasp_ros/octomap_clearance.h"
#include "reactive_grasp_ros/pose_checks.h"
#include "reactive_grasp_ros/realtime_stream.h"
#include "reactive_grasp_ros/urdf_chain.h"

namespace rg = reactive_grasp;
using reactive_grasp_ros::Status;

namespace reactive_grasp_ros {
namespace {

using SteadyClock = std::chrono::steady_clock;

/// A start-up failure: the node logs it and exits non-zero.
struct StartupError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The double fields of rg_config that may be set from parameters of the same name.
struct ConfigField {
  const char* name;
  double rg_config::*member;
};
const ConfigField kConfigFields[] = {
    {"rise_fraction", &rg_config::rise_fraction},
    {"limit_margin", &rg_config::limit_margin},
    {"position_margin_rad", &rg_config::position_margin_rad},
    {"stale_after_s", &rg_config::stale_after_s},
    {"waypoint_spacing_m", &rg_config::waypoint_spacing_m},
    {"reanchor_distance_m", &rg_config::reanchor_distance_m},
    {"trace_gain_per_s", &rg_config::trace_gain_per_s},
    {"orientation_gain_per_s", &rg_config::orientation_gain_per_s},
    {"orientation_ki_per_s2", &rg_config::orientation_ki_per_s2},
    {"alpha_max_m_s", &rg_config::alpha_max_m_s},
    {"alpha_kp_per_s", &rg_config::alpha_kp_per_s},
    {"alpha_ki_per_s2", &rg_config::alpha_ki_per_s2},
    {"alpha_integral_zone_m", &rg_config::alpha_integral_zone_m},
    {"terminal_distance_m", &rg_config::terminal_distance_m},
    {"linear_speed_max_m_s", &rg_config::linear_speed_max_m_s},
    {"angular_speed_max_rad_s", &rg_config::angular_speed_max_rad_s},
    {"d_min_m", &rg_config::d_min_m},
    {"d_max_m", &rg_config::d_max_m},
    {"manipulability_threshold", &rg_config::manipulability_threshold},
    {"damping_max", &rg_config::damping_max},
    {"nullspace_gain_per_s", &rg_config::nullspace_gain_per_s},
    {"posture_gain_per_s", &rg_config::posture_gain_per_s},
    {"grasp_position_tolerance_m", &rg_config::grasp_position_tolerance_m},
    {"grasp_orientation_tolerance_rad", &rg_config::grasp_orientation_tolerance_rad},
    {"grasp_velocity_tolerance_m_s", &rg_config::grasp_velocity_tolerance_m_s},
    {"target_timeout_s", &rg_config::target_timeout_s},
    {"virtual_orientation_blend_m", &rg_config::virtual_orientation_blend_m},
    {"target_velocity_filter_s", &rg_config::target_velocity_filter_s},
    {"target_filter_s", &rg_config::target_filter_s},
    {"target_prediction_max_s", &rg_config::target_prediction_max_s},
};

const char* phase_name(rg_phase p) {
  switch (p) {
    case RG_PHASE_IDLE: return "idle";
    case RG_PHASE_APPROACHING: return "approaching";
    case RG_PHASE_GRASP_READY: return "grasp_ready";
    case RG_PHASE_STOPPING: return "stopping";
  }
  return "unknown";
}

std::string core_stop_text(const rg_planner_output& out) {
  char buf[192];
  switch (out.stop_reason) {
    case RG_STOP_NONE: return "";
    case RG_STOP_NO_TARGET: return "no target received yet";
    case RG_STOP_TARGET_STALE: return "target older than target_timeout_s";
    case RG_STOP_OBSTACLE_ON_PATH:
      std::snprintf(buf, sizeof buf, "obstacle on the path: waypoint (%.3f, %.3f, %.3f) blocked %.3f m ahead",
                    out.blocked_waypoint_m[0], out.blocked_waypoint_m[1], out.blocked_waypoint_m[2],
                    out.distance_to_blocked_m);
      return buf;
    case RG_STOP_CLEARANCE_QUERY_FAILED: return "clearance query failed";
    case RG_STOP_REQUESTED: return "stop requested";
  }
  return "unknown stop reason";
}

double finite_or(double v, double fallback) { return std::isfinite(v) ? v : fallback; }

geometry_msgs::Point point(const double* p) {
  geometry_msgs::Point m;
  m.x = p[0];
  m.y = p[1];
  m.z = p[2];
  return m;
}

void add_ns(timespec& t, long ns) {
  t.tv_nsec += ns;
  while (t.tv_nsec >= 1000000000L) {
    t.tv_nsec -= 1000000000L;
    ++t.tv_sec;
  }
}
long long diff_ns(const timespec& a, const timespec& b) {  // a - b
  return (static_cast<long long>(a.tv_sec) - b.tv_sec) * 1000000000LL + (a.tv_nsec - b.tv_nsec);
}

class ReactiveGraspNode {
 public:
  ReactiveGraspNode() : nh_(), pnh_("~"), tf_buffer_(ros::Duration(10.0)), tf_listener_(tf_buffer_) {}

  ~ReactiveGraspNode() { shutdown(); }

  /// Reads the parameters and the URDF, makes the core's objects. Throws StartupError.
  void init() {
    t0_ = ros::Time::now();  // the controller's clock origin, before any callback can use it
    pnh_.param<std::string>("base_link", base_link_, "panda_link0");
    pnh_.param<std::string>("tip_link", tip_link_, "panda_hand_tcp");
    std::string description_param;
    pnh_.param<std::string>("robot_description_param", description_param, "robot_description");
    std::string urdf_xml;
    if (!nh_.getParam(description_param, urdf_xml)) {
      throw StartupError("parameter '" + nh_.resolveName(description_param) + "' (the URDF) is not set");
    }

    // URDF -> joint array -> model.
    ExtraLimitsMap extra = franka_extra_limits();
    XmlRpc::XmlRpcValue limits;
    if (pnh_.getParam("joint_limits", limits)) {
      if (limits.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
        throw StartupError("~joint_limits must be a map joint -> {max_acceleration, max_jerk}");
      }
      for (auto& kv : limits) {
        const std::string base = "joint_limits/" + kv.first;
        ExtraLimits e = extra.count(kv.first) ? extra[kv.first] : ExtraLimits{};
        pnh_.param(base + "/max_acceleration", e.qdd_max, e.qdd_max);
        pnh_.param(base + "/max_jerk", e.qddd_max, e.qddd_max);
        extra[kv.first] = e;
      }
    }
    Chain chain;
    try {
      chain = walk_chain_string(urdf_xml, base_link_, tip_link_, extra);
    } catch (const ChainError& e) {
      throw StartupError(e.what());
    }
    auto model = rg::Model::try_from_joints(chain.joints);
    if (!model) {
      const char* why = rg_last_error();
      throw StartupError(std::string("the chain ") + base_link_ + " -> " + tip_link_ +
                         " is not a model the core supports: " + (why != nullptr && why[0] ? why : model.message()));
    }
    model_ = std::make_unique<rg::Model>(std::move(model).value());
    dof_ = model_->dof();
    joint_names_ = chain.actuated_names;
    mapper_ = std::make_unique<JointStateMapper>(joint_names_);
    std::string names;
    for (const auto& n : joint_names_) names += (names.empty() ? "" : ", ") + n;
    ROS_INFO("reactive_grasp: chain %s -> %s, %zu actuated joints (%s)", base_link_.c_str(), tip_link_.c_str(),
             dof_, names.c_str());

    // Core configuration from parameters.
    double planner_rate = 60.0;
    pnh_.param("planner_rate", planner_rate, planner_rate);
    if (!(planner_rate >= 1.0 && planner_rate <= 1000.0)) throw StartupError("~planner_rate must be in [1, 1000] Hz");
    config_.setpoint_period_s = 1.0 / planner_rate;
    for (const ConfigField& f : kConfigFields) pnh_.param(f.name, config_.*(f.member), config_.*(f.member));
    pnh_.param("virtual_orientation", config_.virtual_orientation, config_.virtual_orientation);
    int window = static_cast<int>(config_.window_half_size), degree = static_cast<int>(config_.polynomial_degree);
    pnh_.param("window_half_size", window, window);
    pnh_.param("polynomial_degree", degree, degree);
    config_.window_half_size = static_cast<std::size_t>(std::max(window, 0));
    config_.polynomial_degree = static_cast<std::size_t>(std::max(degree, 0));
    auto controller = rg::Controller::create(*model_, &config_);
    if (!controller) throw StartupError("invalid controller configuration: " + explain_config_error(controller.message()));
    controller_ = std::make_unique<rg::Controller>(std::move(controller).value());
    controller_->set_base_frame_name(base_link_);
    // The core validated the configuration: read it back (it is what the stream will use).
    config_ = controller_->config();
    config_d_max_.store(config_.d_max_m);

    // Node parameters.
    pnh_.param("joint_state_timeout", joint_state_timeout_s_, 0.1);
    pnh_.param("tf_timeout", tf_timeout_s_, 0.05);
    pnh_.param("autostart", started_flag_, true);
    started_.store(started_flag_);
    pnh_.param("publish_stream_diagnostics", publish_diagnostics_, true);
    pnh_.param("max_catch_up", max_catch_up_, 10);
    pnh_.param("realtime_priority", realtime_priority_, 0);
    pnh_.param("marker_rate", marker_rate_, 10.0);
    pnh_.param("map_marker_rate", map_marker_rate_, 2.0);
    std::string command_topic;
    pnh_.param<std::string>("command_topic", command_topic, "/joint_group_velocity_controller/command");
    std::string joint_state_topic;
    pnh_.param<std::string>("joint_state_topic", joint_state_topic, "/joint_states");

    // Obstacle map.
    double resolution = 0.02;
    pnh_.param("map/resolution", resolution, resolution);
    pnh_.param("map/max_range", max_range_m_, 3.0);
    pnh_.param("map/clearance_margin", clearance_margin_m_, 0.05);
    pnh_.param("map/enabled", map_enabled_, true);
    if (!(resolution > 0.001 && resolution < 1.0)) throw StartupError("~map/resolution must be in (0.001, 1) m");
    map_ = std::make_unique<ClearanceMap>(resolution);
    std::string map_file;
    pnh_.param<std::string>("map/file", map_file, "");
    if (!map_file.empty()) {
      std::string error;
      if (!map_->load(map_file, &error)) throw StartupError("~map/file: " + error);
      ROS_INFO("reactive_grasp: loaded %zu occupied leaves from %s", map_->occupied_leaf_count(), map_file.c_str());
    }
    std::string backend;
    pnh_.param<std::string>("map/backend", backend, "octree");
    if (backend == "edt") {
      std::vector<double> lo{-0.5, -1.0, -0.3}, hi{1.2, 1.0, 1.3};
      pnh_.param("map/edt_min", lo, lo);
      pnh_.param("map/edt_max", hi, hi);
      if (lo.size() != 3 || hi.size() != 3) throw StartupError("~map/edt_min and ~map/edt_max must be [x, y, z]");
      if (!map_->use_distance_transform(lo.data(), hi.data(), clearance_radius())) {
        throw StartupError("~map/backend is edt but this build has no DynamicEDT3D (libdynamicedt3d-dev)");
      }
      ROS_INFO("reactive_grasp: clearance from a DynamicEDT3D distance transform of [%.2f %.2f %.2f]..[%.2f %.2f %.2f]",
               lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
    } else if (backend != "octree") {
      throw StartupError("~map/backend must be octree or edt, not '" + backend + "'");
    }
    if (map_enabled_) {
      controller_->set_clearance([this](const double* points, std::size_t n, double* clearance) -> int {
        return map_->query(points, n, clearance, clearance_radius());
      });
    }

    // Interaction area (§4.3).
    pnh_.param("interaction/enabled", interaction_enabled_, false);
    std::vector<double> center{0.5, 0.5, 0.0};
    pnh_.param("interaction/center", center, center);
    if (center.size() != 3) throw StartupError("~interaction/center must be [x, y, z]");
    for (int i = 0; i < 3; ++i) cylinder_.base_center_m[i] = center[i];
    pnh_.param("interaction/radius", cylinder_.radius_m, 0.3);
    pnh_.param("interaction/height", cylinder_.height_m, 2.0);
    pnh_.param("interaction/slow_distance", slow_distance_m_, 0.5);
    pnh_.param("interaction/min_scale", min_scale_, 0.0);
    pnh_.param("interaction/hand_timeout", hand_timeout_s_, 1.0);
    static_cylinder_ = cylinder_;

    // ROS interfaces.
    command_pub_ = nh_.advertise<std_msgs::Float64MultiArray>(command_topic, 10);
    stream_pub_ = pnh_.advertise<StreamSample>("stream", 100);
    status_pub_ = pnh_.advertise<Status>("status", 10);
    grasp_pub_ = pnh_.advertise<std_msgs::Empty>("grasp", 10);
    marker_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("markers", 2);
    ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    joint_state_sub_ = nh_.subscribe(joint_state_topic, 20, &ReactiveGraspNode::on_joint_state, this, hints);
    target_sub_ = pnh_.subscribe("target", 20, &ReactiveGraspNode::on_target, this, hints);
    cloud_sub_ = pnh_.subscribe("cloud", 2, &ReactiveGraspNode::on_cloud, this);
    hand_sub_ = pnh_.subscribe("operator_hand", 10, &ReactiveGraspNode::on_hand, this);
    start_srv_ = pnh_.advertiseService("start", &ReactiveGraspNode::on_start, this);
    stop_srv_ = pnh_.advertiseService("stop", &ReactiveGraspNode::on_stop, this);
    abort_srv_ = pnh_.advertiseService("abort", &ReactiveGraspNode::on_abort, this);
    clear_srv_ = pnh_.advertiseService("clear_target", &ReactiveGraspNode::on_clear_target, this);

    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<ReactiveGraspConfig>>(reconfigure_mutex_, pnh_);
    reconfigure_->setCallback([this](ReactiveGraspConfig& c, uint32_t level) { on_reconfigure(c, level); });
  }

  /// Waits for the first usable joint state, then starts the planner and the stream.
  bool start_loops(const std::atomic<bool>& stop) {
    ROS_INFO("reactive_grasp: waiting for a joint state with %s", joint_names_.front().c_str());
    std::array<double, RG_MAX_DOF> q{};
    while (ros::ok() && !stop.load()) {
      {
        std::lock_guard<std::mutex> lock(state_mutex_);
        if (joint_state_.ok) {
          q = joint_state_.q;
          break;
        }
      }
      publish_waiting_status();
      ros::Duration(0.05).sleep();
    }
    if (!ros::ok() || stop.load()) return false;
    stream_ = std::make_unique<RealtimeStream>(*model_, config_, rg::Span<const double>(q.data(), dof_));
    running_.store(true);
    planner_running_.store(true);
    stream_thread_ = std::thread(&ReactiveGraspNode::stream_loop, this);
    planner_thread_ = std::thread(&ReactiveGraspNode::planner_loop, this);
    ROS_INFO("reactive_grasp: running (planner %.0f Hz, stream %.0f Hz, commands on %s)",
             1.0 / config_.setpoint_period_s, 1.0 / config_.sample_period_s, command_pub_.getTopic().c_str());
    return true;
  }

  /// Stops planning, ramps the stream to zero while it is still published (a velocity
  /// controller keeps executing the last command it got), then stops the stream.
  void shutdown() {
    planner_running_.store(false);
    if (planner_thread_.joinable()) planner_thread_.join();
    if (stream_ && stream_thread_.joinable() && ros::ok()) {
      stream_->send_stop();
      const auto until = SteadyClock::now() + std::chrono::milliseconds(1500);
      const std::uint64_t from = stream_->samples();
      while (SteadyClock::now() < until &&
             !(stream_->state() == RG_STREAM_STOPPED && stream_->samples() > from + 2)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      ROS_INFO("reactive_grasp: output ramped to zero, stopping");
    }
    running_.store(false);
    if (stream_thread_.joinable()) stream_thread_.join();
  }

 private:
  struct JointSnapshot {
    bool ok = false;
    bool received = false;
    bool has_velocity = false;
    std::array<double, RG_MAX_DOF> q{};
    std::array<double, RG_MAX_DOF> qd{};
    SteadyClock::time_point received_at{};
    std::string problem = "no joint state received yet";
  };

  /// Why rg_controller_new refused the configuration: rg_last_error(), or (for a core without it)
  /// a default controller's rg_controller_set_config, which names the offending value.
  std::string explain_config_error(const std::string& status_text) {
    const char* last = rg_last_error();  // this thread's message of the failed rg_controller_new
    if (last != nullptr && last[0] != '\0') return last;
    auto probe = rg::Controller::create(*model_, nullptr);
    if (!probe) return status_text;
    rg::Config defaults = probe->config();
    rg_config tunable = config_;
    tunable.sample_period_s = defaults.sample_period_s;
    tunable.setpoint_period_s = defaults.setpoint_period_s;
    tunable.rise_fraction = defaults.rise_fraction;
    tunable.limit_margin = defaults.limit_margin;
    tunable.position_margin_rad = defaults.position_margin_rad;
    tunable.stale_after_s = defaults.stale_after_s;
    tunable.waypoint_spacing_m = defaults.waypoint_spacing_m;
    const rg::Status s = probe->try_set_config(tunable);
    if (!s.ok()) return s.message();
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "%s: check the stream parameters (planner_rate %.1f Hz, rise_fraction %g, limit_margin %g, "
                  "position_margin_rad %g, stale_after_s %g) and waypoint_spacing_m %g",
                  status_text.c_str(), 1.0 / config_.setpoint_period_s, config_.rise_fraction, config_.limit_margin,
                  config_.position_margin_rad, config_.stale_after_s, config_.waypoint_spacing_m);
    return buf;
  }

  double clearance_radius() const {
    return config_d_max_.load(std::memory_order_relaxed) + clearance_margin_m_;
  }

  double controller_time(const ros::Time& t) const { return (t - t0_).toSec(); }

  // ---------------------------------------------------------------------------------------
  // Callbacks.

  void on_joint_state(const sensor_msgs::JointState::ConstPtr& msg) {
    std::array<double, RG_MAX_DOF> q{}, qd{};
    const JointStateMapper::Outcome o = mapper_->map(*msg, q.data(), qd.data());
    std::lock_guard<std::mutex> lock(state_mutex_);
    joint_state_.received = true;
    joint_state_.received_at = SteadyClock::now();
    if (o.ok()) {
      joint_state_.ok = true;
      joint_state_.q = q;
      joint_state_.qd = qd;
      joint_state_.has_velocity = o.has_velocity;
      joint_state_.problem.clear();
    } else {
      joint_state_.ok = false;
      joint_state_.problem = o.message;
    }
  }

  bool transform_to_base(const std::string& frame, const ros::Time& stamp, geometry_msgs::TransformStamped& out,
                         std::string& error) {
    try {
      out = tf_buffer_.lookupTransform(base_link_, frame, stamp, ros::Duration(tf_timeout_s_));
      return true;
    } catch (const tf2::TransformException& e) {
      // A transform that is not (yet) known at the stamp: the newest one, if it is recent.
      try {
        out = tf_buffer_.lookupTransform(base_link_, frame, ros::Time(0));
        if (stamp.isZero() || std::fabs((out.header.stamp - stamp).toSec()) < 0.5 || out.header.stamp.isZero()) {
          return true;
        }
      } catch (const tf2::TransformException&) {
      }
      error = e.what();
      return false;
    }
  }

  void reject_target(const std::string& why) {
    ROS_WARN_THROTTLE(1.0, "reactive_grasp: target rejected: %s (keeping the last good target)", why.c_str());
    std::lock_guard<std::mutex> lock(controller_mutex_);
    target_ok_ = false;
    last_target_error_ = why;
    ++targets_rejected_;
  }

  void on_target(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    const std::string bad = check_pose(msg->pose);
    if (!bad.empty()) return reject_target(bad);
    const ros::Time now = ros::Time::now();
    ros::Time stamp = msg->header.stamp.isZero() ? now : msg->header.stamp;
    if (stamp > now) stamp = now;  // a publisher's clock slightly ahead: treat as "now"
    geometry_msgs::Pose base_pose = msg->pose;
    const std::string& frame = msg->header.frame_id;
    if (frame.empty()) return reject_target("header.frame_id is empty (give the frame of the pose)");
    if (frame != base_link_) {
      geometry_msgs::TransformStamped tf;
      std::string error;
      if (!transform_to_base(frame, stamp, tf, error)) {
        return reject_target("no transform " + base_link_ + " <- " + frame + ": " + error);
      }
      tf2::doTransform(msg->pose, base_pose, tf);
    }
    rg::Pose goal;
    goal.position_m = {{base_pose.position.x, base_pose.position.y, base_pose.position.z}};
    goal.quat_xyzw = {{base_pose.orientation.x, base_pose.orientation.y, base_pose.orientation.z,
                       base_pose.orientation.w}};
    const double norm = std::sqrt(goal.quat_xyzw[0] * goal.quat_xyzw[0] + goal.quat_xyzw[1] * goal.quat_xyzw[1] +
                                  goal.quat_xyzw[2] * goal.quat_xyzw[2] + goal.quat_xyzw[3] * goal.quat_xyzw[3]);
    for (double& c : goal.quat_xyzw) c /= norm;  // only rounding from the transform is left here
    std::string error;
    {
      std::lock_guard<std::mutex> lock(controller_mutex_);
      const rg::Status s = controller_->try_set_target(controller_time(stamp), rg::base_frame, goal);
      if (s.ok()) {
        target_ok_ = true;
        ++targets_accepted_;
        return;
      }
      error = s.message();
    }
    reject_target("the core refused it: " + error);
  }

  void on_cloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    if (!map_enabled_) return;
    geometry_msgs::TransformStamped tf;
    std::string error;
    if (msg->header.frame_id != base_link_ && !transform_to_base(msg->header.frame_id, msg->header.stamp, tf, error)) {
      ROS_WARN_THROTTLE(1.0, "reactive_grasp: point cloud dropped: %s", error.c_str());
      return;
    }
    if (msg->header.frame_id == base_link_) tf.transform.rotation.w = 1.0;
    tf2::Transform base_T_sensor;
    tf2::fromMsg(tf.transform, base_T_sensor);
    std::vector<float> points;
    points.reserve(3 * static_cast<std::size_t>(msg->width) * msg->height);
    try {
      sensor_msgs::PointCloud2ConstIterator<float> x(*msg, "x"), y(*msg, "y"), z(*msg, "z");
      for (; x != x.end(); ++x, ++y, ++z) {
        const tf2::Vector3 p = base_T_sensor * tf2::Vector3(*x, *y, *z);
        points.push_back(static_cast<float>(p.x()));
        points.push_back(static_cast<float>(p.y()));
        points.push_back(static_cast<float>(p.z()));
      }
    } catch (const std::exception& e) {
      ROS_WARN_THROTTLE(1.0, "reactive_grasp: point cloud without float x/y/z fields dropped (%s)", e.what());
      return;
    }
    const tf2::Vector3 o = base_T_sensor.getOrigin();
    const double origin[3] = {o.x(), o.y(), o.z()};
    map_->insert_cloud(points.data(), points.size() / 3, origin, max_range_m_);
  }

  void on_hand(const geometry_msgs::PointStamped::ConstPtr& msg) {
    geometry_msgs::PointStamped base_point = *msg;
    if (!std::isfinite(msg->point.x) || !std::isfinite(msg->point.y) || !std::isfinite(msg->point.z)) {
      ROS_WARN_THROTTLE(1.0, "reactive_grasp: operator hand position is not finite: ignored");
      return;
    }
    if (msg->header.frame_id != base_link_ && !msg->header.frame_id.empty()) {
      geometry_msgs::TransformStamped tf;
      std::string error;
      if (!transform_to_base(msg->header.frame_id, msg->header.stamp, tf, error)) {
        ROS_WARN_THROTTLE(1.0, "reactive_grasp: operator hand dropped: %s", error.c_str());
        return;
      }
      tf2::doTransform(*msg, base_point, tf);
    }
    std::lock_guard<std::mutex> lock(hand_mutex_);
    // The area follows the hand: an upright cylinder under it, on the static cylinder's floor.
    cylinder_.base_center_m[0] = base_point.point.x;
    cylinder_.base_center_m[1] = base_point.point.y;
    cylinder_.base_center_m[2] = static_cylinder_.base_center_m[2];
    hand_at_ = SteadyClock::now();
    hand_seen_ = true;
  }

  bool on_start(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> lock(controller_mutex_);
    (void)controller_->try_resume();
    started_.store(true);
    aborted_.store(false);
    res.success = true;
    res.message = "started";
    return true;
  }

  bool on_stop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> lock(controller_mutex_);
    (void)controller_->try_request_stop();  // the core ramps its setpoints to zero
    started_.store(false);
    res.success = true;
    res.message = "stopping smoothly; call ~start to resume";
    return true;
  }

  bool on_abort(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> lock(controller_mutex_);
    (void)controller_->try_request_stop();
    (void)controller_->try_clear_target();
    started_.store(false);
    aborted_.store(true);          // no setpoints until ~start: the stream's stop is not overridden
    abort_requested_.store(true);  // the planner sends the stream a stop now
    grasped_ = false;
    res.success = true;
    res.message = "aborted: ramping to zero now, target forgotten; call ~start to resume";
    return true;
  }

  bool on_clear_target(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> lock(controller_mutex_);
    (void)controller_->try_clear_target();
    grasped_ = false;
    res.success = true;
    res.message = "target, path and grasp latch cleared";
    return true;
  }

  void on_reconfigure(ReactiveGraspConfig& c, uint32_t /*level*/) {
    std::lock_guard<std::mutex> lock(controller_mutex_);
    rg::Config cfg = controller_->config();
    rg_config next = cfg;
    next.alpha_max_m_s = c.alpha_max_m_s;
    next.alpha_kp_per_s = c.alpha_kp_per_s;
    next.alpha_ki_per_s2 = c.alpha_ki_per_s2;
    next.trace_gain_per_s = c.trace_gain_per_s;
    next.orientation_gain_per_s = c.orientation_gain_per_s;
    next.linear_speed_max_m_s = c.linear_speed_max_m_s;
    next.angular_speed_max_rad_s = c.angular_speed_max_rad_s;
    next.d_min_m = c.d_min_m;
    next.d_max_m = c.d_max_m;
    const rg::Status s = controller_->try_set_config(next);
    if (!s.ok()) {
      ROS_ERROR("reactive_grasp: reconfigure refused (%s); keeping the previous values", s.message());
      next = cfg;
      c.alpha_max_m_s = cfg.alpha_max_m_s;
      c.alpha_kp_per_s = cfg.alpha_kp_per_s;
      c.alpha_ki_per_s2 = cfg.alpha_ki_per_s2;
      c.trace_gain_per_s = cfg.trace_gain_per_s;
      c.orientation_gain_per_s = cfg.orientation_gain_per_s;
      c.linear_speed_max_m_s = cfg.linear_speed_max_m_s;
      c.angular_speed_max_rad_s = cfg.angular_speed_max_rad_s;
      c.d_min_m = cfg.d_min_m;
      c.d_max_m = cfg.d_max_m;
    }
    config_d_max_.store(next.d_max_m, std::memory_order_relaxed);
  }

  // ---------------------------------------------------------------------------------------
  // The planner thread.

  double interaction_scale(const double* tool_m) {
    rg_interaction_cylinder cyl{};
    {
      std::lock_guard<std::mutex> lock(hand_mutex_);
      const bool hand_fresh =
          hand_seen_ && std::chrono::duration<double>(SteadyClock::now() - hand_at_).count() < hand_timeout_s_;
      if (hand_fresh) {
        cyl = cylinder_;
      } else if (interaction_enabled_) {
        cyl = static_cylinder_;
      } else {
        return 1.0;
      }
    }
    const auto scale = rg::try_interaction_speed_scale(cyl, {{tool_m[0], tool_m[1], tool_m[2]}}, slow_distance_m_,
                                                       min_scale_);
    if (!scale) {
      ROS_WARN_THROTTLE(5.0, "reactive_grasp: interaction speed scale failed: %s", scale.message());
      return min_scale_;
    }
    return *scale;
  }

  void planner_loop() {
    const auto period = std::chrono::duration_cast<SteadyClock::duration>(
        std::chrono::duration<double>(config_.setpoint_period_s));
    const int marker_every = std::max(1, static_cast<int>(std::lround((1.0 / config_.setpoint_period_s) / marker_rate_)));
    const int map_marker_every =
        map_marker_rate_ > 0.0 ? std::max(1, static_cast<int>(std::lround((1.0 / config_.setpoint_period_s) / map_marker_rate_)))
                               : 0;
    auto next = SteadyClock::now();
    long cycle = 0;
    bool stream_stopped_for_state = false;
    rg::PlannerOutput out;
    std::array<double, 3> tool{{0.0, 0.0, 0.0}};
    bool have_tool = false;
    while (planner_running_.load() && ros::ok()) {
      next += period;
      std::this_thread::sleep_until(next);
      const auto now_steady = SteadyClock::now();
      if (now_steady - next > 5 * period) next = now_steady;  // far behind: do not try to catch up
      ++cycle;

      JointSnapshot js;
      {
        std::lock_guard<std::mutex> lock(state_mutex_);
        js = joint_state_;
      }
      Status status;
      status.header.stamp = ros::Time::now();
      status.header.frame_id = base_link_;
      const double age = std::chrono::duration<double>(now_steady - js.received_at).count();
      std::string js_problem;
      if (!js.ok) {
        js_problem = js.problem;
      } else if (age > joint_state_timeout_s_) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "joint state stale: last one %.3f s ago (timeout %.3f s)", age,
                      joint_state_timeout_s_);
        js_problem = buf;
      }

      if (abort_requested_.exchange(false)) stream_->send_stop();

      if (!js_problem.empty()) {
        // No trustworthy q: the core cannot plan. Ramp the stream to zero now.
        if (!stream_stopped_for_state) {
          stream_->send_stop();
          stream_stopped_for_state = true;
        }
        ROS_WARN_THROTTLE(1.0, "reactive_grasp: output ramping to zero: %s", js_problem.c_str());
        status.joint_state_ok = false;
        status.stop_reason = Status::STOP_JOINT_STATE;
        status.stop_reason_text = js_problem;
        status.phase = Status::PHASE_STOPPING;
        status.phase_name = phase_name(RG_PHASE_STOPPING);
        fill_common(status);
        status_pub_.publish(status);
        continue;
      }
      stream_stopped_for_state = false;
      status.joint_state_ok = true;

      const double scale = have_tool ? interaction_scale(tool.data()) : 1.0;
      rg::Status s;
      bool grasp_event = false;
      {
        std::lock_guard<std::mutex> lock(controller_mutex_);
        (void)controller_->try_set_speed_scale(std::min(1.0, std::max(0.0, scale)));
        const double t = controller_time(ros::Time::now());
        rg::Span<const double> q(js.q.data(), dof_);
        s = js.has_velocity ? controller_->try_update(t, q, rg::Span<const double>(js.qd.data(), dof_), out)
                            : controller_->try_update(t, q, out);
        if (s.ok() && out.grasp_event) {
          grasp_event = true;
          grasped_ = true;
        }
        status.grasped = grasped_;
        status.target_ok = target_ok_;
        status.last_target_error = last_target_error_;
      }
      status.speed_scale = scale;
      if (!s.ok()) {
        // Keep the last setpoint: the stream ramps down by itself if this persists.
        ROS_ERROR_THROTTLE(1.0, "reactive_grasp: rg_controller_update failed: %s", s.message());
        status.stop_reason = Status::STOP_PLANNER_ERROR;
        status.stop_reason_text = std::string("planner error: ") + s.message();
        status.phase = Status::PHASE_STOPPING;
        status.phase_name = phase_name(RG_PHASE_STOPPING);
        fill_common(status);
        status_pub_.publish(status);
        continue;
      }
      if (!aborted_.load()) stream_->send_setpoint(out.qd_setpoint_rad_s, js.q.data());
      tool = {{out.base_T_tool_position_m[0], out.base_T_tool_position_m[1], out.base_T_tool_position_m[2]}};
      have_tool = true;
      if (grasp_event) {
        grasp_pub_.publish(std_msgs::Empty());
        ROS_INFO("reactive_grasp: grasp event (%.3f m, %.3f rad from the target)", out.distance_to_target_m,
                 out.orientation_error_rad);
      }

      status.phase = static_cast<uint8_t>(out.phase);
      status.phase_name = phase_name(out.phase);
      status.stop_reason = static_cast<uint8_t>(out.stop_reason);
      status.stop_reason_text = core_stop_text(out);
      if (!started_.load() && (out.stop_reason == RG_STOP_REQUESTED || aborted_.load())) {
        status.stop_reason = Status::STOP_NOT_STARTED;
        status.stop_reason_text = aborted_.load() ? "aborted by ~abort: call ~start" : "stopped by ~stop: call ~start";
      }
      status.alpha = out.alpha_m_s;
      status.velocity_scale = out.velocity_scale;
      status.distance_to_target = finite_or(out.distance_to_target_m, -1.0);
      status.orientation_error = out.orientation_error_rad;
      status.blocked = out.blocked;
      status.blocked_waypoint = point(out.blocked_waypoint_m);
      status.distance_to_blocked = finite_or(out.distance_to_blocked_m, -1.0);
      status.min_clearance = finite_or(out.min_clearance_m, -1.0);
      status.manipulability = out.manipulability;
      status.flags = out.flags;
      status.tool_position = point(out.base_T_tool_position_m);
      fill_common(status);
      status_pub_.publish(status);
      if (status.stop_reason == Status::STOP_OBSTACLE_ON_PATH) {
        ROS_WARN_THROTTLE(1.0, "reactive_grasp: %s", status.stop_reason_text.c_str());
      }

      if (cycle % marker_every == 0 && marker_pub_.getNumSubscribers() > 0) publish_markers(out);
      if (map_marker_every > 0 && cycle % map_marker_every == 0 && marker_pub_.getNumSubscribers() > 0) {
        publish_map_markers();
      }
    }
  }

  void fill_common(Status& status) {
    status.stream_state = static_cast<uint8_t>(stream_->state());
    status.stream_samples = stream_->samples();
    status.stream_overruns = overruns_.load(std::memory_order_relaxed);
  }

  void publish_waiting_status() {
    Status status;
    status.header.stamp = ros::Time::now();
    status.header.frame_id = base_link_;
    status.phase = Status::PHASE_IDLE;
    status.phase_name = phase_name(RG_PHASE_IDLE);
    status.stop_reason = Status::STOP_NOT_STARTED;
    {
      std::lock_guard<std::mutex> lock(state_mutex_);
      status.stop_reason_text = "waiting for a usable joint state: " + joint_state_.problem;
    }
    status.stream_state = Status::STREAM_STOPPED;
    status_pub_.publish(status);
    if ((ros::Time::now() - t0_).toSec() > 2.0) {
      ROS_WARN_THROTTLE(2.0, "reactive_grasp: %s", status.stop_reason_text.c_str());
    }
  }

  visualization_msgs::Marker line_marker(const std::string& ns, const double* xyz, std::size_t n, float r, float g,
                                         float b) {
    visualization_msgs::Marker m;
    m.header.frame_id = base_link_;
    m.header.stamp = ros::Time::now();
    m.ns = ns;
    m.id = 0;
    m.type = visualization_msgs::Marker::LINE_STRIP;
    m.action = n >= 2 ? visualization_msgs::Marker::ADD : visualization_msgs::Marker::DELETE;
    m.pose.orientation.w = 1.0;
    m.scale.x = 0.006;
    m.color.r = r;
    m.color.g = g;
    m.color.b = b;
    m.color.a = 1.0f;
    m.points.reserve(n);
    for (std::size_t k = 0; k < n; ++k) m.points.push_back(point(xyz + 3 * k));
    return m;
  }

  void publish_markers(const rg_planner_output& out) {
    visualization_msgs::MarkerArray array;
    std::size_t n_plus = 0, n_minus = 0;
    {
      std::lock_guard<std::mutex> lock(controller_mutex_);
      if (!controller_->try_path_plus(path_plus_, n_plus).ok()) n_plus = 0;
      if (!controller_->try_path_minus(path_minus_, n_minus).ok()) n_minus = 0;
    }
    array.markers.push_back(line_marker("ee_minus", path_minus_.data(), n_minus, 0.3f, 0.5f, 1.0f));
    array.markers.push_back(line_marker("ee_plus", path_plus_.data(), n_plus, 0.1f, 0.9f, 0.2f));
    visualization_msgs::Marker blocked;
    blocked.header = array.markers.back().header;
    blocked.ns = "blocked_waypoint";
    blocked.type = visualization_msgs::Marker::SPHERE;
    blocked.action = out.blocked ? visualization_msgs::Marker::ADD : visualization_msgs::Marker::DELETE;
    blocked.pose.position = point(out.blocked_waypoint_m);
    blocked.pose.orientation.w = 1.0;
    blocked.scale.x = blocked.scale.y = blocked.scale.z = 0.03;
    blocked.color.r = 1.0f;
    blocked.color.a = 1.0f;
    array.markers.push_back(blocked);
    rg_interaction_cylinder cyl{};
    bool show_cylinder = false;
    {
      std::lock_guard<std::mutex> lock(hand_mutex_);
      show_cylinder = interaction_enabled_ || hand_seen_;
      cyl = hand_seen_ ? cylinder_ : static_cylinder_;
    }
    visualization_msgs::Marker c;
    c.header = blocked.header;
    c.ns = "interaction_cylinder";
    c.type = visualization_msgs::Marker::CYLINDER;
    c.action = show_cylinder ? visualization_msgs::Marker::ADD : visualization_msgs::Marker::DELETE;
    c.pose.position.x = cyl.base_center_m[0];
    c.pose.position.y = cyl.base_center_m[1];
    c.pose.position.z = cyl.base_center_m[2] + 0.5 * cyl.height_m;
    c.pose.orientation.w = 1.0;
    c.scale.x = c.scale.y = 2.0 * cyl.radius_m;
    c.scale.z = std::max(cyl.height_m, 1e-3);
    c.color.r = 1.0f;
    c.color.g = 0.6f;
    c.color.a = 0.3f;
    array.markers.push_back(c);
    marker_pub_.publish(array);
  }

  void publish_map_markers() {
    const std::vector<OccupiedVoxel> voxels = map_->occupied_voxels();
    visualization_msgs::MarkerArray array;
    visualization_msgs::Marker m;
    m.header.frame_id = base_link_;
    m.header.stamp = ros::Time::now();
    m.ns = "obstacles";
    m.type = visualization_msgs::Marker::CUBE_LIST;
    m.action = voxels.empty() ? visualization_msgs::Marker::DELETE : visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = m.scale.z = map_->resolution();
    m.color.r = 0.8f;
    m.color.g = 0.2f;
    m.color.b = 0.2f;
    m.color.a = 0.8f;
    for (const OccupiedVoxel& v : voxels) m.points.push_back(point(v.center));
    array.markers.push_back(m);
    marker_pub_.publish(array);
  }

  // ---------------------------------------------------------------------------------------
  // The 1 kHz stream thread. Lock-free with respect to the node: RealtimeStream::tick reads the
  // planner's command from a triple buffer. (roscpp's publish() is the only non-real-time call
  // left; on a robot, the ros_control plugin JointVelocityController is the real-time path.)

  void stream_loop() {
    if (realtime_priority_ > 0) {
      sched_param sp{};
      sp.sched_priority = realtime_priority_;
      if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0) {
        ROS_WARN("reactive_grasp: could not set SCHED_FIFO priority %d for the 1 kHz thread (running without)",
                 realtime_priority_);
      }
    }
    const long period_ns = std::lround(config_.sample_period_s * 1e9);
    std_msgs::Float64MultiArray cmd;
    cmd.layout.dim.resize(1);
    cmd.layout.dim[0].label = "joints";
    cmd.layout.dim[0].size = static_cast<uint32_t>(dof_);
    cmd.layout.dim[0].stride = static_cast<uint32_t>(dof_);
    cmd.data.assign(dof_, 0.0);
    StreamSample diag;
    diag.velocity.assign(dof_, 0.0);
    std::array<double, RG_MAX_DOF> qd{};
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    while (running_.load(std::memory_order_relaxed)) {
      add_ns(next, period_ns);
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      timespec now{};
      clock_gettime(CLOCK_MONOTONIC, &now);
      // Emit the samples that are due (normally one); after a long stall resynchronise.
      long long due = 1 + diff_ns(now, next) / period_ns;
      if (due > max_catch_up_) {
        overruns_.fetch_add(1, std::memory_order_relaxed);
        due = 1;
        next = now;
      } else {
        add_ns(next, period_ns * (due - 1));
      }
      for (long long k = 0; k < due; ++k) {
        const RealtimeStream::Sample s = stream_->tick(qd.data());
        for (std::size_t i = 0; i < dof_; ++i) cmd.data[i] = qd[i];
        command_pub_.publish(cmd);
        if (publish_diagnostics_) {
          diag.header.stamp = ros::Time::now();
          diag.index = s.index;
          diag.state = static_cast<uint8_t>(s.state);
          for (std::size_t i = 0; i < dof_; ++i) diag.velocity[i] = qd[i];
          stream_pub_.publish(diag);
        }
      }
    }
  }

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;

  std::string base_link_, tip_link_;
  std::vector<std::string> joint_names_;
  std::size_t dof_ = 0;
  std::unique_ptr<rg::Model> model_;
  rg::Config config_;
  std::atomic<double> config_d_max_{0.25};
  std::unique_ptr<JointStateMapper> mapper_;

  // Planner state (controller_mutex_).
  std::mutex controller_mutex_;
  std::unique_ptr<rg::Controller> controller_;
  bool target_ok_ = false;
  std::string last_target_error_;
  bool grasped_ = false;
  unsigned long targets_accepted_ = 0, targets_rejected_ = 0;
  std::vector<double> path_plus_ = std::vector<double>(3 * 1024);
  std::vector<double> path_minus_ = std::vector<double>(3 * 1024);

  std::mutex state_mutex_;
  JointSnapshot joint_state_;
  double joint_state_timeout_s_ = 0.1;
  double tf_timeout_s_ = 0.05;

  std::unique_ptr<ClearanceMap> map_;
  bool map_enabled_ = true;
  double max_range_m_ = 3.0;
  double clearance_margin_m_ = 0.05;

  std::mutex hand_mutex_;
  bool interaction_enabled_ = false;
  rg_interaction_cylinder cylinder_{}, static_cylinder_{};
  double slow_distance_m_ = 0.5, min_scale_ = 0.0, hand_timeout_s_ = 1.0;
  bool hand_seen_ = false;
  SteadyClock::time_point hand_at_{};

  std::unique_ptr<RealtimeStream> stream_;
  std::atomic<bool> running_{false};
  std::atomic<bool> started_{true};
  bool started_flag_ = true;
  std::atomic<bool> abort_requested_{false};
  std::atomic<bool> aborted_{false};
  std::atomic<bool> planner_running_{false};
  std::atomic<std::uint64_t> overruns_{0};
  bool publish_diagnostics_ = true;
  int max_catch_up_ = 10;
  int realtime_priority_ = 0;
  double marker_rate_ = 10.0, map_marker_rate_ = 2.0;
  std::thread planner_thread_, stream_thread_;
  ros::Time t0_;

  ros::Publisher command_pub_, stream_pub_, status_pub_, grasp_pub_, marker_pub_;
  ros::Subscriber joint_state_sub_, target_sub_, cloud_sub_, hand_sub_;
  ros::ServiceServer start_srv_, stop_srv_, abort_srv_, clear_srv_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<ReactiveGraspConfig>> reconfigure_;
};

}  // namespace
}  // namespace reactive_grasp_ros

namespace {
std::atomic<bool> g_stop_requested{false};
void on_signal(int) { g_stop_requested.store(true); }
}  // namespace

int main(int argc, char** argv) {
  // Our own SIGINT handler: on Ctrl-C / roslaunch shutdown the stream first ramps to zero while
  // ROS is still up (roscpp's handler would shut the publishers down at once).
  ros::init(argc, argv, "reactive_grasp_node", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (!reactive_grasp::abi_compatible()) {
    ROS_FATAL("reactive_grasp: the loaded libreactive_grasp has ABI %u, this node was built for %u",
              reactive_grasp::abi_version(), RG_ABI_VERSION);
    return 2;
  }
  ros::AsyncSpinner spinner(3);
  spinner.start();
  int code = 0;
  {
    reactive_grasp_ros::ReactiveGraspNode node;
    try {
      node.init();
      if (node.start_loops(g_stop_requested)) {
        while (ros::ok() && !g_stop_requested.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    } catch (const reactive_grasp_ros::StartupError& e) {
      ROS_FATAL("reactive_grasp: cannot start: %s", e.what());
      std::fprintf(stderr, "reactive_grasp_node: cannot start: %s\n", e.what());
      code = 1;
    } catch (const std::exception& e) {
      ROS_FATAL("reactive_grasp: cannot start: %s", e.what());
      std::fprintf(stderr, "reactive_grasp_node: cannot start: %s\n", e.what());
      code = 1;
    }
    node.shutdown();
  }
  spinner.stop();
  ros::shutdown();
  return code;
}
