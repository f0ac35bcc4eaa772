// A one-line progress bar on stderr for the commands that run episodes.
#pragma once

#include <mutex>
#include <string>

namespace quadplan {

// Draws only when enabled and stderr is a terminal, so piped or logged output stays clean.
class Progress {
 public:
  // `unit` names what is counted.
  explicit Progress(bool enabled, std::string unit = "episodes");
  // `done` of `total`; safe to call from worker threads. Ends the line at the last one.
  void update(int done, int total);

 private:
  bool enabled_;
  std::string unit_;
  std::mutex mutex_;
};

}  // namespace quadplan
