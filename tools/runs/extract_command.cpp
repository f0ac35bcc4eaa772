#include "tools/runs/extract_command.hpp"

#include <filesystem>
#include <iostream>

#include "agents/episode_scenario.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/outputs.hpp"
#include "tools/runs/run_folder.hpp"

namespace quadplan {
namespace fs = std::filesystem;

CLI::App* add_extract_command(CLI::App& app, ExtractArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "extract", "write one episode of a run as a scenario file that flies exactly that episode");
  cmd->add_option("run_dir", args.run_dir, "a quadplan run output folder")->required();
  cmd->add_option("--episode", args.episode, "episode index")
      ->required()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", args.out, "scenario file to write (new; default: standard output)");
  return cmd;
}

int command_extract(const ExtractArgs& args) {
  const fs::path dir = args.run_dir;
  const Scenario run = load_run_scenario(dir);
  const Scenario episode = episode_scenario(run, args.episode);
  // The seed the run recorded for this episode: a scenario.yaml edited since would extract
  // another episode than the one that flew.
  const EpisodeResult recorded = load_run_episodes(dir, {args.episode}).at(0);
  if (recorded.seed != episode.seed_of_episode(0)) {
    throw InputError(
        (dir / run_folder::kEpisodesFile).string() + ": episode " + std::to_string(args.episode) +
        ": its seed " + std::to_string(recorded.seed) + " is not the one scenario.yaml gives (" +
        std::to_string(episode.seed_of_episode(0)) + "); was scenario.yaml changed after the run?");
  }
  const std::string text = "# Episode " + std::to_string(args.episode) + " of " +
                           display_path(dir) + " (quadplan extract)\n" +
                           resolved_yaml(with_resolved_planners(episode));
  if (args.out.empty()) {
    std::cout << text;
    return 0;
  }
  const fs::path out = args.out;
  std::error_code ec;
  if (fs::symlink_status(out, ec).type() != fs::file_type::not_found) {
    throw InputError(out.string() + ": --out: exists; quadplan extract writes a new file only");
  }
  const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  if (!fs::is_directory(parent, ec)) {
    throw InputError(out.string() + ": --out: no such folder " + parent.string());
  }
  write_file(out, text);
  std::cerr << "episode " << args.episode << " in " << out.string() << "\n";
  return 0;
}

}  // namespace quadplan
