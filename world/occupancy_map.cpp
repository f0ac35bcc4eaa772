#include "world/occupancy_map.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numbers>
#include <optional>

#include "world/distance_field.hpp"

namespace quadplan {
namespace {

octomap::point3d to_point(const Eigen::Vector3d& v) {
  return octomap::point3d(static_cast<float>(v.x()), static_cast<float>(v.y()),
                          static_cast<float>(v.z()));
}

using Key = octomap::OcTreeKey;

bool key_less(const Key& a, const Key& b) {
  return a[0] != b[0] ? a[0] < b[0] : (a[1] != b[1] ? a[1] < b[1] : a[2] < b[2]);
}

}  // namespace

struct OccupancyMap::Impl {
  explicit Impl(const OccupancyMapConfig& config)
      : tree(config.resolution), cap(cap_voxels(config)) {
    box_origin = tree.coordToKey(to_point(config.bounds.min));
    const Key hi = tree.coordToKey(to_point(config.bounds.max));
    box_size = Eigen::Vector3i(hi[0] - box_origin[0] + 1, hi[1] - box_origin[1] + 1,
                               hi[2] - box_origin[2] + 1);
    box_corner = Eigen::Vector3d(tree.keyToCoord(box_origin[0]), tree.keyToCoord(box_origin[1]),
                                 tree.keyToCoord(box_origin[2]));
  }

  octomap::OcTree tree;
  // Distances are kept over DynamicEDT3D's box: the keys of the bounds' corners, both included.
  Key box_origin;              // the key of voxel (0, 0, 0)
  Eigen::Vector3i box_size;    // voxels per axis
  Eigen::Vector3d box_corner;  // m, the centre of voxel (0, 0, 0)
  int cap = 1;                 // voxel edges, DynamicEDT3D's rounding of max_distance

  // Key k's voxel in box coordinates, and whether it lies in the box.
  Eigen::Vector3i box_voxel(const Key& k) const {
    return Eigen::Vector3i(k[0] - box_origin[0], k[1] - box_origin[1], k[2] - box_origin[2]);
  }
  bool in_box(const Eigen::Vector3i& v) const {
    return (v.array() >= 0).all() && (v.array() < box_size.array()).all();
  }
  // For MapDistances::kField: built on the first refresh after a reset; from then on every
  // write into the tree is written into it too, and its update() propagates them.
  std::optional<DistanceField> field;
  bool field_built = false;
  // Each sphere's voxels (sorted), and the centre and radius they were computed from. The
  // tree's occupied voxels are always the union of these lists.
  std::vector<std::vector<Key>> sphere_keys;
  std::vector<Eigen::Vector3d> sphere_centers;
  std::vector<double> sphere_radii;
  std::vector<Key> scratch;
  // The same voxels inside the box, as z runs of (x, y) columns in box coordinates: what
  // on-demand distances scan.
  struct Columns {
    std::vector<std::int32_t> x, y, z0, z1;
  };
  std::vector<Columns> sphere_columns;
  // Per sphere, side by side so that the test vectorises: its centre (voxel edges, box
  // coordinates) and its reach squared; farther from the centre, all its voxels are past the cap.
  std::vector<float> reach_x, reach_y, reach_z, reach2;

  void resize_spheres(std::size_t n) {
    sphere_keys.resize(n);
    sphere_centers.resize(n);
    sphere_radii.resize(n);
    sphere_columns.resize(n);
    for (auto* v : {&reach_x, &reach_y, &reach_z, &reach2}) v->resize(n);
  }

  void set_columns(std::size_t i) {
    Columns& c = sphere_columns[i];
    c.x.clear();
    c.y.clear();
    c.z0.clear();
    c.z1.clear();
    for (const Key& k : sphere_keys[i]) {
      const Eigen::Vector3i v = box_voxel(k);
      if (!in_box(v)) continue;  // the box only, as DynamicEDT3D
      const int x = v.x(), y = v.y(), z = v.z();
      if (!c.x.empty() && c.x.back() == x && c.y.back() == y && c.z1.back() + 1 == z) {
        c.z1.back() = z;  // keys are sorted by x, y, z: the run goes on
        continue;
      }
      c.x.push_back(x);
      c.y.push_back(y);
      c.z0.push_back(z);
      c.z1.push_back(z);
    }
    const double resolution = tree.getResolution();
    const Eigen::Vector3d center = (sphere_centers[i] - box_corner) / resolution;
    reach_x[i] = static_cast<float>(center.x());
    reach_y[i] = static_cast<float>(center.y());
    reach_z[i] = static_cast<float>(center.z());
    // Every voxel centre of the sphere lies within its radius of its centre; one more voxel
    // covers the float rounding of the test (under 0.01 voxel at 65536 voxels).
    const double reach = sphere_radii[i] / resolution + cap + 1.0;
    reach2[i] = static_cast<float>(reach * reach);
  }

  // The squared distance from voxel (x, y, z) to the nearest occupied voxel in the box, capped
  // at cap^2: the exact Euclidean distance transform, which DynamicEDT3D's propagation gives
  // over these voxels (the field's tests check both against each other).
  std::int32_t squared_on_demand(int x, int y, int z) const {
    std::int32_t best = cap * cap;
    const float qx = static_cast<float>(x), qy = static_cast<float>(y), qz = static_cast<float>(z);
    constexpr std::size_t kChunk = 64;
    std::array<std::int32_t, kChunk> near;  // ints, not bools: the loop vectorises
    const std::size_t n = reach2.size();
    for (std::size_t first = 0; first < n; first += kChunk) {
      const std::size_t count = std::min(kChunk, n - first);
      const float* cx = reach_x.data() + first;
      const float* cy = reach_y.data() + first;
      const float* cz = reach_z.data() + first;
      const float* r2 = reach2.data() + first;
      for (std::size_t i = 0; i < count; ++i) {
        const float dx = qx - cx[i], dy = qy - cy[i], dz = qz - cz[i];
        near[i] = dx * dx + dy * dy + dz * dz < r2[i];
      }
      for (std::size_t i = 0; i < count; ++i) {
        if (near[i] == 0) continue;
        const Columns& c = sphere_columns[first + i];
        const std::size_t columns = c.x.size();
        for (std::size_t k = 0; k < columns; ++k) {
          const std::int32_t dx = c.x[k] - x, dy = c.y[k] - y;
          const std::int32_t dz = std::max({c.z0[k] - z, z - c.z1[k], 0});
          best = std::min(best, dx * dx + dy * dy + dz * dz);
        }
      }
    }
    return best;
  }

  // The one test of "voxel k belongs to the sphere (c, r)": its centre lies inside.
  bool inside(const Key& k, const Eigen::Vector3d& c, double r) const {
    const double dx = tree.keyToCoord(k[0]) - c.x();
    const double dy = tree.keyToCoord(k[1]) - c.y();
    const double dz = tree.keyToCoord(k[2]) - c.z();
    return dx * dx + dy * dy + dz * dz <= r * r;
  }

  // The sphere's voxels in (x, y, z) key order; each column's z range is solved directly.
  void voxelise(const Eigen::Vector3d& c, double r, std::vector<Key>& out) const {
    out.clear();
    Key lo, hi;
    if (!tree.coordToKeyChecked(to_point(c.array() - r), lo) ||
        !tree.coordToKeyChecked(to_point(c.array() + r), hi)) {
      return;  // outside the tree's addressable space; never for spheres inside the bounds
    }
    Key k;
    for (k[0] = lo[0]; k[0] <= hi[0]; ++k[0]) {
      const double dx = tree.keyToCoord(k[0]) - c.x();
      for (k[1] = lo[1]; k[1] <= hi[1]; ++k[1]) {
        const double dy = tree.keyToCoord(k[1]) - c.y();
        const double rest = r * r - dx * dx - dy * dy;
        if (rest < 0) continue;
        const double half = std::sqrt(rest);
        // One voxel of slack each way; inside() decides, so rounding here cannot matter.
        const int z0 = std::max<int>(lo[2], tree.coordToKey(c.z() - half) - 1);
        const int z1 = std::min<int>(hi[2], tree.coordToKey(c.z() + half) + 1);
        for (int z = z0; z <= z1; ++z) {
          k[2] = static_cast<octomap::key_type>(z);
          if (inside(k, c, r)) out.push_back(k);
        }
      }
    }
  }

  bool covered_by_other(const Key& k, std::size_t self) const {
    for (std::size_t j = 0; j < sphere_keys.size(); ++j) {
      if (j != self && inside(k, sphere_centers[j], sphere_radii[j])) return true;
    }
    return false;
  }

  // Writes voxel k into the tree and, once it is built, into the distance field. A freed voxel
  // stays in the tree as a free leaf (rays read free and unknown alike) until prune() drops it.
  void set(const Key& k, bool occupied) {
    tree.setNodeValue(k, occupied ? tree.getClampingThresMaxLog() : tree.getClampingThresMinLog(),
                      true);  // lazy: inner nodes are never read, every query goes to the leaves
    if (!occupied) ++free_leaves;
    if (field_built) set_field(k, occupied);
  }
  // Free leaves written since the tree was last built (an upper bound on those it holds).
  std::size_t free_leaves = 0;

  // Rebuilds the tree from the spheres' voxels once its free leaves outnumber them: it would
  // otherwise keep every voxel a sphere ever swept (17 moving spheres at 1 cm: ~120 MB more a
  // decision). OctoMap's deleteNode cannot drop them one by one: it deletes an emptied inner
  // node with its child array still allocated (an assertion, or a leak under NDEBUG). The rays
  // are the same (free leaves read as unknown), and each rebuild writes at most as many voxels
  // as were freed since the last one.
  void prune() {
    std::size_t occupied = 0;
    for (const auto& keys : sphere_keys) occupied += keys.size();
    if (free_leaves <= occupied) return;
    tree.clear();
    for (const auto& keys : sphere_keys) {
      for (const Key& k : keys) tree.setNodeValue(k, tree.getClampingThresMaxLog(), true);
    }
    free_leaves = 0;
  }
  void set_field(const Key& k, bool occupied) {
    const Eigen::Vector3i v = box_voxel(k);
    if (in_box(v)) field->set(v.x(), v.y(), v.z(), occupied);  // the box only, as DynamicEDT3D
  }

  // Moves sphere i's voxels from its old list to `now`; returns how many voxels changed.
  std::size_t move(std::size_t i, std::vector<Key>& now) {
    const std::vector<Key>& before = sphere_keys[i];
    std::size_t changed = 0;
    auto b = before.cbegin();
    auto n = now.cbegin();
    while (b != before.cend() || n != now.cend()) {
      if (n == now.cend() || (b != before.cend() && key_less(*b, *n))) {
        if (!covered_by_other(*b, i)) {  // left behind, and no other sphere holds it
          set(*b, false);
          ++changed;
        }
        ++b;
      } else if (b == before.cend() || key_less(*n, *b)) {
        set(*n, true);  // newly covered
        ++changed;
        ++n;
      } else {
        ++b;
        ++n;
      }
    }
    std::swap(sphere_keys[i], now);
    return changed;
  }
};

OccupancyMap::OccupancyMap(const OccupancyMapConfig& config)
    : config_(config), impl_(std::make_unique<Impl>(config)) {
  const std::int64_t cap = cap_voxels(config);
  values_.resize(static_cast<std::size_t>(std::min<std::int64_t>(cap * cap, 65536)) + 1);
  for (std::size_t d2 = 0; d2 < values_.size(); ++d2) {
    values_[d2] = exact_value(static_cast<std::int32_t>(d2));
  }
}

OccupancyMap::~OccupancyMap() = default;

void OccupancyMap::reset(const std::vector<Obstacle>& obstacles) {
  // The field is kept (a few MB, allocated once) and refilled at the next refresh.
  std::optional<DistanceField> field = std::move(impl_->field);
  impl_ = std::make_unique<Impl>(config_);
  Impl& m = *impl_;
  m.field = std::move(field);
  m.resize_spheres(obstacles.size());
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    m.voxelise(obstacles[i].center, obstacles[i].radius, m.sphere_keys[i]);
    m.sphere_centers[i] = obstacles[i].center;
    m.sphere_radii[i] = obstacles[i].radius;
    for (const Key& k : m.sphere_keys[i]) m.set(k, true);
    m.set_columns(i);
  }
  distances_fresh_ = false;
}

void OccupancyMap::update(const std::vector<Obstacle>& obstacles) {
  Impl& m = *impl_;
  std::size_t changed = 0;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (obstacles[i].center == m.sphere_centers[i]) continue;
    m.voxelise(obstacles[i].center, obstacles[i].radius, m.scratch);
    m.sphere_centers[i] = obstacles[i].center;
    changed += m.move(i, m.scratch);
    m.set_columns(i);
  }
  m.prune();
  if (changed > 0) distances_fresh_ = false;
}

void OccupancyMap::refresh_distances() {
  if (distances_fresh_) return;
  distances_fresh_ = true;
  if (config_.distances == MapDistances::kOnDemand) return;  // the columns are always current
  Impl& m = *impl_;
  if (!m.field_built) {
    DistanceFieldConfig c;
    c.size = m.box_size;
    c.cap_voxels = m.cap;
    if (m.field && m.field->config().size == c.size &&
        m.field->config().cap_voxels == c.cap_voxels) {
      m.field->clear();
    } else {
      m.field.emplace(c);
    }
    m.field_built = true;
    for (const auto& keys : m.sphere_keys) {
      for (const Key& k : keys) m.set_field(k, true);
    }
  }
  m.field->update();  // everything after a build, else only the changed voxels' surroundings
}

int OccupancyMap::cap_voxels(const OccupancyMapConfig& config) {
  // DynamicEDT3D's rounding, float cap over double resolution included: 1.5 m at 0.2 m is 8.
  return std::clamp(
      static_cast<int>(static_cast<float>(config.max_distance) / config.resolution + 1), 1, 16384);
}

double OccupancyMap::distance(const Eigen::Vector3d& p) const {
  const Impl& m = *impl_;
  assert(config_.distances == MapDistances::kOnDemand || m.field_built);  // refresh first
  const Key k = m.tree.coordToKey(to_point(p));  // DynamicEDT3D's lookup, unchecked like it
  const Eigen::Vector3i v = m.box_voxel(k);
  if (!m.in_box(v)) return 0.0;  // outside the mapped box
  return value_of(squared_distance(v.x(), v.y(), v.z()));
}

std::int32_t OccupancyMap::squared_distance(int x, int y, int z) const {
  const Impl& m = *impl_;
  if (config_.distances == MapDistances::kOnDemand) return m.squared_on_demand(x, y, z);
  return m.field->squared_distance(x, y, z);
}

Eigen::Vector3i OccupancyMap::box_size() const {
  return impl_->box_size;
}

double OccupancyMap::value_of(std::int32_t squared_voxels) const {
  if (static_cast<std::size_t>(squared_voxels) < values_.size()) return values_[squared_voxels];
  return exact_value(squared_voxels);
}

double OccupancyMap::exact_value(std::int32_t squared_voxels) const {
  // DynamicEDT3D's arithmetic, to the bit: a float distance in voxels, times the resolution,
  // returned as a float. The EDT measures between voxel centres; the obstacle's surface is about
  // half a voxel nearer.
  const float voxels = static_cast<float>(std::sqrt(static_cast<double>(squared_voxels)));
  const float metres = static_cast<float>(voxels * config_.resolution);
  return std::clamp(static_cast<double>(metres) - 0.5 * config_.resolution, 0.0,
                    config_.max_distance);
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
  std::vector<Key> all;
  for (const auto& keys : impl_->sphere_keys) all.insert(all.end(), keys.begin(), keys.end());
  std::sort(all.begin(), all.end(), key_less);
  return std::unique(all.begin(), all.end()) - all.begin();
}

std::size_t OccupancyMap::tree_nodes() const {
  return impl_->tree.size();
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
