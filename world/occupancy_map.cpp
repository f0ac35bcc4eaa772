#include "world/occupancy_map.hpp"

#include <dynamicEDT3D/dynamicEDTOctomap.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

namespace quadplan {
namespace {

octomap::point3d to_point(const Eigen::Vector3d& v) {
  return octomap::point3d(static_cast<float>(v.x()), static_cast<float>(v.y()),
                          static_cast<float>(v.z()));
}

}  // namespace

struct OccupancyMap::Impl {
  explicit Impl(double resolution) : tree(resolution) {}

  octomap::OcTree tree;
  std::unique_ptr<DynamicEDTOctomap> edt;
  // How many spheres cover each voxel: a voxel is occupied while its count is positive, so
  // overlapping spheres moving apart never free each other's voxels.
  std::unordered_map<octomap::OcTreeKey, int, octomap::OcTreeKey::KeyHash> cover;
  std::vector<std::vector<octomap::OcTreeKey>> sphere_keys;  // voxels of each sphere
  std::vector<Eigen::Vector3d> sphere_centers;               // where they were voxelised
  std::vector<octomap::OcTreeKey> scratch;

  // The voxels whose centres lie inside the sphere.
  void voxelise(const Eigen::Vector3d& c, double r, std::vector<octomap::OcTreeKey>& out) {
    out.clear();
    octomap::OcTreeKey lo, hi;
    if (!tree.coordToKeyChecked(to_point(c.array() - r), lo) ||
        !tree.coordToKeyChecked(to_point(c.array() + r), hi)) {
      return;  // outside the tree's addressable space; never for spheres inside the bounds
    }
    octomap::OcTreeKey k;
    for (k[0] = lo[0]; k[0] <= hi[0]; ++k[0]) {
      for (k[1] = lo[1]; k[1] <= hi[1]; ++k[1]) {
        for (k[2] = lo[2]; k[2] <= hi[2]; ++k[2]) {
          const octomap::point3d p = tree.keyToCoord(k);
          const Eigen::Vector3d q(p.x(), p.y(), p.z());
          if ((q - c).squaredNorm() <= r * r) out.push_back(k);
        }
      }
    }
  }

  void add(const octomap::OcTreeKey& k) {
    if (++cover[k] == 1) tree.setNodeValue(k, tree.getClampingThresMaxLog(), true);
  }
  void remove(const octomap::OcTreeKey& k) {
    auto it = cover.find(k);
    if (--it->second == 0) {
      cover.erase(it);
      tree.setNodeValue(k, tree.getClampingThresMinLog(), true);
    }
  }
};

OccupancyMap::OccupancyMap(const OccupancyMapConfig& config)
    : config_(config), impl_(std::make_unique<Impl>(config.resolution)) {}

OccupancyMap::~OccupancyMap() = default;

void OccupancyMap::reset(const std::vector<Obstacle>& obstacles) {
  impl_ = std::make_unique<Impl>(config_.resolution);
  Impl& m = *impl_;
  m.sphere_keys.resize(obstacles.size());
  m.sphere_centers.resize(obstacles.size());
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    m.voxelise(obstacles[i].center, obstacles[i].radius, m.sphere_keys[i]);
    m.sphere_centers[i] = obstacles[i].center;
    for (const auto& k : m.sphere_keys[i]) m.add(k);
  }
  // Inner nodes are left stale (lazy writes): every query here goes down to the leaves.
  distances_fresh_ = false;
}

void OccupancyMap::update(const std::vector<Obstacle>& obstacles) {
  Impl& m = *impl_;
  bool changed = false;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (obstacles[i].center == m.sphere_centers[i]) continue;
    m.voxelise(obstacles[i].center, obstacles[i].radius, m.scratch);
    m.sphere_centers[i] = obstacles[i].center;
    if (m.scratch == m.sphere_keys[i]) continue;  // moved less than a voxel
    for (const auto& k : m.scratch) m.add(k);     // add first: shared voxels never flicker
    for (const auto& k : m.sphere_keys[i]) m.remove(k);
    std::swap(m.scratch, m.sphere_keys[i]);
    changed = true;
  }
  if (changed) distances_fresh_ = false;
}

void OccupancyMap::refresh_distances() {
  if (distances_fresh_) return;
  Impl& m = *impl_;
  if (!m.edt) {
    m.edt = std::make_unique<DynamicEDTOctomap>(static_cast<float>(config_.max_distance), &m.tree,
                                                to_point(config_.bounds.min),
                                                to_point(config_.bounds.max), false);
  }
  m.edt->update();  // full on the first call, then from the tree's changed keys
  distances_fresh_ = true;
}

double OccupancyMap::distance(const Eigen::Vector3d& p) const {
  const float d = impl_->edt->getDistance(to_point(p));
  if (d == DynamicEDTOctomap::distanceValue_Error) return 0.0;  // outside the mapped box
  // The EDT measures between voxel centres; the obstacle's surface is about half a voxel nearer.
  return std::clamp(static_cast<double>(d) - 0.5 * config_.resolution, 0.0, config_.max_distance);
}

double OccupancyMap::cast_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                              double max_range) const {
  octomap::point3d end;
  if (!impl_->tree.castRay(to_point(origin), to_point(direction), end, true, max_range)) {
    return max_range;
  }
  const double hit = (Eigen::Vector3d(end.x(), end.y(), end.z()) - origin).norm();
  return std::clamp(hit - 0.5 * config_.resolution, 0.0, max_range);
}

std::size_t OccupancyMap::occupied_voxels() const {
  return impl_->cover.size();
}

std::vector<Eigen::Vector3d> sphere_directions(int count) {
  std::vector<Eigen::Vector3d> directions;
  directions.reserve(count);
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = count == 1 ? 0.0 : 1.0 - 2.0 * (i + 0.5) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    directions.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return directions;
}

}  // namespace quadplan
