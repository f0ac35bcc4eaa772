#include "tools/plots/plot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "agents/message_text.hpp"

extern char** environ;

namespace quadplan {
namespace fs = std::filesystem;
namespace {

// Closes a file descriptor when it leaves scope.
struct Fd {
  int fd = -1;
  Fd() = default;
  explicit Fd(int f) : fd(f) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { reset(); }
  void reset() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
};

bool write_all(int fd, const std::string& text) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

std::string read_all(int fd) {
  std::string text;
  char buffer[4096];
  ::lseek(fd, 0, SEEK_SET);
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
    if (text.size() > 4096) break;  // enough for a message
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw std::runtime_error("gnuplot failed for " + file.string() + ": " + what);
}

}  // namespace

std::string gnuplot_quoted(const std::string& text) {
  // Inside '...' gnuplot expands nothing (no backquotes, no macros); only a line break could end
  // the command, so control characters are shown as \xNN (printable) instead.
  std::string out = "'";
  for (char c : printable(text)) {
    if (c == '\'') out.push_back('\'');  // '' is a quote inside a gnuplot '...' string
    out.push_back(c);
  }
  out.push_back('\'');
  return out;
}

void plot_png(const fs::path& png, const std::string& script, int width, int height) {
  plot_file(png, script, width, height);
}

void plot_file(const fs::path& file, const std::string& script, int width, int height) {
  // gnuplot runs without a shell and is given no path: it writes the image to its standard
  // output (`set output` with no name), which is a hidden sibling opened here, renamed when whole.
  std::string hidden = ".";  // appended piece by piece (GCC 12 warns falsely on "." + string)
  hidden += file.filename().string();
  const fs::path temp = file.parent_path() / (hidden + ".tmp");
  std::ostringstream full;
  if (file.extension() == ".svg") {
    // A fixed size (not `dynamic`): pages and tests know it; white, as the PNGs are.
    full << "set terminal svg size " << width << "," << height
         << " font 'sans,10' background '#ffffff'\n";
  } else {
    full << "set terminal pngcairo size " << width << "," << height << " font 'sans,10'\n";
  }
  full << "set output\n" << script << "\nset output\n";

  Fd out(::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0644));
  if (out.fd < 0) fail(file, "cannot write " + temp.string() + ": " + std::strerror(errno));
  Fd log(::memfd_create("gnuplot-stderr", MFD_CLOEXEC));
  int script_pipe[2];
  if (log.fd < 0 || ::pipe2(script_pipe, O_CLOEXEC) != 0) fail(file, std::strerror(errno));
  Fd read_end(script_pipe[0]), write_end(script_pipe[1]);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, read_end.fd, 0);
  posix_spawn_file_actions_adddup2(&actions, out.fd, 1);
  posix_spawn_file_actions_adddup2(&actions, log.fd, 2);
  char name[] = "gnuplot";
  char* argv[] = {name, nullptr};
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  std::error_code ignored;
  if (spawned != 0) {
    fs::remove(temp, ignored);
    if (spawned == ENOENT) {
      throw std::runtime_error("gnuplot not found (install gnuplot-nox) for " + file.string());
    }
    fail(file, std::strerror(spawned));
  }
  read_end.reset();
  signal(SIGPIPE, SIG_IGN);  // a dead gnuplot must give an error from write, not kill us
  const bool written = write_all(write_end.fd, full.str());
  write_end.reset();  // end of the script
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  // The image's bytes reached the disk only if closing reports no error (a full disk may).
  const bool closed = ::fsync(out.fd) == 0;
  const bool drawn = ::lseek(out.fd, 0, SEEK_END) > 0;
  out.reset();
  const std::string detail = read_all(log.fd);
  const bool ok = written && closed && WIFEXITED(status) && WEXITSTATUS(status) == 0 && drawn &&
                  detail.find("rror") == std::string::npos;
  if (!ok) {
    fs::remove(temp, ignored);
    if (!closed) fail(file, "cannot write " + temp.string() + ": " + std::strerror(errno));
    if (!drawn && detail.empty()) {
      // gnuplot says nothing when its own writes fail; a full disk is the usual reason.
      struct statvfs disk {};
      const bool full =
          ::statvfs(file.parent_path().empty() ? "." : file.parent_path().c_str(), &disk) == 0 &&
          disk.f_bavail == 0;
      fail(file, "gnuplot wrote no image to " + temp.string() +
                     (full ? std::string(": ") + std::strerror(ENOSPC) : std::string()));
    }
    fail(file, detail.empty() ? "exit status " + std::to_string(WEXITSTATUS(status)) : detail);
  }
  fs::rename(temp, file);
}

}  // namespace quadplan
