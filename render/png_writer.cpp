#include "render/png_writer.hpp"

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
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

// libpng's message for a failure, instead of its default print to stderr; the longjmp follows.
void keep_error(png_structp png, png_const_charp message) {
  *static_cast<std::string*>(png_get_error_ptr(png)) = message;
  png_longjmp(png, 1);
}

void ignore_warning(png_structp, png_const_charp) {}

bool write_rows(std::FILE* file, const Image& image, std::string& error) {
  PngWriter w;
  w.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, keep_error, ignore_warning);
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
  if (file == nullptr) {
    throw std::runtime_error("cannot write PNG " + path.string() + ": " + std::strerror(errno) +
                             " (creating " + temp.string() + ")");
  }
  std::string error;
  errno = 0;
  const bool ok = write_rows(file, image, error);
  // The reason a write failed (libpng says only "Write Error"), before fclose can change it.
  int reason = ok ? 0 : errno;
  errno = 0;
  if (std::fflush(file) != 0 && reason == 0) reason = errno;
  const bool closed = std::fclose(file) == 0;
  if (!closed && reason == 0) reason = errno;
  if (!ok || !closed) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    std::string why = reason != 0 ? std::strerror(reason) : error;
    if (why.empty()) why = "libpng failed";
    throw std::runtime_error("cannot write PNG " + path.string() + ": " + why);
  }
  fs::rename(temp, path);
}

}  // namespace quadplan::render
