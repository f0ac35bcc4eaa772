// What one frame shows: plain data, filled by the caller from a recorded episode.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "world/world_config.hpp"

namespace quadplan::render {

// The seed's colour for planned trajectories.
inline const Eigen::Vector3f kPathBlue{0.1f, 0.25f, 0.95f};

struct Path {
  std::vector<Eigen::Vector3d> points;  // m, in time order
  Eigen::Vector3f color = kPathBlue;    // RGB in [0, 1]
};

struct Scene {
  Bounds bounds;
  std::vector<Eigen::Vector3d> obstacle_centers;  // m, where they are at this instant
  std::vector<double> obstacle_radii;             // m
  std::vector<Eigen::Vector3d> starts;            // m, small green markers
  std::vector<Eigen::Vector3d> goals;             // m, black spheres
  double goal_radius = 0.3;                       // m, drawn size of the goal spheres
  std::vector<Path> paths;                        // the trajectories so far
  bool show_vehicle = true;
  Eigen::Vector3d vehicle_position = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d vehicle_velocity = Eigen::Vector3d::Zero();  // m/s, sets the heading
  double vehicle_radius = 0.3;                                 // m
  // m; > 0 draws a translucent sphere of this radius round the vehicle (its safety distance).
  double halo_radius = 0.0;
  // Text drawn over the finished frame (render/text_overlay.hpp); none by default.
  struct Label {
    std::string text;  // ASCII; other bytes are drawn as '?'
    int x = 0, y = 0;  // px: top-left corner of the text, from the image's top-left
    Eigen::Vector3f color{0.05f, 0.05f, 0.05f};
    bool swatch = false;  // a square of swatch_color before the text (a legend's entry)
    Eigen::Vector3f swatch_color{0.0f, 0.0f, 0.0f};
  };
  std::vector<Label> labels;
};

// RGB, 8 bits per channel, rows top-down as PNG and ffmpeg take them.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
  // The pixel at column x, row y counted from the top.
  const std::uint8_t* at(int x, int y) const {
    return rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3;
  }
};

}  // namespace quadplan::render
