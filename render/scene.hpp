// What one frame shows: plain data, filled by the caller from a recorded episode.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "world/world_config.hpp"

namespace quadplan::render {

struct Scene {
  Bounds bounds;
  std::vector<Eigen::Vector3d> obstacle_centers;    // m, where they are at this instant
  std::vector<double> obstacle_radii;               // m
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();   // m
  double goal_radius = 0.3;                         // m, drawn size of the goal sphere
  std::vector<Eigen::Vector3d> trajectory;          // m, the path so far
  bool show_vehicle = true;
  Eigen::Vector3d vehicle_position = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d vehicle_velocity = Eigen::Vector3d::Zero();  // m/s, sets the heading
  double vehicle_radius = 0.3;                                 // m
};

// RGB, 8 bits per channel, rows bottom-up as OpenGL gives them.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
  // The pixel at column x, row y counted from the top.
  const std::uint8_t* at(int x, int y) const {
    return rgb.data() + (static_cast<std::size_t>(height - 1 - y) * width + x) * 3;
  }
};

}  // namespace quadplan::render
