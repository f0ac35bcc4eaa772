#include "render/scene_renderer.hpp"

#include <GL/gl.h>
#include <GL/glext.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "render/box_filter.hpp"
#include "render/gl_context.hpp"
#include "render/meshes.hpp"
#include "render/shader.hpp"
#include "render/text_overlay.hpp"

namespace quadplan::render {
namespace {

using Color = Eigen::Vector3f;
const Color kSky{0.96f, 0.97f, 1.0f};
const Color kGround{0.86f, 0.87f, 0.85f};
const Color kGridLine{0.62f, 0.63f, 0.62f};
const Color kObstacle{0.85f, 0.08f, 0.06f};
const Color kGoal{0.04f, 0.04f, 0.04f};
const Color kStart{0.1f, 0.65f, 0.2f};
const Color kBody{0.2f, 0.2f, 0.22f};
const Color kRotor{0.95f, 0.55f, 0.1f};
const Color kHalo{0.3f, 0.75f, 1.0f};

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

}  // namespace

struct SceneRenderer::Gl {
  // Nested, not in the anonymous namespace: members of such a type make GCC warn
  // (-Wsubobject-linkage) when a unity build includes this file.
  // A framebuffer object: a colour texture (so the box filter can read it) and a depth buffer.
  struct Target {
    GLuint fbo = 0, color = 0, depth = 0;
    void create(int w, int h, bool with_depth) {
      glGenFramebuffers(1, &fbo);
      glBindFramebuffer(GL_FRAMEBUFFER, fbo);
      glGenTextures(1, &color);
      glBindTexture(GL_TEXTURE_2D, color);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color, 0);
      if (with_depth) {
        glGenRenderbuffers(1, &depth);
        glBindRenderbuffer(GL_RENDERBUFFER, depth);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
      }
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        throw std::runtime_error("OpenGL: cannot make a " + std::to_string(w) + "x" +
                                 std::to_string(h) + " framebuffer");
      }
    }
  };

  // All drawing goes to framebuffer objects, so OSMesa's own buffer stays tiny: it is copied
  // out at every flush.
  GlContext context{16, 16};
  GLuint mesh_program = 0, sphere_program = 0;
  struct Uniforms {
    GLint view_projection = -1, eye = -1, forward = -1, up = -1, ortho = -1, light = -1;
  } mesh_u, sphere_u;
  GLint u_unlit = -1;
  const Mesh cylinder = unit_cylinder(8, false);  // tubes and arms: their ends are hidden
  const Mesh rotor = unit_cylinder(12, true);
  // Drawn at the supersampled size; `output`, at the image size, only holds a filtered frame
  // that gets labels.
  Target scene, output;
  std::vector<std::uint8_t> supersampled;  // the scene read back, RGBA bottom-up, to be filtered
  // The sky, ground and box as the last camera saw them (colour and depth): copying them costs
  // a fraction of drawing the ground, which covers much of the frame, again. Redrawn whenever
  // the camera or the bounds change (every frame for orbit and chase).
  Target background;
  bool background_valid = false;
  Eigen::Matrix4d background_view_projection = Eigen::Matrix4d::Zero();
  Bounds background_bounds;
  GLuint mesh_vao = 0, mesh_vbo = 0, mesh_ebo = 0, flat_vao = 0, flat_vbo = 0;
  GLuint sphere_vao = 0, sphere_vbo = 0;
  std::size_t mesh_vbo_capacity = 0, mesh_ebo_capacity = 0, sphere_vbo_capacity = 0;  // bytes
  // This frame's meshes, in world space: x y z nx ny nz r g b per vertex.
  std::vector<float> vertices;
  std::vector<std::uint32_t> indices;
  // This frame's spheres: x y z radius r g b a each; translucent ones apart, drawn last.
  std::vector<float> spheres, translucent;
  std::unique_ptr<TextOverlay> text;  // made at the first frame with labels

  static Uniforms uniforms(GLuint program) {
    Uniforms u;
    u.view_projection = glGetUniformLocation(program, "u_view_projection");
    u.eye = glGetUniformLocation(program, "u_eye");
    u.forward = glGetUniformLocation(program, "u_forward");
    u.up = glGetUniformLocation(program, "u_up");
    u.ortho = glGetUniformLocation(program, "u_ortho");
    u.light = glGetUniformLocation(program, "u_light_dir");
    return u;
  }

  Gl(int w, int h, int s) {
    GLint max_size = 0;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
    if (w * s > max_size || h * s > max_size) {
      throw std::runtime_error("render: " + std::to_string(w) + "x" + std::to_string(h) +
                               " at supersample " + std::to_string(s) + " exceeds OpenGL's " +
                               std::to_string(max_size) +
                               " px; use a smaller size or --supersample 1");
    }
    mesh_program = build_phong_program();
    sphere_program = build_sphere_program();
    mesh_u = uniforms(mesh_program);
    sphere_u = uniforms(sphere_program);
    u_unlit = glGetUniformLocation(mesh_program, "u_unlit");
    glGenVertexArrays(1, &mesh_vao);
    glGenBuffers(1, &mesh_vbo);
    glGenBuffers(1, &mesh_ebo);
    glGenVertexArrays(1, &flat_vao);
    glGenBuffers(1, &flat_vbo);
    glGenVertexArrays(1, &sphere_vao);
    glGenBuffers(1, &sphere_vbo);
    scene.create(w * s, h * s, true);
    background.create(w * s, h * s, true);
    output = s == 1 ? scene : Target{};
    if (s != 1) output.create(w, h, false);
  }

  void set_camera(GLuint program, const Uniforms& u, const Camera& cam) {
    glUseProgram(program);
    const Eigen::Matrix4f vp = cam.view_projection().cast<float>();
    const Eigen::Vector3f eye = cam.eye.cast<float>(), forward = cam.forward().cast<float>(),
                          up = cam.up().cast<float>();
    // A light fixed to the camera, above it and to its right: whatever the view, highlights sit
    // off the spheres' projected centres and no side that faces the camera is in shadow.
    const Eigen::Vector3f right = forward.cross(up);
    const Eigen::Vector3f light = (0.4f * right + 0.6f * up - 0.7f * forward).normalized();
    glUniformMatrix4fv(u.view_projection, 1, GL_FALSE, vp.data());
    glUniform3fv(u.eye, 1, eye.data());
    glUniform3fv(u.forward, 1, forward.data());
    if (u.up >= 0) glUniform3fv(u.up, 1, up.data());
    glUniform1i(u.ortho, cam.orthographic ? 1 : 0);
    glUniform3fv(u.light, 1, light.data());
  }

  // Queues a unit mesh placed by `model`; draw_meshes() draws everything queued.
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

  // Queues a sphere; one whose inside holds the eye is left out (it would fill the screen).
  void add_sphere(const Camera& cam, const Eigen::Vector3d& c, double r, const Color& color,
                  float alpha = 1.0f) {
    if (!cam.orthographic && (c - cam.eye).norm() <= r * 1.001) return;
    std::vector<float>& out = alpha < 1.0f ? translucent : spheres;
    for (double v : {c.x(), c.y(), c.z(), r}) out.push_back(static_cast<float>(v));
    for (int k = 0; k < 3; ++k) out.push_back(color[k]);
    out.push_back(alpha);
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

  void draw_meshes() {
    if (indices.empty()) return;
    glUseProgram(mesh_program);
    glBindVertexArray(mesh_vao);
    glBindBuffer(GL_ARRAY_BUFFER, mesh_vbo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh_ebo);
    upload(GL_ARRAY_BUFFER, vertices.data(), vertices.size() * sizeof(float), mesh_vbo_capacity);
    upload(GL_ELEMENT_ARRAY_BUFFER, indices.data(), indices.size() * sizeof(std::uint32_t),
           mesh_ebo_capacity);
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

  // One instanced draw: four corners of a quad per sphere.
  void draw_spheres(const std::vector<float>& data) {
    if (data.empty()) return;
    glUseProgram(sphere_program);
    glBindVertexArray(sphere_vao);
    glBindBuffer(GL_ARRAY_BUFFER, sphere_vbo);
    upload(GL_ARRAY_BUFFER, data.data(), data.size() * sizeof(float), sphere_vbo_capacity);
    for (GLuint a = 0; a < 2; ++a) {
      glVertexAttribPointer(a, 4, GL_FLOAT, GL_FALSE, 8 * sizeof(float),
                            reinterpret_cast<void*>(4 * a * sizeof(float)));
      glEnableVertexAttribArray(a);
      glVertexAttribDivisor(a, 1);
    }
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(data.size() / 8));
  }

  // Translucent spheres back to front, over everything opaque, without hiding what is behind
  // one another.
  void draw_translucent(const Camera& cam) {
    const std::size_t n = translucent.size() / 8;
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    auto depth = [&](std::size_t i) {
      const Eigen::Vector3d c(translucent[8 * i], translucent[8 * i + 1], translucent[8 * i + 2]);
      return (c - cam.eye).dot(cam.forward());
    };
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return depth(a) > depth(b); });
    std::vector<float> sorted;
    for (std::size_t i : order) {
      sorted.insert(sorted.end(), translucent.begin() + 8 * i, translucent.begin() + 8 * i + 8);
    }
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    draw_spheres(sorted);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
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
    glUseProgram(mesh_program);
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
  if (params.width <= 0 || params.height <= 0 || !(params.grid_spacing > 0)) {
    throw std::runtime_error("render: width, height and grid spacing must be > 0");
  }
  if (params.supersample != 1 && params.supersample != 2) {
    throw std::runtime_error("render: supersample must be 1 or 2");
  }
  gl_ = std::make_unique<Gl>(params.width, params.height, params.supersample);
}

SceneRenderer::~SceneRenderer() = default;

Camera SceneRenderer::camera(const Bounds& bounds, const CameraTarget& target) const {
  return make_camera(params_.camera, bounds, static_cast<double>(params_.width) / params_.height,
                     target);
}

Image SceneRenderer::render(const Scene& scene, const CameraTarget& target) {
  return render(scene, camera(scene.bounds, target));
}

Image SceneRenderer::render(const Scene& scene, const Camera& cam) {
  Gl& gl = *gl_;
  const int s = params_.supersample, w = params_.width * s, h = params_.height * s;
  glViewport(0, 0, w, h);
  glEnable(GL_DEPTH_TEST);
  gl.set_camera(gl.mesh_program, gl.mesh_u, cam);
  gl.set_camera(gl.sphere_program, gl.sphere_u, cam);
  const bool same_bounds =
      gl.background_bounds.min == scene.bounds.min && gl.background_bounds.max == scene.bounds.max;
  if (!gl.background_valid || !same_bounds ||
      gl.background_view_projection != cam.view_projection()) {
    glBindFramebuffer(GL_FRAMEBUFFER, gl.background.fbo);
    glClearColor(kSky.x(), kSky.y(), kSky.z(), 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.draw_ground(scene.bounds, params_.grid_spacing);
    gl.background_valid = true;
    gl.background_view_projection = cam.view_projection();
    gl.background_bounds = scene.bounds;
  }
  glCopyImageSubData(gl.background.color, GL_TEXTURE_2D, 0, 0, 0, 0, gl.scene.color, GL_TEXTURE_2D,
                     0, 0, 0, 0, w, h, 1);
  glCopyImageSubData(gl.background.depth, GL_RENDERBUFFER, 0, 0, 0, 0, gl.scene.depth,
                     GL_RENDERBUFFER, 0, 0, 0, 0, w, h, 1);
  glBindFramebuffer(GL_FRAMEBUFFER, gl.scene.fbo);

  for (std::size_t i = 0; i < scene.obstacle_centers.size(); ++i) {
    gl.add_sphere(cam, scene.obstacle_centers[i], scene.obstacle_radii[i], kObstacle);
  }
  for (const Eigen::Vector3d& g : scene.goals) gl.add_sphere(cam, g, scene.goal_radius, kGoal);
  for (const Eigen::Vector3d& p : scene.starts) gl.add_sphere(cam, p, params_.start_radius, kStart);
  const double tube = params_.path_radius;
  for (const Path& path : scene.paths) {
    const auto& p = path.points;
    // Tubes without caps, with a sphere at every joint: round bends at a fraction of the cost.
    for (std::size_t i = 0; i < p.size(); ++i) {
      gl.add_sphere(cam, p[i], tube, path.color);
      if (i > 0 && (p[i] - p[i - 1]).norm() > 1e-9) {
        gl.add(gl.cylinder, cylinder_between(p[i - 1], p[i], tube), path.color);
      }
    }
  }
  if (scene.show_vehicle) {
    // Upright, heading along the horizontal velocity: a body, four arms, four rotor discs.
    const Eigen::Vector3d p = scene.vehicle_position, v = scene.vehicle_velocity;
    const double r = scene.vehicle_radius;
    const double yaw = std::hypot(v.x(), v.y()) > 1e-6 ? std::atan2(v.y(), v.x()) : 0.0;
    gl.add_sphere(cam, p, 0.35 * r, kBody);
    for (int k = 0; k < 4; ++k) {
      const double a = yaw + (0.25 + 0.5 * k) * 3.14159265358979323846;
      const Eigen::Vector3d tip = p + 0.8 * r * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
      gl.add(gl.cylinder, cylinder_between(p, tip, 0.06 * r), kBody);
      gl.add(gl.rotor, cylinder_between(tip, tip + Eigen::Vector3d(0, 0, 0.08 * r), 0.4 * r),
             kRotor);
    }
    if (scene.halo_radius > 0) gl.add_sphere(cam, p, scene.halo_radius, kHalo, params_.halo_alpha);
  }
  gl.draw_spheres(gl.spheres);
  gl.spheres.clear();
  gl.draw_meshes();
  gl.draw_translucent(cam);
  gl.translucent.clear();

  // 2x2 box filter on the CPU (render/box_filter.hpp), rows flipped there so that the image is
  // top-down, ready for PNG and ffmpeg: reading the 4x bigger frame back and averaging it here
  // cost llvmpipe a fifth of the fragment shader that did it before, and that shader had
  // replaced a glBlitFramebuffer at half size (the same average), four times slower still.
  const int ow = params_.width, oh = params_.height;
  Image image;
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  if (s != 1) {
    gl.supersampled.resize(static_cast<std::size_t>(w) * h * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, gl.scene.fbo);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, gl.supersampled.data());
    box_filter_2x2(gl.supersampled.data(), ow, oh, image);
    if (scene.labels.empty()) return image;
    // The filtered frame goes back up, top row first as the shader wrote it, for the labels.
    glBindTexture(GL_TEXTURE_2D, gl.output.color);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, ow, oh, GL_RGB, GL_UNSIGNED_BYTE, image.rgb.data());
  }
  // Labels at the output's size, over the filtered frame: text stays sharp at any supersample.
  if (!scene.labels.empty()) {
    if (!gl.text) gl.text = std::make_unique<TextOverlay>(params_.text);
    glBindFramebuffer(GL_FRAMEBUFFER, gl.output.fbo);
    glViewport(0, 0, ow, oh);
    gl.text->draw(scene.labels, ow, oh, s != 1);
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, gl.output.fbo);
  image.width = ow;
  image.height = oh;
  image.rgb.resize(static_cast<std::size_t>(ow) * oh * 3);
  glReadPixels(0, 0, ow, oh, GL_RGB, GL_UNSIGNED_BYTE, image.rgb.data());
  if (s == 1) {
    // Not flipped by the box filter: flip here.
    const std::size_t stride = static_cast<std::size_t>(ow) * 3;
    for (int y = 0; y < oh / 2; ++y) {
      std::uint8_t* a = image.rgb.data() + y * stride;
      std::swap_ranges(a, a + stride, image.rgb.data() + (oh - 1 - y) * stride);
    }
  }
  return image;
}

const TextOverlay& SceneRenderer::text() {
  if (!gl_->text) gl_->text = std::make_unique<TextOverlay>(params_.text);
  return *gl_->text;
}

}  // namespace quadplan::render
