#include "tools/runs/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <string>

namespace quadplan {

Progress::Progress(bool enabled, std::string unit)
    : enabled_(enabled && isatty(STDERR_FILENO)), unit_(std::move(unit)) {}

void Progress::update(int done, int total) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const int width = 30, filled = total > 0 ? done * width / total : width;
  std::fprintf(stderr, "\r[%s%s] %d/%d %s", std::string(filled, '#').c_str(),
               std::string(width - filled, ' ').c_str(), done, total, unit_.c_str());
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace quadplan
