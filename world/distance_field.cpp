#include "world/distance_field.hpp"

#include <algorithm>
#include <cassert>

namespace quadplan {

DistanceField::DistanceField(const DistanceFieldConfig& config)
    : config_(config),
      cap2_(config.cap_voxels * config.cap_voxels),
      stride_y_(config.size.x()),
      stride_z_(static_cast<std::ptrdiff_t>(config.size.x()) * config.size.y()),
      blocks_((config.size.array() + kBlock - 1) / kBlock) {
  assert(config.cap_voxels >= 1 && config.cap_voxels <= 16384);
  assert((config.size.array() >= 1).all() && (config.size.array() <= 65536).all());
  while (((cap2_ - 1) >> shift_) >= 65536) ++shift_;
  buckets_.resize(static_cast<std::size_t>((cap2_ - 1) >> shift_) + 1);
  clear();
}

void DistanceField::clear() {
  const std::size_t n = static_cast<std::size_t>(stride_z_) * config_.size.z();
  occupied_.assign(n, 0);
  cells_.assign(n, Offset{kNone, 0, 0});
  const std::size_t b = static_cast<std::size_t>(blocks_.x()) * blocks_.y() * blocks_.z();
  dirty_.assign(b, 0);
  scanned_.assign(b, 0);
  epoch_ = 0;
  inserted_.clear();
  cleared_.clear();
  dirty_blocks_.clear();
  for (auto& bucket : buckets_) bucket.clear();
}

void DistanceField::set(int x, int y, int z, bool occupied) {
  assert(contains(x, y, z));
  const std::size_t i = index(x, y, z);
  if ((occupied_[i] != 0) == occupied) return;
  occupied_[i] = occupied ? 1 : 0;
  if (occupied) {
    cells_[i] = Offset{0, 0, 0};
    inserted_.push_back(Voxel{static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y),
                              static_cast<std::uint16_t>(z)});
    return;
  }
  const std::int32_t b = ((z / kBlock) * blocks_.y() + y / kBlock) * blocks_.x() + x / kBlock;
  if (dirty_[b] == 0) {
    dirty_[b] = 1;
    dirty_blocks_.push_back(b);
  }
}

// Forgets the closest voxel of every voxel near `block` whose closest is no longer occupied. A
// voxel's closest lies within cap - 1 edges on each axis, so the blocks that far are enough.
void DistanceField::clear_around(int bx, int by, int bz) {
  const int reach = (config_.cap_voxels - 1 + kBlock - 1) / kBlock;
  const int x0 = std::max(bx - reach, 0), x1 = std::min(bx + reach, blocks_.x() - 1);
  const int y0 = std::max(by - reach, 0), y1 = std::min(by + reach, blocks_.y() - 1);
  const int z0 = std::max(bz - reach, 0), z1 = std::min(bz + reach, blocks_.z() - 1);
  for (int cz = z0; cz <= z1; ++cz) {
    for (int cy = y0; cy <= y1; ++cy) {
      for (int cx = x0; cx <= x1; ++cx) {
        const std::int32_t b = (cz * blocks_.y() + cy) * blocks_.x() + cx;
        if (scanned_[b] == epoch_) continue;
        scanned_[b] = epoch_;
        const int vx1 = std::min((cx + 1) * kBlock, config_.size.x());
        const int vy1 = std::min((cy + 1) * kBlock, config_.size.y());
        const int vz1 = std::min((cz + 1) * kBlock, config_.size.z());
        for (int z = cz * kBlock; z < vz1; ++z) {
          for (int y = cy * kBlock; y < vy1; ++y) {
            const std::size_t row = index(0, y, z);
            for (int x = cx * kBlock; x < vx1; ++x) {
              Offset& o = cells_[row + x];
              if (o.x == kNone) continue;
              const std::size_t closest = row + x + o.x + o.y * stride_y_ + o.z * stride_z_;
              if (occupied_[closest] != 0) continue;
              o = Offset{kNone, 0, 0};
              cleared_.push_back(Voxel{static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y),
                                       static_cast<std::uint16_t>(z)});
            }
          }
        }
      }
    }
  }
}

// A cleared voxel takes the nearest of the closest voxels its 26 neighbours know, and joins the
// wave at that distance.
void DistanceField::take_from_neighbours(const Voxel& v) {
  const int x0 = v.x > 0 ? -1 : 0, x1 = v.x + 1 < config_.size.x() ? 1 : 0;
  const int y0 = v.y > 0 ? -1 : 0, y1 = v.y + 1 < config_.size.y() ? 1 : 0;
  const int z0 = v.z > 0 ? -1 : 0, z1 = v.z + 1 < config_.size.z() ? 1 : 0;
  const std::size_t i = index(v.x, v.y, v.z);
  std::int32_t best = cap2_;
  Offset chosen{kNone, 0, 0};
  for (int dz = z0; dz <= z1; ++dz) {
    for (int dy = y0; dy <= y1; ++dy) {
      for (int dx = x0; dx <= x1; ++dx) {
        const Offset& n = cells_[i + dx + dy * stride_y_ + dz * stride_z_];
        if (n.x == kNone) continue;
        const Offset o{static_cast<std::int16_t>(n.x + dx), static_cast<std::int16_t>(n.y + dy),
                       static_cast<std::int16_t>(n.z + dz)};
        const std::int32_t d2 = squared(o);
        if (d2 < best) {
          best = d2;
          chosen = o;
        }
      }
    }
  }
  if (best < cap2_) {
    cells_[i] = chosen;
    push(v, best);
  }
}

// Nearest first: a voxel offers its closest voxel to the neighbours on the far side from it
// (all 26 for an occupied voxel), which take it where it is nearer than theirs and within the
// cap. DynamicEDT3D's propagation rule, over flat arrays.
void DistanceField::propagate() {
  const int sx = config_.size.x(), sy = config_.size.y(), sz = config_.size.z();
  const int levels = static_cast<int>(buckets_.size());
  for (int level = 0; level < levels;) {
    std::vector<Voxel>& bucket = buckets_[level];
    if (bucket.empty()) {
      ++level;
      continue;
    }
    const Voxel v = bucket.back();
    bucket.pop_back();
    const std::size_t i = index(v.x, v.y, v.z);
    const Offset o = cells_[i];
    if ((squared(o) >> shift_) != level) continue;  // lowered since queued, or cleared
    // Offsets point from the voxel to its closest: step away from it on each axis.
    const int x0 = (o.x >= 0 && v.x > 0) ? -1 : 0, x1 = (o.x <= 0 && v.x + 1 < sx) ? 1 : 0;
    const int y0 = (o.y >= 0 && v.y > 0) ? -1 : 0, y1 = (o.y <= 0 && v.y + 1 < sy) ? 1 : 0;
    const int z0 = (o.z >= 0 && v.z > 0) ? -1 : 0, z1 = (o.z <= 0 && v.z + 1 < sz) ? 1 : 0;
    int lowest = level;
    for (int dz = z0; dz <= z1; ++dz) {
      const std::int32_t oz = o.z - dz;
      for (int dy = y0; dy <= y1; ++dy) {
        const std::int32_t oy = o.y - dy;
        const std::int32_t d2yz = oy * oy + oz * oz;
        if (d2yz >= cap2_) continue;
        const std::size_t row = i + dy * stride_y_ + dz * stride_z_;
        for (int dx = x0; dx <= x1; ++dx) {
          const std::int32_t ox = o.x - dx;
          const std::int32_t d2 = ox * ox + d2yz;
          if (d2 >= cap2_) continue;
          Offset& n = cells_[row + dx];
          if (d2 >= squared(n)) continue;  // also skips the voxel itself (d2 unchanged)
          n = Offset{static_cast<std::int16_t>(ox), static_cast<std::int16_t>(oy),
                     static_cast<std::int16_t>(oz)};
          const Voxel w{static_cast<std::uint16_t>(v.x + dx), static_cast<std::uint16_t>(v.y + dy),
                        static_cast<std::uint16_t>(v.z + dz)};
          push(w, d2);
          lowest = std::min(lowest, d2 >> shift_);
          ++visited_;
        }
      }
    }
    level = lowest;  // rarely below the current level, but then it is served first
  }
}

void DistanceField::update() {
  visited_ = 0;
  cleared_.clear();
  // 1. Every voxel whose closest occupied voxel was freed forgets it (the freed ones included).
  if (!dirty_blocks_.empty()) {
    if (++epoch_ == 0) {  // wrapped: every block's mark is stale
      std::fill(scanned_.begin(), scanned_.end(), 0);
      epoch_ = 1;
    }
    for (const std::int32_t b : dirty_blocks_) {
      dirty_[b] = 0;
      clear_around(b % blocks_.x(), (b / blocks_.x()) % blocks_.y(),
                   b / (blocks_.x() * blocks_.y()));
    }
    dirty_blocks_.clear();
  }
  // 2. They take what their neighbours still know, and join the wave.
  for (const Voxel& v : cleared_) take_from_neighbours(v);
  visited_ += cleared_.size();
  // 3. New occupied voxels are their own closest (set() wrote that); they start the wave too.
  for (const Voxel& v : inserted_) {
    if (occupied_[index(v.x, v.y, v.z)] != 0) push(v, 0);
  }
  inserted_.clear();
  propagate();
}

}  // namespace quadplan
