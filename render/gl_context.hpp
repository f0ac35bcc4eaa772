// An OSMesa off-screen OpenGL context (core profile 3.3) rendering into client memory.
#pragma once

#include <cstdint>
#include <vector>

namespace quadplan::render {

class GlContext {
 public:
  // Creates the context and makes it current. Throws std::runtime_error when OSMesa cannot
  // give a working core-profile context (e.g. libGL linked ahead of OSMesa).
  GlContext(int width, int height);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Makes the context current on a buffer of this size (reallocating it if it changed).
  void make_current(int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }
  // RGBA, rows bottom-up as OpenGL writes them; valid after glFinish().
  const std::vector<std::uint8_t>& pixels() const { return buffer_; }

 private:
  void* context_ = nullptr;  // OSMesaContext, kept opaque so callers need no OSMesa headers
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace quadplan::render
