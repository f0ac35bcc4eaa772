#include "render/camera.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace quadplan::render {
namespace {

Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                        const Eigen::Vector3d& up) {
  const Eigen::Vector3d f = (target - eye).normalized();
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4d perspective(double fov_y_rad, double aspect, double near, double far) {
  const double f = 1.0 / std::tan(fov_y_rad / 2);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = f / aspect;
  m(1, 1) = f;
  m(2, 2) = (far + near) / (near - far);
  m(2, 3) = 2 * far * near / (near - far);
  m(3, 2) = -1;
  return m;
}

// Maps view-space x in [-hw, hw], y in [-hh, hh], depth in [near, far] onto the unit cube.
Eigen::Matrix4d orthographic(double hw, double hh, double near, double far) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 1 / hw;
  m(1, 1) = 1 / hh;
  m(2, 2) = -2 / (far - near);
  m(2, 3) = -(far + near) / (far - near);
  return m;
}

// A perspective camera at `dir` from the centre that keeps the box's bounding sphere in view.
Camera framing(const Bounds& bounds, double aspect, double fov_y_deg, const Eigen::Vector3d& dir) {
  const Eigen::Vector3d centre = (bounds.min + bounds.max) / 2;
  const double radius = (bounds.max - bounds.min).norm() / 2;
  const double fov = fov_y_deg * std::numbers::pi / 180;
  // The box's bounding sphere fits the narrower of the two fields of view.
  const double half = std::min(fov / 2, std::atan(std::tan(fov / 2) * aspect));
  const double distance = radius / std::sin(half);
  Camera c;
  c.eye = centre + distance * dir.normalized();
  c.view = look_at(c.eye, centre, Eigen::Vector3d::UnitZ());
  c.projection = perspective(fov, aspect, distance * 0.05, distance + 2 * radius);
  return c;
}

// An orthographic view along `dir` (unit) with `up`, framing the box's extent across it.
Camera ortho_framing(const Bounds& bounds, double aspect, double margin, const Eigen::Vector3d& dir,
                     const Eigen::Vector3d& up) {
  const Eigen::Vector3d centre = (bounds.min + bounds.max) / 2;
  const Eigen::Vector3d size = bounds.max - bounds.min;
  const Eigen::Vector3d right = dir.cross(up);
  // Half extents of the box on the screen's axes (axis-aligned views: one box edge each).
  const double w = 0.5 * size.cwiseProduct(right).cwiseAbs().sum();
  const double h = 0.5 * size.cwiseProduct(up).cwiseAbs().sum();
  const double depth = size.cwiseProduct(dir).cwiseAbs().sum();
  const double hh = margin * std::max(h, w / aspect);
  Camera c;
  c.orthographic = true;
  c.eye = centre - dir * depth;  // one box depth in front of the centre: the whole box is ahead
  c.view = look_at(c.eye, centre, up);
  c.projection = orthographic(hh * aspect, hh, 0.1 * depth, 2.1 * depth);
  return c;
}

}  // namespace

Eigen::Vector2d Camera::project(const Eigen::Vector3d& p, int width, int height) const {
  const Eigen::Vector4d clip = view_projection() * p.homogeneous();
  const double x = clip.x() / clip.w(), y = clip.y() / clip.w();
  return {(x + 1) / 2 * width, (1 - y) / 2 * height};
}

std::optional<CameraKind> camera_kind(const std::string& name) {
  if (name == "fixed") return CameraKind::kFixed;
  if (name == "orbit") return CameraKind::kOrbit;
  if (name == "chase") return CameraKind::kChase;
  if (name == "top") return CameraKind::kTop;
  if (name == "side") return CameraKind::kSide;
  return std::nullopt;
}

Camera fixed_camera(const Bounds& bounds, double aspect, double fov_y_deg) {
  return framing(bounds, aspect, fov_y_deg, Eigen::Vector3d(-0.55, -0.75, 0.6));
}

Camera make_camera(const CameraParams& p, const Bounds& bounds, double aspect,
                   const CameraTarget& target) {
  switch (p.kind) {
    case CameraKind::kFixed:
      return fixed_camera(bounds, aspect, p.fov_y_deg);
    case CameraKind::kOrbit: {
      // Starts at the fixed view's bearing and turns about the vertical through the centre.
      const double a0 = std::atan2(-0.75, -0.55);
      const double a =
          a0 + 2 * std::numbers::pi * p.orbit_turns * std::clamp(target.phase, 0.0, 1.0);
      const double horizontal = std::hypot(-0.55, -0.75);
      return framing(bounds, aspect, p.fov_y_deg,
                     Eigen::Vector3d(horizontal * std::cos(a), horizontal * std::sin(a), 0.6));
    }
    case CameraKind::kChase: {
      // Behind the vehicle along its horizontal velocity (a fixed bearing while it hovers),
      // looking a little ahead of it.
      Eigen::Vector3d heading(target.vehicle_velocity.x(), target.vehicle_velocity.y(), 0.0);
      heading = heading.norm() > 0.05 ? heading.normalized()
                                      : Eigen::Vector3d(0.55, 0.75, 0.0).normalized();
      const Eigen::Vector3d look = target.vehicle_position + heading;
      Camera c;
      c.eye = target.vehicle_position - p.chase_distance * heading +
              p.chase_height * Eigen::Vector3d::UnitZ();
      c.view = look_at(c.eye, look, Eigen::Vector3d::UnitZ());
      const double far = 2 * (bounds.max - bounds.min).norm() + p.chase_distance;
      c.projection = perspective(p.fov_y_deg * std::numbers::pi / 180, aspect, 0.05, far);
      return c;
    }
    case CameraKind::kTop:
      // Looking down, +y up on the screen, +x to the right.
      return ortho_framing(bounds, aspect, p.ortho_margin, -Eigen::Vector3d::UnitZ(),
                           Eigen::Vector3d::UnitY());
    case CameraKind::kSide:
      // Looking along +y, z up on the screen, +x to the right.
      return ortho_framing(bounds, aspect, p.ortho_margin, Eigen::Vector3d::UnitY(),
                           Eigen::Vector3d::UnitZ());
  }
  return fixed_camera(bounds, aspect, p.fov_y_deg);
}

}  // namespace quadplan::render
