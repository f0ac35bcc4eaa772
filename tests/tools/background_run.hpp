// quadplan run in the background as a child of the test, so that the test sees exactly how it
// ended (its exit status, or the signal that ended it), and can hold it still (SIGSTOP) while it
// looks at what it has written: what the test sees then is what a signal sent meanwhile meets.
// No sleeps as synchronisation: every wait is for an event, with a generous deadline that only
// turns a hang into a failure.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <thread>

#include "tests/tools/run_quadplan.hpp"

extern char** environ;

namespace quadplan::testing {

// How a background process ended.
struct Ending {
  bool ended = false;  // false: still running at the deadline (then killed)
  int exit_code = -1;  // its exit status, when it exited
  int signal = 0;      // the signal that ended it, when one did
  bool exited_with(int code) const { return ended && signal == 0 && exit_code == code; }
  bool ended_by(int sig) const { return ended && signal == sig; }
};

inline std::ostream& operator<<(std::ostream& os, const Ending& e) {
  if (!e.ended) return os << "still running at the deadline";
  if (e.signal != 0)
    return os << "ended by signal " << e.signal << " (" << ::strsignal(e.signal) << ")";
  return os << "exited with " << e.exit_code;
}

// Generous: only a hang reaches it, also under the sanitizers on a loaded machine.
constexpr std::chrono::seconds kHangDeadline{300};

// Polls `condition` until it holds or `deadline` passes; true when it held.
inline bool wait_until(const std::function<bool()>& condition,
                       std::chrono::steady_clock::duration deadline = kHangDeadline) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

class BackgroundRun {
 public:
  struct Options {
    std::filesystem::path dir;  // its working folder
    std::string args;           // quadplan's arguments, as a shell reads them
    std::filesystem::path log;  // its stdout and stderr
    bool nice = false;          // nice 19: it runs only when the test is not runnable
    std::string program = QUADPLAN_BINARY;  // what `args` are given to
    bool own_group = false;  // a process group of its own, as a terminal's foreground job
  };
  explicit BackgroundRun(const Options& o) : log_(o.log) {
    // exec: the PID is quadplan's. No core file from SIGQUIT's default action.
    const std::string script = "ulimit -c 0; cd '" + o.dir.string() + "' && exec " +
                               (o.nice ? "nice -n 19 " : "") + o.program + " " + o.args +
                               " > '" + o.log.string() + "' 2>&1";
    // The signals it is sent start with their default actions and unblocked, whatever the
    // test's own.
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t none, defaults;
    sigemptyset(&none);
    sigemptyset(&defaults);
    for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) sigaddset(&defaults, sig);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setsigdefault(&attr, &defaults);
    posix_spawnattr_setpgroup(&attr, 0);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF |
                                        (o.own_group ? POSIX_SPAWN_SETPGROUP : 0));
    const char* argv[] = {"/bin/sh", "-c", script.c_str(), nullptr};
    if (posix_spawn(&pid_, "/bin/sh", nullptr, &attr, const_cast<char**>(argv), environ) != 0) {
      pid_ = -1;
    }
    posix_spawnattr_destroy(&attr);
  }
  ~BackgroundRun() {
    if (pid_ > 0 && !ending_.ended) {
      ::kill(pid_, SIGKILL);
      int raw = 0;
      ::waitpid(pid_, &raw, 0);
    }
  }
  BackgroundRun(const BackgroundRun&) = delete;
  BackgroundRun& operator=(const BackgroundRun&) = delete;

  int pid() const { return pid_; }
  bool started() const { return pid_ > 0; }
  std::string log() const { return text_of(log_); }
  void send(int sig) const { ::kill(pid_, sig); }
  // To its whole process group (with own_group), as Ctrl-C at a terminal does.
  void send_group(int sig) const { ::kill(-pid_, sig); }

  // Stops it (SIGSTOP), checks `condition` while it is stopped, and lets it go on (SIGCONT)
  // until the condition holds: then it is left stopped, true. False when it ended first (see
  // ending()) or at the deadline. What `condition` saw stays true until resume().
  bool stop_when(const std::function<bool()>& condition,
                 std::chrono::steady_clock::duration deadline = kHangDeadline) {
    const auto end = std::chrono::steady_clock::now() + deadline;
    while (std::chrono::steady_clock::now() < end) {
      ::kill(pid_, SIGSTOP);
      int raw = 0;
      if (::waitpid(pid_, &raw, WUNTRACED) != pid_) return false;
      if (!WIFSTOPPED(raw)) {
        record(raw);
        return false;
      }
      if (condition()) return true;
      ::kill(pid_, SIGCONT);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }
  void resume() const { ::kill(pid_, SIGCONT); }

  // Waits for it to end; at the deadline kills it (ended false).
  Ending wait(std::chrono::steady_clock::duration deadline = kHangDeadline) {
    if (ending_.ended || pid_ <= 0) return ending_;
    const auto end = std::chrono::steady_clock::now() + deadline;
    for (;;) {
      int raw = 0;
      const pid_t got = ::waitpid(pid_, &raw, WNOHANG);
      if (got == pid_) {
        record(raw);
        return ending_;
      }
      if (got < 0 || std::chrono::steady_clock::now() > end) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::kill(pid_, SIGKILL);
    int raw = 0;
    ::waitpid(pid_, &raw, 0);
    ending_ = Ending{};
    ending_.ended = false;
    pid_ = -1;
    return ending_;
  }
  const Ending& ending() const { return ending_; }

 private:
  void record(int raw) {
    ending_.ended = true;
    if (WIFEXITED(raw)) ending_.exit_code = WEXITSTATUS(raw);
    if (WIFSIGNALED(raw)) ending_.signal = WTERMSIG(raw);
  }
  pid_t pid_ = -1;
  std::filesystem::path log_;
  Ending ending_;
};

}  // namespace quadplan::testing
