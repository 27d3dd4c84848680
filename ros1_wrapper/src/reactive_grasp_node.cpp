// reactive_grasp_node: the ROS 1 front end of the reactive_grasp core, as wiring. Every decision
// about motion is the core's (rg_controller_update, rg_interpolator_*); what the node and the
// ros_control plugin share lives in the package's library: parameters (parameters.h), message
// conversions and tf (conversions.h), the start/stop/abort state machine and the planner cycle
// (grasp_session.h), ~status (status.h), the obstacle map (clearance_setup.h), the interaction
// area (interaction.h), the gripper of the pick (gripper_link.h), the external force on the tool
// (force_link.h), the ~pick action (pick_action.h). The node adds its threads, topics, services,
// dynamic_reconfigure and the markers.
//
// Threads:
//   - ROS callbacks (AsyncSpinner): joint states, targets (tf2), point clouds (OctoMap), the
//     operator's hand, the gripper's state (finger joints or its topic: gripper_link.h), the
//     external force (force_link.h: converted here, handed to the core by the planner),
//     services, dynamic_reconfigure;
//   - the planner (rg_config.setpoint_period_s, 60 Hz): rg_controller_update with the latest
//     joint state, the clearance query answered from the map, status, markers and the gripper
//     command (~gripper_command, when the core's changes);
//   - the stream (rg_config.sample_period_s, 1 kHz): RealtimeStream::tick (the interpolator),
//     then the command topic. The planner hands its setpoints to the stream through a lock-free
//     triple buffer (std::atomic only); the stream takes no lock of the node's.
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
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
#include <std_msgs/Empty.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <urdf/model.h>
#include <visualization_msgs/MarkerArray.h>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/ReactiveGraspConfig.h"
#include "reactive_grasp_ros/Status.h"
#include "reactive_grasp_ros/StreamSample.h"
#include "reactive_grasp_ros/clearance_setup.h"
#include "reactive_grasp_ros/conversions.h"
#include "reactive_grasp_ros/force_link.h"
#include "reactive_grasp_ros/grasp_session.h"
#include "reactive_grasp_ros/gripper_link.h"
#include "reactive_grasp_ros/interaction.h"
#include "reactive_grasp_ros/joint_state_mapper.h"
#include "reactive_grasp_ros/octomap_clearance.h"
#include "reactive_grasp_ros/parameters.h"
#include "reactive_grasp_ros/pick_action.h"
#include "reactive_grasp_ros/realtime_stream.h"
#include "reactive_grasp_ros/reconfigure.h"
#include "reactive_grasp_ros/status.h"
#include "reactive_grasp_ros/trajectory_command.h"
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
    ros::Time::waitForValid();              // with /use_sim_time: the first /clock, the controller's clock origin
    const ros::Time t0 = ros::Time::now();  // the controller's clock origin, before any callback can use it
    XmlRpc::XmlRpcValue ns;
    if (!pnh_.getParam(pnh_.getNamespace(), ns)) ns = XmlRpc::XmlRpcValue();
    try {
      params_ = load_parameters(ns, "~");
    } catch (const ParamError& e) {
      throw StartupError(e.what());
    }
    for (const std::string& w : params_.warnings) ROS_WARN("reactive_grasp: %s", w.c_str());
    const WrapperParams& p = params_.wrapper;
    base_link_ = p.base_link;

    // URDF -> joint array -> model.
    std::string urdf_xml;
    if (!nh_.getParam(p.robot_description_param, urdf_xml)) {
      throw StartupError("parameter '" + nh_.resolveName(p.robot_description_param) + "' (the URDF) is not set");
    }
    Chain chain;
    try {
      chain = walk_chain_string(urdf_xml, p.base_link, p.tip_link, p.joint_limits);
    } catch (const ChainError& e) {
      throw StartupError(e.what());
    }
    auto model = rg::Model::try_from_joints(chain.joints);
    if (!model) {
      const char* why = rg_last_error();
      throw StartupError(std::string("the chain ") + p.base_link + " -> " + p.tip_link +
                         " is not a model the core supports: " + (why != nullptr && why[0] ? why : model.message()));
    }
    model_ = std::make_unique<rg::Model>(std::move(model).value());
    dof_ = model_->dof();
    joint_names_ = chain.actuated_names;
    mapper_ = std::make_unique<JointStateMapper>(joint_names_);
    std::string names;
    for (const auto& n : joint_names_) names += (names.empty() ? "" : ", ") + n;
    ROS_INFO("reactive_grasp: chain %s -> %s, %zu actuated joints (%s)", p.base_link.c_str(), p.tip_link.c_str(), dof_,
             names.c_str());

    // The core (its configuration was validated by load_parameters).
    auto controller = rg::Controller::create(*model_, &params_.core);
    if (!controller) throw StartupError(std::string("invalid controller configuration: ") + rg_last_error());
    controller->set_base_frame_name(p.base_link);
    session_ = std::make_unique<GraspSession>(std::move(controller).value(), t0, p.autostart);
    config_ = session_->config();  // what the stream will use
    config_d_max_.store(config_.d_max_m);
    frames_ = std::make_unique<FrameResolver>(tf_buffer_, p.base_link, p.tf_timeout_s, p.tf_tolerance_s);

    // Obstacle map.
    try {
      std::string log;
      map_ = make_clearance_map(p, config_.d_max_m, "~", &log);
      ROS_INFO("reactive_grasp: %s", log.c_str());
    } catch (const ParamError& e) {
      throw StartupError(e.what());
    }
    if (p.map_enabled) {
      session_->set_clearance([this](const double* points, std::size_t n, double* clearance) -> int {
        return map_->query(points, n, clearance, clearance_radius());
      });
    }

    // Interaction area (§4.3).
    interaction_ = std::make_unique<InteractionArea>(p);

    // ROS interfaces.
    // 100 samples (0.1 s) as ~stream: with 10, a CPU hog made the publisher drop commands
    // while ~stream kept all of them. What the receiver keeps is its own queue's business.
    if (p.command_mode == "trajectory") {
      // One message per command (60 Hz), each the whole future: the newest is all that counts.
      command_pub_ = nh_.advertise<trajectory_msgs::JointTrajectory>(p.command_topic, 10);
    } else {
      command_pub_ = nh_.advertise<std_msgs::Float64MultiArray>(p.command_topic, 100);
    }
    stream_pub_ = pnh_.advertise<StreamSample>("stream", 100);
    status_pub_ = pnh_.advertise<Status>("status", 10);
    grasp_pub_ = pnh_.advertise<std_msgs::Empty>("grasp", 10);
    marker_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("markers", 2);
    // The gripper of the pick phases (gripper_link.h, shared with the plugin).
    try {
      gripper_ = std::make_unique<GripperLink>(p, config_, *session_, nh_, pnh_, "~", "reactive_grasp");
    } catch (const ParamError& e) {
      throw StartupError(e.what());
    }
    ROS_INFO("reactive_grasp: %s", gripper_->description().c_str());
    force_ = std::make_unique<ExternalForceLink>(p, *frames_, *session_, nh_, "reactive_grasp");
    ROS_INFO("reactive_grasp: %s", force_->description().c_str());
    ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    joint_state_sub_ = nh_.subscribe(p.joint_state_topic, 20, &ReactiveGraspNode::on_joint_state, this, hints);
    target_sub_ = pnh_.subscribe("target", 20, &ReactiveGraspNode::on_target, this, hints);
    cloud_sub_ = pnh_.subscribe("cloud", 2, &ReactiveGraspNode::on_cloud, this);
    hand_sub_ = pnh_.subscribe("operator_hand", 10, &ReactiveGraspNode::on_hand, this);
    services_ = advertise_session_services(pnh_, *session_);
    pick_ = std::make_unique<PickActionServer>(
        pnh_, *session_, config_.pick_enabled,
        [this](const geometry_msgs::PoseStamped& object) {
          return session_->set_target(target_in_base(object, *frames_, ros::Time::now()));
        },
        "reactive_grasp");

    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<ReactiveGraspConfig>>(reconfigure_mutex_, pnh_);
    reconfigure_->setCallback([this](ReactiveGraspConfig& c, uint32_t /*level*/) {
      const std::string refused = apply_reconfigure(*session_, c);
      if (!refused.empty())
        ROS_ERROR("reactive_grasp: reconfigure refused (%s); keeping the previous values", refused.c_str());
      config_d_max_.store(session_->config().d_max_m, std::memory_order_relaxed);
    });
  }

  /// Waits for the first usable joint state, then starts the planner and the stream.
  bool start_loops(const std::atomic<bool>& stop) {
    ROS_INFO("reactive_grasp: waiting for a joint state with %s", joint_names_.front().c_str());
    std::array<double, RG_MAX_DOF> q{};
    const ros::Time waiting_since = ros::Time::now();
    while (ros::ok() && !stop.load()) {
      std::string problem;
      {
        std::lock_guard<std::mutex> lock(state_mutex_);
        if (joint_state_.ok) {
          q = joint_state_.q;
          break;
        }
        problem = joint_state_.problem;
      }
      Status status;
      status.header.stamp = ros::Time::now();
      status.header.frame_id = base_link_;
      session_->waiting_status(session_->controller_time(status.header.stamp), problem, status);
      status_pub_.publish(status);
      if ((ros::Time::now() - waiting_since).toSec() > 2.0) {
        ROS_WARN_THROTTLE(2.0, "reactive_grasp: %s", status.stop_reason_text.c_str());
      }
      ros::Duration(0.05).sleep();
    }
    if (!ros::ok() || stop.load()) return false;
    stream_ = std::make_unique<RealtimeStream>(*model_, config_, rg::Span<const double>(q.data(), dof_));
    running_.store(true);
    planner_running_.store(true);
    if (params_.wrapper.command_mode == "trajectory") {
      // The measured positions lag the stream by the lead: the stream's own integral is what the
      // trajectory controller executes.
      stream_->set_position_resync(false);
      trajectory_ = std::make_unique<TrajectoryCommand>(
          joint_names_, config_.sample_period_s,
          static_cast<std::size_t>(std::lround(params_.wrapper.trajectory_horizon_s / config_.sample_period_s)),
          static_cast<std::size_t>(
              std::max(1L, std::lround(params_.wrapper.trajectory_overlap_s / config_.sample_period_s))),
          q.data());
      stream_thread_ = std::thread(&ReactiveGraspNode::trajectory_loop, this);
    } else {
      stream_thread_ = std::thread(&ReactiveGraspNode::stream_loop, this);
    }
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
      while (SteadyClock::now() < until && !(stream_->state() == RG_STREAM_STOPPED && stream_->samples() > from + 2)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      ROS_INFO("reactive_grasp: output ramped to zero, stopping");
    }
    running_.store(false);
    if (stream_thread_.joinable()) stream_thread_.join();
    if (trajectory_truncated_.load() > 0) {
      ROS_ERROR("reactive_grasp: %llu trajectories did not reach rest within trajectory/horizon (raise it)",
                static_cast<unsigned long long>(trajectory_truncated_.load()));
    }
  }

 private:
  struct JointSnapshot {
    bool ok = false;
    bool has_velocity = false;
    std::array<double, RG_MAX_DOF> q{};
    std::array<double, RG_MAX_DOF> qd{};
    SteadyClock::time_point received_at{};
    std::string problem = "no joint state received yet";
  };

  double clearance_radius() const {
    return config_d_max_.load(std::memory_order_relaxed) + params_.wrapper.map_clearance_margin_m;
  }

  // ---------------------------------------------------------------------------------------
  // Callbacks.

  void on_joint_state(const sensor_msgs::JointState::ConstPtr& msg) {
    std::array<double, RG_MAX_DOF> q{}, qd{};
    const JointStateMapper::Outcome o = mapper_->map(*msg, q.data(), qd.data());
    std::lock_guard<std::mutex> lock(state_mutex_);
    joint_state_.received_at = SteadyClock::now();
    joint_state_.ok = o.ok();
    if (o.ok()) {
      joint_state_.q = q;
      joint_state_.qd = qd;
      joint_state_.has_velocity = o.has_velocity;
      joint_state_.problem.clear();
    } else {
      joint_state_.problem = o.message;
    }
  }

  void on_target(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    const std::string refused = session_->set_target(target_in_base(*msg, *frames_, ros::Time::now()));
    if (!refused.empty()) {
      ROS_WARN_THROTTLE(1.0, "reactive_grasp: target rejected: %s (keeping the last good target)", refused.c_str());
    }
  }

  void on_cloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    if (!params_.wrapper.map_enabled) return;
    const CloudInBase cloud = cloud_in_base(*msg, *frames_);
    if (!cloud.ok) {
      ROS_WARN_THROTTLE(1.0, "reactive_grasp: point cloud dropped: %s", cloud.error.c_str());
      return;
    }
    map_->insert_cloud(cloud.points_xyz_m.data(), cloud.points_xyz_m.size() / 3, cloud.sensor_origin_m.data(),
                       params_.wrapper.map_max_range_m);
  }

  void on_hand(const geometry_msgs::PointStamped::ConstPtr& msg) {
    const std::string error = interaction_->on_hand_message(*msg, *frames_, SteadyClock::now());
    if (!error.empty()) ROS_WARN_THROTTLE(1.0, "reactive_grasp: operator hand dropped: %s", error.c_str());
  }

  // ---------------------------------------------------------------------------------------
  // The planner thread.

  double interaction_scale(const std::array<double, 3>& tool_m) {
    std::string error;
    const double scale = interaction_->speed_scale(tool_m, SteadyClock::now(), &error);
    if (!error.empty()) ROS_WARN_THROTTLE(5.0, "reactive_grasp: interaction speed scale failed: %s", error.c_str());
    return scale;
  }

  void planner_loop() {
    const WrapperParams& p = params_.wrapper;
    const auto period =
        std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(config_.setpoint_period_s));
    const double planner_rate = 1.0 / config_.setpoint_period_s;
    const int marker_every = std::max(1, static_cast<int>(std::lround(planner_rate / p.marker_rate_hz)));
    const int map_marker_every = p.map_marker_rate_hz > 0.0
                                     ? std::max(1, static_cast<int>(std::lround(planner_rate / p.map_marker_rate_hz)))
                                     : 0;
    auto next = SteadyClock::now();
    long cycle = 0;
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
      JointInput joint;
      joint.q_rad = js.q.data();
      joint.qd_rad_s = js.has_velocity ? js.qd.data() : nullptr;
      joint.problem = js.ok
                          ? joint_state_age_problem(std::chrono::duration<double>(now_steady - js.received_at).count(),
                                                    p.joint_state_timeout_s)
                          : js.problem;
      Status status;
      status.header.stamp = ros::Time::now();
      status.header.frame_id = base_link_;
      const double pick_scale = pick_->before_cycle();  // a new ~pick goal or a cancel; the goal's speed scale
      const double scale = (have_tool ? interaction_scale(tool) : 1.0) * pick_scale;
      const GraspSession::Cycle c = session_->cycle(session_->controller_time(ros::Time::now()), joint, scale, *stream_,
                                                    overruns_.load(std::memory_order_relaxed), status, out);
      status.stream_late_wakeups = late_wakeups_.load(std::memory_order_relaxed);
      status.stream_samples_skipped = samples_skipped_.load(std::memory_order_relaxed);
      status.stream_max_wakeup_latency = 1e-9 * static_cast<double>(max_latency_ns_.load(std::memory_order_relaxed));
      fill_map(params_.wrapper.map_enabled ? map_.get() : nullptr, status);
      status_pub_.publish(status);
      pick_->on_cycle(status, c.grasp_event);
      if (!joint.problem.empty()) {
        ROS_WARN_THROTTLE(1.0, "reactive_grasp: output ramping to zero: %s", joint.problem.c_str());
        continue;
      }
      if (!status.planner_ok) {
        ROS_ERROR_THROTTLE(1.0, "reactive_grasp: rg_controller_update failed: %s", status.stop_reason_text.c_str());
        continue;
      }
      tool = {{out.base_T_tool_position_m[0], out.base_T_tool_position_m[1], out.base_T_tool_position_m[2]}};
      have_tool = c.planned;
      if (c.planned) gripper_->on_planner_output(out);
      if (c.grasp_event) {
        grasp_pub_.publish(std_msgs::Empty());
        ROS_INFO("reactive_grasp: grasp event (%.3f m, %.3f rad from the target)", out.distance_to_target_m,
                 out.orientation_error_rad);
      }
      if (status.stop_reason == Status::STOP_OBSTACLE_ON_PATH) {
        ROS_WARN_THROTTLE(1.0, "reactive_grasp: %s", status.stop_reason_text.c_str());
      }
      if (cycle % marker_every == 0 && marker_pub_.getNumSubscribers() > 0) publish_markers(out);
      if (map_marker_every > 0 && cycle % map_marker_every == 0 && marker_pub_.getNumSubscribers() > 0) {
        publish_map_markers();
      }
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
    for (std::size_t k = 0; k < n; ++k) m.points.push_back(to_point(xyz + 3 * k));
    return m;
  }

  void publish_markers(const rg_planner_output& out) {
    visualization_msgs::MarkerArray array;
    std::size_t n_plus = 0, n_minus = 0;
    { session_->paths(&path_plus_, &n_plus, &path_minus_, &n_minus); }
    array.markers.push_back(line_marker("ee_minus", path_minus_.data(), n_minus, 0.3f, 0.5f, 1.0f));
    array.markers.push_back(line_marker("ee_plus", path_plus_.data(), n_plus, 0.1f, 0.9f, 0.2f));
    visualization_msgs::Marker blocked;
    blocked.header = array.markers.back().header;
    blocked.ns = "blocked_waypoint";
    blocked.type = visualization_msgs::Marker::SPHERE;
    blocked.action = out.blocked ? visualization_msgs::Marker::ADD : visualization_msgs::Marker::DELETE;
    blocked.pose.position = to_point(out.blocked_waypoint_m);
    blocked.pose.orientation.w = 1.0;
    blocked.scale.x = blocked.scale.y = blocked.scale.z = 0.03;
    blocked.color.r = 1.0f;
    blocked.color.a = 1.0f;
    array.markers.push_back(blocked);
    const InteractionArea::Shown shown = interaction_->shown();
    const rg_interaction_cylinder& cyl = shown.cylinder;
    visualization_msgs::Marker c;
    c.header = blocked.header;
    c.ns = "interaction_cylinder";
    c.type = visualization_msgs::Marker::CYLINDER;
    c.action = shown.visible ? visualization_msgs::Marker::ADD : visualization_msgs::Marker::DELETE;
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
    for (const OccupiedVoxel& v : voxels) m.points.push_back(to_point(v.center));
    array.markers.push_back(m);
    marker_pub_.publish(array);
  }

  // ---------------------------------------------------------------------------------------
  // The 1 kHz stream thread. Lock-free with respect to the node: RealtimeStream::tick reads the
  // planner's command from a triple buffer. (roscpp's publish() is the only non-real-time call
  // left; on a robot, the ros_control plugin JointVelocityController is the real-time path.)

  void stream_loop() {
    const WrapperParams& p = params_.wrapper;
    set_realtime_priority(p.realtime_priority);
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
      const long long late_ns = diff_ns(now, next);
      long long due = 1 + late_ns / period_ns;
      // Counters for ~status (only this thread writes them).
      if (late_ns > max_latency_ns_.load(std::memory_order_relaxed))
        max_latency_ns_.store(late_ns, std::memory_order_relaxed);
      if (due > 1) late_wakeups_.fetch_add(1, std::memory_order_relaxed);
      if (due > p.max_catch_up) {
        overruns_.fetch_add(1, std::memory_order_relaxed);
        samples_skipped_.fetch_add(static_cast<std::uint64_t>(due - 1), std::memory_order_relaxed);
        due = 1;
        next = now;
      } else {
        add_ns(next, period_ns * (due - 1));
      }
      for (long long k = 0; k < due; ++k) {
        const RealtimeStream::Sample s = stream_->tick(qd.data());
        for (std::size_t i = 0; i < dof_; ++i) cmd.data[i] = qd[i];
        command_pub_.publish(cmd);
        if (p.publish_stream_diagnostics) {
          diag.header.stamp = ros::Time::now();
          diag.index = s.index;
          diag.state = static_cast<uint8_t>(s.state);
          for (std::size_t i = 0; i < dof_; ++i) diag.velocity[i] = qd[i];
          stream_pub_.publish(diag);
        }
      }
    }
  }

  // ---------------------------------------------------------------------------------------
  // The 1 kHz stream thread of command_mode "trajectory" (trajectory_command.h): the same stream,
  // published as timestamped trajectories. Sample k is stamped at its deadline plus the lead, on
  // ROS time; samples are never skipped (their stamps are the schedule). After a wake-up later
  // than the lead the controller has already executed the samples it held, the last message's
  // future without a new command: they are emitted without one too, so that the stream stays what
  // the robot did, and the command is taken by the first sample still ahead of the controller.
  // One message per wake-up that applied a command, after its last sample (a catch-up that applied
  // two would otherwise send two back to back, and the controller keeps only the newer), or
  // earlier if the command would otherwise fall out of the message's overlap.

  void trajectory_loop() {
    const WrapperParams& p = params_.wrapper;
    set_realtime_priority(p.realtime_priority);
    const long period_ns = std::lround(config_.sample_period_s * 1e9);
    const long long lead_ns = std::llround(p.trajectory_lead_s * 1e9);
    StreamSample diag;
    diag.velocity.assign(dof_, 0.0);
    std::array<double, RG_MAX_DOF> qd{};
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    const timespec mono0 = next;
    const ros::Time ros0 = ros::Time::now();
    const long long overlap = static_cast<long long>(trajectory_->overlap());
    long long pending_since = 0;  // samples since the oldest command no message carries yet
    bool pending = true;          // the first message: the stream at rest
    while (running_.load(std::memory_order_relaxed)) {
      add_ns(next, period_ns);
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      timespec now{};
      clock_gettime(CLOCK_MONOTONIC, &now);
      const long long late_ns = std::max(0LL, diff_ns(now, next));
      const long long due = 1 + late_ns / period_ns;
      if (late_ns > max_latency_ns_.load(std::memory_order_relaxed))
        max_latency_ns_.store(late_ns, std::memory_order_relaxed);
      if (due > 1) late_wakeups_.fetch_add(1, std::memory_order_relaxed);
      // Samples [0, executed) of the due ones were due at the controller already.
      const long long executed = late_ns > lead_ns ? (late_ns - lead_ns) / period_ns + 1 : 0;
      if (executed > 0) overruns_.fetch_add(1, std::memory_order_relaxed);
      for (long long k = 0; k < due; ++k) {
        const RealtimeStream::Sample s = stream_->tick(qd.data(), k >= executed);
        trajectory_->advance(qd.data());
        if (p.publish_stream_diagnostics) {
          diag.header.stamp = ros::Time::now();
          diag.index = s.index;
          diag.state = static_cast<uint8_t>(s.state);
          for (std::size_t i = 0; i < dof_; ++i) diag.velocity[i] = qd[i];
          stream_pub_.publish(diag);
        }
        if (s.applied_command && !pending) {
          pending = true;
          pending_since = 0;
        } else if (pending) {
          ++pending_since;
        }
        // The message starts `overlap` samples before this one: the sample before the oldest
        // command it carries must be among them.
        if (pending && (k + 1 == due || pending_since + 1 >= overlap)) {
          ros::Duration due_at;
          due_at.fromNSec(diff_ns(next, mono0) + k * period_ns + lead_ns);
          if (trajectory_->build(*stream_, ros0 + due_at)) {
            command_pub_.publish(trajectory_->message());
            if (!trajectory_->ends_at_rest()) trajectory_truncated_.fetch_add(1, std::memory_order_relaxed);
          }
          pending = false;
        }
      }
      add_ns(next, period_ns * (due - 1));
    }
  }

  static void set_realtime_priority(int priority) {
    if (priority <= 0) return;
    sched_param sp{};
    sp.sched_priority = priority;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0) {
      ROS_WARN("reactive_grasp: could not set SCHED_FIFO priority %d for the 1 kHz thread (running without)", priority);
    }
  }

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;

  Parameters params_;  // read once in init(); constant afterwards
  std::string base_link_;
  std::vector<std::string> joint_names_;
  std::size_t dof_ = 0;
  std::unique_ptr<rg::Model> model_;
  rg_config config_{};  // as created (the stream's); reconfigure changes the session's copy
  std::atomic<double> config_d_max_{0.25};
  std::unique_ptr<JointStateMapper> mapper_;
  std::unique_ptr<GraspSession> session_;
  std::unique_ptr<FrameResolver> frames_;
  std::vector<double> path_plus_ = std::vector<double>(3 * 1024);
  std::vector<double> path_minus_ = std::vector<double>(3 * 1024);

  std::mutex state_mutex_;
  JointSnapshot joint_state_;

  std::unique_ptr<ClearanceMap> map_;

  std::unique_ptr<InteractionArea> interaction_;

  std::unique_ptr<GripperLink> gripper_;
  std::unique_ptr<ExternalForceLink> force_;

  std::unique_ptr<RealtimeStream> stream_;
  std::unique_ptr<TrajectoryCommand> trajectory_;  // command_mode "trajectory"
  std::atomic<std::uint64_t> trajectory_truncated_{0};
  std::atomic<bool> running_{false};
  std::atomic<bool> planner_running_{false};
  std::atomic<std::uint64_t> overruns_{0};
  std::atomic<std::uint64_t> late_wakeups_{0}, samples_skipped_{0};
  std::atomic<long long> max_latency_ns_{0};
  std::thread planner_thread_, stream_thread_;

  ros::Publisher command_pub_, stream_pub_, status_pub_, grasp_pub_, marker_pub_;
  ros::Subscriber joint_state_sub_, target_sub_, cloud_sub_, hand_sub_;
  std::vector<ros::ServiceServer> services_;  // ~start, ~stop, ~abort, ~clear_target
  std::unique_ptr<PickActionServer> pick_;    // ~pick (planner thread after start_loops)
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
