// The operator's interaction area (§4.3 of the paper): the speed scale near the operator's hand,
// shared by reactive_grasp_node and the ros_control plugin.
//
// An upright cylinder in the base frame: the static one of the parameters (interaction/center,
// radius, height), or, while hand messages keep coming (younger than interaction/hand_timeout),
// one under the operator's hand on the static cylinder's floor. Without a fresh hand the static
// cylinder applies if interaction/enabled, else no area (scale 1). The scale itself is the core's
// rg_interaction_cylinder_speed_scale (1 beyond slow_distance, linear down to min_scale at the
// cylinder, min_scale inside).
//
// Threads: update_hand() runs on a ROS callback thread, speed_scale() and shown() on the planner
// thread; a mutex guards the hand. Neither belongs on the 1 kHz path (the scale goes to the
// planner cycle, rg_controller_set_speed_scale).
#pragma once

#include <array>
#include <chrono>
#include <mutex>
#include <string>

#include <geometry_msgs/PointStamped.h>

#include "reactive_grasp.h"
#include "reactive_grasp_ros/conversions.h"
#include "reactive_grasp_ros/parameters.h"

namespace reactive_grasp_ros {

class InteractionArea {
 public:
  using Clock = std::chrono::steady_clock;

  /// The static cylinder and the scale's parameters (interaction/*, validated by load_parameters).
  explicit InteractionArea(const WrapperParams& p);

  /// The operator's hand at `base_p_hand_m` (base frame), received at `now`. Ignores a
  /// non-finite position (returns false).
  bool update_hand(const std::array<double, 3>& base_p_hand_m, Clock::time_point now);

  /// ~operator_hand: the message's point into the base frame (tf), then update_hand(). Returns ""
  /// or why the message was dropped.
  std::string on_hand_message(const geometry_msgs::PointStamped& msg, const FrameResolver& frames,
                              Clock::time_point now);

  /// The speed scale for a tool at `base_p_tool_m` at `now`. If the core refuses the input
  /// (non-finite tool position), min_scale and the reason in `*error` (if given).
  double speed_scale(const std::array<double, 3>& base_p_tool_m, Clock::time_point now,
                     std::string* error = nullptr) const;

  /// The cylinder to draw: the hand's once seen (else the static one), and whether to draw it.
  struct Shown {
    bool visible = false;
    rg_interaction_cylinder cylinder{};
  };
  Shown shown() const;

 private:
  const rg_interaction_cylinder static_cylinder_;
  const bool enabled_;
  const double slow_distance_m_, min_scale_, hand_timeout_s_;

  mutable std::mutex mutex_;
  rg_interaction_cylinder hand_cylinder_{};
  bool hand_seen_ = false;
  Clock::time_point hand_at_{};
};

}  // namespace reactive_grasp_ros
