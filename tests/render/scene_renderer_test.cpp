// Renders a known scene and checks what lands where, with the renderer's own camera.
#include "render/scene_renderer.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace quadplan::render
