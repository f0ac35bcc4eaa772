// Labels drawn from the glyph atlas: text pixels where the label is (at the top, for either
// supersample), nothing changed outside its box, a legend's swatch in its colour.
#include "render/text_overlay.hpp"

#include <gtest/gtest.h>

#include "render/scene_renderer.hpp"

namespace {
using quadplan::render::Image;
using quadplan::render::RenderParams;
using quadplan::render::Scene;
using quadplan::render::SceneRenderer;

struct Box {
  int x0, y0, x1, y1;  // px, inclusive-exclusive, from the top-left
};

int dark_pixels(const Image& image, const Box& b) {
  int n = 0;
  for (int y = b.y0; y < b.y1; ++y) {
    for (int x = b.x0; x < b.x1; ++x) {
      const std::uint8_t* p = image.at(x, y);
      n += p[0] + p[1] + p[2] < 3 * 80;
    }
  }
  return n;
}

Scene empty_scene() {
  Scene scene;
  scene.show_vehicle = false;
  return scene;
}

class TextOverlay : public ::testing::TestWithParam<int> {};

TEST_P(TextOverlay, TextPixelsOnlyInsideTheLabelsBoxAtTheTop) {
  RenderParams params;
  params.width = 320;
  params.height = 240;
  params.supersample = GetParam();
  SceneRenderer renderer(params);
  Scene scene = empty_scene();
  const Image plain = renderer.render(scene);
  scene.labels.push_back({"Hello, quadplan", 12, 10});
  const Image labelled = renderer.render(scene);

  const int line = renderer.text().line_height();
  const int width = renderer.text().text_width("Hello, quadplan");
  EXPECT_GT(line, 10);
  EXPECT_GT(width, 60);
  const Box box{12, 10, 12 + width, 10 + line};
  EXPECT_EQ(dark_pixels(plain, box), 0) << "the background there is light";
  EXPECT_GT(dark_pixels(labelled, box), 40) << "the glyphs are drawn";
  // Upside down it would be at the bottom.
  EXPECT_EQ(dark_pixels(labelled, {12, 240 - 10 - line, 12 + width, 240 - 10}), 0);
  // Outside the white box (3 px of padding) nothing changed.
  int changed = 0;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      const bool inside = x >= box.x0 - 3 && x < box.x1 + 3 && y >= box.y0 - 3 && y < box.y1 + 3;
      if (inside) continue;
      changed += !std::equal(plain.at(x, y), plain.at(x, y) + 3, labelled.at(x, y));
    }
  }
  EXPECT_EQ(changed, 0);
}

TEST_P(TextOverlay, ALegendEntryShowsItsSwatchColour) {
  RenderParams params;
  params.width = 200;
  params.height = 100;
  params.supersample = GetParam();
  SceneRenderer renderer(params);
  Scene scene = empty_scene();
  Scene::Label entry{"episode 0: reached", 10, 10};
  entry.swatch = true;
  entry.swatch_color = {0.0f, 1.0f, 0.0f};
  scene.labels.push_back(entry);
  const Image image = renderer.render(scene);
  int green = 0;
  for (int y = 10; y < 10 + renderer.text().line_height(); ++y) {
    for (int x = 10; x < 30; ++x) {
      const std::uint8_t* p = image.at(x, y);
      green += p[0] < 10 && p[1] > 245 && p[2] < 10;
    }
  }
  EXPECT_GT(green, 40);
}

INSTANTIATE_TEST_SUITE_P(Supersample, TextOverlay, ::testing::Values(1, 2));

}  // namespace
