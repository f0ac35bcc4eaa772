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

// Trains and writes out/model.pt, out/checkpoint.pt, out/learning_curve.csv and out/scenario.yaml.
// Throws InputError for bad input before training starts.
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
