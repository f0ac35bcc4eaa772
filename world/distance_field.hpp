// A capped Euclidean distance field over a box of voxels, kept up to date incrementally from the
// voxels that became occupied or free, in time proportional to what changed: FIESTA's scheme
// (Han et al. 2019, "FIESTA: Fast Incremental Euclidean Distance Fields for Online Motion
// Planning of Aerial Robots"). Every voxel remembers its closest occupied voxel; the voxels whose
// closest was freed are cleared (found by scanning the blocks within the cap of a freed voxel,
// which costs less than FIESTA's per-voxel lists here), and waves from the new occupied voxels
// and from the cleared region's rim propagate closest voxels outward, nearest first, up to the
// cap. OccupancyMap drives it with exactly the voxels it writes into the OctoMap.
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
  static constexpr int kBlock = 4;  // voxels per block edge, the unit of the clearing scan
  struct Cell {
    std::int32_t d2;       // squared distance to closest, voxel edges^2
    std::int32_t closest;  // closest occupied voxel, kNone beyond the cap
  };
  std::int32_t index(const Eigen::Vector3i& v) const {
    return (v.z() * config_.size.y() + v.y()) * config_.size.x() + v.x();
  }
  Eigen::Vector3i voxel_of(std::int32_t i) const;
  std::int32_t block_of(const Eigen::Vector3i& v) const {
    return ((v.z() / kBlock) * blocks_.y() + v.y() / kBlock) * blocks_.x() + v.x() / kBlock;
  }
  void clear_around(const Eigen::Vector3i& block);

  DistanceFieldConfig config_;
  std::int32_t cap2_ = 0;  // squared cap, voxel edges^2
  std::int32_t far_ = 0;   // d2 of a voxel with no occupied voxel within the cap
  Eigen::Vector3i blocks_ = Eigen::Vector3i::Zero();
  std::vector<std::uint8_t> occupied_;
  std::vector<Cell> cells_;
  std::vector<std::uint8_t> dirty_;     // per block: a voxel in it was freed since the update
  std::vector<std::uint32_t> scanned_;  // per block: the update (epoch_) that last scanned it
  std::uint32_t epoch_ = 0;
  // Changes since the last update, and the waves' queues (kept: no allocation once grown).
  std::vector<std::int32_t> inserted_, dirty_blocks_, clear_queue_, wave_;
  std::vector<std::vector<std::int32_t>> buckets_;  // by squared distance, 0 to cap2_
  std::size_t visited_ = 0;
};

}  // namespace quadplan
