// What the plot and page tests ask of a picture: a PNG that decodes, its size, how much of it is
// drawn; an SVG's declared size and that it holds drawing.
#pragma once

#include <png.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "tests/tools/run_quadplan.hpp"

namespace quadplan::testing {

struct PngInfo {
  bool ok = false;
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // width * height * 4
  int colours = 0;                 // distinct RGB values (capped at 1000)
  double drawn = 0.0;              // fraction of pixels that are not white
  int count(std::uint8_t r, std::uint8_t g, std::uint8_t b, int tolerance = 8) const {
    int n = 0;
    for (std::size_t i = 0; i + 3 < rgba.size(); i += 4) {
      n += std::abs(rgba[i] - r) <= tolerance && std::abs(rgba[i + 1] - g) <= tolerance &&
           std::abs(rgba[i + 2] - b) <= tolerance;
    }
    return n;
  }
};

inline PngInfo read_png_info(const std::filesystem::path& file) {
  PngInfo info;
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, file.c_str())) return info;
  image.format = PNG_FORMAT_RGBA;
  info.rgba.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, info.rgba.data(), 0, nullptr)) return info;
  info.ok = true;
  info.width = static_cast<int>(image.width);
  info.height = static_cast<int>(image.height);
  std::set<std::uint32_t> colours;
  std::size_t drawn = 0;
  for (std::size_t i = 0; i + 3 < info.rgba.size(); i += 4) {
    const std::uint32_t c = info.rgba[i] << 16 | info.rgba[i + 1] << 8 | info.rgba[i + 2];
    if (colours.size() < 1000) colours.insert(c);
    drawn += c != 0xffffff;
  }
  info.colours = static_cast<int>(colours.size());
  info.drawn = static_cast<double>(drawn) / (info.width * static_cast<double>(info.height));
  return info;
}

// An SVG document of the given size with at least `min_paths` drawing elements.
inline ::testing::AssertionResult is_svg(const std::filesystem::path& file, int width, int height,
                                         int min_paths = 10) {
  const std::string text = text_of(file);
  if (text.find("<svg") == std::string::npos || text.rfind("</svg>") == std::string::npos) {
    return ::testing::AssertionFailure() << file << " is not an SVG document";
  }
  const std::string size =
      "width=\"" + std::to_string(width) + "\" height=\"" + std::to_string(height) + "\"";
  if (text.find(size) == std::string::npos) {
    return ::testing::AssertionFailure() << file << " lacks " << size;
  }
  int paths = 0;
  for (std::size_t at = 0; (at = text.find("<path", at)) != std::string::npos; ++at) ++paths;
  if (paths < min_paths) {
    return ::testing::AssertionFailure() << file << " has only " << paths << " <path> elements";
  }
  return ::testing::AssertionSuccess();
}

}  // namespace quadplan::testing
