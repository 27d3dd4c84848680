// One grasp controller as the node and the ros_control plugin both run it: the core's controller,
// the start / stop / abort / clear-target state machine behind the ~start, ~stop, ~abort and
// ~clear_target services, the target's health, the grasp latch, and the planner cycle (joint
// state check, rg_controller_update, the setpoint or stop handed to the 1 kHz stream, ~status),
// the gripper state reported to the core's pick phases and the external force on the tool (handed
// to the core by the planner cycle).
//
// The callers only move data: messages in (conversions.h), the cycle at the planner rate, the
// status and the grasp event out. Every method may be called from any thread (one mutex, never
// taken by the 1 kHz side: the stream is fed through RealtimeStream's lock-free buffer).
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <ros/node_handle.h>
#include <ros/service_server.h>
#include <ros/time.h>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/Status.h"
#include "reactive_grasp_ros/conversions.h"
#include "reactive_grasp_ros/realtime_stream.h"

namespace reactive_grasp_ros {

/// The joint state of one planner cycle.
struct JointInput {
  const double* q_rad = nullptr;     ///< dof values
  const double* qd_rad_s = nullptr;  ///< dof values, or nullptr (the core differentiates q)
  std::string problem;               ///< non-empty: unusable (missing joint, NaN, stale): hold at zero
};

/// "joint state stale: last one 0.123 s ago (timeout 0.100 s)" if `age_s > timeout_s`, else "".
std::string joint_state_age_problem(double age_s, double timeout_s);

class GraspSession {
 public:
  /// Takes the controller (configured, with its base frame name set). `t0` is the controller's
  /// clock origin (controller time = ROS time - t0). Without `autostart` the controller holds
  /// still (rg_controller_request_stop) until start().
  GraspSession(reactive_grasp::Controller controller, const ros::Time& t0, bool autostart);

  double controller_time(const ros::Time& t) const { return (t - t0_).toSec(); }

  /// Hands a converted target to the core (at its stamp); a refused one is recorded with the
  /// reason, the last good target stays. Returns "" or the reason.
  std::string set_target(const TargetInBase& target);

  /// Reports the gripper's state to the core (rg_controller_set_gripper_state, stamp in controller
  /// time); a refused one changes nothing and is counted. Returns "" or the reason.
  std::string set_gripper_state(const rg_gripper_state& state);
  /// Counts a gripper state the caller refused before the core saw it (a broken message).
  void reject_gripper_state();

  /// Takes a converted force report (force_in_base): the next planner cycle hands it to the core
  /// (rg_controller_set_external_force, its stamp in controller time) before rg_controller_update,
  /// so the core hears of forces from the planner thread only; a newer report replaces one still
  /// waiting (the core keeps only the latest anyway). A failed conversion is counted and its
  /// reason kept for ~status. Returns "" or the reason.
  std::string set_external_force(const ForceInBase& force);

  // The services. Each returns the message for the std_srvs/Trigger response.
  std::string start();         ///< resume (rg_controller_resume)
  std::string stop();          ///< smooth stop by the core (rg_controller_request_stop)
  std::string abort();         ///< the stream ramps to zero at the next cycle; target forgotten; until start()
  std::string clear_target();  ///< forget the target, the path and the grasp latch (next object)

  /// rg_controller_set_config; a refused configuration leaves the previous one in place.
  reactive_grasp::Status set_config(const rg_config& config);
  rg_config config();

  /// The clearance callback (see reactive_grasp::Controller::set_clearance).
  template <class F>
  void set_clearance(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    controller_.set_clearance(std::forward<F>(f));
  }

  /// EE+ and EE- of the last cycle (for markers); the vectors hold 3 values per point.
  void paths(std::vector<double>* plus, std::size_t* n_plus, std::vector<double>* minus, std::size_t* n_minus);

  /// What a cycle produced besides the status.
  struct Cycle {
    bool planned = false;      ///< rg_controller_update ran and succeeded (`out` is valid)
    bool grasp_event = false;  ///< publish the grasp event (once per target)
  };

  /// One planner cycle at controller time `t_s`: holds the output at zero if `joint` has a
  /// problem (one stop request to the stream), else plans with `speed_scale` in [0, 1] and hands
  /// the setpoint to `stream` (not while aborted). Fills every field of `status` except the
  /// header.
  Cycle cycle(double t_s, const JointInput& joint, double speed_scale, RealtimeStream& stream, std::uint64_t overruns,
              Status& status, rg_planner_output& out);

  /// The status before the first cycle (waiting for a usable joint state) at controller time `t_s`.
  void waiting_status(double t_s, const std::string& problem, Status& status);

 private:
  void fill_session(double t_s, Status& status);  // under mutex_; t_s: controller time of the status
  void hand_over_force();                         // under mutex_

  std::mutex mutex_;
  reactive_grasp::Controller controller_;
  ros::Time t0_;
  bool started_;
  bool aborted_ = false;
  bool grasped_ = false;
  bool target_ok_ = false;
  std::string last_target_error_;
  std::uint64_t targets_accepted_ = 0, targets_rejected_ = 0;
  bool have_gripper_state_ = false;
  rg_gripper_state gripper_state_{};
  std::uint64_t gripper_states_rejected_ = 0;
  bool force_pending_ = false, have_force_ = false;
  rg_external_force pending_force_{}, force_{};  // waiting for the next cycle; the last the core took
  std::uint64_t forces_accepted_ = 0, forces_rejected_ = 0;
  std::string last_force_error_;
  std::atomic<bool> abort_requested_{false};
  bool stopped_for_joint_state_ = false;  // planner thread only
};

}  // namespace reactive_grasp_ros

namespace reactive_grasp_ros {

/// ~start, ~stop, ~abort, ~clear_target (std_srvs/Trigger) on `nh`, calling `session`'s methods
/// of those names. Keep the returned servers alive as long as the services should exist.
std::vector<ros::ServiceServer> advertise_session_services(ros::NodeHandle& nh, GraspSession& session);

}  // namespace reactive_grasp_ros
