// The one GLSL program every object is drawn with: Phong lighting, or flat colour for lines.
// Vertices come in world space with a colour each (attributes 0 position, 1 normal, 2 colour),
// so a whole frame's solids go in one draw call: llvmpipe's cost per call dominated otherwise.
#pragma once

namespace quadplan::render {

// Compiles and links the program; throws std::runtime_error with the GLSL log on failure.
unsigned int build_phong_program();

}  // namespace quadplan::render
