#include "world/distance_field.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace quadplan {

DistanceField::DistanceField(const DistanceFieldConfig& config)
    : config_(config),
      cap2_(static_cast<std::int32_t>(
          std::floor(config.max_distance_voxels * config.max_distance_voxels))),
      far_(std::numeric_limits<std::int32_t>::max()),
      blocks_((config.size.array() + kBlock - 1) / kBlock) {
  clear();
}

void DistanceField::clear() {
  const std::size_t n =
      static_cast<std::size_t>(config_.size.x()) * config_.size.y() * config_.size.z();
  occupied_.assign(n, 0);
  cells_.assign(n, Cell{far_, kNone});
  const std::size_t b = static_cast<std::size_t>(blocks_.x()) * blocks_.y() * blocks_.z();
  dirty_.assign(b, 0);
  scanned_.assign(b, 0);
  epoch_ = 0;
  inserted_.clear();
  dirty_blocks_.clear();
  buckets_.assign(static_cast<std::size_t>(cap2_) + 1, {});
}

Eigen::Vector3i DistanceField::voxel_of(std::int32_t i) const {
  const std::int32_t sx = config_.size.x();
  const std::int32_t sy = config_.size.y();
  return {i % sx, (i / sx) % sy, i / (sx * sy)};
}

void DistanceField::set(const Eigen::Vector3i& voxel, bool occupied) {
  assert(contains(voxel));
  const std::int32_t i = index(voxel);
  if ((occupied_[i] != 0) == occupied) return;
  occupied_[i] = occupied ? 1 : 0;
  if (occupied) {
    inserted_.push_back(i);
    return;
  }
  const std::int32_t b = block_of(voxel);
  if (dirty_[b] == 0) {
    dirty_[b] = 1;
    dirty_blocks_.push_back(b);
  }
}

// Clears every voxel within the cap of `block` whose closest voxel is no longer occupied.
void DistanceField::clear_around(const Eigen::Vector3i& block) {
  const int reach = static_cast<int>(std::ceil(config_.max_distance_voxels / kBlock));
  const Eigen::Vector3i lo = (block.array() - reach).max(0);
  const Eigen::Vector3i hi = (block.array() + reach).min(blocks_.array() - 1);
  for (int bz = lo.z(); bz <= hi.z(); ++bz) {
    for (int by = lo.y(); by <= hi.y(); ++by) {
      for (int bx = lo.x(); bx <= hi.x(); ++bx) {
        const std::int32_t b = (bz * blocks_.y() + by) * blocks_.x() + bx;
        if (scanned_[b] == epoch_) continue;
        scanned_[b] = epoch_;
        const Eigen::Vector3i v0(bx * kBlock, by * kBlock, bz * kBlock);
        const Eigen::Vector3i v1 = (v0.array() + kBlock).min(config_.size.array());
        for (int z = v0.z(); z < v1.z(); ++z) {
          for (int y = v0.y(); y < v1.y(); ++y) {
            const std::int32_t row = (z * config_.size.y() + y) * config_.size.x();
            for (int x = v0.x(); x < v1.x(); ++x) {
              Cell& cell = cells_[row + x];
              if (cell.closest == kNone || occupied_[cell.closest] != 0) continue;
              cell = Cell{far_, kNone};
              clear_queue_.push_back(row + x);
            }
          }
        }
      }
    }
  }
}

void DistanceField::update() {
  visited_ = 0;
  clear_queue_.clear();
  wave_.clear();
  const Eigen::Vector3i size = config_.size;
  const std::int32_t stride[3] = {1, size.x(), size.x() * size.y()};

  // 1. Every voxel whose closest occupied voxel was freed forgets it (the freed ones included).
  if (!dirty_blocks_.empty()) {
    ++epoch_;
    for (const std::int32_t b : dirty_blocks_) {
      dirty_[b] = 0;
      clear_around(
          {b % blocks_.x(), (b / blocks_.x()) % blocks_.y(), b / (blocks_.x() * blocks_.y())});
    }
    dirty_blocks_.clear();
  }
  // 2. The cleared region's rim, whose closest voxels are all still occupied, refills it.
  for (const std::int32_t u : clear_queue_) {
    const Eigen::Vector3i v = voxel_of(u);
    for (int axis = 0; axis < 3; ++axis) {
      if (v[axis] > 0 && cells_[u - stride[axis]].closest != kNone) {
        wave_.push_back(u - stride[axis]);
      }
      if (v[axis] + 1 < size[axis] && cells_[u + stride[axis]].closest != kNone) {
        wave_.push_back(u + stride[axis]);
      }
    }
  }
  // 3. New occupied voxels are their own closest.
  for (const std::int32_t s : inserted_) {
    if (occupied_[s] == 0 || cells_[s].closest == s) continue;
    cells_[s] = Cell{0, s};
    wave_.push_back(s);
  }
  visited_ = clear_queue_.size();
  inserted_.clear();

  // 4. Nearest first (a bucket queue over squared distances, so a voxel is seldom lowered twice):
  // a voxel offers its closest occupied voxel to its 26 neighbours, which take it where it is
  // nearer than theirs and within the cap. (Six neighbours err by up to half a voxel; 26 were
  // exact in the tests.)
  for (const std::int32_t u : wave_) buckets_[cells_[u].d2].push_back(u);
  const std::int32_t sx = size.x();
  const std::int32_t sy = size.y();
  const std::int32_t sz = size.z();
  for (std::int32_t level = 0; level <= cap2_;) {
    std::vector<std::int32_t>& bucket = buckets_[level];
    if (bucket.empty()) {
      ++level;
      continue;
    }
    const std::int32_t u = bucket.back();
    bucket.pop_back();
    const Cell cell = cells_[u];
    if (cell.closest == kNone || cell.d2 != level) continue;  // lowered again since queued
    const Eigen::Vector3i v = voxel_of(u);
    const Eigen::Vector3i cv = voxel_of(cell.closest);
    std::int32_t lowest = level;
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = v.z() + dz;
      if (z < 0 || z >= sz) continue;
      const std::int32_t oz = z - cv.z();
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = v.y() + dy;
        if (y < 0 || y >= sy) continue;
        const std::int32_t oy = y - cv.y();
        const std::int32_t d2yz = oy * oy + oz * oz;
        if (d2yz > cap2_) continue;
        const std::int32_t row = (z * sy + y) * sx;
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = v.x() + dx;
          if (x < 0 || x >= sx) continue;
          const std::int32_t ox = x - cv.x();
          const std::int32_t d2 = ox * ox + d2yz;
          Cell& n = cells_[row + x];
          if (d2 >= n.d2 || d2 > cap2_) continue;
          n = Cell{d2, cell.closest};
          buckets_[d2].push_back(row + x);
          lowest = std::min(lowest, d2);
          ++visited_;
        }
      }
    }
    level = lowest;  // rarely below the current level, but then it is served first
  }
}

double DistanceField::distance(const Eigen::Vector3i& voxel) const {
  const Cell& cell = cells_[index(voxel)];
  if (cell.closest == kNone) return std::numeric_limits<double>::infinity();
  return std::sqrt(static_cast<double>(cell.d2));
}

}  // namespace quadplan
