#include "render/camera.hpp"

#include <Eigen/Geometry>
#include <cmath>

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

}  // namespace

Eigen::Vector2d Camera::project(const Eigen::Vector3d& p, int width, int height) const {
  const Eigen::Vector4d clip = view_projection() * p.homogeneous();
  const double x = clip.x() / clip.w(), y = clip.y() / clip.w();
  return {(x + 1) / 2 * width, (1 - y) / 2 * height};
}

Camera fixed_camera(const Bounds& bounds, double aspect, double fov_y_deg) {
  const Eigen::Vector3d centre = (bounds.min + bounds.max) / 2;
  const double radius = (bounds.max - bounds.min).norm() / 2;
  const double fov = fov_y_deg * 3.14159265358979323846 / 180;
  // The box's bounding sphere fits the narrower of the two fields of view.
  const double half = std::min(fov / 2, std::atan(std::tan(fov / 2) * aspect));
  const double distance = radius / std::sin(half);
  Camera c;
  c.eye = centre + distance * Eigen::Vector3d(-0.55, -0.75, 0.6).normalized();
  c.view = look_at(c.eye, centre, Eigen::Vector3d::UnitZ());
  c.projection = perspective(fov, aspect, distance * 0.05, distance + 2 * radius);
  return c;
}

}  // namespace quadplan::render
