// The pick as ROS users drive a grasp (MoveIt's pick, franka_gripper's actions): the ~pick action
// server (reactive_grasp_ros/Pick) of reactive_grasp_node, and the "pick done" / "pick failed:
// reason" log lines, on top of GraspSession (the services' state machine) and ~status.
//
//   goal:     GraspSession::clear_target, the goal's object pose (if any) as a target, start;
//   feedback: from each planner cycle's Status (phase, attempt, distance, speed scale);
//   result:   done at PHASE_DONE (the grasp event with pick_enabled false); failed at PHASE_FAILED
//             with the core's reason, at the goal's timeout, or when ~abort stopped the arm;
//   cancel:   GraspSession::stop (the core's smooth stop), preempted.
//
// Threads: everything runs on the planner thread, in on_cycle: it polls the server for a new goal or
// a cancel (within a planner period), so no lock of this class meets actionlib's (which holds its
// own while it calls goal callbacks). Nothing here runs in the 1 kHz loop.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <actionlib/server/simple_action_server.h>
#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>

#include "reactive_grasp_ros/PickAction.h"
#include "reactive_grasp_ros/Status.h"
#include "reactive_grasp_ros/grasp_session.h"

namespace reactive_grasp_ros {

/// What ended a pick: "" while it goes on; `done` with the reason otherwise.
struct PickOutcome {
  bool ended = false;
  bool done = false;
  std::string reason;
};

/// The end of a pick as one cycle's status says it (`pick_enabled`: the core's parameter; without
/// the pick phases the grasp event ends it). Pure: the unit the server and its tests share.
PickOutcome pick_outcome(const Status& status, bool grasp_event, bool pick_enabled);

/// The log line of a failed pick: "pick failed: <reason>" (`reason` as is when it starts so).
std::string pick_failed_line(const std::string& reason);

class PickActionServer {
 public:
  /// Sets the target from a goal's object pose ("" or why it was refused).
  using TargetSink = std::function<std::string(const geometry_msgs::PoseStamped&)>;

  /// Advertises `pnh`'s "pick" action. `session` must outlive this; `log_name` starts each log line.
  PickActionServer(ros::NodeHandle& pnh, GraspSession& session, bool pick_enabled, TargetSink set_target,
                   std::string log_name);
  ~PickActionServer();
  PickActionServer(const PickActionServer&) = delete;
  PickActionServer& operator=(const PickActionServer&) = delete;

  /// Planner thread, before a cycle: takes a new goal or a cancel. Returns the active goal's speed
  /// scale (1 without a goal), for the cycle's external scale.
  double before_cycle();

  /// Planner thread, after every cycle: feedback, the goal's end, and the pick's log lines.
  void on_cycle(const Status& status, bool grasp_event);

 private:
  void accept_goal();
  void finish(bool done, const PickResult& result);

  GraspSession& session_;
  bool pick_enabled_;
  TargetSink set_target_;
  std::string log_name_;
  actionlib::SimpleActionServer<PickAction> server_;
  // The active goal.
  bool active_ = false;
  bool armed_ = false;  // a cycle after the goal showed no finished pick: its end is this goal's
  double speed_scale_ = 1.0;
  ros::WallTime goal_start_;
  double timeout_s_ = 0.0;
  ros::WallTime last_feedback_;
  std::uint8_t last_phase_ = 255;
  std::uint32_t last_attempt_ = 0;
  // The log lines (planner thread only): once per pick.
  std::uint8_t logged_phase_ = Status::PHASE_IDLE;
};

}  // namespace reactive_grasp_ros
