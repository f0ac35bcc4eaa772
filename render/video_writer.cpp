#include "render/video_writer.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "render/temp_path.hpp"

namespace quadplan::render {
namespace fs = std::filesystem;
namespace {

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string tail_of(const fs::path& log) {
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  while (!s.empty() && s.back() == '\n') s.pop_back();
  const auto line = s.rfind('\n');
  return line == std::string::npos ? s : s.substr(line + 1);
}

// Why ffmpeg left no message: a disk without room takes no log either.
std::string silent_reason(const fs::path& dir) {
  struct statvfs disk {};
  if (::statvfs(dir.empty() ? "." : dir.c_str(), &disk) == 0 && disk.f_bavail == 0) {
    return std::string("ffmpeg wrote no message; the disk holding it is full (") +
           std::strerror(ENOSPC) + ")";
  }
  return "";
}

}  // namespace

VideoWriter::VideoWriter(const fs::path& path, VideoFormat format, int width, int height,
                         double fps)
    : path_(path), width_(width), height_(height) {
  temp_ = hidden_sibling(path, ".tmp");
  log_ = hidden_sibling(path, ".log");
  // Made here, so a folder that cannot take it is said with the reason (the shell's own
  // redirection error would go to stderr, and ffmpeg would not start).
  {
    const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
      throw std::runtime_error("cannot write " + path_.string() + ": " + std::strerror(errno) +
                               " (creating " + log_.string() + ")");
    }
    ::close(fd);
  }
  // A dead ffmpeg must give an error from fwrite, not kill this process.
  signal(SIGPIPE, SIG_IGN);
  std::ostringstream cmd;
  cmd << "ffmpeg -nostdin -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " << width
      << "x" << height << " -r " << fps << " -i - ";
  if (format == VideoFormat::kMp4) {
    // yuv420p needs even sizes; H.264 in MP4 for players everywhere.
    // veryfast: on rendered episodes x264's default (medium) was slower for files no smaller.
    // Against a lossless encode of BM_RenderVideo's 600 frames (PSNR Y, from a file):
    // veryfast 1.32 MB 39.1 dB; superfast -crf 26 2.0 MB 39.4 dB, ~0.7x the CPU; ultrafast
    // -crf 30 3.4 MB 39.2 dB, ~0.5x the CPU. Drawing takes as much CPU as encoding, so the
    // faster presets saved 10-18% of a video's CPU for 1.5-2.6x the bytes: not taken. x264's
    // own thread count (1.5 per core) used no more CPU than 1 or 2 threads.
    cmd << "-vf " << quoted("pad=ceil(iw/2)*2:ceil(ih/2)*2")
        << " -pix_fmt yuv420p -c:v libx264 -preset veryfast -f mp4 ";
  } else {
    cmd << "-vf " << quoted("split[a][b];[a]palettegen[p];[b][p]paletteuse") << " -f gif ";
  }
  cmd << quoted(temp_.string()) << " 2>" << quoted(log_.string());
  pipe_ = popen(cmd.str().c_str(), "w");
  if (pipe_ == nullptr) fail("cannot start ffmpeg");
    // A whole frame fits in the pipe (Linux's default is 64 KiB; 1 MiB is the usual limit for
    // users), so ffmpeg is woken once a frame, not fifteen times. Only a hint: ignored if refused.
#ifdef F_SETPIPE_SZ
  fcntl(fileno(pipe_), F_SETPIPE_SZ, 1 << 20);
#endif
  writer_ = std::thread([this] { write_frames(); });
}

VideoWriter::~VideoWriter() {
  stop_writing();
  if (pipe_ != nullptr) pclose(pipe_);
  std::error_code ignored;
  fs::remove(temp_, ignored);
  fs::remove(log_, ignored);
}

void VideoWriter::write_frames() {
  const int fd = fileno(pipe_);
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return !queue_.empty() || closing_; });
    if (queue_.empty()) return;
    std::vector<std::uint8_t> frame = std::move(queue_.front());
    queue_.pop_front();
    changed_.notify_all();  // room in the queue
    lock.unlock();
    // Straight from the frame's storage into the pipe: no stdio buffer in between.
    const std::uint8_t* p = frame.data();
    std::size_t left = frame.size();
    bool ok = true;
    while (left > 0) {
      const ssize_t n = ::write(fd, p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        ok = false;
        break;
      }
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    const int error = errno;
    lock.lock();
    if (!ok) {
      write_failed_ = true;
      write_errno_ = error;
      queue_.clear();
      changed_.notify_all();
      return;
    }
    if (spare_.size() < kQueuedFrames) spare_.push_back(std::move(frame));
  }
}

bool VideoWriter::stop_writing() {
  if (!writer_.joinable()) return !write_failed_;
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
  }
  changed_.notify_all();
  writer_.join();
  return !write_failed_;
}

void VideoWriter::fail(const std::string& what) {
  stop_writing();
  // 127: the shell found no ffmpeg. Said plainly, whichever call noticed first.
  bool missing = false;
  if (pipe_ != nullptr) {
    const int status = pclose(pipe_);
    missing = status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 127;
  }
  pipe_ = nullptr;
  std::string detail = tail_of(log_);
  if (detail.empty()) detail = silent_reason(path_.parent_path());
  if (detail.empty() && write_errno_ != 0) detail = std::strerror(write_errno_);
  std::error_code ignored;
  fs::remove(temp_, ignored);
  fs::remove(log_, ignored);
  throw std::runtime_error((missing ? "ffmpeg not found (install ffmpeg)" : what) + " for " +
                           path_.string() + (detail.empty() ? "" : ": " + detail));
}

void VideoWriter::add_frame(Image&& frame) {
  if (pipe_ == nullptr) fail("video already finished");
  if (frame.width != width_ || frame.height != height_ ||
      frame.rgb.size() != static_cast<std::size_t>(width_) * height_ * 3) {
    fail("frame size changed");
  }
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [this] { return queue_.size() < kQueuedFrames || write_failed_; });
  if (write_failed_) {
    lock.unlock();
    fail("ffmpeg stopped taking frames");
  }
  queue_.push_back(std::move(frame.rgb));
  lock.unlock();
  changed_.notify_all();
}

void VideoWriter::add_frame(const Image& frame) {
  Image copy{frame.width, frame.height, {}};
  {
    std::lock_guard lock(mutex_);
    if (!spare_.empty()) {
      copy.rgb = std::move(spare_.back());
      spare_.pop_back();
    }
  }
  copy.rgb.assign(frame.rgb.begin(), frame.rgb.end());
  add_frame(std::move(copy));
}

void VideoWriter::finish() {
  if (pipe_ == nullptr) fail("video already finished");
  if (!stop_writing()) fail("ffmpeg stopped taking frames");
  const int status = pclose(pipe_);
  pipe_ = nullptr;
  if (status == -1) fail("cannot wait for ffmpeg");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fail(WIFEXITED(status) && WEXITSTATUS(status) == 127 ? "ffmpeg not found (install ffmpeg)"
                                                         : "ffmpeg failed");
  }
  fs::rename(temp_, path_);
  std::error_code ignored;
  fs::remove(log_, ignored);
}

}  // namespace quadplan::render
