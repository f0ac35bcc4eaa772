#include "render/box_filter.hpp"

#include <array>
#include <cstddef>
#include <cstring>

namespace quadplan::render {
namespace {

// A byte as llvmpipe's texel fetch turns it into a float: x * (1 / 255.0f).
const std::array<float, 256> kUnorm = [] {
  std::array<float, 256> t{};
  const float scale = 1.0f / 255.0f;
  for (int i = 0; i < 256; ++i) t[i] = static_cast<float>(i) * scale;
  return t;
}();

// Rounds to the nearest integer, ties to even, as a float store into an 8-bit target does: adding
// and subtracting 1.5 * 2^23 leaves no fraction bits (exact for 0 <= v < 2^22). Compiled with
// -ffp-contract=off (render/CMakeLists.txt), so neither this nor the sums become FMAs.
inline std::uint8_t to_byte(float v) {
  constexpr float kMagic = 12582912.0f;
  return static_cast<std::uint8_t>(static_cast<int>((v + kMagic) - kMagic));
}

}  // namespace

void box_filter_2x2(const std::uint8_t* rgba, int width, int height, Image& out) {
  out.width = width;
  out.height = height;
  out.rgb.resize(static_cast<std::size_t>(width) * height * 3);
  const std::size_t source_stride = static_cast<std::size_t>(width) * 8;  // 2 * width RGBA
  for (int y = 0; y < height; ++y) {
    // Output row y (top-down) averages source rows 2 (height - 1 - y) and the one above it.
    const std::uint8_t* lower = rgba + 2 * static_cast<std::size_t>(height - 1 - y) * source_stride;
    const std::uint8_t* upper = lower + source_stride;
    std::uint8_t* row = out.rgb.data() + static_cast<std::size_t>(y) * width * 3;
    for (int x = 0; x < width; ++x) {
      const std::uint8_t* a = lower + 8 * static_cast<std::size_t>(x);
      const std::uint8_t* b = upper + 8 * static_cast<std::size_t>(x);
      // Four equal pixels (most of the sky and ground) average to themselves, in floats too.
      if (std::memcmp(a, a + 4, 4) == 0 && std::memcmp(a, b, 4) == 0 &&
          std::memcmp(a, b + 4, 4) == 0) {
        std::memcpy(row + 3 * x, a, 3);
        continue;
      }
      for (int c = 0; c < 3; ++c) {
        // The shader's order: (s), (s + (1, 0)), (s + (0, 1)), (s + (1, 1)).
        const float sum = ((kUnorm[a[c]] + kUnorm[a[4 + c]]) + kUnorm[b[c]]) + kUnorm[b[4 + c]];
        row[3 * x + c] = to_byte((0.25f * sum) * 255.0f);
      }
    }
  }
}

}  // namespace quadplan::render
