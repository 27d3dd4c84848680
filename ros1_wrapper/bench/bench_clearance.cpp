// The clearance query for the core's batch of EE+ waypoints: the OcTree bounded neighbourhood
// search (ClearanceMap::query, chunked; query_per_point) against a DynamicEDT3D distance
// transform of the same tree (EdtClearance: lookups are cheap, but the transform must be updated
// after every cloud). Also the cost of inserting a cloud (ray casting) and of the EDT update.
//
//   <devel>/lib/reactive_grasp_ros/bench_clearance --benchmark_min_time=0.2
//
// The scene: a depth camera 1.2 m above a 0.6 x 0.6 m table patch (1 cm grid, z = 0), a ball of
// 5 cm radius and a 10 x 10 x 20 cm box on it, seen from above, 2 cm voxels. The batch: n waypoints
// 1 cm apart on a line from the ready pose's tool to a grasp pose on the table, passing 6 cm from
// the ball (the core asks for at most 256 points per cycle).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <vector>

#include <octomap/OcTree.h>

#include "reactive_grasp_ros/octomap_clearance.h"

using namespace reactive_grasp_ros;

namespace {

constexpr double kRes = 0.02;
constexpr double kRadius = 0.30;  // d_max 0.25 + margin 0.05
const double kSensor[3] = {0.5, -0.1, 1.2};

std::vector<float> scene_cloud() {
  std::vector<float> pts;
  auto add = [&](double x, double y, double z) {
    pts.push_back(static_cast<float>(x));
    pts.push_back(static_cast<float>(y));
    pts.push_back(static_cast<float>(z));
  };
  for (double x = 0.2; x <= 0.8; x += 0.01)
    for (double y = -0.4; y <= 0.2; y += 0.01) add(x, y, 0.0);
  const double c[3] = {0.45, -0.05, 0.25};
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < 2000; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / 2000;
    const double rho = std::sqrt(1.0 - z * z);
    add(c[0] + 0.05 * rho * std::cos(golden * i), c[1] + 0.05 * rho * std::sin(golden * i), c[2] + 0.05 * z);
  }
  for (double x = 0.6; x <= 0.7; x += 0.005)
    for (double y = 0.0; y <= 0.1; y += 0.005) add(x, y, 0.2);  // the box's top face
  return pts;
}

std::vector<double> waypoints(int n) {
  const double a[3] = {0.307, 0.0, 0.487}, b[3] = {0.55, -0.1, 0.05};
  double d[3], len = 0.0;
  for (int i = 0; i < 3; ++i) {
    d[i] = b[i] - a[i];
    len += d[i] * d[i];
  }
  len = std::sqrt(len);
  std::vector<double> p;
  for (int k = 0; k < n; ++k) {
    const double s = std::min(0.01 * k, len);
    for (int i = 0; i < 3; ++i) p.push_back(a[i] + d[i] / len * s);
  }
  return p;
}

ClearanceMap& shared_map() {
  static std::unique_ptr<ClearanceMap> map = [] {
    auto m = std::make_unique<ClearanceMap>(kRes);
    const std::vector<float> pts = scene_cloud();
    m->insert_cloud(pts.data(), pts.size() / 3, kSensor, 3.0);
    return m;
  }();
  return *map;
}

void BM_OctreeChunked(benchmark::State& state) {
  ClearanceMap& map = shared_map();
  const int n = static_cast<int>(state.range(0));
  const std::vector<double> p = waypoints(n);
  std::vector<double> c(n);
  for (auto _ : state) {
    map.query(p.data(), n, c.data(), kRadius);
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["occupied_leaves"] = static_cast<double>(map.occupied_leaf_count());
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_OctreeChunked)->Arg(32)->Arg(64)->Arg(128)->Arg(256)->Unit(benchmark::kMicrosecond);

void BM_OctreePerPoint(benchmark::State& state) {
  ClearanceMap& map = shared_map();
  const int n = static_cast<int>(state.range(0));
  const std::vector<double> p = waypoints(n);
  std::vector<double> c(n);
  for (auto _ : state) {
    map.query_per_point(p.data(), n, c.data(), kRadius);
    benchmark::DoNotOptimize(c.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_OctreePerPoint)->Arg(32)->Arg(64)->Arg(128)->Arg(256)->Unit(benchmark::kMicrosecond);

void BM_InsertCloud(benchmark::State& state) {
  const std::vector<float> pts = scene_cloud();
  for (auto _ : state) {
    ClearanceMap map(kRes);
    map.insert_cloud(pts.data(), pts.size() / 3, kSensor, 3.0);
    benchmark::ClobberMemory();
  }
  state.counters["points"] = static_cast<double>(pts.size() / 3);
}
BENCHMARK(BM_InsertCloud)->Unit(benchmark::kMillisecond);

#ifdef REACTIVE_GRASP_ROS_HAVE_EDT
struct EdtScene {
  octomap::OcTree tree{kRes};
  std::unique_ptr<EdtClearance> edt;
  EdtScene() {
    const std::vector<float> pts = scene_cloud();
    octomap::Pointcloud cloud;
    for (std::size_t k = 0; k < pts.size(); k += 3) cloud.push_back(pts[k], pts[k + 1], pts[k + 2]);
    tree.insertPointCloud(cloud, octomap::point3d(kSensor[0], kSensor[1], kSensor[2]), 3.0, false, true);
    // The workspace box of the Panda in front of the robot.
    const double lo[3] = {-0.2, -0.8, -0.1}, hi[3] = {1.0, 0.8, 1.0};
    edt = std::make_unique<EdtClearance>(&tree, kRadius, lo, hi);
    edt->update();
  }
};

EdtScene& shared_edt() {
  static EdtScene scene;
  return scene;
}

void BM_EdtQuery(benchmark::State& state) {
  EdtScene& s = shared_edt();
  const int n = static_cast<int>(state.range(0));
  const std::vector<double> p = waypoints(n);
  std::vector<double> c(n);
  for (auto _ : state) {
    s.edt->query(p.data(), n, c.data());
    benchmark::DoNotOptimize(c.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_EdtQuery)->Arg(32)->Arg(64)->Arg(128)->Arg(256)->Unit(benchmark::kMicrosecond);

/// What the EDT adds per cloud: a new obstacle appears (a 5 cm ball at a new place each
/// iteration, ~100 voxels turn occupied), the cloud is inserted (not timed: the same for both
/// backends, see BM_InsertCloud) and the distance transform is updated incrementally (timed).
void BM_EdtUpdateNewObstacle(benchmark::State& state) {
  EdtScene s;  // its own tree: the shared one stays as the query benchmarks expect
  int k = 0;
  for (auto _ : state) {
    state.PauseTiming();
    octomap::Pointcloud cloud;
    const double c[3] = {0.25 + 0.1 * (k % 5), -0.35 + 0.12 * ((k / 5) % 5), 0.45 + 0.1 * (k / 25)};
    ++k;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < 600; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / 600;
      const double rho = std::sqrt(1.0 - z * z);
      cloud.push_back(static_cast<float>(c[0] + 0.05 * rho * std::cos(golden * i)),
                      static_cast<float>(c[1] + 0.05 * rho * std::sin(golden * i)),
                      static_cast<float>(c[2] + 0.05 * z));
    }
    s.tree.insertPointCloud(cloud, octomap::point3d(kSensor[0], kSensor[1], kSensor[2]), 3.0, false, true);
    state.ResumeTiming();
    s.edt->update();
  }
}
BENCHMARK(BM_EdtUpdateNewObstacle)->Unit(benchmark::kMillisecond)->Iterations(20);

/// The same when the obstacle goes away again (the camera sees the floor through it: its voxels
/// turn free after a few clouds and the transform grows back).
void BM_EdtUpdateObstacleCleared(benchmark::State& state) {
  EdtScene s;
  const std::vector<float> floor_only = [] {
    std::vector<float> pts;
    for (double x = 0.2; x <= 0.8; x += 0.01)
      for (double y = -0.4; y <= 0.2; y += 0.01) {
        pts.push_back(static_cast<float>(x));
        pts.push_back(static_cast<float>(y));
        pts.push_back(0.0f);
      }
    return pts;
  }();
  octomap::Pointcloud cloud;
  for (std::size_t k = 0; k < floor_only.size(); k += 3)
    cloud.push_back(floor_only[k], floor_only[k + 1], floor_only[k + 2]);
  for (auto _ : state) {
    state.PauseTiming();
    s.tree.insertPointCloud(cloud, octomap::point3d(kSensor[0], kSensor[1], kSensor[2]), 3.0, false, true);
    state.ResumeTiming();
    s.edt->update();
  }
}
BENCHMARK(BM_EdtUpdateObstacleCleared)->Unit(benchmark::kMillisecond)->Iterations(6);

/// Building the EDT of the workspace box from scratch (what a node would pay at start-up or
/// after loading a map).
void BM_EdtBuild(benchmark::State& state) {
  EdtScene& s = shared_edt();
  const double lo[3] = {-0.2, -0.8, -0.1}, hi[3] = {1.0, 0.8, 1.0};
  for (auto _ : state) {
    EdtClearance edt(&s.tree, kRadius, lo, hi);
    edt.update();
  }
}
BENCHMARK(BM_EdtBuild)->Unit(benchmark::kMillisecond)->Iterations(5);
#endif

}  // namespace

BENCHMARK_MAIN();
