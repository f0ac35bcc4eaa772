// The learned planners and their training, as seen from outside the module: no torch types here,
// so the application can load the module (libquadplan_learning.so) only when it needs it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "agents/config_node.hpp"
#include "planners/planner.hpp"

namespace quadplan::learning {

struct TrainOptions {
  std::string scenario;             // scenario file to train on
  std::vector<std::string> sets;    // --set overrides of the scenario
  std::string algo = "dqn";         // dqn or ppo
  std::string net = "mlp";          // dqn: mlp, dueling, ego_attention; ppo: cnn, vae, dueling
  long long steps = 0;              // environment steps; 0: the algorithm's default
  std::uint64_t seed = 0;           // training seed (episodes drawn apart from evaluation's)
  int threads = 1;                  // environments stepped in parallel (ppo)
  std::string out;                  // output folder; empty: out/train-<algo>-<net>
  bool resume = false;              // continue from out/checkpoint.pt
  bool quiet = false;               // no progress line
  std::vector<std::string> params;  // hyperparameters, key=value
};

// Trains and writes OUT/model.pt, OUT/checkpoint.pt (with optimizer.pt and checkpoint.json),
// OUT/learning_curve.csv and OUT/scenario.yaml. Throws InputError for bad input before anything
// is written, the files it resumes from included (checkpoint.json, the model files, the curve).
// Every temporary file is in one hidden folder, OUT/.partial/: made at the start, removed at the
// end and on every failure, so removing that one folder cleans up after a killed process. Write
// failures throw std::runtime_error("PATH: cannot write: REASON"); a fresh run that fails before
// its first checkpoint removes what it wrote, a later failure keeps the checkpoint for --resume.
// Resuming keeps the curve's rows up to the checkpoint's step, so env_steps stays increasing.
int train(const TrainOptions& options);

// A planner section of kind dqn, ppo or hybrid (see planners/learning/README.md).
std::unique_ptr<Planner> make_learned_planner(const ConfigNode& section);

// What the module exports, found with dlsym under kModuleEntry.
struct ModuleApi {
  int version = 1;
  int (*train)(const TrainOptions& options) = nullptr;
  std::unique_ptr<Planner> (*make_planner)(const ConfigNode& section) = nullptr;
};
inline constexpr int kModuleVersion = 1;
inline constexpr const char* kModuleEntry = "quadplan_learning_module";

}  // namespace quadplan::learning
