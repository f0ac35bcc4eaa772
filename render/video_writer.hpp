// A video encoded while rendering: raw RGB frames piped into an `ffmpeg` child process.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "render/scene.hpp"

namespace quadplan::render {

enum class VideoFormat { kMp4, kGif };

class VideoWriter {
 public:
  // Starts ffmpeg writing a temporary file beside `path`. Throws std::runtime_error.
  VideoWriter(const std::filesystem::path& path, VideoFormat format, int width, int height,
              double fps);
  // Without finish(): ffmpeg is stopped and the partial file removed.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Throws std::runtime_error (with ffmpeg's last words) if ffmpeg has stopped taking frames.
  void add_frame(const Image& frame);
  // Waits for ffmpeg and renames the file into place; throws if ffmpeg failed.
  void finish();

 private:
  [[noreturn]] void fail(const std::string& what);
  std::filesystem::path path_, temp_, log_;
  int width_, height_;
  std::FILE* pipe_ = nullptr;
};

}  // namespace quadplan::render
