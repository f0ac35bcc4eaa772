// The obstacles as an OctoMap occupancy tree, with a distance map over it and a ray-casting range
// sensor. Updated at the decision rate: only the voxels a moved sphere gained or lost are written.
// Distances are DynamicEDT3D's numbers for the same tree, to the bit, answered one of two ways
// (MapDistances): on demand, by scanning the voxel columns of the spheres near the asked voxel, or
// from a distance field (world/distance_field.hpp) repaired from the changed voxels at every
// refresh. A planner asks a few hundred to a few thousand voxels per decision, a field holds a
// million, so on demand is the default.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "world/obstacles.hpp"

namespace quadplan {

struct OccupancyMapConfig {
  Bounds bounds;
  double resolution = 0.2;    // m, voxel edge
  double max_distance = 3.0;  // m, distances are capped here (cost grows with it)
  MapDistances distances = MapDistances::kOnDemand;
};

class OccupancyMap {
 public:
  explicit OccupancyMap(const OccupancyMapConfig& config);
  ~OccupancyMap();
  OccupancyMap(const OccupancyMap&) = delete;
  OccupancyMap& operator=(const OccupancyMap&) = delete;

  // Rebuilds the tree for a new episode. The distance map is rebuilt on the next refresh.
  void reset(const std::vector<Obstacle>& obstacles);
  // Writes the voxels that moved spheres gained or lost since the last call.
  void update(const std::vector<Obstacle>& obstacles);
  // Brings the distance map up to date with the tree (a field: full build after reset, else
  // incremental; on demand: nothing to do).
  void refresh_distances();

  // Obstacle-free distance from `p` to the nearest occupied voxel's surface, m: DynamicEDT3D's
  // distance between the centres of p's voxel and the nearest occupied one (as a float), less
  // half a voxel, clamped to [0, max_distance]; 0 inside an obstacle and outside the bounds.
  // Needs refresh_distances() after the last change.
  double distance(const Eigen::Vector3d& p) const;
  // The same as a squared distance between voxel centres, voxel edges^2, capped at the cap
  // squared; for the voxel of box coordinates (x, y, z), which must lie in the box.
  std::int32_t squared_distance(int x, int y, int z) const;
  // The distance box's voxels per axis: DynamicEDT3D's, the keys of the bounds' corners included.
  Eigen::Vector3i box_size() const;
  bool distances_fresh() const { return distances_fresh_; }

  // Distance along the unit `direction` from `origin` to the first occupied voxel, or
  // `max_range` when none is hit before it.
  double cast_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                  double max_range) const;

  std::size_t occupied_voxels() const;
  // The OcTree's nodes, inner ones included: those of the occupied voxels alone (no free ones).
  std::size_t tree_nodes() const;
  double resolution() const { return config_.resolution; }
  // The distance cap in voxel edges as DynamicEDT3D rounds it: int(max_distance / resolution + 1).
  static int cap_voxels(const OccupancyMapConfig& config);

 private:
  struct Impl;
  double value_of(std::int32_t squared_voxels) const;
  double exact_value(std::int32_t squared_voxels) const;

  OccupancyMapConfig config_;
  std::unique_ptr<Impl> impl_;
  std::vector<double> values_;  // distance() by squared voxel distance, up to the cap
  bool distances_fresh_ = false;
};

// `count` unit directions spread evenly over the sphere (a Fibonacci lattice).
std::vector<Eigen::Vector3d> sphere_directions(int count);

}  // namespace quadplan
