#include "render/text_overlay.hpp"

#include <GL/gl.h>
#include <GL/glext.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <array>
#include <cstdlib>
#include <stdexcept>

#include "render/shader.hpp"

namespace quadplan::render {
namespace {

constexpr int kFirst = 32, kLast = 126;  // printable ASCII
constexpr int kAtlasWidth = 512;         // px
constexpr int kSolid = 4;                // px: the solid corner boxes and swatches sample

}  // namespace

struct TextOverlay::Impl {
  // Nested, not in the anonymous namespace: members of such a type make GCC warn
  // (-Wsubobject-linkage) when a unity build includes this file.
  struct Glyph {
    int width = 0, height = 0;  // px of its bitmap
    int left = 0, top = 0;      // px: bitmap offset from the pen, top above the baseline
    int advance = 0;            // px
    float u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  };

  TextParams params;
  std::array<Glyph, kLast - kFirst + 1> glyphs;
  int ascender = 0, line = 0;  // px
  float solid_u = 0, solid_v = 0;
  GLuint texture = 0, program = 0, vao = 0, vbo = 0;
  GLint u_atlas = -1, u_size = -1, u_top_first = -1;
  std::vector<float> vertices;  // x y u v r g b a

  const Glyph& glyph(char c) const {
    const int i = static_cast<unsigned char>(c);
    return glyphs[(i >= kFirst && i <= kLast ? i : '?') - kFirst];
  }

  void quad(float x0, float y0, float x1, float y1, float u0, float v0, float u1, float v1,
            const Eigen::Vector3f& c, float a) {
    const float corners[6][4] = {{x0, y0, u0, v0}, {x1, y0, u1, v0}, {x1, y1, u1, v1},
                                 {x0, y0, u0, v0}, {x1, y1, u1, v1}, {x0, y1, u0, v1}};
    for (const auto& p : corners) {
      vertices.insert(vertices.end(), {p[0], p[1], p[2], p[3], c.x(), c.y(), c.z(), a});
    }
  }
  void box(float x0, float y0, float x1, float y1, const Eigen::Vector3f& c, float a) {
    quad(x0, y0, x1, y1, solid_u, solid_v, solid_u, solid_v, c, a);
  }
};

TextOverlay::TextOverlay(const TextParams& params) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.params = params;
  const char* env = std::getenv("QUADPLAN_FONT");
  const std::string font = env != nullptr && *env != '\0' ? env : kDefaultFont;
  FT_Library library = nullptr;
  if (FT_Init_FreeType(&library) != 0) throw std::runtime_error("FreeType: cannot start");
  FT_Face face = nullptr;
  if (FT_New_Face(library, font.c_str(), 0, &face) != 0) {
    FT_Done_FreeType(library);
    throw std::runtime_error(font +
                             ": cannot load the font for labels (install fonts-dejavu-core"
                             ", or --label none)");
  }
  FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(params.pixel_size));
  m.ascender = static_cast<int>(face->size->metrics.ascender >> 6);
  m.line = static_cast<int>(face->size->metrics.height >> 6);

  // Shelf packing, left to right, a new row when full; the solid block first.
  int x = kSolid + 1, y = 0, row = kSolid + 1;
  std::vector<std::vector<unsigned char>> bitmaps(m.glyphs.size());
  std::vector<std::pair<int, int>> at(m.glyphs.size(), {-1, -1});
  for (int c = kFirst; c <= kLast; ++c) {
    Impl::Glyph& g = m.glyphs[c - kFirst];
    if (FT_Load_Char(face, static_cast<FT_ULong>(c), FT_LOAD_RENDER) != 0) continue;
    const FT_Bitmap& b = face->glyph->bitmap;
    g.width = static_cast<int>(b.width);
    g.height = static_cast<int>(b.rows);
    g.left = face->glyph->bitmap_left;
    g.top = face->glyph->bitmap_top;
    g.advance = static_cast<int>(face->glyph->advance.x >> 6);
    if (x + g.width + 1 > kAtlasWidth) {
      x = 0;
      y += row;
      row = 0;
    }
    at[c - kFirst] = {x, y};
    for (int r = 0; r < g.height; ++r) {
      const unsigned char* src = b.buffer + r * b.pitch;
      bitmaps[c - kFirst].insert(bitmaps[c - kFirst].end(), src, src + g.width);
    }
    x += g.width + 1;
    row = std::max(row, g.height + 1);
  }
  const int height = y + row;
  std::vector<unsigned char> atlas(static_cast<std::size_t>(kAtlasWidth) * height, 0);
  for (int r = 0; r < kSolid; ++r) {
    for (int c = 0; c < kSolid; ++c) atlas[r * kAtlasWidth + c] = 255;
  }
  for (std::size_t i = 0; i < m.glyphs.size(); ++i) {
    Impl::Glyph& g = m.glyphs[i];
    const auto [px, py] = at[i];
    if (px < 0) continue;
    for (int r = 0; r < g.height; ++r) {
      std::copy(bitmaps[i].begin() + r * g.width, bitmaps[i].begin() + (r + 1) * g.width,
                atlas.begin() + (py + r) * kAtlasWidth + px);
    }
    g.u0 = static_cast<float>(px) / kAtlasWidth;
    g.v0 = static_cast<float>(py) / height;
    g.u1 = static_cast<float>(px + g.width) / kAtlasWidth;
    g.v1 = static_cast<float>(py + g.height) / height;
  }
  m.solid_u = (kSolid / 2.0f) / kAtlasWidth;
  m.solid_v = (kSolid / 2.0f) / height;
  FT_Done_Face(face);
  FT_Done_FreeType(library);

  glGenTextures(1, &m.texture);
  glBindTexture(GL_TEXTURE_2D, m.texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, kAtlasWidth, height, 0, GL_RED, GL_UNSIGNED_BYTE,
               atlas.data());
  // Glyphs are drawn at their rendered size on whole pixels: nearest keeps them crisp.
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  m.program = build_text_program();
  m.u_atlas = glGetUniformLocation(m.program, "u_atlas");
  m.u_size = glGetUniformLocation(m.program, "u_size");
  m.u_top_first = glGetUniformLocation(m.program, "u_top_first");
  glGenVertexArrays(1, &m.vao);
  glGenBuffers(1, &m.vbo);
}

TextOverlay::~TextOverlay() {
  glDeleteBuffers(1, &impl_->vbo);
  glDeleteVertexArrays(1, &impl_->vao);
  glDeleteProgram(impl_->program);
  glDeleteTextures(1, &impl_->texture);
}

int TextOverlay::line_height() const {
  return impl_->line;
}

int TextOverlay::text_width(const std::string& text) const {
  int width = 0;
  for (const char c : text) width += impl_->glyph(c).advance;
  return width;
}

void TextOverlay::draw(const std::vector<Scene::Label>& labels, int width, int height,
                       bool top_first) {
  Impl& m = *impl_;
  m.vertices.clear();
  const float pad = static_cast<float>(m.params.padding);
  const Eigen::Vector3f white{1.0f, 1.0f, 1.0f};
  for (const Scene::Label& label : labels) {
    const float swatch = label.swatch ? static_cast<float>(m.ascender) : 0.0f;
    const float gap = label.swatch ? 4.0f : 0.0f;
    const float x0 = static_cast<float>(label.x), y0 = static_cast<float>(label.y);
    m.box(x0 - pad, y0 - pad, x0 + swatch + gap + text_width(label.text) + pad, y0 + m.line + pad,
          white, m.params.box_alpha);
    if (label.swatch) {
      const float top = y0 + (m.line - swatch) / 2;
      m.box(x0, top, x0 + swatch, top + swatch, label.swatch_color, 1.0f);
    }
    float pen = x0 + swatch + gap;
    const float baseline = y0 + m.ascender;
    for (const char c : label.text) {
      const Impl::Glyph& g = m.glyph(c);
      if (g.width > 0 && g.height > 0) {
        const float gx = pen + g.left, gy = baseline - g.top;
        m.quad(gx, gy, gx + g.width, gy + g.height, g.u0, g.v0, g.u1, g.v1, label.color, 1.0f);
      }
      pen += g.advance;
    }
  }
  if (m.vertices.empty()) return;
  glDisable(GL_DEPTH_TEST);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
  glUseProgram(m.program);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, m.texture);
  glUniform1i(m.u_atlas, 0);
  glUniform2f(m.u_size, static_cast<float>(width), static_cast<float>(height));
  glUniform1i(m.u_top_first, top_first ? 1 : 0);
  glBindVertexArray(m.vao);
  glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.vertices.size() * sizeof(float)),
               m.vertices.data(), GL_STREAM_DRAW);
  const GLsizei stride = 8 * sizeof(float);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride, nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(2 * sizeof(float)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(4 * sizeof(float)));
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(m.vertices.size() / 8));
  glDisable(GL_BLEND);
}

}  // namespace quadplan::render
