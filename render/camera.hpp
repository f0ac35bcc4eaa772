// A perspective camera; the same matrix draws the scene and projects points for tests.
#pragma once

#include <Eigen/Core>

#include "world/world_config.hpp"

namespace quadplan::render {

struct Camera {
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();  // m
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();

  Eigen::Matrix4d view_projection() const { return projection * view; }
  // Pixel coordinates of a world point in a width x height image, x right and y down from the
  // top-left corner (pixel centres at .5).
  Eigen::Vector2d project(const Eigen::Vector3d& p, int width, int height) const;
};

// A fixed view from above one corner that keeps the whole box in the frame.
Camera fixed_camera(const Bounds& bounds, double aspect, double fov_y_deg);

}  // namespace quadplan::render
