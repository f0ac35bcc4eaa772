// `quadplan train`: trains a DQN or PPO network on a scenario through the learning module.
#pragma once

#include <CLI/CLI.hpp>

#include "planners/learning/learning.hpp"

namespace quadplan {

// Registers the `train` subcommand, filling `options` when parsed.
CLI::App* add_train_command(CLI::App& app, learning::TrainOptions& options);
int command_train(const learning::TrainOptions& options);

}  // namespace quadplan
