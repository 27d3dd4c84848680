// InteractionArea (interaction.h): the §4.3 speed scale the node and the plugin apply, checked
// against the closed form of rg_interaction_cylinder_speed_scale (distance d to the solid upright
// cylinder; scale = min_scale + (1 - min_scale) * clamp(d / slow_distance, 0, 1)) computed here
// independently, and the hand's timeout.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

#include "reactive_grasp_ros/interaction.h"
#include "reactive_grasp_ros/parameters.h"

using reactive_grasp_ros::InteractionArea;
using reactive_grasp_ros::WrapperParams;
using Clock = InteractionArea::Clock;
using P3 = std::array<double, 3>;

namespace {

WrapperParams params(bool enabled) {
  WrapperParams p = reactive_grasp_ros::default_parameters().wrapper;
  p.interaction_enabled = enabled;
  p.interaction_center_m = {{0.5, 0.5, 0.1}};
  p.interaction_radius_m = 0.3;
  p.interaction_height_m = 1.0;
  p.interaction_slow_distance_m = 0.5;
  p.interaction_min_scale = 0.2;
  p.interaction_hand_timeout_s = 1.0;
  return p;
}

// The closed form, written from the cylinder's geometry (not from the core's code).
double expected(const P3& c, double r, double h, const P3& p, double slow, double min_scale) {
  const double radial = std::max(0.0, std::hypot(p[0] - c[0], p[1] - c[1]) - r);
  const double below = c[2] - p[2], above = p[2] - (c[2] + h);
  const double axial = std::max({0.0, below, above});
  const double d = std::hypot(radial, axial);
  return min_scale + (1.0 - min_scale) * std::min(1.0, d / slow);
}

std::chrono::milliseconds ms(int n) { return std::chrono::milliseconds(n); }

}  // namespace

TEST(InteractionArea, StaticCylinderFarInsideAndBetween) {
  const InteractionArea area(params(true));
  const Clock::time_point t = Clock::now();
  EXPECT_EQ(area.speed_scale({{3.0, 3.0, 0.5}}, t), 1.0);                        // far away
  EXPECT_EQ(area.speed_scale({{1.31, 0.5, 0.5}}, t), 1.0);                       // just beyond slow_distance (d = 0.51)
  EXPECT_DOUBLE_EQ(area.speed_scale({{0.5, 0.5, 0.5}}, t), 0.2);                 // on the axis
  EXPECT_DOUBLE_EQ(area.speed_scale({{0.7, 0.6, 1.0}}, t), 0.2);                 // inside, off the axis
  EXPECT_NEAR(area.speed_scale({{1.0, 0.5, 0.5}}, t), 0.2 + 0.8 * 0.4, 1e-12);   // d = 0.2 radially
  EXPECT_NEAR(area.speed_scale({{0.5, 0.5, 1.4}}, t), 0.2 + 0.8 * 0.6, 1e-12);   // d = 0.3 above the top
  EXPECT_NEAR(area.speed_scale({{0.5, 0.5, 0.0}}, t), 0.2 + 0.8 * 0.2, 1e-12);   // d = 0.1 below the floor
  EXPECT_NEAR(area.speed_scale({{0.95, 0.5, 1.3}}, t), 0.2 + 0.8 * 0.5, 1e-12);  // d = hypot(0.15, 0.2) = 0.25
  // A grid around the cylinder against the closed form; the scale is in [min_scale, 1].
  for (double x = -0.5; x <= 1.5; x += 0.0625) {
    for (double z = -0.6; z <= 1.8; z += 0.075) {
      const P3 tool{{x, 0.5 + 0.3 * x, z}};
      const double s = area.speed_scale(tool, t);
      EXPECT_NEAR(s, expected({{0.5, 0.5, 0.1}}, 0.3, 1.0, tool, 0.5, 0.2), 1e-12) << x << " " << z;
      EXPECT_GE(s, 0.2);
      EXPECT_LE(s, 1.0);
    }
  }
}

TEST(InteractionArea, DisabledWithoutHandIsOne) {
  const InteractionArea area(params(false));
  EXPECT_EQ(area.speed_scale({{0.5, 0.5, 0.5}}, Clock::now()), 1.0);  // inside the static cylinder
  EXPECT_FALSE(area.shown().visible);
}

TEST(InteractionArea, HandMovesTheCylinderUntilItTimesOut) {
  for (const bool enabled : {false, true}) {
    InteractionArea area(params(enabled));
    const Clock::time_point t0 = Clock::now();
    // The hand at (2, 2, 1.7): the cylinder stands under it, on the static cylinder's floor (z 0.1).
    ASSERT_TRUE(area.update_hand({{2.0, 2.0, 1.7}}, t0));
    EXPECT_TRUE(area.shown().visible);
    EXPECT_EQ(area.shown().cylinder.base_center_m[0], 2.0);
    EXPECT_EQ(area.shown().cylinder.base_center_m[2], 0.1);
    EXPECT_DOUBLE_EQ(area.speed_scale({{2.0, 2.0, 0.5}}, t0 + ms(500)), 0.2);
    EXPECT_NEAR(area.speed_scale({{2.5, 2.0, 0.5}}, t0 + ms(500)), 0.2 + 0.8 * 0.4, 1e-12);
    EXPECT_EQ(area.speed_scale({{0.5, 0.5, 0.5}}, t0 + ms(500)), 1.0);  // the static one does not apply
    // After hand_timeout (1 s): the static cylinder if enabled, else no area.
    EXPECT_EQ(area.speed_scale({{2.0, 2.0, 0.5}}, t0 + ms(1001)), 1.0);
    EXPECT_EQ(area.speed_scale({{0.5, 0.5, 0.5}}, t0 + ms(1001)), enabled ? 0.2 : 1.0);
    // A new hand message revives it.
    ASSERT_TRUE(area.update_hand({{2.0, 2.0, 0.0}}, t0 + ms(2000)));
    EXPECT_DOUBLE_EQ(area.speed_scale({{2.0, 2.0, 0.5}}, t0 + ms(2100)), 0.2);
  }
}

TEST(InteractionArea, RejectsNonFiniteInput) {
  InteractionArea area(params(true));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Clock::time_point t0 = Clock::now();
  EXPECT_FALSE(area.update_hand({{nan, 2.0, 0.0}}, t0));
  EXPECT_DOUBLE_EQ(area.speed_scale({{0.5, 0.5, 0.5}}, t0), 0.2);  // still the static cylinder
  std::string error;
  EXPECT_EQ(area.speed_scale({{0.5, nan, 0.5}}, t0, &error), 0.2);  // the safe side: min_scale
  EXPECT_FALSE(error.empty());
  error.clear();
  EXPECT_EQ(area.speed_scale({{3.0, 3.0, 0.5}}, t0, &error), 1.0);
  EXPECT_TRUE(error.empty());
}

TEST(InteractionArea, HandUpdatesFromAnotherThread) {
  // The node's and the plugin's use: hand callbacks on one thread, the planner on another. Every
  // scale read is one of the two cylinders' (never a torn centre).
  InteractionArea area(params(false));
  const Clock::time_point t0 = Clock::now();
  std::atomic<bool> stop{false};
  std::thread hands([&] {
    for (int k = 0; !stop.load(); ++k) area.update_hand(k % 2 == 0 ? P3{{2.0, 2.0, 0.0}} : P3{{-2.0, -2.0, 0.0}}, t0);
  });
  const P3 tool{{2.0, 2.0, 0.5}};
  for (int k = 0; k < 20000; ++k) {
    const double s = area.speed_scale(tool, t0);
    EXPECT_TRUE(s == 1.0 || s == 0.2) << s;  // at the first hand, or ~5.3 m from the second (or none yet)
  }
  stop.store(true);
  hands.join();
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
