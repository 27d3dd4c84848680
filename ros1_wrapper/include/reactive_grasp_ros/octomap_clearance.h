// The obstacle map of the node and the answer to the core's clearance query.
//
// ClearanceMap holds an octomap::OcTree filled from point clouds (insertPointCloud ray-casts the
// free space from the sensor origin to each point, so an obstacle that moves away is cleared by the
// next clouds that see through where it was) and/or loaded from a .bt / .ot file. `query` answers
// rg_clearance_fn: for each point, the distance to the nearest occupied voxel centre (the OctoMap
// and DynamicEDT3D convention; within the map's resolution of the distance to the surface that was
// seen, a voxel half-diagonal, 0.87 x resolution, at most; a pruned leaf counts as all of its
// finest voxels), found by a
// bounded neighbourhood search: only occupied leaves within `radius` of the point are visited
// (octree bounding-box iteration); when there is none the answer is `radius` ("at least radius").
// The core only needs distances up to d_max, so radius = d_max + margin.
//
// Forgetting: OctoMap frees a cell only when a later ray crosses it: each cloud whose
// rays cross it adds log-odds(prob_miss) once; from the clamp (log-odds(0.971) = 3.51 with
// OctoMap's defaults, miss -0.41) that takes clouds_to_free() = 9 clouds. A cell no later ray
// crosses (outside the sensor's view, behind another surface, where the sensor returns nothing, a
// NaN point, which is dropped) kept its occupancy forever: an obstacle seen once and gone from the
// view stopped the arm for good. With set_forget_after_clouds(K > 0), an occupied cell that no end
// point of the last K clouds fell in is freed too, so every obstacle that is gone is forgotten within
// min(clouds_to_free(), K) clouds if rays cross it, K clouds if not. Cells of a loaded map file are
// never forgotten (only rays clear them); a map without clouds keeps everything.
//
// Unknown space counts as free (the map only knows what the sensor saw). All methods lock an
// internal mutex: a cloud insertion and a query never overlap. The planner thread is the only
// caller of `query`; the 1 kHz stream never touches the map.
//
// EdtClearance answers the same query from a DynamicEDT3D distance transform of a tree (bounded to
// a box); ClearanceMap::use_distance_transform switches a map to it. See PERFORMANCE_NOTES.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include <octomap/OcTree.h>

namespace reactive_grasp_ros {

struct OccupiedVoxel {
  double center[3];
  double size;         ///< edge length of the (possibly pruned, larger) leaf [m]
  double half_extent;  ///< half edge of the box of its finest-resolution voxel centres: (size - resolution) / 2
};

class ClearanceMap {
 public:
  explicit ClearanceMap(double resolution_m);
  ~ClearanceMap();

  double resolution() const;

  /// Loads a .bt (binary) or .ot (full) OcTree file, replacing the map. On failure the map is
  /// unchanged and `error` says why.
  bool load(const std::string& path, std::string* error);
  /// Writes the map as a .bt file.
  bool save_binary(const std::string& path);

  /// Inserts a scan: `points_xyz_m` (3n, map frame), seen from `origin_m`. Rays longer than
  /// `max_range_m` (<= 0: unlimited) clear free space up to max_range only.
  void insert_cloud(const float* points_xyz_m, std::size_t n, const double origin_m[3], double max_range_m);
  void clear();

  /// K > 0: after each cloud, an occupied cell no end point of the last K clouds fell in is freed
  /// (set just below the occupancy threshold: one hit makes it occupied again). 0 (the default):
  /// only rays free cells.
  void set_forget_after_clouds(std::uint32_t clouds);
  /// Cells freed that way so far.
  std::uint64_t forgotten_cells() const;
  /// Clouds whose rays cross a cell at the clamping maximum until it is free (the closed form
  /// clouds_to_free of this tree's hit/miss/clamping values; 9 with OctoMap's defaults).
  int clouds_to_free_a_saturated_cell() const;

  /// Answers `query` from a DynamicEDT3D distance transform of the map instead, inside the box
  /// [min_m, max_m] (points outside it get `max_dist_m`), distances capped at `max_dist_m`. The
  /// transform is updated incrementally after every insertion and rebuilt after `load` / `clear`.
  /// Returns false (and keeps the neighbourhood search) when DynamicEDT3D was not available at
  /// build time.
  bool use_distance_transform(const double min_m[3], const double max_m[3], double max_dist_m);
  bool uses_distance_transform() const;

  /// rg_clearance_fn: distances from `points_xyz_m[3k..3k+3]` to the nearest occupied leaf, capped
  /// at `radius_m`, into `clearance_m[k]`. Returns 0. Points are processed in chunks of
  /// consecutive points (the core's waypoints are 1 cm apart), one bounding-box search per chunk.
  int query(const double* points_xyz_m, std::size_t n, double* clearance_m, double radius_m) const;
  /// The same with one bounding-box search per point (for comparison in the benchmark).
  int query_per_point(const double* points_xyz_m, std::size_t n, double* clearance_m, double radius_m) const;

  std::size_t occupied_leaf_count() const;
  /// The occupied leaves (for visualisation).
  std::vector<OccupiedVoxel> occupied_voxels() const;
  /// Cloud insertions so far.
  std::uint64_t insertions() const;

  /// Runs `f(const octomap::OcTree&)` under the map's lock.
  template <class F>
  auto with_tree(F&& f) const -> decltype(f(std::declval<const octomap::OcTree&>())) {
    std::lock_guard<std::mutex> lock(mutex_);
    return f(*tree_);
  }

 private:
  void collect(const double lo[3], const double hi[3], std::vector<OccupiedVoxel>& out) const;

  void rebuild_edt_locked();
  void forget_unconfirmed_locked(const octomap::Pointcloud& cloud, const octomap::point3d& origin, double max_range_m);

  mutable std::mutex mutex_;
  std::unique_ptr<octomap::OcTree> tree_;
  struct Edt;
  std::unique_ptr<Edt> edt_;
  std::uint64_t insertions_ = 0;
  std::uint32_t forget_after_clouds_ = 0;
  std::uint64_t forgotten_ = 0;
  /// Occupied-candidate cells -> the insertion that last put an end point in them.
  std::unordered_map<octomap::OcTreeKey, std::uint64_t, octomap::OcTreeKey::KeyHash> last_hit_;
  mutable std::vector<OccupiedVoxel> scratch_;
};

/// Clouds that free a cell at log-odds `clamp_max_log` when each adds `miss_log` (< 0) and a cell is
/// occupied while its log-odds is >= `occupied_log`: floor((clamp_max - occupied) / -miss) + 1.
int clouds_to_free(double clamp_max_log, double miss_log, double occupied_log);

/// Distance from `p` to the nearest finest-resolution voxel centre of `v` (the box of those
/// centres, 0 inside).
double distance_to_voxel(const double p[3], const OccupiedVoxel& v);

#ifdef REACTIVE_GRASP_ROS_HAVE_EDT
class EdtClearance {
 public:
  /// A distance transform of `tree` inside the box [min, max], distances capped at `max_dist_m`.
  /// The tree must outlive this object; call update() after every change of the tree.
  EdtClearance(octomap::OcTree* tree, double max_dist_m, const double min_m[3], const double max_m[3]);
  ~EdtClearance();
  void update();
  /// Same contract as ClearanceMap::query (points outside the box get max_dist).
  int query(const double* points_xyz_m, std::size_t n, double* clearance_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
#endif

}  // namespace reactive_grasp_ros
