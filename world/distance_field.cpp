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
      far_(std::numeric_limits<std::int32_t>::max()) {
  clear();
}

void DistanceField::clear() {
  const std::size_t n =
      static_cast<std::size_t>(config_.size.x()) * config_.size.y() * config_.size.z();
  occupied_.assign(n, 0);
  d2_.assign(n, far_);
  closest_.assign(n, kNone);
  head_.assign(n, kNone);
  next_.assign(n, kNone);
  prev_.assign(n, kNone);
  inserted_.clear();
  freed_.clear();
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
  (occupied ? inserted_ : freed_).push_back(i);
}

void DistanceField::link(std::int32_t voxel, std::int32_t closest) {
  closest_[voxel] = closest;
  prev_[voxel] = kNone;
  next_[voxel] = head_[closest];
  if (head_[closest] != kNone) prev_[head_[closest]] = voxel;
  head_[closest] = voxel;
}

void DistanceField::unlink(std::int32_t voxel) {
  const std::int32_t c = closest_[voxel];
  if (c == kNone) return;
  if (prev_[voxel] != kNone) {
    next_[prev_[voxel]] = next_[voxel];
  } else {
    head_[c] = next_[voxel];
  }
  if (next_[voxel] != kNone) prev_[next_[voxel]] = prev_[voxel];
  closest_[voxel] = kNone;
  next_[voxel] = prev_[voxel] = kNone;
}

void DistanceField::lower(std::int32_t voxel, std::int32_t closest, std::int32_t d2) {
  unlink(voxel);
  link(voxel, closest);
  d2_[voxel] = d2;
}

void DistanceField::update() {
  visited_ = 0;
  clear_queue_.clear();
  wave_.clear();
  const Eigen::Vector3i size = config_.size;
  const std::int32_t stride[3] = {1, size.x(), size.x() * size.y()};

  // 1. Every voxel whose closest occupied voxel was freed forgets it (the freed one included).
  for (const std::int32_t f : freed_) {
    if (occupied_[f] != 0) continue;  // occupied again since
    for (std::int32_t u = head_[f]; u != kNone;) {
      const std::int32_t following = next_[u];
      closest_[u] = kNone;
      next_[u] = prev_[u] = kNone;
      d2_[u] = far_;
      clear_queue_.push_back(u);
      u = following;
    }
    head_[f] = kNone;
  }
  // 2. The cleared region's rim, whose closest voxels are all still occupied, refills it.
  for (const std::int32_t u : clear_queue_) {
    const Eigen::Vector3i v = voxel_of(u);
    for (int axis = 0; axis < 3; ++axis) {
      if (v[axis] > 0 && closest_[u - stride[axis]] != kNone) wave_.push_back(u - stride[axis]);
      if (v[axis] + 1 < size[axis] && closest_[u + stride[axis]] != kNone) {
        wave_.push_back(u + stride[axis]);
      }
    }
  }
  // 3. New occupied voxels are their own closest.
  for (const std::int32_t s : inserted_) {
    if (occupied_[s] == 0 || closest_[s] == s) continue;
    lower(s, s, 0);
    wave_.push_back(s);
  }
  visited_ = clear_queue_.size();
  inserted_.clear();
  freed_.clear();

  // 4. Nearest first (a bucket queue over squared distances, so a voxel is seldom lowered twice):
  // a voxel offers its closest occupied voxel to its 26 neighbours, which take it where it is
  // nearer than theirs and within the cap. (Six neighbours err by up to half a voxel; 26 were
  // exact in the tests.)
  for (const std::int32_t u : wave_) buckets_[d2_[u]].push_back(u);
  wave_.clear();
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
    const std::int32_t c = closest_[u];
    if (c == kNone || d2_[u] != level) continue;  // lowered again since it was queued
    const Eigen::Vector3i v = voxel_of(u);
    const Eigen::Vector3i cv = voxel_of(c);
    std::int32_t lowest = level;
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = v.z() + dz;
      if (z < 0 || z >= sz) continue;
      const std::int32_t oz = z - cv.z();
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = v.y() + dy;
        if (y < 0 || y >= sy) continue;
        const std::int32_t oy = y - cv.y();
        const std::int32_t row = (z * sy + y) * sx;
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = v.x() + dx;
          if (x < 0 || x >= sx) continue;
          const std::int32_t ox = x - cv.x();
          const std::int32_t d2 = ox * ox + oy * oy + oz * oz;
          const std::int32_t n = row + x;
          if (d2 >= d2_[n] || d2 > cap2_) continue;
          lower(n, c, d2);
          buckets_[d2].push_back(n);
          lowest = std::min(lowest, d2);
          ++visited_;
        }
      }
    }
    level = lowest;  // rarely below the current level, but then it is served first
  }
}

double DistanceField::distance(const Eigen::Vector3i& voxel) const {
  const std::int32_t i = index(voxel);
  if (closest_[i] == kNone) return std::numeric_limits<double>::infinity();
  return std::sqrt(static_cast<double>(d2_[i]));
}

}  // namespace quadplan
