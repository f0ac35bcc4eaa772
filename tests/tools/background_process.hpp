// A quadplan started in the background, for tests that signal it at a moment they choose: the
// test holds its PID, so it signals that process alone and reads its exit status, and it waits
// for an event (a file appearing, a line count reached), never for a stretch of the clock.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>

#include "tests/tools/run_quadplan.hpp"

namespace quadplan::testing {

// Lines ended by a newline in `file` (0 when it cannot be read).
inline int lines_in(const std::filesystem::path& file) {
  const std::string text = text_of(file);
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

class Background {
 public:
  // Runs `QUADPLAN_BINARY args` in `dir`, its stdout and stderr into `log`, with the default
  // action for every signal and none blocked (a test runner's own mask is not inherited), and
  // no core file (SIGQUIT's default action writes one).
  Background(const std::filesystem::path& dir, const std::string& args,
             const std::filesystem::path& log) {
    const std::string command = "exec " + std::string(QUADPLAN_BINARY) + " " + args;
    const std::string folder = dir.string(), out = log.string();
    pid_ = ::fork();
    if (pid_ == 0) {
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) ::signal(sig, SIG_DFL);
      const rlimit no_core{0, 0};
      ::setrlimit(RLIMIT_CORE, &no_core);
      const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (::chdir(folder.c_str()) != 0 || fd < 0) ::_exit(127);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~Background() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;

  pid_t pid() const { return pid_; }

  // Has it ended? (It is not reaped: wait() still reads its status.)
  bool ended() const {
    siginfo_t info{};
    return ::waitid(P_PID, pid_, &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid_;
  }

  // Waits until `done()` holds or the process ends (checking every 5 ms, at most 120 s: a
  // limit for a hung test, not a timing). Returns done().
  bool wait_until(const std::function<bool()>& done) const {
    const auto limit = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!done() && !ended() && std::chrono::steady_clock::now() < limit) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return done();
  }

  void signal(int sig) const { ::kill(pid_, sig); }

  // Waits for it to end; its raw wait status (WIFEXITED, WIFSIGNALED...).
  int wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    reaped_ = true;
    return status;
  }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
};

// "exit N" or "killed by signal S": for messages comparing wait statuses.
inline std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "killed by signal " + std::to_string(WTERMSIG(status));
  return "status " + std::to_string(status);
}

}  // namespace quadplan::testing
