// What the trainers (dqn, ppo, distil) share: hyperparameters from --param, the training
// episodes' seeds, the learning curve, checkpoints, the progress line and a parallel loop.
// Includes torch.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "agents/environment.hpp"
#include "planners/learning/learning.hpp"
#include "planners/learning/networks.hpp"

namespace quadplan::learning {

// Calls fn(t, i) for i in [0, n) on up to `threads` threads, index i always on thread
// t = i % threads (so per-thread state, such as an environment, sees the same indices whatever
// the timing); the first exception thrown by any call is rethrown here once all have joined.
template <typename Fn>
void parallel_for(int n, int threads, Fn fn) {
  threads = std::max(1, std::min(threads, n));
  if (threads == 1) {
    for (int i = 0; i < n; ++i) fn(0, i);
    return;
  }
  std::vector<std::thread> pool;
  std::exception_ptr failure;
  std::mutex failure_mutex;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      try {
        for (int i = t; i < n; i += threads) fn(t, i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
    });
  }
  for (std::thread& thread : pool) thread.join();
  if (failure) std::rethrow_exception(failure);
}

struct TrainSetup {
  Scenario scenario;
  TrainOptions options;
  std::filesystem::path out;
  ConfigNode params;  // the --param values as a map; each algorithm reads and finishes it
};

// Where training keeps its temporary files: one hidden folder, OUT/.partial, made by
// prepare_output and removed by train() at the end and on every failure.
inline std::filesystem::path temp_folder(const TrainSetup& setup) {
  return setup.out / ".partial";
}

// Creates the output folder and its temporary folder and writes scenario.yaml: trainers call it
// once their parameters have been read (and a checkpoint to resume from loaded), so bad input
// leaves nothing behind.
void prepare_output(const TrainSetup& setup);

// Writes OUT/NAME through the temporary folder (checked, fsync'ed, renamed); throws
// std::runtime_error("PATH: cannot write: REASON").
void write_output(const TrainSetup& setup, const std::string& name, const std::string& bytes);

// The network a trainer starts from: the setup's algorithm and network on the scenario's sensor.
// Throws InputError for sizes a model file could not be loaded back with (networks.hpp).
NetSpec training_spec(const TrainSetup& setup, int hidden, double gamma);

// Training episodes come from a seed stream of their own, so a model never trains on the
// episodes `quadplan run` evaluates it on.
std::uint64_t training_episode_seed(std::uint64_t seed, std::uint64_t index);

// Where a finished step leaves the return that follows it: terminal states are absorbing, as in
// the planning model (1 per step after the goal, 0 after a crash); other states bootstrap.
struct StepEnd {
  bool bootstrap = true;      // the value of the next state counts
  bool episode_over = false;  // the environment must be reset
  double terminal_value = 0;  // the absorbing return when not bootstrapping
};
StepEnd step_end(const StepResult& step, double gamma);

// Success and return over the most recent episodes.
class EpisodeStats {
 public:
  explicit EpisodeStats(std::size_t window = 50) : window_(window) {}
  void add(bool success, double episode_return);
  double success_rate() const;
  double mean_return() const;
  long long episodes() const { return episodes_; }
  std::size_t window() const { return window_; }
  void set_episodes(long long episodes) { episodes_ = episodes; }

 private:
  std::size_t window_;  // the most recent episodes counted
  std::deque<std::pair<bool, double>> recent_;
  long long episodes_ = 0;
};

struct Checkpoint;

// OUT/learning_curve.csv: one row per report interval. No wall-clock column, so the same seed
// gives the same file. Resuming, it starts from the checkpoint's rows (Checkpoint::curve).
class LearningCurve {
 public:
  LearningCurve(const TrainSetup& setup, const Checkpoint& resumed);
  ~LearningCurve();
  LearningCurve(const LearningCurve&) = delete;
  LearningCurve& operator=(const LearningCurve&) = delete;
  // Throws std::runtime_error("PATH: cannot write: REASON").
  void add(long long steps, const EpisodeStats& stats, double loss, double exploration,
           double extra);

 private:
  std::filesystem::path file_;
  int fd_ = -1;
};

// The progress line on stderr (only on a terminal and unless quiet).
void show_progress(const TrainSetup& setup, long long steps, long long total,
                   const EpisodeStats& stats);

// A checkpoint: the model, the optimizer, and the counters to resume from.
struct Checkpoint {
  long long steps = 0;
  long long episodes = 0;
  // Resuming: learning_curve.csv's header and the rows up to `steps` (those after it were
  // evaluated after the last checkpoint, and training repeats them).
  std::string curve;
};
// Writes checkpoint.pt, optimizer.pt and checkpoint.json (each serialised in memory, written to
// the temporary folder, then renamed). Throws std::runtime_error("PATH: cannot write: REASON").
void save_checkpoint(const TrainSetup& setup, const Model& model,
                     torch::optim::Optimizer& optimizer, const Checkpoint& checkpoint);
// Restores model and optimizer in place and reads learning_curve.csv; throws InputError("FILE:
// LINE: field: ...") when a file does not fit: steps outside [0, total_steps], episodes outside
// [0, max_episodes], a checkpoint of another network, a malformed curve. Writes nothing.
Checkpoint load_checkpoint(const TrainSetup& setup, Model& model,
                           torch::optim::Optimizer& optimizer, long long total_steps,
                           long long max_episodes);

int train_dqn(TrainSetup& setup);
int train_ppo(TrainSetup& setup);
// DAgger of a planner into a ppo network (distil.cpp).
int train_distil(TrainSetup& setup);

}  // namespace quadplan::learning
