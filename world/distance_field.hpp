// A capped Euclidean distance field over a box of voxels, kept up to date incrementally from the
// voxels that became occupied or free, in time proportional to what changed: FIESTA's scheme
// (Han et al. 2019, "FIESTA: Fast Incremental Euclidean Distance Fields for Online Motion
// Planning of Aerial Robots"). Every voxel remembers its closest occupied voxel; a freed voxel's
// dependants (kept in a list per occupied voxel) are cleared, and breadth-first waves from the
// new occupied voxels and from the cleared region's rim propagate closest voxels outward, up to
// the cap. OccupancyMap drives it with exactly the voxels it writes into the OctoMap.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace quadplan {

struct DistanceFieldConfig {
  Eigen::Vector3i size = Eigen::Vector3i::Constant(1);  // voxels per axis
  double max_distance_voxels = 7.5;  // voxel edges; farther voxels read as the cap
};

class DistanceField {
 public:
  explicit DistanceField(const DistanceFieldConfig& config);
  const DistanceFieldConfig& config() const { return config_; }

  // Every voxel free again, nothing pending (one pass over the arrays, no allocation).
  void clear();

  // Marks voxel (x, y, z) occupied or free; takes effect at the next update().
  void set(const Eigen::Vector3i& voxel, bool occupied);
  // Propagates every change since the last update().
  void update();

  // Distance from the voxel's centre to the nearest occupied voxel's centre, voxel edges;
  // +infinity when none is within max_distance_voxels.
  double distance(const Eigen::Vector3i& voxel) const;
  bool contains(const Eigen::Vector3i& voxel) const {
    return (voxel.array() >= 0).all() && (voxel.array() < config_.size.array()).all();
  }
  bool occupied(const Eigen::Vector3i& voxel) const { return occupied_[index(voxel)] != 0; }
  // Voxels the last update() visited (cleared or lowered): its cost, for tests and benchmarks.
  std::size_t last_visited() const { return visited_; }

 private:
  static constexpr std::int32_t kNone = -1;
  std::int32_t index(const Eigen::Vector3i& v) const {
    return (v.z() * config_.size.y() + v.y()) * config_.size.x() + v.x();
  }
  Eigen::Vector3i voxel_of(std::int32_t i) const;
  void link(std::int32_t voxel, std::int32_t closest);
  void unlink(std::int32_t voxel);
  void lower(std::int32_t voxel, std::int32_t closest, std::int32_t d2);

  DistanceFieldConfig config_;
  std::int32_t cap2_ = 0;  // squared cap, voxel edges^2
  std::int32_t far_ = 0;   // squared distance of a voxel with no occupied voxel within the cap
  std::vector<std::uint8_t> occupied_;
  std::vector<std::int32_t> d2_;       // squared distance to closest_, voxel edges^2
  std::vector<std::int32_t> closest_;  // closest occupied voxel, kNone beyond the cap
  // Per occupied voxel, the doubly linked list of the voxels whose closest it is.
  std::vector<std::int32_t> head_, next_, prev_;
  // Changes since the last update, and the waves' queues (kept: no allocation once grown).
  std::vector<std::int32_t> inserted_, freed_, clear_queue_, wave_;
  std::vector<std::vector<std::int32_t>> buckets_;  // by squared distance, 0 to cap2_
  std::size_t visited_ = 0;
};

}  // namespace quadplan
