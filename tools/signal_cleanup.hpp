// What this process was writing is removed when SIGINT, SIGTERM, SIGHUP or SIGQUIT stops it:
// a thread waits for those signals (blocked everywhere else), removes every registered path,
// then lets the signal end the process as it would have.
#pragma once

#include <filesystem>

namespace quadplan {

// Once, at the start of main, before any other thread exists (threads inherit the blocked
// signals; the waiting thread is the only one that takes them).
void install_signal_cleanup();

// While registered, `path` (a file or a folder, with all it holds) is removed on those signals.
void remove_on_signal(const std::filesystem::path& path);
void forget_on_signal(const std::filesystem::path& path);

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
