// What DQN and PPO training share: hyperparameters from --param, the training episodes' seeds,
// the learning curve, checkpoints and the progress line. Includes torch.
#pragma once

#include <cstdint>
#include <deque>
#include <filesystem>
#include <fstream>
#include <string>

#include "agents/environment.hpp"
#include "planners/learning/learning.hpp"
#include "planners/learning/networks.hpp"

namespace quadplan::learning {

struct TrainSetup {
  Scenario scenario;
  TrainOptions options;
  std::filesystem::path out;
  ConfigNode params;  // the --param values as a map; each algorithm reads and finishes it
};

// Creates the output folder and writes scenario.yaml: trainers call it once their parameters
// have been read, so bad input leaves nothing behind.
void prepare_output(const TrainSetup& setup);

// The network a trainer starts from: the setup's algorithm and network on the scenario's sensor.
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
  void add(bool success, double episode_return);
  double success_rate() const;
  double mean_return() const;
  long long episodes() const { return episodes_; }
  void set_episodes(long long episodes) { episodes_ = episodes; }

 private:
  std::deque<std::pair<bool, double>> recent_;
  long long episodes_ = 0;
};

// DIR/learning_curve.csv: one row per report interval. No wall-clock column, so the same seed
// gives the same file.
class LearningCurve {
 public:
  LearningCurve(const std::filesystem::path& file, bool append);
  void add(long long steps, const EpisodeStats& stats, double loss, double exploration,
           double extra);

 private:
  std::ofstream out_;
};

// The progress line on stderr (only on a terminal and unless quiet).
void show_progress(const TrainSetup& setup, long long steps, long long total,
                   const EpisodeStats& stats);

// A checkpoint: the model, the optimizer, and the counters to resume from.
struct Checkpoint {
  long long steps = 0;
  long long episodes = 0;
};
void save_checkpoint(const TrainSetup& setup, const Model& model,
                     torch::optim::Optimizer& optimizer, const Checkpoint& checkpoint);
// Restores model and optimizer in place; throws InputError when the checkpoint does not fit.
Checkpoint load_checkpoint(const TrainSetup& setup, Model& model,
                           torch::optim::Optimizer& optimizer);

int train_dqn(TrainSetup& setup);
int train_ppo(TrainSetup& setup);

}  // namespace quadplan::learning
