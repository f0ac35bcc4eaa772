#include "render/scene_renderer.hpp"

#include <GL/gl.h>
#include <GL/glext.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "render/gl_context.hpp"
#include "render/meshes.hpp"
#include "render/shader.hpp"

namespace quadplan::render {
namespace {

using Color = Eigen::Vector3f;
const Color kSky{0.96f, 0.97f, 1.0f};
const Color kGround{0.86f, 0.87f, 0.85f};
const Color kGridLine{0.62f, 0.63f, 0.62f};
const Color kObstacle{0.85f, 0.08f, 0.06f};
const Color kGoal{0.04f, 0.04f, 0.04f};
const Color kStart{0.1f, 0.65f, 0.2f};
const Color kPath{0.1f, 0.25f, 0.95f};
const Color kBody{0.2f, 0.2f, 0.22f};
const Color kRotor{0.95f, 0.55f, 0.1f};
constexpr double kCoarseSphereMaxPx = 24.0;  // px, output image

// Model matrix of the unit cylinder stretched from a to b with this radius.
Eigen::Matrix4d cylinder_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  const Eigen::Vector3d axis = b - a;
  const Eigen::Vector3d dir = axis.normalized();
  const Eigen::Vector3d helper =
      std::abs(dir.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d x = dir.cross(helper).normalized(), y = dir.cross(x);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 0) = x * r;
  m.block<3, 1>(0, 1) = y * r;
  m.block<3, 1>(0, 2) = axis;
  m.block<3, 1>(0, 3) = a;
  return m;
}

Eigen::Matrix4d sphere_at(const Eigen::Vector3d& c, double r) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) *= r;
  m.block<3, 1>(0, 3) = c;
  return m;
}

}  // namespace

struct SceneRenderer::Gl {
  GlContext context;
  GLuint program = 0;
  GLint u_view_projection = 0, u_eye = 0, u_light = 0, u_unlit = 0;
  // llvmpipe is bound by triangle count: small spheres get the coarse mesh, which per-pixel
  // lighting hides up to a radius of kCoarseSphereMaxPx on screen.
  const Mesh sphere = unit_sphere(40, 24);
  const Mesh coarse_sphere = unit_sphere(18, 10);
  const Mesh cylinder = unit_cylinder(12);
  GLuint vao = 0, vbo = 0, ebo = 0, flat_vao = 0, flat_vbo = 0;
  std::size_t vbo_capacity = 0, ebo_capacity = 0;  // bytes
  // This frame's solids, in world space: x y z nx ny nz r g b per vertex.
  std::vector<float> vertices;
  std::vector<std::uint32_t> indices;

  Gl(int w, int h) : context(w, h) {
    program = build_phong_program();
    u_view_projection = glGetUniformLocation(program, "u_view_projection");
    u_eye = glGetUniformLocation(program, "u_eye");
    u_light = glGetUniformLocation(program, "u_light_dir");
    u_unlit = glGetUniformLocation(program, "u_unlit");
    glGenVertexArrays(1, &vao);
    glGenBuffers(1, &vbo);
    glGenBuffers(1, &ebo);
    glGenVertexArrays(1, &flat_vao);
    glGenBuffers(1, &flat_vbo);
  }

  // Queues a unit mesh placed by `model`; flush() draws everything queued.
  void add(const Mesh& mesh, const Eigen::Matrix4d& model, const Color& color) {
    const Eigen::Matrix3d linear = model.block<3, 3>(0, 0);
    const Eigen::Matrix3d normal = linear.inverse().transpose();
    const Eigen::Vector3d offset = model.block<3, 1>(0, 3);
    const auto base = static_cast<std::uint32_t>(vertices.size() / 9);
    for (std::size_t i = 0; i < mesh.vertices.size(); i += 6) {
      const Eigen::Vector3d p = linear * Eigen::Vector3f(&mesh.vertices[i]).cast<double>() + offset;
      const Eigen::Vector3d n = normal * Eigen::Vector3f(&mesh.vertices[i + 3]).cast<double>();
      for (int k = 0; k < 3; ++k) vertices.push_back(static_cast<float>(p[k]));
      for (int k = 0; k < 3; ++k) vertices.push_back(static_cast<float>(n[k]));
      for (int k = 0; k < 3; ++k) vertices.push_back(color[k]);
    }
    for (std::uint32_t index : mesh.indices) indices.push_back(base + index);
  }

  // Reuses the buffer's storage while it is big enough: fresh storage every frame cost more in
  // page faults than the drawing itself.
  static void upload(GLenum target, const void* data, std::size_t bytes, std::size_t& capacity) {
    if (bytes > capacity) {
      capacity = bytes * 2;
      glBufferData(target, static_cast<GLsizeiptr>(capacity), nullptr, GL_DYNAMIC_DRAW);
    }
    glBufferSubData(target, 0, static_cast<GLsizeiptr>(bytes), data);
  }

  void flush() {
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    upload(GL_ARRAY_BUFFER, vertices.data(), vertices.size() * sizeof(float), vbo_capacity);
    upload(GL_ELEMENT_ARRAY_BUFFER, indices.data(), indices.size() * sizeof(std::uint32_t),
           ebo_capacity);
    for (GLuint a = 0; a < 3; ++a) {
      glVertexAttribPointer(a, 3, GL_FLOAT, GL_FALSE, 9 * sizeof(float),
                            reinterpret_cast<void*>(3 * a * sizeof(float)));
      glEnableVertexAttribArray(a);
    }
    glUniform1i(u_unlit, 0);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(indices.size()), GL_UNSIGNED_INT, nullptr);
    vertices.clear();
    indices.clear();
  }

  // Flat-coloured primitives (the ground and its 1-pixel grid lines) from world points.
  void draw_flat(GLenum mode, const std::vector<float>& points, const Color& color) {
    glUniform1i(u_unlit, 1);
    glBindVertexArray(flat_vao);
    glBindBuffer(GL_ARRAY_BUFFER, flat_vbo);
    glBufferData(GL_ARRAY_BUFFER, points.size() * sizeof(float), points.data(), GL_STREAM_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
    glEnableVertexAttribArray(0);
    glVertexAttrib3f(1, 0.0f, 0.0f, 1.0f);
    glVertexAttrib3f(2, color.x(), color.y(), color.z());
    glDrawArrays(mode, 0, static_cast<GLsizei>(points.size() / 3));
  }
  void draw_ground(const Bounds& b, double spacing) {
    const double z = b.min.z();
    std::vector<float> quad;
    for (int k : {0, 1, 2, 0, 2, 3}) {
      const double x = (k == 1 || k == 2) ? b.max.x() : b.min.x();
      const double y = (k >= 2) ? b.max.y() : b.min.y();
      for (double v : {x, y, z}) quad.push_back(static_cast<float>(v));
    }
    // Pushed back in depth so the grid lines on it always win.
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 1.0f);
    draw_flat(GL_TRIANGLES, quad, kGround);
    glDisable(GL_POLYGON_OFFSET_FILL);

    std::vector<float> lines;
    auto segment = [&](double x0, double y0, double z0, double x1, double y1, double z1) {
      for (double v : {x0, y0, z0, x1, y1, z1}) lines.push_back(static_cast<float>(v));
    };
    for (double x = b.min.x(); x <= b.max.x() + 1e-9; x += spacing) {
      segment(x, b.min.y(), z, x, b.max.y(), z);
    }
    for (double y = b.min.y(); y <= b.max.y() + 1e-9; y += spacing) {
      segment(b.min.x(), y, z, b.max.x(), y, z);
    }
    // The box's vertical edges and top outline, so its height reads too.
    const double top = b.max.z();
    for (double x : {b.min.x(), b.max.x()}) {
      for (double y : {b.min.y(), b.max.y()}) segment(x, y, z, x, y, top);
    }
    segment(b.min.x(), b.min.y(), top, b.max.x(), b.min.y(), top);
    segment(b.min.x(), b.max.y(), top, b.max.x(), b.max.y(), top);
    segment(b.min.x(), b.min.y(), top, b.min.x(), b.max.y(), top);
    segment(b.max.x(), b.min.y(), top, b.max.x(), b.max.y(), top);
    draw_flat(GL_LINES, lines, kGridLine);
  }
};

SceneRenderer::SceneRenderer(const RenderParams& params) : params_(params) {
  if (params.width <= 0 || params.height <= 0 || params.supersample < 1 ||
      !(params.grid_spacing > 0)) {
    throw std::runtime_error("render: width, height, supersample and grid spacing must be > 0");
  }
  gl_ = std::make_unique<Gl>(params.width * params.supersample, params.height * params.supersample);
}

SceneRenderer::~SceneRenderer() = default;

Camera SceneRenderer::camera(const Bounds& bounds) const {
  return fixed_camera(bounds, static_cast<double>(params_.width) / params_.height,
                      params_.fov_y_deg);
}

Image SceneRenderer::render(const Scene& scene) {
  Gl& gl = *gl_;
  const int s = params_.supersample, w = params_.width * s, h = params_.height * s;
  gl.context.make_current(w, h);
  glViewport(0, 0, w, h);
  glEnable(GL_DEPTH_TEST);
  glClearColor(kSky.x(), kSky.y(), kSky.z(), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(gl.program);

  const Camera cam = camera(scene.bounds);
  const Eigen::Matrix4f vp = cam.view_projection().cast<float>();
  const Eigen::Vector3f eye = cam.eye.cast<float>();
  const Eigen::Vector3f light = Eigen::Vector3f(0.6f, -0.9f, 1.6f).normalized();
  glUniformMatrix4fv(gl.u_view_projection, 1, GL_FALSE, vp.data());
  glUniform3fv(gl.u_eye, 1, eye.data());
  glUniform3fv(gl.u_light, 1, light.data());

  gl.draw_ground(scene.bounds, params_.grid_spacing);
  // Pixels per metre at unit distance, for the level of detail of spheres.
  const double px_per_m = cam.projection(1, 1) * params_.height / 2;
  auto add_sphere = [&](const Eigen::Vector3d& c, double r, const Color& color) {
    const double radius_px = r * px_per_m / std::max((c - cam.eye).norm(), 1e-6);
    gl.add(radius_px > kCoarseSphereMaxPx ? gl.sphere : gl.coarse_sphere, sphere_at(c, r), color);
  };
  for (std::size_t i = 0; i < scene.obstacle_centers.size(); ++i) {
    add_sphere(scene.obstacle_centers[i], scene.obstacle_radii[i], kObstacle);
  }
  add_sphere(scene.goal, scene.goal_radius, kGoal);
  add_sphere(scene.start, params_.start_radius, kStart);
  const auto& path = scene.trajectory;
  for (std::size_t i = 1; i < path.size(); ++i) {
    if ((path[i] - path[i - 1]).norm() < 1e-9) continue;
    gl.add(gl.cylinder, cylinder_between(path[i - 1], path[i], params_.path_radius), kPath);
  }
  if (scene.show_vehicle) {
    // Upright, heading along the horizontal velocity: a body, four arms, four rotor discs.
    const Eigen::Vector3d p = scene.vehicle_position, v = scene.vehicle_velocity;
    const double r = scene.vehicle_radius;
    const double yaw = std::hypot(v.x(), v.y()) > 1e-6 ? std::atan2(v.y(), v.x()) : 0.0;
    add_sphere(p, 0.35 * r, kBody);
    for (int k = 0; k < 4; ++k) {
      const double a = yaw + (0.25 + 0.5 * k) * 3.14159265358979323846;
      const Eigen::Vector3d tip = p + 0.8 * r * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
      gl.add(gl.cylinder, cylinder_between(p, tip, 0.06 * r), kBody);
      gl.add(gl.cylinder, cylinder_between(tip, tip + Eigen::Vector3d(0, 0, 0.08 * r), 0.4 * r),
             kRotor);
    }
  }
  gl.flush();
  glFinish();

  // Box filter s x s blocks down to the output size, rounding to nearest: deterministic.
  Image image;
  image.width = params_.width;
  image.height = params_.height;
  image.rgb.resize(static_cast<std::size_t>(image.width) * image.height * 3);
  const std::uint8_t* src = gl.context.pixels().data();
  const int n = s * s;
  std::vector<int> sums(static_cast<std::size_t>(image.width) * 4);
  for (int y = 0; y < image.height; ++y) {
    std::fill(sums.begin(), sums.end(), n / 2);
    // Row by row, so the inner loop runs over contiguous memory.
    for (int dy = 0; dy < s; ++dy) {
      const std::uint8_t* row = src + static_cast<std::size_t>(y * s + dy) * w * 4;
      for (int x = 0; x < w; ++x) {
        for (int c = 0; c < 4; ++c) sums[(x / s) * 4 + c] += row[x * 4 + c];
      }
    }
    std::uint8_t* out = image.rgb.data() + static_cast<std::size_t>(y) * image.width * 3;
    for (int x = 0; x < image.width; ++x) {
      for (int c = 0; c < 3; ++c) out[x * 3 + c] = static_cast<std::uint8_t>(sums[x * 4 + c] / n);
    }
  }
  return image;
}

}  // namespace quadplan::render
