// The 2x2 box filter that turns a supersampled frame into the output image, on the CPU.
#pragma once

#include <cstdint>

#include "render/scene.hpp"

namespace quadplan::render {

// Averages each 2x2 block of `rgba` (2 * width by 2 * height RGBA pixels, rows bottom-up as
// OpenGL reads them) into `out` (width by height RGB, rows top-down), reusing its storage.
// Bit for bit what llvmpipe computed for the GLSL filter this replaces
// (build_downsample_program(), kept as the reference the tests compare with): bytes to floats
// times 1/255, summed in the shader's order, times 0.25, back to bytes rounding to nearest even.
// Reading the supersampled frame back and filtering here cost a fifth of that shader.
void box_filter_2x2(const std::uint8_t* rgba, int width, int height, Image& out);

}  // namespace quadplan::render
