// The CPU box filter against the GLSL filter it replaced, run by llvmpipe on the same pixels.
#include "render/box_filter.hpp"

#include <GL/gl.h>
#include <GL/glext.h>
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "render/gl_context.hpp"
#include "render/shader.hpp"

namespace quadplan::render {
namespace {

// What build_downsample_program() draws from `rgba` (2w x 2h, bottom-up), read back top-down.
Image shader_filter(const std::vector<std::uint8_t>& rgba, int w, int h) {
  GlContext context(16, 16);
  GLuint source = 0, target = 0, fbo = 0, vao = 0;
  glGenTextures(1, &source);
  glBindTexture(GL_TEXTURE_2D, source);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 2 * w, 2 * h, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glGenTextures(1, &target);
  glBindTexture(GL_TEXTURE_2D, target);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, target, 0);
  EXPECT_EQ(glCheckFramebufferStatus(GL_FRAMEBUFFER), GLenum{GL_FRAMEBUFFER_COMPLETE});
  const GLuint program = build_downsample_program();
  glUseProgram(program);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, source);
  glUniform1i(glGetUniformLocation(program, "u_source"), 0);
  glUniform1i(glGetUniformLocation(program, "u_height"), h);
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glViewport(0, 0, w, h);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  Image image{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, image.rgb.data());
  return image;
}

TEST(BoxFilterTest, MatchesTheShaderBitForBitOnRandomPixels) {
  // Random bytes: a quarter of the blocks sum to 2 mod 4, an exact tie in real numbers, where
  // only the shader's float rounding decides.
  const int w = 512, h = 384;
  std::mt19937 random(12);
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(4) * w * h * 4);
  for (auto& byte : rgba) byte = static_cast<std::uint8_t>(random());
  Image cpu;
  box_filter_2x2(rgba.data(), w, h, cpu);
  const Image gpu = shader_filter(rgba, w, h);
  ASSERT_EQ(cpu.width, w);
  ASSERT_EQ(cpu.height, h);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < cpu.rgb.size(); ++i) differ += cpu.rgb[i] != gpu.rgb[i];
  EXPECT_EQ(differ, 0u) << "of " << cpu.rgb.size();
}

TEST(BoxFilterTest, MatchesTheShaderOnUniformAndNearlyUniformBlocks) {
  // Every byte value in uniform blocks (the filter's shortcut), and blocks one pixel off.
  const int w = 256, h = 4;
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(4) * w * h * 4);
  for (int y = 0; y < 2 * h; ++y) {
    for (int x = 0; x < 2 * w; ++x) {
      std::uint8_t* p = &rgba[(static_cast<std::size_t>(y) * 2 * w + x) * 4];
      const int v = x / 2;
      const bool off = y >= h && x % 2 == 1 && y % 2 == 1;  // the lower rows: one pixel differs
      for (int c = 0; c < 3; ++c) p[c] = static_cast<std::uint8_t>(off ? (v + 1 + c) % 256 : v);
      p[3] = 255;
    }
  }
  Image cpu;
  box_filter_2x2(rgba.data(), w, h, cpu);
  EXPECT_EQ(cpu.rgb, shader_filter(rgba, w, h).rgb);
}

TEST(BoxFilterTest, FlipsRowsAndAveragesBlocks) {
  // 2x1 output from a 4x2 source: the left block all 10, the right block 0, 0, 200, 200.
  std::vector<std::uint8_t> rgba(4 * 2 * 4, 255);
  auto set = [&](int x, int y, std::uint8_t v) {
    for (int c = 0; c < 3; ++c) rgba[(y * 4 + x) * 4 + c] = v;
  };
  for (int y = 0; y < 2; ++y) {
    set(0, y, 10), set(1, y, 10), set(2, y, y == 0 ? 0 : 200), set(3, y, y == 0 ? 0 : 200);
  }
  Image out;
  box_filter_2x2(rgba.data(), 2, 1, out);
  EXPECT_EQ(out.rgb, (std::vector<std::uint8_t>{10, 10, 10, 100, 100, 100}));
}

}  // namespace
}  // namespace quadplan::render
