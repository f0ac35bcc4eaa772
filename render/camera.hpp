// Cameras: perspective (fixed, orbit, chase) and orthographic (top, side) views. The same
// matrices draw the scene and project points for tests.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "world/world_config.hpp"

namespace quadplan::render {

struct Camera {
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();  // m; for orthographic views, a point behind
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();
  bool orthographic = false;

  Eigen::Matrix4d view_projection() const { return projection * view; }
  // Unit viewing direction and up vector in the world.
  Eigen::Vector3d forward() const { return -view.block<1, 3>(2, 0).transpose(); }
  Eigen::Vector3d up() const { return view.block<1, 3>(1, 0).transpose(); }
  // Pixel coordinates of a world point in a width x height image, x right and y down from the
  // top-left corner (pixel centres at .5).
  Eigen::Vector2d project(const Eigen::Vector3d& p, int width, int height) const;
};

enum class CameraKind { kFixed, kOrbit, kChase, kTop, kSide };

// The kind named `fixed`, `orbit`, `chase`, `top` or `side`; nullopt for anything else.
std::optional<CameraKind> camera_kind(const std::string& name);

// What a camera may follow in one frame.
struct CameraTarget {
  double phase = 0.0;  // in [0, 1]: how far through the video (the orbit's angle)
  Eigen::Vector3d vehicle_position = Eigen::Vector3d::Zero();  // m, for the chase camera
  Eigen::Vector3d vehicle_velocity = Eigen::Vector3d::Zero();  // m/s
};

struct CameraParams {
  CameraKind kind = CameraKind::kFixed;
  double fov_y_deg = 45.0;      // deg, vertical field of view of perspective views
  double orbit_turns = 0.25;    // turns over the whole video: slow enough to follow
  double chase_distance = 4.0;  // m behind the vehicle
  double chase_height = 1.5;    // m above it
  double ortho_margin = 1.05;   // top/side views frame the bounds with 5% to spare
};

// The camera of one frame for a scene with these bounds, seen at this width/height ratio.
Camera make_camera(const CameraParams& params, const Bounds& bounds, double aspect,
                   const CameraTarget& target = {});

// The fixed view from above one corner that keeps the whole box in the frame.
Camera fixed_camera(const Bounds& bounds, double aspect, double fov_y_deg);

}  // namespace quadplan::render
