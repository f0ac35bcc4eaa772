// PNG files through libpng, written to a temporary file and renamed so none is ever partial.
#pragma once

#include <filesystem>

#include "render/scene.hpp"

namespace quadplan::render {

// Throws std::runtime_error naming the file when it cannot be written.
void write_png(const std::filesystem::path& path, const Image& image);

}  // namespace quadplan::render
