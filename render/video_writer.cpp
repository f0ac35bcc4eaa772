#include "render/video_writer.hpp"

#include <signal.h>
#include <sys/wait.h>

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

}  // namespace

VideoWriter::VideoWriter(const fs::path& path, VideoFormat format, int width, int height,
                         double fps)
    : path_(path), width_(width), height_(height) {
  temp_ = hidden_sibling(path, ".tmp");
  log_ = hidden_sibling(path, ".log");
  // A dead ffmpeg must give an error from fwrite, not kill this process.
  signal(SIGPIPE, SIG_IGN);
  std::ostringstream cmd;
  cmd << "ffmpeg -nostdin -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " << width
      << "x" << height << " -r " << fps << " -i - ";
  if (format == VideoFormat::kMp4) {
    // yuv420p needs even sizes; H.264 in MP4 for players everywhere.
    // veryfast: on rendered episodes x264's default (medium) was slower for files no smaller;
    // ultrafast was ~1.4x faster for files 5-6x bigger.
    cmd << "-vf " << quoted("pad=ceil(iw/2)*2:ceil(ih/2)*2")
        << " -pix_fmt yuv420p -c:v libx264 -preset veryfast -f mp4 ";
  } else {
    cmd << "-vf " << quoted("split[a][b];[a]palettegen[p];[b][p]paletteuse") << " -f gif ";
  }
  cmd << quoted(temp_.string()) << " 2>" << quoted(log_.string());
  pipe_ = popen(cmd.str().c_str(), "w");
  if (pipe_ == nullptr) fail("cannot start ffmpeg");
}

VideoWriter::~VideoWriter() {
  if (pipe_ != nullptr) pclose(pipe_);
  std::error_code ignored;
  fs::remove(temp_, ignored);
  fs::remove(log_, ignored);
}

void VideoWriter::fail(const std::string& what) {
  // 127: the shell found no ffmpeg. Said plainly, whichever call noticed first.
  bool missing = false;
  if (pipe_ != nullptr) {
    const int status = pclose(pipe_);
    missing = status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 127;
  }
  pipe_ = nullptr;
  const std::string detail = tail_of(log_);
  std::error_code ignored;
  fs::remove(temp_, ignored);
  fs::remove(log_, ignored);
  throw std::runtime_error((missing ? "ffmpeg not found (install ffmpeg)" : what) + " for " +
                           path_.string() + (detail.empty() ? "" : ": " + detail));
}

void VideoWriter::add_frame(const Image& frame) {
  if (pipe_ == nullptr) fail("video already finished");
  if (frame.width != width_ || frame.height != height_) fail("frame size changed");
  if (std::fwrite(frame.rgb.data(), 1, frame.rgb.size(), pipe_) != frame.rgb.size()) {
    fail("ffmpeg stopped taking frames");
  }
}

void VideoWriter::finish() {
  if (pipe_ == nullptr) fail("video already finished");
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
