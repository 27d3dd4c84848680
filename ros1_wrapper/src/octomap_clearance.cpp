#include "reactive_grasp_ros/octomap_clearance.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include <octomap/AbstractOcTree.h>

#ifdef REACTIVE_GRASP_ROS_HAVE_EDT
#include <dynamicEDT3D/dynamicEDTOctomap.h>
#endif

namespace reactive_grasp_ros {

namespace {
constexpr std::size_t kChunk = 16;  // consecutive points per bounding-box search

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

namespace {
inline double squared_distance_to_voxel(const double p[3], const OccupiedVoxel& v) {
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double d = std::fabs(p[a] - v.center[a]) - v.half_extent;
    if (d > 0.0) d2 += d * d;
  }
  return d2;
}

/// min(radius, distance to the nearest voxel of `voxels`).
inline double nearest(const double p[3], const std::vector<OccupiedVoxel>& voxels, double radius) {
  double best2 = radius * radius;
  for (const OccupiedVoxel& v : voxels) best2 = std::min(best2, squared_distance_to_voxel(p, v));
  return std::min(radius, std::sqrt(best2));
}
}  // namespace

double distance_to_voxel(const double p[3], const OccupiedVoxel& v) {
  return std::sqrt(squared_distance_to_voxel(p, v));
}

struct ClearanceMap::Edt {
#ifdef REACTIVE_GRASP_ROS_HAVE_EDT
  double min[3], max[3], max_dist;
  std::unique_ptr<EdtClearance> edt;
#endif
};

ClearanceMap::ClearanceMap(double resolution_m) : tree_(std::make_unique<octomap::OcTree>(resolution_m)) {
  scratch_.reserve(4096);
}

ClearanceMap::~ClearanceMap() = default;

bool ClearanceMap::use_distance_transform(const double min_m[3], const double max_m[3], double max_dist_m) {
#ifdef REACTIVE_GRASP_ROS_HAVE_EDT
  std::lock_guard<std::mutex> lock(mutex_);
  edt_ = std::make_unique<Edt>();
  for (int a = 0; a < 3; ++a) {
    edt_->min[a] = min_m[a];
    edt_->max[a] = max_m[a];
  }
  edt_->max_dist = max_dist_m;
  rebuild_edt_locked();
  return true;
#else
  (void)min_m;
  (void)max_m;
  (void)max_dist_m;
  return false;
#endif
}

bool ClearanceMap::uses_distance_transform() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return edt_ != nullptr;
}

void ClearanceMap::rebuild_edt_locked() {
#ifdef REACTIVE_GRASP_ROS_HAVE_EDT
  if (!edt_) return;
  edt_->edt.reset();  // detach from the old tree first
  edt_->edt = std::make_unique<EdtClearance>(tree_.get(), edt_->max_dist, edt_->min, edt_->max);
  edt_->edt->update();
#endif
}

double ClearanceMap::resolution() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return tree_->getResolution();
}

bool ClearanceMap::load(const std::string& path, std::string* error) {
  std::unique_ptr<octomap::OcTree> loaded;
  if (ends_with(path, ".bt")) {
    loaded = std::make_unique<octomap::OcTree>(0.1);
    if (!loaded->readBinary(path)) {
      if (error) *error = "cannot read the binary OcTree file '" + path + "'";
      return false;
    }
  } else if (ends_with(path, ".ot")) {
    std::unique_ptr<octomap::AbstractOcTree> tree(octomap::AbstractOcTree::read(path));
    auto* oc = dynamic_cast<octomap::OcTree*>(tree.get());
    if (oc == nullptr) {
      if (error) *error = "'" + path + "' is not a readable OcTree (.ot) file";
      return false;
    }
    tree.release();
    loaded.reset(oc);
  } else {
    if (error) *error = "map file '" + path + "' must end in .bt or .ot";
    return false;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (edt_) {
#ifdef REACTIVE_GRASP_ROS_HAVE_EDT
    edt_->edt.reset();
#endif
  }
  last_hit_.clear();  // a loaded map is a static one: its cells are never forgotten, only cleared by rays
  tree_ = std::move(loaded);
  rebuild_edt_locked();
  return true;
}

bool ClearanceMap::save_binary(const std::string& path) {
  std::lock_guard<std::mutex> lock(mutex_);
  return tree_->writeBinary(path);
}

void ClearanceMap::insert_cloud(const float* points_xyz_m, std::size_t n, const double origin_m[3],
                                double max_range_m) {
  octomap::Pointcloud cloud;
  cloud.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const float* p = points_xyz_m + 3 * k;
    if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) cloud.push_back(p[0], p[1], p[2]);
  }
  const octomap::point3d origin(static_cast<float>(origin_m[0]), static_cast<float>(origin_m[1]),
                                static_cast<float>(origin_m[2]));
  std::lock_guard<std::mutex> lock(mutex_);
  tree_->insertPointCloud(cloud, origin, max_range_m > 0.0 ? max_range_m : -1.0, /*lazy_eval=*/false,
                          /*discretize=*/true);
  ++insertions_;
  if (forget_after_clouds_ > 0) forget_unconfirmed_locked(cloud, origin, max_range_m);
#ifdef REACTIVE_GRASP_ROS_HAVE_EDT
  if (edt_) edt_->edt->update();  // incremental: the cells whose occupancy changed
#endif
}

void ClearanceMap::forget_unconfirmed_locked(const octomap::Pointcloud& cloud, const octomap::point3d& origin,
                                             double max_range_m) {
  // The cells this cloud's end points fall in (the ones insertPointCloud counted as hits).
  octomap::OcTreeKey key;
  for (const octomap::point3d& p : cloud) {
    if (max_range_m > 0.0 && (p - origin).norm() > max_range_m) continue;
    if (tree_->coordToKeyChecked(p, key)) last_hit_[key] = insertions_;
  }
  // A cell no end point confirmed in the last forget_after_clouds_ clouds goes back to just below
  // the occupancy threshold (unknown, as the map treats unseen space): freed, and one hit makes it
  // occupied again. setNodeValue, not deleteNode, so the EDT's change detection sees it.
  const float below = std::nextafter(tree_->getOccupancyThresLog(), -std::numeric_limits<float>::infinity());
  for (auto it = last_hit_.begin(); it != last_hit_.end();) {
    const octomap::OcTreeNode* node = tree_->search(it->first);
    if (node == nullptr || !tree_->isNodeOccupied(node)) {
      it = last_hit_.erase(it);  // freed by rays already (or never stored): nothing to forget
    } else if (insertions_ - it->second >= forget_after_clouds_) {
      tree_->setNodeValue(it->first, below);
      ++forgotten_;
      it = last_hit_.erase(it);
    } else {
      ++it;
    }
  }
}

void ClearanceMap::set_forget_after_clouds(std::uint32_t clouds) {
  std::lock_guard<std::mutex> lock(mutex_);
  forget_after_clouds_ = clouds;
  if (clouds == 0) last_hit_.clear();
}

std::uint64_t ClearanceMap::forgotten_cells() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return forgotten_;
}

int ClearanceMap::clouds_to_free_a_saturated_cell() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return clouds_to_free(tree_->getClampingThresMaxLog(), tree_->getProbMissLog(), tree_->getOccupancyThresLog());
}

int clouds_to_free(double clamp_max_log, double miss_log, double occupied_log) {
  // Occupied while l >= occupied_log; each crossing cloud adds miss_log (< 0) once (OctoMap keeps one
  // update per cell and cloud): the first k with clamp_max_log + k * miss_log < occupied_log.
  return static_cast<int>(std::floor((clamp_max_log - occupied_log) / -miss_log)) + 1;
}

void ClearanceMap::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  last_hit_.clear();
  tree_->clear();
  rebuild_edt_locked();
}

void ClearanceMap::collect(const double lo[3], const double hi[3], std::vector<OccupiedVoxel>& out) const {
  out.clear();
  octomap::OcTreeKey kmin, kmax;
  const octomap::point3d pmin(static_cast<float>(lo[0]), static_cast<float>(lo[1]), static_cast<float>(lo[2]));
  const octomap::point3d pmax(static_cast<float>(hi[0]), static_cast<float>(hi[1]), static_cast<float>(hi[2]));
  if (!tree_->coordToKeyChecked(pmin, kmin) || !tree_->coordToKeyChecked(pmax, kmax)) {
    // Outside the tree's addressable cube (hundreds of metres): clamp by hand.
    const double limit = tree_->getResolution() * 32767.0;
    octomap::point3d a, b;
    for (int i = 0; i < 3; ++i) {
      a(i) = static_cast<float>(std::clamp(lo[i], -limit, limit));
      b(i) = static_cast<float>(std::clamp(hi[i], -limit, limit));
    }
    if (!tree_->coordToKeyChecked(a, kmin) || !tree_->coordToKeyChecked(b, kmax)) return;
  }
  for (auto it = tree_->begin_leafs_bbx(kmin, kmax), end = tree_->end_leafs_bbx(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    const double size = it.getSize();
    out.push_back({{c.x(), c.y(), c.z()}, size, 0.5 * (size - tree_->getResolution())});
  }
}

int ClearanceMap::query(const double* points_xyz_m, std::size_t n, double* clearance_m, double radius_m) const {
  std::lock_guard<std::mutex> lock(mutex_);
#ifdef REACTIVE_GRASP_ROS_HAVE_EDT
  if (edt_) {
    edt_->edt->query(points_xyz_m, n, clearance_m);
    for (std::size_t k = 0; k < n; ++k) clearance_m[k] = std::min(clearance_m[k], radius_m);
    return 0;
  }
#endif
  for (std::size_t start = 0; start < n; start += kChunk) {
    const std::size_t end = std::min(n, start + kChunk);
    double lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::numeric_limits<double>::infinity();
      hi[a] = -std::numeric_limits<double>::infinity();
    }
    for (std::size_t k = start; k < end; ++k) {
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], points_xyz_m[3 * k + a]);
        hi[a] = std::max(hi[a], points_xyz_m[3 * k + a]);
      }
    }
    for (int a = 0; a < 3; ++a) {
      lo[a] -= radius_m;
      hi[a] += radius_m;
    }
    collect(lo, hi, scratch_);
    for (std::size_t k = start; k < end; ++k) clearance_m[k] = nearest(points_xyz_m + 3 * k, scratch_, radius_m);
  }
  return 0;
}

int ClearanceMap::query_per_point(const double* points_xyz_m, std::size_t n, double* clearance_m,
                                  double radius_m) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t k = 0; k < n; ++k) {
    const double* p = points_xyz_m + 3 * k;
    const double lo[3] = {p[0] - radius_m, p[1] - radius_m, p[2] - radius_m};
    const double hi[3] = {p[0] + radius_m, p[1] + radius_m, p[2] + radius_m};
    collect(lo, hi, scratch_);
    clearance_m[k] = nearest(p, scratch_, radius_m);
  }
  return 0;
}

std::size_t ClearanceMap::occupied_leaf_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t count = 0;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (tree_->isNodeOccupied(*it)) ++count;
  }
  return count;
}

std::vector<OccupiedVoxel> ClearanceMap::occupied_voxels() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<OccupiedVoxel> out;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    const double size = it.getSize();
    out.push_back({{c.x(), c.y(), c.z()}, size, 0.5 * (size - tree_->getResolution())});
  }
  return out;
}

std::uint64_t ClearanceMap::insertions() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return insertions_;
}

#ifdef REACTIVE_GRASP_ROS_HAVE_EDT
struct EdtClearance::Impl {
  Impl(octomap::OcTree* tree, double max_dist, const octomap::point3d& lo, const octomap::point3d& hi)
      : edt(static_cast<float>(max_dist), tree, lo, hi, /*treatUnknownAsOccupied=*/false), max_dist(max_dist) {}
  DynamicEDTOctomap edt;
  double max_dist;
};

EdtClearance::EdtClearance(octomap::OcTree* tree, double max_dist_m, const double min_m[3], const double max_m[3])
    : impl_(std::make_unique<Impl>(
          tree, max_dist_m,
          octomap::point3d(static_cast<float>(min_m[0]), static_cast<float>(min_m[1]), static_cast<float>(min_m[2])),
          octomap::point3d(static_cast<float>(max_m[0]), static_cast<float>(max_m[1]), static_cast<float>(max_m[2])))) {
}

EdtClearance::~EdtClearance() = default;

void EdtClearance::update() { impl_->edt.update(true); }

int EdtClearance::query(const double* points_xyz_m, std::size_t n, double* clearance_m) const {
  for (std::size_t k = 0; k < n; ++k) {
    const octomap::point3d p(static_cast<float>(points_xyz_m[3 * k]), static_cast<float>(points_xyz_m[3 * k + 1]),
                             static_cast<float>(points_xyz_m[3 * k + 2]));
    const float d = impl_->edt.getDistance(p);
    clearance_m[k] = (d == DynamicEDTOctomap::distanceValue_Error || d < 0.0f) ? impl_->max_dist
                                                                               : std::min<double>(d, impl_->max_dist);
  }
  return 0;
}
#endif

}  // namespace reactive_grasp_ros
