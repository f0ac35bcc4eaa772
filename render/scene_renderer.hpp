// Draws a Scene with Phong lighting into an RGB image, supersampled for anti-aliasing.
#pragma once

#include <memory>

#include "render/camera.hpp"
#include "render/scene.hpp"
#include "render/text_overlay.hpp"

namespace quadplan::render {

struct RenderParams {
  int width = 640;   // px, of the output image
  int height = 480;  // px
  // 1 or 2 per axis: drawn at that multiple, 2x2 box-filtered down. llvmpipe's 4x multisampling
  // cost as much and leaves ray-cast sphere outlines jagged.
  int supersample = 2;
  CameraParams camera;         // which view, and its field of view
  double path_radius = 0.06;   // m, of the trajectory tube
  double grid_spacing = 1.0;   // m, between ground-grid lines
  double start_radius = 0.15;  // m, of the start marker
  float halo_alpha = 0.22f;    // opacity of the safety-distance halo
  TextParams text;             // the labels' font size and boxes
};

class SceneRenderer {
 public:
  // Creates the OSMesa context. Throws std::runtime_error when there is none to be had.
  explicit SceneRenderer(const RenderParams& params = {});
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // The camera a scene with these bounds is drawn with, at this point of the video.
  Camera camera(const Bounds& bounds, const CameraTarget& target = {}) const;
  // Draws with camera(scene.bounds, target).
  Image render(const Scene& scene, const CameraTarget& target = {});
  Image render(const Scene& scene, const Camera& camera);
  const RenderParams& params() const { return params_; }
  // The labels' measures, for laying them out (loads the font on first use).
  const TextOverlay& text();

 private:
  struct Gl;
  RenderParams params_;
  std::unique_ptr<Gl> gl_;
};

}  // namespace quadplan::render
