#include "render/gl_context.hpp"

#include <GL/gl.h>
#include <GL/osmesa.h>

#include <stdexcept>
#include <string>

// LeakSanitizer's hook (read only when it is linked in, i.e. in the sanitize build): Mesa 22
// keeps the small framebuffer OSMesaMakeCurrent allocates (480 bytes) after the context is
// destroyed. Defined here, in the file every renderer pulls in, so no environment is needed.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libOSMesa.so\n";
}

namespace quadplan::render {

GlContext::GlContext(int width, int height) {
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  context_ = OSMesaCreateContextAttribs(attribs, nullptr);
  if (context_ == nullptr) {
    throw std::runtime_error("OSMesa: cannot create an OpenGL 3.3 core-profile context");
  }
  make_current(width, height);
  // A NULL renderer means GL calls went to a library without our context (libGL linked ahead
  // of OSMesa): frames would be silently black.
  if (glGetString(GL_RENDERER) == nullptr) {
    OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
    throw std::runtime_error(
        "OSMesa: glGetString(GL_RENDERER) is NULL; is libGL linked ahead of libOSMesa?");
  }
}

GlContext::~GlContext() {
  OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

void GlContext::make_current(int width, int height) {
  if (width <= 0 || height <= 0) throw std::runtime_error("OSMesa: buffer size must be > 0");
  if (width != width_ || height != height_) {
    buffer_.assign(static_cast<std::size_t>(width) * height * 4, 0);
    width_ = width;
    height_ = height;
  }
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_.data(), GL_UNSIGNED_BYTE,
                         width, height)) {
    throw std::runtime_error("OSMesa: cannot make the context current at " + std::to_string(width) +
                             "x" + std::to_string(height));
  }
}

}  // namespace quadplan::render
