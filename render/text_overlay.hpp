// Text on rendered frames: FreeType renders the printable ASCII glyphs of a DejaVu font (Debian's
// fonts-dejavu-core) once into an atlas texture; each label is then quads sampling it, drawn
// over the finished frame in the current OpenGL context, on a translucent white box.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "render/scene.hpp"

namespace quadplan::render {

// The font file; QUADPLAN_FONT in the environment names another.
inline constexpr char kDefaultFont[] = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct TextParams {
  int pixel_size = 14;      // px: the font's em height in the output image
  int padding = 3;          // px: of the white box round each label
  float box_alpha = 0.72f;  // opacity of that box
};

class TextOverlay {
 public:
  // Loads the font and builds the atlas in the current context. Throws std::runtime_error naming
  // the font file when it is missing or unreadable.
  explicit TextOverlay(const TextParams& params = {});
  ~TextOverlay();
  TextOverlay(const TextOverlay&) = delete;
  TextOverlay& operator=(const TextOverlay&) = delete;

  // Draws `labels` into the bound framebuffer, `width` x `height` px; `top_first`: its row 0 is
  // the image's top row.
  void draw(const std::vector<Scene::Label>& labels, int width, int height, bool top_first);

  int line_height() const;                        // px between baselines
  int text_width(const std::string& text) const;  // px

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace quadplan::render
