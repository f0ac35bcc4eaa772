// A video encoded while rendering: raw RGB frames piped into an `ffmpeg` child process.
#pragma once

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "render/scene.hpp"

namespace quadplan::render {

enum class VideoFormat { kMp4, kGif };

// Frames go to ffmpeg from a thread of the writer's own, so drawing the next frame goes on while
// ffmpeg takes this one: add_frame() only waits when kQueuedFrames are already waiting.
class VideoWriter {
 public:
  static constexpr std::size_t kQueuedFrames = 3;

  // Starts ffmpeg writing a temporary file beside `path`. Throws std::runtime_error.
  VideoWriter(const std::filesystem::path& path, VideoFormat format, int width, int height,
              double fps);
  // Without finish(): ffmpeg is stopped and the partial file removed.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Queues the frame: a temporary is moved in, never copied. Throws std::runtime_error (with
  // ffmpeg's last words) if ffmpeg has stopped taking frames.
  void add_frame(Image&& frame);
  void add_frame(const Image& frame);
  // Waits for ffmpeg and renames the file into place; throws if ffmpeg failed.
  void finish();

 private:
  void write_frames();  // the writer thread
  // Stops the writer thread; true if it wrote everything it was given.
  bool stop_writing();
  [[noreturn]] void fail(const std::string& what);
  std::filesystem::path path_, temp_, log_;
  int width_, height_;
  std::FILE* pipe_ = nullptr;

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::vector<std::uint8_t>> queue_;   // RGB frames for the writer thread, oldest first
  std::vector<std::vector<std::uint8_t>> spare_;  // written frames' storage, for copies
  bool closing_ = false;       // no more frames: the thread ends when the queue is empty
  bool write_failed_ = false;  // ffmpeg stopped reading: the thread has ended
  int write_errno_ = 0;        // why the frame thread's write(2) failed
  std::thread writer_;
};

}  // namespace quadplan::render
