// Draws a Scene with Phong lighting into an RGB image, supersampled for anti-aliasing.
#pragma once

#include <memory>

#include "render/camera.hpp"
#include "render/scene.hpp"

namespace quadplan::render {

struct RenderParams {
  int width = 640;             // px, of the output image
  int height = 480;            // px
  int supersample = 2;         // per axis: drawn at that multiple, box-filtered down
  double fov_y_deg = 45.0;     // deg, vertical field of view
  double path_radius = 0.06;   // m, of the trajectory tube
  double grid_spacing = 1.0;   // m, between ground-grid lines
  double start_radius = 0.15;  // m, of the start marker
};

class SceneRenderer {
 public:
  // Creates the OSMesa context. Throws std::runtime_error when there is none to be had.
  explicit SceneRenderer(const RenderParams& params = {});
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // The camera a scene with these bounds is drawn with.
  Camera camera(const Bounds& bounds) const;
  Image render(const Scene& scene);
  const RenderParams& params() const { return params_; }

 private:
  struct Gl;
  RenderParams params_;
  std::unique_ptr<Gl> gl_;
};

}  // namespace quadplan::render
