// Renders a known scene and checks what lands where, with the renderer's own camera.
#include "render/scene_renderer.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace quadplan::render {
namespace {

Scene known_scene() {
  Scene s;
  s.obstacle_centers = {{3.0, 2.0, 4.0}};
  s.obstacle_radii = {1.5};
  s.starts = {{-6.0, -6.0, 2.0}};
  s.goals = {{6.0, -4.0, 3.0}};
  s.goal_radius = 0.6;
  s.paths.emplace_back();
  for (int i = 0; i <= 20; ++i) s.paths[0].points.push_back({-6.0 + 0.4 * i, -6.0, 2.0});
  s.vehicle_position = s.paths[0].points.back();
  s.vehicle_velocity = {1.0, 0.0, 0.0};
  return s;
}

struct Rgb {
  int r, g, b;
};

Rgb pixel(const Image& image, const Eigen::Vector2d& p) {
  const int x = static_cast<int>(std::floor(p.x())), y = static_cast<int>(std::floor(p.y()));
  EXPECT_TRUE(x >= 0 && x < image.width && y >= 0 && y < image.height) << x << "," << y;
  const std::uint8_t* q =
      image.at(std::clamp(x, 0, image.width - 1), std::clamp(y, 0, image.height - 1));
  return {q[0], q[1], q[2]};
}

class SceneRendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    renderer_ = new SceneRenderer(RenderParams{});
    image_ = new Image(renderer_->render(known_scene()));
  }
  static void TearDownTestSuite() {
    delete image_;
    delete renderer_;
  }
  Eigen::Vector2d project(const Eigen::Vector3d& p) const {
    return renderer_->camera(known_scene().bounds).project(p, image_->width, image_->height);
  }
  static SceneRenderer* renderer_;
  static Image* image_;
};
SceneRenderer* SceneRendererTest::renderer_ = nullptr;
Image* SceneRendererTest::image_ = nullptr;

TEST_F(SceneRendererTest, ImageHasTheAskedSizeAndIsNotUniform) {
  ASSERT_EQ(image_->width, 640);
  ASSERT_EQ(image_->height, 480);
  ASSERT_EQ(image_->rgb.size(), 640u * 480u * 3u);
  const auto [lo, hi] = std::minmax_element(image_->rgb.begin(), image_->rgb.end());
  EXPECT_GT(*hi - *lo, 100);
}

TEST_F(SceneRendererTest, ObstacleCentreIsRed) {
  const Rgb c = pixel(*image_, project(known_scene().obstacle_centers[0]));
  EXPECT_GT(c.r, 120);
  EXPECT_GT(c.r, c.g + 60);
  EXPECT_GT(c.r, c.b + 60);
}

TEST_F(SceneRendererTest, GoalIsDark) {
  const Rgb c = pixel(*image_, project(known_scene().goals[0]));
  EXPECT_LT(std::max({c.r, c.g, c.b}), 60);
}

TEST_F(SceneRendererTest, TrajectoryMidpointIsBlue) {
  const Scene s = known_scene();
  const Eigen::Vector3d mid = (s.paths[0].points.front() + s.paths[0].points.back()) / 2;
  const Rgb c = pixel(*image_, project(mid));
  EXPECT_GT(c.b, c.r + 40);
  EXPECT_GT(c.b, c.g + 40);
}

TEST_F(SceneRendererTest, AwayFromEverythingIsNotRed) {
  // The far top corner of the frame is sky: the red test above is not passing everywhere.
  const Rgb c = pixel(*image_, {2.0, 2.0});
  EXPECT_LT(std::abs(c.r - c.b), 40);
}

TEST_F(SceneRendererTest, RenderingTwiceGivesIdenticalBytes) {
  const Image again = renderer_->render(known_scene());
  EXPECT_TRUE(again.rgb == image_->rgb);
}

// Every camera: the projected centres of an obstacle and of the goal land on their colours.
// The vehicle flies +x towards the obstacle, so the chase camera has it ahead.
Scene camera_scene() {
  Scene s;
  s.obstacle_centers = {{3.0, -6.0, 3.0}};
  s.obstacle_radii = {1.2};
  s.starts = {{-6.0, -6.0, 2.0}};
  s.goals = {{6.0, 4.0, 5.0}};
  s.goal_radius = 0.7;
  s.paths.emplace_back();
  for (int i = 0; i <= 8; ++i) s.paths[0].points.push_back({-6.0 + 0.5 * i, -6.0, 2.0});
  s.vehicle_position = s.paths[0].points.back();
  s.vehicle_velocity = {1.0, 0.0, 0.0};
  return s;
}

struct CameraCase {
  const char* name;
  double phase;
  int supersample;
  bool goal_in_view;
};

class CameraTest : public ::testing::TestWithParam<CameraCase> {};

TEST_P(CameraTest, ObstacleAndGoalCentresLandOnTheirColours) {
  const CameraCase& c = GetParam();
  RenderParams params;
  params.camera.kind = *camera_kind(c.name);
  params.supersample = c.supersample;
  SceneRenderer renderer(params);
  const Scene scene = camera_scene();
  const CameraTarget target{c.phase, scene.vehicle_position, scene.vehicle_velocity};
  const Image image = renderer.render(scene, target);
  const Camera cam = renderer.camera(scene.bounds, target);
  EXPECT_EQ(cam.orthographic, std::string(c.name) == "top" || std::string(c.name) == "side");
  const Rgb o = pixel(image, cam.project(scene.obstacle_centers[0], image.width, image.height));
  EXPECT_GT(o.r, 120);
  EXPECT_GT(o.r, o.g + 60);
  EXPECT_GT(o.r, o.b + 60);
  if (c.goal_in_view) {
    const Rgb g = pixel(image, cam.project(scene.goals[0], image.width, image.height));
    EXPECT_LT(std::max({g.r, g.g, g.b}), 60);
  }
  // Just right of the obstacle on the screen is not red: the picture is not all red.
  const Eigen::Vector3d right = cam.forward().cross(cam.up());
  const Eigen::Vector2d beside =
      cam.project(scene.obstacle_centers[0] + 2.2 * right, image.width, image.height);
  const Rgb b = pixel(image, beside);
  EXPECT_LT(b.r, b.g + 60);
}

INSTANTIATE_TEST_SUITE_P(
    Cameras, CameraTest,
    ::testing::Values(CameraCase{"fixed", 0.0, 2, true}, CameraCase{"fixed", 0.0, 1, true},
                      CameraCase{"orbit", 0.5, 2, true}, CameraCase{"orbit", 0.3, 1, true},
                      CameraCase{"chase", 0.0, 2, false}, CameraCase{"top", 0.0, 2, true},
                      CameraCase{"top", 0.0, 1, true}, CameraCase{"side", 0.0, 2, true}),
    [](const auto& info) {
      return std::string(info.param.name) + "_phase" +
             std::to_string(static_cast<int>(info.param.phase * 10)) + "_ss" +
             std::to_string(info.param.supersample);
    });

TEST(SceneRendererReuseTest, ACameraOrBoundsChangeDrawsTheSameAsAFreshRenderer) {
  // The renderer keeps the ground of the last camera: a new camera or box must not show it.
  const Scene scene = camera_scene();
  Scene smaller = scene;
  smaller.bounds.max = {8.0, 8.0, 8.0};
  SceneRenderer reused;
  reused.render(scene);
  const Camera top = make_camera({CameraKind::kTop}, scene.bounds, 4.0 / 3);
  SceneRenderer fresh;
  EXPECT_TRUE(reused.render(scene, top).rgb == fresh.render(scene, top).rgb);
  reused.render(scene);
  SceneRenderer fresh2;
  EXPECT_TRUE(reused.render(smaller).rgb == fresh2.render(smaller).rgb);
}

TEST(CameraTest, ASphereBesideTheChaseCameraShowsWhereItReachesIntoView) {
  // Centred just behind the eye and 5.2 m to its right, radius 5: its front fills the right of
  // the view though its centre is behind the camera (the near plane clips its billboard).
  RenderParams params;
  params.camera.kind = CameraKind::kChase;
  SceneRenderer renderer(params);
  Scene scene = camera_scene();
  const CameraTarget target{0.0, scene.vehicle_position, scene.vehicle_velocity};
  const Camera cam = renderer.camera(scene.bounds, target);
  const Eigen::Vector3d f = cam.forward(), right = f.cross(cam.up());
  scene.obstacle_centers = {cam.eye - 0.2 * f + 5.2 * right};
  scene.obstacle_radii = {5.0};
  ASSERT_GT((cam.eye - scene.obstacle_centers[0]).norm(), 5.0);
  const Eigen::Vector3d inside = cam.eye + 2.0 * f + 1.0 * right;
  ASSERT_LT((inside - scene.obstacle_centers[0]).norm(), 4.9);
  const Image image = renderer.render(scene, target);
  const Rgb c = pixel(image, cam.project(inside, image.width, image.height));
  EXPECT_GT(c.r, c.g + 40);
  EXPECT_GT(c.r, c.b + 40);
  // The left of the view is not in it.
  const Rgb left =
      pixel(image, cam.project(cam.eye + 2.0 * f - 1.0 * right, image.width, image.height));
  EXPECT_LT(left.r, left.g + 40);
}

TEST(HaloTest, TintsWhatIsBehindItWithoutHidingIt) {
  SceneRenderer renderer;
  Scene scene = camera_scene();
  const Camera cam = renderer.camera(scene.bounds);
  const Eigen::Vector3d right = cam.forward().cross(cam.up());
  // Inside the halo, beside the vehicle's body and arms.
  const Eigen::Vector2d p = cam.project(scene.vehicle_position + 0.9 * right,
                                        renderer.params().width, renderer.params().height);
  const Rgb plain = pixel(renderer.render(scene), p);
  scene.halo_radius = 1.3;
  const Rgb halo = pixel(renderer.render(scene), p);
  EXPECT_LT(halo.r, plain.r - 15);  // tinted towards its light blue
  EXPECT_GT(halo.b, halo.r + 10);
  EXPECT_GT(halo.r, 110);  // still see-through: the halo alone is far darker in red
  // Outside the halo nothing changes.
  const Eigen::Vector2d far = cam.project(scene.vehicle_position + 3.0 * right,
                                          renderer.params().width, renderer.params().height);
  scene.halo_radius = 0.0;
  const Rgb a = pixel(renderer.render(scene), far);
  scene.halo_radius = 1.3;
  const Rgb b = pixel(renderer.render(scene), far);
  EXPECT_EQ(a.r, b.r);
  EXPECT_EQ(a.b, b.b);
}

TEST(CameraTest, OrbitStartsAtTheFixedViewAndTurns) {
  const Bounds b;
  CameraParams p;
  p.kind = CameraKind::kOrbit;
  const Camera fixed = fixed_camera(b, 4.0 / 3, p.fov_y_deg);
  EXPECT_LT((make_camera(p, b, 4.0 / 3, {0.0}).eye - fixed.eye).norm(), 1e-9);
  const Camera later = make_camera(p, b, 4.0 / 3, {1.0});
  EXPECT_GT((later.eye - fixed.eye).norm(), 5.0);
  // Same distance from the centre, same height: it turns about the vertical.
  const Eigen::Vector3d centre = (b.min + b.max) / 2;
  EXPECT_NEAR((later.eye - centre).norm(), (fixed.eye - centre).norm(), 1e-9);
  EXPECT_NEAR(later.eye.z(), fixed.eye.z(), 1e-9);
}

TEST(CameraTest, ChaseSitsBehindTheVehicleAlongItsVelocity) {
  CameraParams p;
  p.kind = CameraKind::kChase;
  CameraTarget t{0.0, {1.0, 2.0, 3.0}, {0.0, 2.0, 0.0}};
  const Camera c = make_camera(p, Bounds{}, 4.0 / 3, t);
  EXPECT_NEAR(c.eye.y(), 2.0 - p.chase_distance, 1e-9);
  EXPECT_NEAR(c.eye.z(), 3.0 + p.chase_height, 1e-9);
  EXPECT_GT(c.forward().y(), 0.9);
  // The vehicle projects into the middle third of the frame.
  const Eigen::Vector2d v = c.project(t.vehicle_position, 640, 480);
  EXPECT_NEAR(v.x(), 320, 1);
  EXPECT_GT(v.y(), 160);
  EXPECT_LT(v.y(), 320);
}

TEST(CameraTest, TopAndSideFrameTheBounds) {
  const Bounds b;
  for (const char* name : {"top", "side"}) {
    CameraParams p;
    p.kind = *camera_kind(name);
    const Camera c = make_camera(p, b, 4.0 / 3);
    for (double x : {b.min.x(), b.max.x()}) {
      for (double y : {b.min.y(), b.max.y()}) {
        for (double z : {b.min.z(), b.max.z()}) {
          const Eigen::Vector2d q = c.project({x, y, z}, 640, 480);
          EXPECT_TRUE(q.x() >= 0 && q.x() <= 640 && q.y() >= 0 && q.y() <= 480) << name;
        }
      }
    }
  }
  EXPECT_FALSE(camera_kind("fisheye").has_value());
}

}  // namespace
}  // namespace quadplan::render
