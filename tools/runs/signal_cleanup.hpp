// What this process was writing is removed when SIGINT, SIGTERM, SIGHUP or SIGQUIT stops it:
// a thread waits for those signals (blocked everywhere else), removes every registered path,
// then lets the signal end the process as it would have.
#pragma once

#include <atomic>
#include <filesystem>

namespace quadplan {

// Once, at the start of main, before any other thread exists (threads inherit the blocked
// signals; the waiting thread is the only one that takes them).
void install_signal_cleanup();

// While registered, `path` (a file or a folder, with all it holds) is removed on those signals.
void remove_on_signal(const std::filesystem::path& path);
void forget_on_signal(const std::filesystem::path& path);
// While registered, the folder `path` is removed on those signals if it is empty by then (after
// the paths above): the parents a command created for its output, and nothing put in them since.
// Removed innermost first (the reverse of registration).
void remove_on_signal_if_empty(const std::filesystem::path& path);
void forget_on_signal_if_empty(const std::filesystem::path& path);

// While one exists, those signals remove nothing and do not end the process: they set the
// flag, so a command stops handing out work, finishes what is in flight and keeps its temporary
// folder for --resume. A second signal then ends the process at once, still removing nothing.
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

  const std::atomic<bool>& flag() const;
  bool requested() const { return flag(); }
  int signal() const;  // the signal that asked, 0 when none
};

// remove_on_signal for a scope.
class RemovedOnSignal {
 public:
  explicit RemovedOnSignal(std::filesystem::path path) : path_(std::move(path)) {
    remove_on_signal(path_);
  }
  ~RemovedOnSignal() { forget_on_signal(path_); }
  RemovedOnSignal(const RemovedOnSignal&) = delete;
  RemovedOnSignal& operator=(const RemovedOnSignal&) = delete;

 private:
  std::filesystem::path path_;
};

}  // namespace quadplan
