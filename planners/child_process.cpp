#include "planners/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

extern char** environ;

namespace quadplan {
namespace {

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

std::string status_text(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "was killed by signal " + std::to_string(WTERMSIG(status));
  return "ended";
}

}  // namespace

bool ChildProcess::start(const std::vector<std::string>& argv, const std::string& cwd,
                         std::string& error) {
  stop();
  int in[2], out[2], err[2];
  if (pipe2(in, O_CLOEXEC) != 0) {
    error = std::strerror(errno);
    return false;
  }
  if (pipe2(out, O_CLOEXEC) != 0) {
    error = std::strerror(errno);
    ::close(in[0]), ::close(in[1]);
    return false;
  }
  if (pipe2(err, O_CLOEXEC) != 0) {
    error = std::strerror(errno);
    ::close(in[0]), ::close(in[1]), ::close(out[0]), ::close(out[1]);
    return false;
  }
  // A planner that dies must give EPIPE from write, not kill this process (render/video_writer
  // does the same); the child gets every signal back at its default.
  signal(SIGPIPE, SIG_IGN);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in[0], 0);  // dup2 clears O_CLOEXEC on 0, 1, 2
  posix_spawn_file_actions_adddup2(&actions, out[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err[1], 2);
  if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, all;
  sigemptyset(&none);
  sigfillset(&all);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &all);
  // A process group of its own: Ctrl-C at the terminal stops quadplan, which lets the episodes
  // in flight finish and then stops its planners, instead of killing them mid-episode (which
  // would record planner errors that a resumed run keeps).
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETPGROUP);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // glibc's posix_spawnp reports a failed chdir or exec as its result (it waits for the exec).
  const int failed = posix_spawnp(&pid_, args[0], &actions, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(in[0]), ::close(out[1]), ::close(err[1]);
  if (failed != 0) {
    pid_ = -1;
    ::close(in[1]), ::close(out[0]), ::close(err[0]);
    error = std::strerror(failed);
    return false;
  }
  in_ = in[1], out_ = out[0], err_ = err[0];
  for (int fd : {in_, out_, err_}) fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  pending_.clear();
  stderr_.clear();
  exit_.clear();
  return true;
}

bool ChildProcess::wait_for(int fd, short events, Clock::time_point deadline, std::string& error) {
  for (;;) {
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) {
      error = "did not answer in time";
      return false;
    }
    pollfd fds[2] = {{fd, events, 0}, {err_, POLLIN, 0}};
    const int ready = poll(fds, err_ >= 0 ? 2 : 1, static_cast<int>(left.count()));
    if (ready < 0 && errno != EINTR) {
      error = std::string("poll: ") + std::strerror(errno);
      return false;
    }
    if (ready <= 0) continue;  // interrupted, or the deadline: the loop's head decides
    if (err_ >= 0 && fds[1].revents != 0) drain_stderr();
    if (fds[0].revents != 0) return true;  // ready, or closed: the read or write says which
  }
}

void ChildProcess::drain_stderr() {
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(err_, buffer, sizeof buffer);
    if (n > 0) {
      stderr_.append(buffer, static_cast<std::size_t>(n));
      if (stderr_.size() > kStderrKept) stderr_.erase(0, stderr_.size() - kStderrKept);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) close_fd(err_);
    return;
  }
}

bool ChildProcess::write(const std::string& text, Clock::time_point deadline, std::string& error) {
  if (!running()) {
    error = "is not running";
    return false;
  }
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(in_, text.data() + done, text.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EPIPE) {
      error = ended_reason();
      return false;
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      if (!wait_for(in_, POLLOUT, deadline, error)) return false;
    } else if (n < 0 && errno != EINTR) {
      error = std::string("write: ") + std::strerror(errno);
      return false;
    }
  }
  return true;
}

bool ChildProcess::read_line(std::string& line, Clock::time_point deadline, std::string& error) {
  if (!running()) {
    error = "is not running";
    return false;
  }
  std::size_t scanned = 0;
  for (;;) {
    const std::size_t end = pending_.find('\n', scanned);
    if (end != std::string::npos) {
      line.assign(pending_, 0, end);
      pending_.erase(0, end + 1);
      return true;
    }
    if (pending_.size() > kMaxLine) {
      error = "wrote a line longer than " + std::to_string(kMaxLine) + " bytes";
      return false;
    }
    scanned = pending_.size();
    char buffer[4096];
    const ssize_t n = ::read(out_, buffer, sizeof buffer);
    if (n > 0) {
      pending_.append(buffer, static_cast<std::size_t>(n));
    } else if (n == 0) {
      error = ended_reason();
      return false;
    } else if (errno == EAGAIN || errno == EWOULDBLOCK) {
      if (!wait_for(out_, POLLIN, deadline, error)) return false;
    } else if (errno != EINTR) {
      error = std::string("read: ") + std::strerror(errno);
      return false;
    }
  }
}

std::string ChildProcess::ended_reason() {
  // Its stdout or stdin closed: it has exited, or is about to; give it a moment to say how.
  for (int tries = 0; tries < 50 && exit_.empty(); ++tries) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      exit_ = status_text(status);
      pid_ = -1;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (err_ >= 0) drain_stderr();
  return exit_.empty() ? "closed its stdin or stdout" : exit_;
}

std::string ChildProcess::stop() {
  close_fd(in_);  // end of input: a planner that reads to the end exits by itself
  if (pid_ > 0) {
    int status = 0;
    pid_t reaped = 0;
    for (int tries = 0; tries < 50 && (reaped = waitpid(pid_, &status, WNOHANG)) == 0; ++tries) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (reaped == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
    }
    exit_ = status_text(status);
    pid_ = -1;
  }
  if (err_ >= 0) drain_stderr();
  close_fd(out_);
  close_fd(err_);
  return exit_;
}

std::string ChildProcess::stderr_tail(int count) const {
  std::size_t end = stderr_.size();
  while (end > 0 && (stderr_[end - 1] == '\n' || stderr_[end - 1] == '\r')) --end;
  std::size_t begin = end;
  for (int lines = 0; begin > 0; --begin) {
    if (stderr_[begin - 1] == '\n' && ++lines == count) break;
  }
  // One line of text: the lines joined, other control bytes dropped.
  std::string joined;
  for (std::size_t i = begin; i < end; ++i) {
    const char c = stderr_[i];
    if (c == '\n') {
      joined += " | ";
    } else if (c == '\r' || c == '\t') {
      joined += ' ';
    } else if (static_cast<unsigned char>(c) >= 0x20) {
      joined += c;
    }
  }
  return joined;
}

}  // namespace quadplan
