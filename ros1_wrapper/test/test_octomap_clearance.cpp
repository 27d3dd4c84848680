// The OctoMap clearance: a map built in the test from point clouds of known shapes (a sphere, a
// box) answers the core's clearance query with the geometric distance, within the map resolution;
// ray casting clears an obstacle that is gone; the search is bounded; files load; the chunked
// search equals the per-point one; DynamicEDT3D agrees.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "reactive_grasp_ros/octomap_clearance.h"

using namespace reactive_grasp_ros;

namespace {

constexpr double kRes = 0.02;
const double kCenter[3] = {0.5, 0.0, 0.3};
constexpr double kRadius = 0.08;
const double kSensor[3] = {0.5, -0.1, 1.2};

/// Points on a sphere (Fibonacci lattice, ~4 mm apart).
std::vector<float> sphere_points(const double c[3], double r) {
  std::vector<float> pts;
  const int n = static_cast<int>(4.0 * M_PI * r * r / (0.004 * 0.004));
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double rho = std::sqrt(1.0 - z * z);
    const double phi = golden * i;
    pts.push_back(static_cast<float>(c[0] + r * rho * std::cos(phi)));
    pts.push_back(static_cast<float>(c[1] + r * rho * std::sin(phi)));
    pts.push_back(static_cast<float>(c[2] + r * z));
  }
  return pts;
}

/// Points on the surface of the box [lo, hi] (5 mm grid).
std::vector<float> box_points(const double lo[3], const double hi[3]) {
  std::vector<float> pts;
  const double step = 0.005;
  for (double x = lo[0]; x <= hi[0] + 1e-9; x += step)
    for (double y = lo[1]; y <= hi[1] + 1e-9; y += step)
      for (double z = lo[2]; z <= hi[2] + 1e-9; z += step) {
        const bool surface = std::fabs(x - lo[0]) < 1e-9 || std::fabs(x - hi[0]) < step / 2 ||
                             std::fabs(y - lo[1]) < 1e-9 || std::fabs(y - hi[1]) < step / 2 ||
                             std::fabs(z - lo[2]) < 1e-9 || std::fabs(z - hi[2]) < step / 2;
        if (!surface) continue;
        pts.push_back(static_cast<float>(x));
        pts.push_back(static_cast<float>(y));
        pts.push_back(static_cast<float>(z));
      }
  return pts;
}

/// A floor patch at height z (1 cm grid: rays ~7 mm apart where the sphere was, so that every
/// 2 cm voxel there is crossed), seen through where the sphere was.
std::vector<float> floor_points(double z) {
  std::vector<float> pts;
  for (double x = 0.2; x <= 0.8; x += 0.01)
    for (double y = -0.4; y <= 0.3; y += 0.01) {
      pts.push_back(static_cast<float>(x));
      pts.push_back(static_cast<float>(y));
      pts.push_back(static_cast<float>(z));
    }
  return pts;
}

std::unique_ptr<ClearanceMap> sphere_map() {
  auto map = std::make_unique<ClearanceMap>(kRes);
  const std::vector<float> pts = sphere_points(kCenter, kRadius);
  map->insert_cloud(pts.data(), pts.size() / 3, kSensor, 3.0);
  return map;
}

/// Unit directions spread over the sphere.
std::vector<std::array<double, 3>> directions(int n) {
  std::vector<std::array<double, 3>> d;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double rho = std::sqrt(1.0 - z * z);
    d.push_back({rho * std::cos(golden * i), rho * std::sin(golden * i), z});
  }
  return d;
}

/// Occupied leaves within `margin` of the sphere (kCenter, kRadius).
std::size_t occupied_near_sphere(const ClearanceMap& map, double margin) {
  std::size_t n = 0;
  for (const OccupiedVoxel& v : map.occupied_voxels()) {
    const double d = std::sqrt(std::pow(v.center[0] - kCenter[0], 2) + std::pow(v.center[1] - kCenter[1], 2) +
                               std::pow(v.center[2] - kCenter[2], 2));
    if (d < kRadius + margin) ++n;
  }
  return n;
}

double logit(double p) { return std::log(p / (1.0 - p)); }

/// A wall at x = 0.05 (y in [-0.4, 0.2], z in [0, 1]): the sensor's rays to it never come near the
/// sphere (x = 0.5 +- 0.08), so clouds of it neither hit nor cross the sphere's cells.
std::vector<float> wall_points() {
  std::vector<float> pts;
  for (double y = -0.4; y <= 0.2; y += 0.01)
    for (double z = 0.0; z <= 1.0; z += 0.01) {
      pts.push_back(0.05f);
      pts.push_back(static_cast<float>(y));
      pts.push_back(static_cast<float>(z));
    }
  return pts;
}

}  // namespace

TEST(OctomapClearance, SphereDistancesMatchTheGeometryWithinTheResolution) {
  const auto map_ptr = sphere_map();
  const ClearanceMap& map = *map_ptr;
  ASSERT_GT(map.occupied_leaf_count(), 50u);
  const double radius = 0.3;
  std::vector<double> pts, expected;
  for (const auto& u : directions(60)) {
    for (double d : {0.01, 0.03, 0.05, 0.1, 0.2}) {
      for (int a = 0; a < 3; ++a) pts.push_back(kCenter[a] + (kRadius + d) * u[a]);
      expected.push_back(d);
    }
  }
  std::vector<double> c(expected.size());
  ASSERT_EQ(map.query(pts.data(), expected.size(), c.data(), radius), 0);
  double worst = 0.0;
  for (std::size_t k = 0; k < expected.size(); ++k) {
    // Voxel centres are within half a voxel diagonal (0.87 x resolution) of the surface seen.
    EXPECT_NEAR(c[k], expected[k], kRes) << k;
    worst = std::max(worst, std::fabs(c[k] - expected[k]));
  }
  RecordProperty("worst_error_m", std::to_string(worst));
}

TEST(OctomapClearance, BoxDistancesMatchTheGeometryWithinTheResolution) {
  ClearanceMap map(kRes);
  const double lo[3] = {0.4, -0.1, 0.2}, hi[3] = {0.6, 0.1, 0.3};
  const std::vector<float> pts = box_points(lo, hi);
  const double sensor[3] = {0.5, 0.0, 1.5};
  map.insert_cloud(pts.data(), pts.size() / 3, sensor, 3.0);
  // Straight above the top face, in front of the +x face, off a vertical edge (diagonal).
  struct Case {
    double p[3];
    double d;
  };
  const Case cases[] = {
      {{0.5, 0.0, 0.35}, 0.05},
      {{0.5, 0.0, 0.45}, 0.15},
      {{0.7, 0.0, 0.25}, 0.1},
      {{0.5, -0.2, 0.25}, 0.1},
      {{0.7, 0.2, 0.25}, std::sqrt(0.02)},
      {{0.62, 0.0, 0.25}, 0.02},
  };
  for (const Case& k : cases) {
    double c = 0.0;
    ASSERT_EQ(map.query(k.p, 1, &c, 0.3), 0);
    EXPECT_NEAR(c, k.d, kRes) << k.p[0] << " " << k.p[1] << " " << k.p[2];
  }
}

TEST(OctomapClearance, TheSearchIsBoundedByTheRadius) {
  const auto map_ptr = sphere_map();
  const ClearanceMap& map = *map_ptr;
  const double far[3] = {kCenter[0] + 0.5, kCenter[1], kCenter[2]};
  double c = 0.0;
  ASSERT_EQ(map.query(far, 1, &c, 0.3), 0);
  EXPECT_EQ(c, 0.3);  // nothing within the radius: "at least 0.3"
  ClearanceMap empty(kRes);
  ASSERT_EQ(empty.query(kCenter, 1, &c, 0.25), 0);
  EXPECT_EQ(c, 0.25);
}

TEST(OctomapClearance, RayCastingClearsAnObstacleThatIsGone) {
  ClearanceMap map(kRes);
  std::vector<float> with = sphere_points(kCenter, kRadius);
  const std::vector<float> floor = floor_points(-0.1);
  with.insert(with.end(), floor.begin(), floor.end());
  map.insert_cloud(with.data(), with.size() / 3, kSensor, 3.0);
  const double above[3] = {kCenter[0], kCenter[1], kCenter[2] + kRadius + 0.05};
  double c = 0.0;
  ASSERT_EQ(map.query(above, 1, &c, 0.3), 0);
  EXPECT_NEAR(c, 0.05, kRes);
  // The sensor now sees the floor through where the sphere was: a few scans clear it.
  for (int i = 0; i < 5; ++i) map.insert_cloud(floor.data(), floor.size() / 3, kSensor, 3.0);
  ASSERT_EQ(map.query(above, 1, &c, 0.3), 0);
  EXPECT_EQ(c, 0.3) << "the sphere's voxels should have been cleared by the rays to the floor";
  // The floor is still there, 0.1 below z = 0.
  const double over_floor[3] = {0.5, 0.0, 0.0};
  ASSERT_EQ(map.query(over_floor, 1, &c, 0.3), 0);
  EXPECT_NEAR(c, 0.1, kRes);
}

TEST(OctomapClearance, ChunkedSearchEqualsPerPointSearch) {
  const auto map_ptr = sphere_map();
  const ClearanceMap& map = *map_ptr;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  // A waypoint line (1 cm apart) through the neighbourhood, like the core's EE+.
  std::vector<double> pts;
  const int n = 200;
  for (int k = 0; k < n; ++k) {
    pts.push_back(0.2 + 0.003 * k);
    pts.push_back(-0.3 + 0.003 * k);
    pts.push_back(0.6 - 0.002 * k + 0.01 * u(rng));
  }
  std::vector<double> a(n), b(n);
  ASSERT_EQ(map.query(pts.data(), n, a.data(), 0.3), 0);
  ASSERT_EQ(map.query_per_point(pts.data(), n, b.data(), 0.3), 0);
  for (int k = 0; k < n; ++k) EXPECT_DOUBLE_EQ(a[k], b[k]) << k;
}

TEST(OctomapClearance, BinaryFilesRoundTripAndBadFilesAreRefused) {
  const auto map_ptr = sphere_map();
  ClearanceMap& map = *map_ptr;
  const std::string path = testing::TempDir() + "rg_sphere.bt";
  ASSERT_TRUE(map.save_binary(path));
  ClearanceMap loaded(0.05);
  std::string error;
  ASSERT_TRUE(loaded.load(path, &error)) << error;
  EXPECT_DOUBLE_EQ(loaded.resolution(), kRes);
  EXPECT_EQ(loaded.occupied_leaf_count(), map.occupied_leaf_count());
  const double p[3] = {kCenter[0], kCenter[1], kCenter[2] + kRadius + 0.1};
  double a = 0.0, b = 0.0;
  ASSERT_EQ(map.query(p, 1, &a, 0.3), 0);
  ASSERT_EQ(loaded.query(p, 1, &b, 0.3), 0);
  EXPECT_DOUBLE_EQ(a, b);
  std::remove(path.c_str());
  EXPECT_FALSE(loaded.load("/nonexistent/map.bt", &error));
  EXPECT_FALSE(loaded.load("/nonexistent/map.ot", &error));
  EXPECT_FALSE(loaded.load("map.pcd", &error));
  EXPECT_NE(error.find(".bt or .ot"), std::string::npos) << error;
  EXPECT_EQ(loaded.occupied_leaf_count(), map.occupied_leaf_count()) << "a failed load keeps the map";
}

TEST(OctomapClearance, NonFinitePointsInACloudAreSkipped) {
  ClearanceMap map(kRes);
  std::vector<float> pts = {0.5f, 0.0f, 0.3f, std::nanf(""), 0.0f, 0.0f, 0.5f, INFINITY, 0.1f};
  map.insert_cloud(pts.data(), 3, kSensor, 3.0);
  EXPECT_EQ(map.occupied_leaf_count(), 1u);
}

#ifdef REACTIVE_GRASP_ROS_HAVE_EDT
TEST(OctomapClearance, DynamicEdt3dAgreesWithTheNeighbourhoodSearch) {
  octomap::OcTree tree(kRes);
  const std::vector<float> pts = sphere_points(kCenter, kRadius);
  octomap::Pointcloud cloud;
  for (std::size_t k = 0; k < pts.size(); k += 3) cloud.push_back(pts[k], pts[k + 1], pts[k + 2]);
  tree.insertPointCloud(cloud, octomap::point3d(kSensor[0], kSensor[1], kSensor[2]), 3.0, false, true);
  const double lo[3] = {0.0, -0.5, 0.0}, hi[3] = {1.0, 0.5, 0.8};
  EdtClearance edt(&tree, 0.3, lo, hi);
  edt.update();
  const auto map_ptr = sphere_map();
  const ClearanceMap& map = *map_ptr;
  for (const auto& u : directions(40)) {
    for (double d : {0.03, 0.1, 0.2}) {
      double p[3];
      for (int a = 0; a < 3; ++a) p[a] = kCenter[a] + (kRadius + d) * u[a];
      double e = 0.0, s = 0.0;
      edt.query(p, 1, &e);
      map.query(p, 1, &s, 0.3);
      // EDT: voxel centre to voxel centre; the search: point to voxel box.
      EXPECT_NEAR(e, d, 1.5 * kRes);
      EXPECT_NEAR(e, s, 1.5 * kRes);
    }
  }
  const double outside[3] = {5.0, 5.0, 5.0};
  double e = 0.0;
  edt.query(outside, 1, &e);
  EXPECT_EQ(e, 0.3);
}

TEST(OctomapClearance, AMapOnTheDistanceTransformFollowsInsertionsAndClearing) {
  ClearanceMap map(kRes);
  const double lo[3] = {0.0, -0.6, -0.3}, hi[3] = {1.0, 0.6, 0.9};
  ASSERT_TRUE(map.use_distance_transform(lo, hi, 0.3));
  EXPECT_TRUE(map.uses_distance_transform());
  const double above[3] = {kCenter[0], kCenter[1], kCenter[2] + kRadius + 0.05};
  double c = 0.0;
  map.query(above, 1, &c, 0.3);
  EXPECT_EQ(c, 0.3) << "empty map";
  std::vector<float> with = sphere_points(kCenter, kRadius);
  const std::vector<float> floor = floor_points(-0.1);
  with.insert(with.end(), floor.begin(), floor.end());
  map.insert_cloud(with.data(), with.size() / 3, kSensor, 3.0);
  map.query(above, 1, &c, 0.3);
  EXPECT_NEAR(c, 0.05, 1.5 * kRes) << "the ball, incrementally";
  for (int i = 0; i < 5; ++i) map.insert_cloud(floor.data(), floor.size() / 3, kSensor, 3.0);
  map.query(above, 1, &c, 0.3);
  EXPECT_EQ(c, 0.3) << "the ball cleared by ray casting, incrementally";
  const double over_floor[3] = {0.5, 0.0, 0.0};
  map.query(over_floor, 1, &c, 0.3);
  EXPECT_NEAR(c, 0.1, 1.5 * kRes);
  map.query(over_floor, 1, &c, 0.05);
  EXPECT_EQ(c, 0.05) << "capped at the query radius";
  map.clear();
  map.query(over_floor, 1, &c, 0.3);
  EXPECT_EQ(c, 0.3) << "cleared map";
}
#endif

// The number of clouds that free a cell is the closed form of OctoMap's
// probabilities (hit 0.7, miss 0.4, clamping max 0.971, occupancy threshold 0.5: each cloud whose
// rays cross a cell adds logit(0.4) once; from logit(0.971) to below 0 that is
// floor(3.5115 / 0.4055) + 1 = 9), computed here from the probabilities, not from the tree.
TEST(OctomapClearance, CellsCrossedByRaysAreFreedAfterTheClosedFormNumberOfClouds) {
  const int n = static_cast<int>(std::floor((logit(0.971) - logit(0.5)) / -logit(0.4))) + 1;
  ASSERT_EQ(n, 9);
  ClearanceMap map(kRes);
  EXPECT_EQ(map.clouds_to_free_a_saturated_cell(), n) << "the tree's own values give the same closed form";
  std::vector<float> with = sphere_points(kCenter, kRadius);
  const std::vector<float> floor = floor_points(-0.1);
  with.insert(with.end(), floor.begin(), floor.end());
  for (int i = 0; i < 10; ++i) map.insert_cloud(with.data(), with.size() / 3, kSensor, 3.0);  // saturated
  const std::size_t sphere_cells = occupied_near_sphere(map, kRes);
  ASSERT_GT(sphere_cells, 50u);
  for (int i = 1; i < n; ++i) {
    map.insert_cloud(floor.data(), floor.size() / 3, kSensor, 3.0);
    EXPECT_EQ(occupied_near_sphere(map, kRes), sphere_cells) << "still occupied after " << i << " clouds";
  }
  map.insert_cloud(floor.data(), floor.size() / 3, kSensor, 3.0);
  EXPECT_EQ(occupied_near_sphere(map, kRes), 0u) << "every cell of the ball freed by the " << n << "th cloud";
  EXPECT_EQ(map.forgotten_cells(), 0u) << "forgetting is off: the rays alone did it";
}

// The cause of the map that did not forget: a cell no later ray crosses keeps its occupancy for
// ever (here the sensor looks at a wall elsewhere). With map/forget_after = K it is freed by the
// K-th cloud that puts no point in it, not before; the wall, hit by every cloud, stays.
TEST(OctomapClearance, ACellNoRayCrossesIsKeptForeverOrForgottenAfterForgetAfterClouds) {
  const std::vector<float> ball = sphere_points(kCenter, kRadius);
  const std::vector<float> wall = wall_points();
  for (const std::uint32_t k : {0u, 1u, 4u}) {
    ClearanceMap map(kRes);
    map.set_forget_after_clouds(k);
    for (int i = 0; i < 5; ++i) map.insert_cloud(ball.data(), ball.size() / 3, kSensor, 3.0);
    const std::size_t sphere_cells = occupied_near_sphere(map, kRes);
    ASSERT_GT(sphere_cells, 50u);
    const int clouds = k == 0 ? 50 : static_cast<int>(k);
    for (int i = 1; i <= clouds; ++i) {
      map.insert_cloud(wall.data(), wall.size() / 3, kSensor, 3.0);
      const bool forgotten = k > 0 && i == static_cast<int>(k);
      EXPECT_EQ(occupied_near_sphere(map, kRes), forgotten ? 0u : sphere_cells) << "K = " << k << ", cloud " << i;
    }
    EXPECT_EQ(map.forgotten_cells(), k == 0 ? 0u : sphere_cells);
    const double on_wall[3] = {0.1, -0.1, 0.5};
    double c = 0.0;
    map.query(on_wall, 1, &c, 0.3);
    EXPECT_NEAR(c, 0.05, kRes) << "the wall, seen by every cloud, is never forgotten (K = " << k << ")";
    // A forgotten cell is just below the threshold: the ball seen once more is back at once.
    map.insert_cloud(ball.data(), ball.size() / 3, kSensor, 3.0);
    EXPECT_GE(occupied_near_sphere(map, kRes), sphere_cells * 9 / 10);
  }
}

TEST(OctomapClearance, ALoadedMapIsNeverForgotten) {
  const auto map_ptr = sphere_map();
  const std::string path = testing::TempDir() + "rg_sphere_static.bt";
  ASSERT_TRUE(map_ptr->save_binary(path));
  ClearanceMap loaded(kRes);
  loaded.set_forget_after_clouds(2);
  std::string error;
  ASSERT_TRUE(loaded.load(path, &error)) << error;
  std::remove(path.c_str());
  const std::size_t cells = occupied_near_sphere(loaded, kRes);
  ASSERT_GT(cells, 0u);
  const std::vector<float> wall = wall_points();
  for (int i = 0; i < 10; ++i) loaded.insert_cloud(wall.data(), wall.size() / 3, kSensor, 3.0);
  EXPECT_EQ(occupied_near_sphere(loaded, kRes), cells);
  EXPECT_EQ(loaded.forgotten_cells(), 0u);
}

#ifdef REACTIVE_GRASP_ROS_HAVE_EDT
TEST(OctomapClearance, TheDistanceTransformSeesForgottenCells) {
  ClearanceMap map(kRes);
  const double lo[3] = {0.0, -0.6, -0.3}, hi[3] = {1.0, 0.6, 1.1};
  ASSERT_TRUE(map.use_distance_transform(lo, hi, 0.3));
  map.set_forget_after_clouds(3);
  const std::vector<float> ball = sphere_points(kCenter, kRadius);
  const std::vector<float> wall = wall_points();
  map.insert_cloud(ball.data(), ball.size() / 3, kSensor, 3.0);
  const double above[3] = {kCenter[0], kCenter[1], kCenter[2] + kRadius + 0.05};
  double c = 0.0;
  map.query(above, 1, &c, 0.3);
  EXPECT_NEAR(c, 0.05, 1.5 * kRes);
  for (int i = 0; i < 3; ++i) map.insert_cloud(wall.data(), wall.size() / 3, kSensor, 3.0);
  map.query(above, 1, &c, 0.3);
  EXPECT_EQ(c, 0.3) << "the forgotten ball is gone from the distance transform too";
}
#endif

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
