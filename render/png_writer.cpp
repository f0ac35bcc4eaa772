#include "render/png_writer.hpp"

#include <png.h>

#include <cstdio>
#include <stdexcept>
#include <vector>

#include "render/temp_path.hpp"

namespace quadplan::render {
namespace fs = std::filesystem;
namespace {

// Frees libpng's structures on every path out of write_rows.
struct PngWriter {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngWriter() { png_destroy_write_struct(&png, &info); }
};

bool write_rows(std::FILE* file, const Image& image) {
  PngWriter w;
  w.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (w.png == nullptr) return false;
  w.info = png_create_info_struct(w.png);
  if (w.info == nullptr) return false;
  std::vector<png_bytep> rows(image.height);
  for (int y = 0; y < image.height; ++y) rows[y] = const_cast<png_bytep>(image.at(0, y));
  // libpng reports errors by longjmp to here: nothing with a destructor is created after it.
  if (setjmp(png_jmpbuf(w.png))) return false;
  png_init_io(w.png, file);
  png_set_IHDR(w.png, w.info, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_rows(w.png, w.info, rows.data());
  png_write_png(w.png, w.info, PNG_TRANSFORM_IDENTITY, nullptr);
  return true;
}

}  // namespace

void write_png(const fs::path& path, const Image& image) {
  const fs::path temp = hidden_sibling(path, ".tmp");
  std::FILE* file = std::fopen(temp.c_str(), "wb");
  if (file == nullptr) throw std::runtime_error("cannot write " + temp.string());
  const bool ok = write_rows(file, image);
  const bool closed = std::fclose(file) == 0;
  if (!ok || !closed) {
    fs::remove(temp);
    throw std::runtime_error("cannot write PNG " + path.string());
  }
  fs::rename(temp, path);
}

}  // namespace quadplan::render
