// A capped Euclidean distance field over a box of voxels, kept up to date from the voxels that
// became occupied or free, in time proportional to what changed: FIESTA's scheme (Han et al.
// 2019, "FIESTA: Fast Incremental Euclidean Distance Fields for Online Motion Planning of Aerial
// Robots") with DynamicEDT3D's directional propagation (Lau, Sprunk, Burgard 2013).
//
// It keeps DynamicEDT3D's convention, so that a planner reads the same numbers from either:
// squared distances between voxel centres, in voxel edges; 0 in an occupied voxel; every voxel
// with no occupied voxel nearer than the cap reads as the cap squared. (DynamicEDT3D computes its
// cap as int(max_distance / resolution + 1) voxel edges; OccupancyMap passes that in.)
//
// Every voxel remembers the offset to its closest occupied voxel. A freed voxel's surroundings
// (the blocks within the cap) are scanned for voxels whose closest was freed; those forget it and
// take the best their neighbours still know. Waves from them and from new occupied voxels then
// hand closest voxels on to neighbours, nearest first, up to the cap. Nothing is allocated once
// the queues have grown to a scene's size.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <vector>

namespace quadplan {

struct DistanceFieldConfig {
  Eigen::Vector3i size = Eigen::Vector3i::Constant(1);  // voxels per axis, each at most 65536
  int cap_voxels = 8;  // voxel edges, 1 to 16384; voxels this far or farther read as the cap
};

class DistanceField {
 public:
  explicit DistanceField(const DistanceFieldConfig& config);
  const DistanceFieldConfig& config() const { return config_; }

  // Every voxel free again, nothing pending (no allocation).
  void clear();

  // Marks voxel (x, y, z) occupied or free; takes effect at the next update().
  void set(int x, int y, int z, bool occupied);
  // Propagates every change since the last update().
  void update();

  bool contains(int x, int y, int z) const {
    return x >= 0 && y >= 0 && z >= 0 && x < config_.size.x() && y < config_.size.y() &&
           z < config_.size.z();
  }
  // Squared distance from the voxel's centre to the nearest occupied voxel's centre, voxel
  // edges^2; cap_voxels^2 when none is nearer than the cap. Up to date after update().
  std::int32_t squared_distance(int x, int y, int z) const {
    return std::min(squared(cells_[index(x, y, z)]), cap2_);
  }
  bool occupied(int x, int y, int z) const { return occupied_[index(x, y, z)] != 0; }
  std::int32_t cap_squared() const { return cap2_; }
  // Voxels the last update() cleared or lowered: its cost, for tests and benchmarks.
  std::size_t last_visited() const { return visited_; }

 private:
  // From a voxel to its closest occupied voxel, voxel edges; x == kNone: none within the cap.
  struct Offset {
    std::int16_t x, y, z;
  };
  struct Voxel {
    std::uint16_t x, y, z;
  };
  static constexpr std::int16_t kNone = INT16_MIN;  // squared() of it, 2^30, exceeds every cap
  static constexpr int kBlock = 4;                  // voxels per block edge, the clearing unit

  static std::int32_t squared(const Offset& o) {
    return std::int32_t{o.x} * o.x + std::int32_t{o.y} * o.y + std::int32_t{o.z} * o.z;
  }
  std::size_t index(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * config_.size.y() + y) * config_.size.x() + x;
  }
  void push(const Voxel& v, std::int32_t d2) { buckets_[d2 >> shift_].push_back(v); }
  void clear_around(int bx, int by, int bz);
  void take_from_neighbours(const Voxel& v);
  void propagate();

  DistanceFieldConfig config_;
  std::int32_t cap2_ = 0;  // voxel edges^2
  int shift_ = 0;          // a wave's bucket is d2 >> shift_ (fewer than 65536 buckets)
  std::ptrdiff_t stride_y_ = 0, stride_z_ = 0;
  Eigen::Vector3i blocks_ = Eigen::Vector3i::Zero();
  std::vector<std::uint8_t> occupied_;
  std::vector<Offset> cells_;
  std::vector<std::uint8_t> dirty_;     // per block: a voxel in it was freed since the update
  std::vector<std::uint32_t> scanned_;  // per block: the update (epoch_) that last scanned it
  std::uint32_t epoch_ = 0;
  // Changes since the last update, and the waves' queues (kept: no allocation once grown).
  std::vector<Voxel> inserted_, cleared_;
  std::vector<std::int32_t> dirty_blocks_;
  std::vector<std::vector<Voxel>> buckets_;
  std::size_t visited_ = 0;
};

}  // namespace quadplan
