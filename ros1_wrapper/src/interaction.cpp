#include "reactive_grasp_ros/interaction.h"

#include <cmath>

#include "reactive_grasp.hpp"

namespace reactive_grasp_ros {
namespace {

rg_interaction_cylinder static_cylinder(const WrapperParams& p) {
  rg_interaction_cylinder c{};
  for (int i = 0; i < 3; ++i) c.base_center_m[i] = p.interaction_center_m[i];
  c.radius_m = p.interaction_radius_m;
  c.height_m = p.interaction_height_m;
  return c;
}

}  // namespace

InteractionArea::InteractionArea(const WrapperParams& p)
    : static_cylinder_(static_cylinder(p)),
      enabled_(p.interaction_enabled),
      slow_distance_m_(p.interaction_slow_distance_m),
      min_scale_(p.interaction_min_scale),
      hand_timeout_s_(p.interaction_hand_timeout_s),
      hand_cylinder_(static_cylinder_) {}

bool InteractionArea::update_hand(const std::array<double, 3>& base_p_hand_m, Clock::time_point now) {
  if (!std::isfinite(base_p_hand_m[0]) || !std::isfinite(base_p_hand_m[1]) || !std::isfinite(base_p_hand_m[2])) {
    return false;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  // The area follows the hand: an upright cylinder under it, on the static cylinder's floor.
  hand_cylinder_.base_center_m[0] = base_p_hand_m[0];
  hand_cylinder_.base_center_m[1] = base_p_hand_m[1];
  hand_cylinder_.base_center_m[2] = static_cylinder_.base_center_m[2];
  hand_at_ = now;
  hand_seen_ = true;
  return true;
}

std::string InteractionArea::on_hand_message(const geometry_msgs::PointStamped& msg, const FrameResolver& frames,
                                             Clock::time_point now) {
  std::array<double, 3> hand{};
  std::string error;
  if (!point_in_base(msg, frames, &hand, &error)) return error;
  if (!update_hand(hand, now)) return "the hand's position is not finite";
  return "";
}

double InteractionArea::speed_scale(const std::array<double, 3>& base_p_tool_m, Clock::time_point now,
                                    std::string* error) const {
  rg_interaction_cylinder cyl{};
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const bool hand_fresh = hand_seen_ && std::chrono::duration<double>(now - hand_at_).count() < hand_timeout_s_;
    if (hand_fresh) {
      cyl = hand_cylinder_;
    } else if (enabled_) {
      cyl = static_cylinder_;
    } else {
      return 1.0;
    }
  }
  const auto scale = reactive_grasp::try_interaction_speed_scale(cyl, base_p_tool_m, slow_distance_m_, min_scale_);
  if (!scale) {
    if (error != nullptr) *error = scale.message();
    return min_scale_;
  }
  return *scale;
}

InteractionArea::Shown InteractionArea::shown() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Shown s;
  s.visible = enabled_ || hand_seen_;
  s.cylinder = hand_seen_ ? hand_cylinder_ : static_cylinder_;
  return s;
}

}  // namespace reactive_grasp_ros
