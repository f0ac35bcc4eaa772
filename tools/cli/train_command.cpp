#include "tools/cli/train_command.hpp"

#include <filesystem>

#include "agents/config_node.hpp"
#include "tools/runs/learning_loader.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/seed_option.hpp"
#include "tools/runs/signal_cleanup.hpp"

namespace quadplan {
namespace fs = std::filesystem;

CLI::App* add_train_command(CLI::App& app, learning::TrainOptions& options) {
  CLI::App* train = app.add_subcommand(
      "train", "train a learned planner (dqn, ppo, or distil: a planner imitated) on a scenario");
  train->add_option("scenario", options.scenario, "scenario file (YAML)")->required();
  train
      ->add_option("--algo", options.algo,
                   "dqn, ppo or distil (DAgger of --param expert into a ppo network)")
      ->required();
  train
      ->add_option("--net", options.net,
                   "dqn: mlp, dueling, ego_attention; ppo and distil: cnn, vae, dueling, "
                   "ego_attention")
      ->required();
  train->add_option("--steps", options.steps, "environment steps (default: the algorithm's)")
      ->check(CLI::PositiveNumber);
  train->add_option("--seed", options.seed, "training seed (0 to 2^64 - 1)")
      ->check(seed_validator());
  train->add_option("--threads", options.threads, "environments stepped in parallel (ppo, distil)")
      ->check(CLI::Range(1, 256));
  train->add_option("--out", options.out, "output folder (default out/train-<algo>-<net>)");
  train->add_flag("--resume", options.resume, "continue from the folder's checkpoint");
  train->add_option("--set", options.sets,
                    "override a scenario field: key.path=value (repeatable)");
  train->add_option("--param", options.params, "hyperparameter: key=value (repeatable)");
  train->add_flag("--quiet", options.quiet, "no progress line");
  return train;
}

int command_train(const learning::TrainOptions& given) {
  // A training folder grows in place (checkpoints, resumed later), so it is not a temporary
  // sibling moved into place: it is locked against a second writer instead, and what this
  // process created is removed when training fails before its first checkpoint.
  learning::TrainOptions options = given;
  const fs::path out = normalized_output_path(
      options.out.empty() ? fs::path("out") / ("train-" + options.algo + "-" + options.net)
                          : fs::path(options.out));
  options.out = out.string();
  check_output_place(out);  // the module judges what is in it (--resume or empty)
  std::error_code ec;
  const bool created = !fs::exists(fs::symlink_status(out, ec));
  if (created) {
    fs::create_directories(out, ec);
    if (ec) throw std::runtime_error(display_path(out) + ": cannot create: " + ec.message());
  }
  const auto remove_if_created = [&] {
    std::error_code ignored;
    if (created && !fs::exists(out / "checkpoint.pt", ignored)) fs::remove_all(out, ignored);
  };
  try {
    const FolderLock lock(out);
    const RemovedOnSignal partial(out / ".partial");  // the module's temporary files
    const int status = learning_module().train(options);
    return status;
  } catch (...) {
    remove_if_created();
    throw;
  }
}

}  // namespace quadplan
