#include "tools/train_command.hpp"

#include "tools/learning_loader.hpp"

namespace quadplan {

CLI::App* add_train_command(CLI::App& app, learning::TrainOptions& options) {
  CLI::App* train =
      app.add_subcommand("train", "train a learned planner (dqn or ppo) on a scenario");
  train->add_option("scenario", options.scenario, "scenario file (YAML)")->required();
  train->add_option("--algo", options.algo, "dqn or ppo")->required();
  train
      ->add_option("--net", options.net, "dqn: mlp, dueling, ego_attention; ppo: cnn, vae, dueling")
      ->required();
  train->add_option("--steps", options.steps, "environment steps (default: the algorithm's)")
      ->check(CLI::PositiveNumber);
  train->add_option("--seed", options.seed, "training seed");
  train->add_option("--threads", options.threads, "environments stepped in parallel (ppo)")
      ->check(CLI::Range(1, 256));
  train->add_option("--out", options.out, "output folder (default out/train-<algo>-<net>)");
  train->add_flag("--resume", options.resume, "continue from the folder's checkpoint");
  train->add_option("--set", options.sets,
                    "override a scenario field: key.path=value (repeatable)");
  train->add_option("--param", options.params, "hyperparameter: key=value (repeatable)");
  train->add_flag("--quiet", options.quiet, "no progress line");
  return train;
}

int command_train(const learning::TrainOptions& options) {
  return learning_module().train(options);
}

}  // namespace quadplan
