#include "tools/runs/signal_cleanup.hpp"

#include <pthread.h>
#include <signal.h>
#include <string.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

namespace quadplan {
namespace fs = std::filesystem;
namespace {

struct Registry {
  std::mutex mutex;
  std::vector<fs::path> paths;
  std::vector<fs::path> if_empty;  // folders removed only when empty, last registered first
  std::atomic<int> stoppers{0};    // StopOnSignal objects alive
  std::atomic<bool> stop{false};
  std::atomic<int> stop_signal{0};
};

// Never destroyed: the waiting thread may use it while static destructors run at exit.
Registry& registry() {
  static Registry* instance = new Registry;
  return *instance;
}

sigset_t cleanup_signals() {
  sigset_t set;
  sigemptyset(&set);
  for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) sigaddset(&set, sig);
  return set;
}

void wait_and_clean() {
  const sigset_t set = cleanup_signals();
  int sig = 0;
  for (;;) {
    if (sigwait(&set, &sig) != 0) return;
    if (registry().stoppers == 0) break;
    if (!registry().stop) {
      registry().stop_signal = sig;
      registry().stop = true;
      std::fprintf(stderr,
                   "\nquadplan: %s: finishing the episodes in flight, then stopping (again to "
                   "stop at once; the run can be resumed either way)\n",
                   ::strsignal(sig));
      continue;
    }
    std::fprintf(stderr, "\nquadplan: %s: stopped at once; the temporary folder is kept\n",
                 ::strsignal(sig));
    ::_exit(128 + sig);
  }
  {
    std::lock_guard<std::mutex> lock(registry().mutex);
    for (const fs::path& path : registry().paths) {
      // Workers may still be creating files in it: a few tries.
      for (int attempt = 0; attempt < 5; ++attempt) {
        std::error_code ec;
        fs::remove_all(path, ec);
        if (!ec && !fs::exists(fs::symlink_status(path, ec))) break;
        ::usleep(10000);
      }
      std::fprintf(stderr, "\nquadplan: %s: removed %s\n", ::strsignal(sig), path.c_str());
    }
    const auto& folders = registry().if_empty;
    for (auto it = folders.rbegin(); it != folders.rend(); ++it) ::rmdir(it->c_str());
  }
  // End as the signal would have: default action, delivered to this thread.
  ::signal(sig, SIG_DFL);
  sigset_t just_this;
  sigemptyset(&just_this);
  sigaddset(&just_this, sig);
  pthread_sigmask(SIG_UNBLOCK, &just_this, nullptr);
  ::raise(sig);
  ::_exit(128 + sig);  // not reached
}

}  // namespace

void install_signal_cleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    const sigset_t set = cleanup_signals();
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread(wait_and_clean).detach();
  });
}

StopOnSignal::StopOnSignal() {
  ++registry().stoppers;
}

StopOnSignal::~StopOnSignal() {
  --registry().stoppers;
}

const std::atomic<bool>& StopOnSignal::flag() const {
  return registry().stop;
}

int StopOnSignal::signal() const {
  return registry().stop_signal;
}

void remove_on_signal(const fs::path& path) {
  std::lock_guard<std::mutex> lock(registry().mutex);
  registry().paths.push_back(path);
}

void remove_on_signal_if_empty(const fs::path& path) {
  std::lock_guard<std::mutex> lock(registry().mutex);
  registry().if_empty.push_back(path);
}

void forget_on_signal_if_empty(const fs::path& path) {
  std::lock_guard<std::mutex> lock(registry().mutex);
  auto& folders = registry().if_empty;
  const auto it = std::find(folders.begin(), folders.end(), path);
  if (it != folders.end()) folders.erase(it);
}

void forget_on_signal(const fs::path& path) {
  std::lock_guard<std::mutex> lock(registry().mutex);
  auto& paths = registry().paths;
  const auto it = std::find(paths.begin(), paths.end(), path);
  if (it != paths.end()) paths.erase(it);
}

}  // namespace quadplan
