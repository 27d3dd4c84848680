// rostests of the ~pick action (reactive_grasp_ros/Pick) on the simulated loop (sim.launch, the node
// with autostart false: it holds still until a goal comes), each in its own .test file:
//
//   PickAction.GoalsAreCheckedCancelledTimedOutThenOnePicksTheObject   (sim_pick_action.test)
//   PickAction.EmptyClosuresFailTheGoalWithTheCoreReason                (sim_pick_action_empty.test)
//
// Judged from the action's own messages, ~status, /rosout and the simulated hand's finger joints.
#include <gtest/gtest.h>

#include <actionlib/client/simple_action_client.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/JointState.h>
#include <std_srvs/Trigger.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pick_checks.h"
#include "reactive_grasp_ros/GripperCommand.h"
#include "reactive_grasp_ros/PickAction.h"
#include "reactive_grasp_ros/Status.h"
#ifdef REACTIVE_GRASP_ROS_HAVE_CONTROL_MSGS
#include <control_msgs/GripperCommand.h>
#endif

using reactive_grasp_ros::PickAction;
using reactive_grasp_ros::PickFeedback;
using reactive_grasp_ros::PickGoal;
using reactive_grasp_ros::PickResult;
using reactive_grasp_ros::Status;
using Client = actionlib::SimpleActionClient<PickAction>;
using State = actionlib::SimpleClientGoalState;

namespace {

/// Feedback of the current goal, the node's log lines, its status and the finger joints.
struct Watch {
  Watch() {
    ros::NodeHandle nh;
    rosout_ = nh.subscribe<rosgraph_msgs::Log>("/rosout", 200, [this](const rosgraph_msgs::Log::ConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      if (m->name == "/reactive_grasp") log.push_back(m->msg);
    });
    status_ = nh.subscribe<Status>("/reactive_grasp/status", 100, [this](const Status::ConstPtr& s) {
      std::lock_guard<std::mutex> lock(mutex);
      status = *s;
      ++statuses;
    });
    commands_ = nh.subscribe<reactive_grasp_ros::GripperCommand>(
        "/reactive_grasp/gripper_command", 20, [this](const reactive_grasp_ros::GripperCommand::ConstPtr& c) {
          std::lock_guard<std::mutex> lock(mutex);
          commands.push_back(*c);
        });
#ifdef REACTIVE_GRASP_ROS_HAVE_CONTROL_MSGS
    control_commands_ = nh.subscribe<control_msgs::GripperCommand>(
        "/reactive_grasp/gripper_command_position", 20, [this](const control_msgs::GripperCommand::ConstPtr& c) {
          std::lock_guard<std::mutex> lock(mutex);
          control_commands.push_back(*c);
        });
#endif
    joints_ =
        nh.subscribe<sensor_msgs::JointState>("/joint_states", 10, [this](const sensor_msgs::JointState::ConstPtr& j) {
          std::lock_guard<std::mutex> lock(mutex);
          if (reactive_grasp_ros::test::finger_width_of(*j) >= 0.0)
            finger_width_m = reactive_grasp_ros::test::finger_width_of(*j);
        });
  }

  /// Sends `goal` and waits up to `timeout_s` for its result; the feedback goes to `feedback`.
  State run(Client& client, const PickGoal& goal, double timeout_s) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      feedback.clear();
    }
    client.sendGoal(goal, Client::SimpleDoneCallback(), Client::SimpleActiveCallback(),
                    [this](const reactive_grasp_ros::PickFeedbackConstPtr& f) {
                      std::lock_guard<std::mutex> lock(mutex);
                      feedback.push_back(*f);
                    });
    client.waitForResult(ros::Duration(timeout_s));
    return client.getState();
  }

  bool logged(const std::string& prefix, double timeout_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < until) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (const auto& l : log)
          if (l.rfind(prefix, 0) == 0) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  std::mutex mutex;
  std::vector<PickFeedback> feedback;
  std::vector<std::string> log;
  Status status;
  std::size_t statuses = 0;
  double finger_width_m = -1.0;
  std::vector<reactive_grasp_ros::GripperCommand> commands;
#ifdef REACTIVE_GRASP_ROS_HAVE_CONTROL_MSGS
  std::vector<control_msgs::GripperCommand> control_commands;
#endif

 private:
  ros::Subscriber rosout_, status_, joints_, commands_, control_commands_;
};

/// The phases of the feedback, each run once.
std::vector<std::uint8_t> phase_runs(const std::vector<PickFeedback>& feedback) {
  std::vector<std::uint8_t> runs;
  for (const auto& f : feedback)
    if (runs.empty() || runs.back() != f.phase) runs.push_back(f.phase);
  return runs;
}

std::string names(const std::vector<PickFeedback>& feedback) {
  std::string s;
  for (const auto& f : feedback) s += " " + f.phase_name + "/" + std::to_string(f.attempt);
  return s;
}

bool restart_conveyor() {
  std_srvs::Trigger t;
  return ros::service::waitForService("/conveyor_target/restart", ros::Duration(10.0)) &&
         ros::service::call("/conveyor_target/restart", t) && t.response.success;
}

}  // namespace

TEST(PickAction, GoalsAreCheckedCancelledTimedOutThenOnePicksTheObject) {
  Watch w;
  Client client("/reactive_grasp/pick", true);
  ASSERT_TRUE(client.waitForServer(ros::Duration(30.0))) << "no ~pick action server";
  {
    // The node holds still until a goal (autostart false).
    std::this_thread::sleep_for(std::chrono::seconds(1));
    std::lock_guard<std::mutex> lock(w.mutex);
    ASSERT_GT(w.statuses, 0u) << "no ~status";
    EXPECT_FALSE(w.status.started);
  }

  // A goal outside its ranges is refused at once, with the reason.
  PickGoal bad;
  bad.speed_scale = 1.5;
  ASSERT_EQ(w.run(client, bad, 5.0), State::ABORTED);
  EXPECT_FALSE(client.getResult()->done);
  EXPECT_NE(client.getResult()->reason.find("speed_scale must be in [0, 1]"), std::string::npos)
      << client.getResult()->reason;

  // A timeout shorter than any pick: failed with the reason, the arm stopped.
  PickGoal quick;
  quick.timeout = 0.5;
  ASSERT_EQ(w.run(client, quick, 10.0), State::ABORTED);
  EXPECT_FALSE(client.getResult()->done);
  EXPECT_EQ(client.getResult()->reason.rfind("timeout after 0.5 s", 0), 0u) << client.getResult()->reason;
  EXPECT_GE(client.getResult()->duration, 0.5);
  EXPECT_TRUE(w.logged("reactive_grasp: pick failed: timeout after 0.5 s", 5.0));

  // Cancelled while approaching: preempted, the arm stops (the status says not started).
  PickGoal cancelled;
  cancelled.timeout = 30.0;
  client.sendGoal(cancelled);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  client.cancelGoal();
  ASSERT_TRUE(client.waitForResult(ros::Duration(5.0)));
  EXPECT_EQ(client.getState(), State::PREEMPTED);
  EXPECT_EQ(client.getResult()->reason, "cancelled");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  {
    std::lock_guard<std::mutex> lock(w.mutex);
    EXPECT_FALSE(w.status.started);
  }

  // The pick: the object back at the start of the belt, a goal with its poses from ~target.
  ASSERT_TRUE(restart_conveyor());
  PickGoal goal;
  goal.timeout = 40.0;
  const State state = w.run(client, goal, 45.0);
  // /rosout arrives on its own connection, possibly after the action's result: wait for the line
  // before holding the watch's lock (its callbacks take it).
  const bool done_logged = w.logged("reactive_grasp: pick done", 5.0);
  std::lock_guard<std::mutex> lock(w.mutex);
  ASSERT_EQ(state, State::SUCCEEDED) << client.getResult()->reason << "; feedback:" << names(w.feedback);
  const PickResult& r = *client.getResult();
  EXPECT_TRUE(r.done);
  EXPECT_EQ(r.reason, "pick done");
  EXPECT_EQ(r.stop_reason, Status::STOP_PICK_DONE);
  EXPECT_EQ(r.attempts, 1u);
  EXPECT_GT(r.duration, 0.0);
  EXPECT_LT(r.duration, 40.0);
  // Feedback: the pick's phases in order, one attempt, finite distances and scales in [0, 1].
  const std::vector<std::uint8_t> runs = phase_runs(w.feedback);
  std::vector<std::uint8_t> pick_phases;
  for (std::uint8_t p : runs)
    if (p == Status::PHASE_DESCENDING || p == Status::PHASE_CLOSING || p == Status::PHASE_LIFTING)
      pick_phases.push_back(p);
  EXPECT_EQ(pick_phases,
            (std::vector<std::uint8_t>{Status::PHASE_DESCENDING, Status::PHASE_CLOSING, Status::PHASE_LIFTING}))
      << "feedback:" << names(w.feedback);
  EXPECT_GE(w.feedback.size(), 10u);
  for (const PickFeedback& f : w.feedback) {
    EXPECT_TRUE(std::isfinite(f.distance_to_target));
    EXPECT_GE(f.speed_scale, 0.0);
    EXPECT_LE(f.speed_scale, 1.0);
    EXPECT_LE(f.attempt, 1u);
  }
  // Independently of the controller: the simulated hand's fingers stalled on the 5 cm cube.
  EXPECT_NEAR(w.finger_width_m, 0.05, 0.005);
  EXPECT_TRUE(done_logged) << "no \"pick done\" on /rosout";
#ifdef REACTIVE_GRASP_ROS_HAVE_CONTROL_MSGS
  // The same commands as control_msgs/GripperCommand: OPEN at half the opening, CLOSE to 0 with the force.
  ASSERT_EQ(w.control_commands.size(), w.commands.size());
  ASSERT_FALSE(w.commands.empty());
  for (std::size_t k = 0; k < w.commands.size(); ++k) {
    const auto& c = w.commands[k];
    if (c.command == reactive_grasp_ros::GripperCommand::OPEN) {
      EXPECT_DOUBLE_EQ(w.control_commands[k].position, 0.5 * c.width_m);
    } else {
      EXPECT_EQ(w.control_commands[k].position, 0.0);
      EXPECT_DOUBLE_EQ(w.control_commands[k].max_effort, c.force_n);
      EXPECT_GT(c.force_n, 0.0);
    }
  }
#endif
}

TEST(PickAction, EmptyClosuresFailTheGoalWithTheCoreReason) {
  // The simulated hand is given no object (sim_pick_action_empty.test): every closure is empty; the
  // goal fails after pick_max_attempts with the core's reason.
  Watch w;
  int max_attempts = 0;
  ASSERT_TRUE(ros::param::get("/reactive_grasp/pick_max_attempts", max_attempts));
  Client client("/reactive_grasp/pick", true);
  ASSERT_TRUE(client.waitForServer(ros::Duration(30.0))) << "no ~pick action server";
  PickGoal goal;
  goal.timeout = 80.0;
  const State state = w.run(client, goal, 90.0);
  // One line "pick failed: <reason>" (the core's text already starts with "pick failed"), waited for
  // before holding the watch's lock; a duplicate would arrive within the extra half second.
  const std::string reason = client.getResult()->reason;
  const std::string line =
      "reactive_grasp: " + (reason.rfind("pick failed", 0) == 0 ? reason : "pick failed: " + reason);
  const bool failed_logged = w.logged(line, 5.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::lock_guard<std::mutex> lock(w.mutex);
  ASSERT_EQ(state, State::ABORTED) << client.getResult()->reason << "; feedback:" << names(w.feedback);
  const PickResult& r = *client.getResult();
  EXPECT_FALSE(r.done);
  EXPECT_EQ(r.stop_reason, Status::STOP_PICK_FAILED);
  EXPECT_EQ(r.attempts, static_cast<std::uint32_t>(max_attempts));
  EXPECT_FALSE(r.reason.empty());
  EXPECT_EQ(r.reason, w.status.stop_reason_text);  // the core's reason, as ~status says it
  EXPECT_TRUE(failed_logged) << "no \"" << line << "\" on /rosout";
  EXPECT_EQ(std::count(w.log.begin(), w.log.end(), line), 1) << "more than one \"" << line << "\" on /rosout";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_pick_action");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return rc;
}
