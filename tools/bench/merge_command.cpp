#include "tools/bench/merge_command.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "agents/config_node.hpp"
#include "tools/bench/bench_command.hpp"
#include "tools/bench/bench_report.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/outputs.hpp"
#include "tools/runs/result_table.hpp"
#include "tools/runs/run_folder.hpp"
#include "tools/runs/run_folder_input.hpp"
#include "tools/runs/run_record.hpp"
#include "tools/runs/run_writer.hpp"

namespace quadplan {
namespace fs = std::filesystem;
using namespace run_folder;
namespace {

constexpr std::uintmax_t kMaxScenarioText = 16u << 20;  // bytes of a scenario.yaml

[[noreturn]] void refuse(const fs::path& shard, const std::string& why) {
  throw InputError(display_path(shard) + ": " + why + "; nothing was merged");
}

// One shard's run folder, as its summary.json describes it. Every file is read as input
// (tools/runs/run_folder_input.hpp): regular files inside the shard, each field checked.
struct RunShard {
  fs::path shard;  // the folder given on the command line (for messages)
  fs::path dir;    // the run folder inside it
  std::string scenario_text;
  SummaryFile summary;
  int index = 0, count = 1, first = 0, end = 0;
};

RunShard read_run_shard(const fs::path& shard, const fs::path& dir) {
  RunShard s{shard, dir, read_input_file(dir, kScenarioFile, kMaxScenarioText, "a scenario"),
             read_summary_file(dir)};
  s.index = s.summary.shard.index;
  s.count = s.summary.shard.count;
  s.first = s.summary.first_episode;
  s.end = s.summary.end_episode;
  return s;
}

// Checks that `shards` (one run folder each) are shards of one run and cover it exactly once;
// returns them in episode order.
std::vector<RunShard> checked_cover(std::vector<RunShard> shards, const Scenario& scenario) {
  const RunShard& model = shards.front();
  for (const RunShard& s : shards) {
    if (s.scenario_text != model.scenario_text) {
      refuse(s.shard, std::string(kScenarioFile) + " differs from " + display_path(model.shard) +
                          "'s: the shards come from different scenarios, planners or overrides");
    }
    if (s.summary.revision() != model.summary.revision()) {
      refuse(s.shard, "written by quadplan " + s.summary.revision() + ", " +
                          display_path(model.shard) + " by " + model.summary.revision());
    }
    if (s.summary.trajectories != model.summary.trajectories) {
      refuse(s.shard, "--trajectories differs from " + display_path(model.shard) + "'s");
    }
    if (s.count != model.count) {
      refuse(s.shard, "is shard " + std::to_string(s.index) + " of " + std::to_string(s.count) +
                          ", " + display_path(model.shard) + " one of " +
                          std::to_string(model.count));
    }
    const auto expected = shard_episodes(scenario.episodes, {s.index, s.count});
    if (expected != std::make_pair(s.first, s.end)) {
      refuse(s.shard, "its episodes [" + std::to_string(s.first) + ", " + std::to_string(s.end) +
                          ") are not shard " + std::to_string(s.index) + " of " +
                          std::to_string(s.count) + "'s");
    }
  }
  std::sort(shards.begin(), shards.end(),
            [](const RunShard& a, const RunShard& b) { return a.index < b.index; });
  for (std::size_t k = 1; k < shards.size(); ++k) {
    if (shards[k].index == shards[k - 1].index) {
      refuse(shards[k].shard, "overlaps " + display_path(shards[k - 1].shard) +
                                  ": both are shard " + std::to_string(shards[k].index) + " of " +
                                  std::to_string(model.count));
    }
  }
  std::set<int> given;
  for (const RunShard& s : shards) given.insert(s.index);
  std::string missing;
  for (int k = 0; k < model.count; ++k) {
    if (given.count(k) == 0) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
  }
  if (!missing.empty()) {
    refuse(model.shard, "the shards given do not cover the run: shard " + missing + " of " +
                            std::to_string(model.count) + " is missing");
  }
  return shards;
}

// Streams the shards' run folders into `out` (a new folder): what a whole run writes there.
Summary merge_run(const std::vector<RunShard>& shards, const Scenario& scenario,
                  const fs::path& out) {
  fs::create_directory(out);
  fs::create_directory(out / kTrajectoriesFolder);
  write_file(out / kScenarioFile, shards.front().scenario_text);
  const KeptTrajectories kept = shards.front().summary.trajectories;
  std::ofstream lines(out / kEpisodesFile, std::ios::binary);
  SummaryBuilder builder;
  double wall = 0.0;
  int group = -1;
  for (const RunShard& s : shards) {
    int next = s.first;
    const fs::path jsonl = s.dir / kEpisodesFile;
    for_each_episode_line(jsonl, scenario, [&](const EpisodeLine& line) {
      if (line.episode.index != next) {
        refuse(s.shard, jsonl.string() + ":" + std::to_string(line.line) + ": episode " +
                            std::to_string(line.episode.index) + " where " + std::to_string(next) +
                            " belongs");
      }
      if (keeps_trajectory(kept, line.episode)) {
        // Checked against the line as render --from checks them, then copied as read.
        EpisodeResult episode = line.episode;
        EpisodeFileTexts texts;
        read_episode_files(s.dir, scenario, episode, line.line, &texts);
        if (next / 1000 != group) {
          fs::create_directory(out / trajectory_file(next).parent_path());
          group = next / 1000;
        }
        write_file(out / trajectory_file(next), texts.trajectory);
        write_file(out / obstacles_file(next), texts.obstacles);
      }
      lines << line.text << '\n';
      builder.add(line.episode);
      ++next;
    });
    if (next != s.end) {
      refuse(s.shard, jsonl.string() + " holds episodes up to " + std::to_string(next) +
                          ", the shard up to " + std::to_string(s.end));
    }
    wall = std::max(wall, s.summary.wall_time_s);
  }
  lines.close();
  if (!lines) {
    throw std::runtime_error((out / kEpisodesFile).string() +
                             ": cannot write: " + std::strerror(errno));
  }
  RunWriterOptions options;
  options.threads = shards.front().summary.threads;
  options.trajectories = kept;
  const Summary summary = builder.summary(wall);
  write_file(out / kSummaryFile, json_text(run_summary_file(scenario, summary, options), 2) + "\n");
  return summary;
}

// The run folders inside a bench folder, relative to it.
std::vector<fs::path> run_folders(const fs::path& shard) {
  try {
    return read_bench_layout(shard).run_folders();
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + "; nothing was merged");
  }
}

}  // namespace

CLI::App* add_merge_command(CLI::App& app, MergeArgs& args) {
  CLI::App* merge = app.add_subcommand(
      "merge", "join the folders of run|bench --shard K/N into the folder of the whole run");
  merge->add_option("shards", args.shards, "the shard folders (any order)")->required();
  merge->add_option("--out", args.out, "output folder")->required();
  merge->add_flag("--force", args.force, "replace a non-empty output folder quadplan wrote");
  return merge;
}

int command_merge(const MergeArgs& args) {
  std::vector<fs::path> shards;
  for (const std::string& given : args.shards) {
    const fs::path shard = normalized_output_path(given);
    std::error_code ec;
    if (!fs::is_directory(shard, ec)) refuse(shard, "no such folder");
    if (std::find(shards.begin(), shards.end(), shard) != shards.end()) {
      refuse(shard, "given twice");
    }
    shards.push_back(shard);
  }
  const bool bench = fs::exists(shards.front() / "bench.json");
  std::vector<fs::path> folders = {""};
  if (bench) {
    for (const fs::path& shard : shards) {
      if (!fs::exists(shard / "bench.json")) refuse(shard, "has no bench.json, the first has");
    }
    folders = run_folders(shards.front());
    for (std::size_t k = 1; k < shards.size(); ++k) {
      if (run_folders(shards[k]) != folders) {
        refuse(shards[k],
               "holds other planners or swept values than " + display_path(shards.front()));
      }
    }
  } else {
    for (const fs::path& shard : shards) {
      if (fs::exists(shard / "bench.json"))
        refuse(shard, "is a bench folder, the first is a run's");
    }
  }

  // Every check before anything is written: the claims below stay empty until then.
  std::vector<std::vector<RunShard>> covers;
  std::vector<Scenario> scenarios;
  for (const fs::path& folder : folders) {
    std::vector<RunShard> parts;
    for (const fs::path& shard : shards) parts.push_back(read_run_shard(shard, shard / folder));
    scenarios.push_back(load_run_scenario(shards.front() / folder));
    // The file the shards were run from, not the copy in the shard folder.
    scenarios.back().file = parts.front().summary.scenario_file;
    covers.push_back(checked_cover(std::move(parts), scenarios.back()));
  }

  OutputFolder out(args.out, args.force);
  for (std::size_t f = 0; f < folders.size(); ++f) {
    const fs::path dir = out.staging() / folders[f];
    if (!folders[f].parent_path().empty()) fs::create_directories(dir.parent_path());
    merge_run(covers[f], scenarios[f], dir);
  }
  std::string table;
  if (bench) {
    table = write_merged_bench_reports(out.staging(), read_bench_layout(shards.front()).json);
  } else {
    const Scenario& scenario = scenarios.front();
    table = summary_table(scenario, read_run_summary(out.staging(), scenario));
  }
  out.commit();
  std::cout << table << "merged " << shards.size() << " shards into " << display_path(out.path())
            << "/\n";
  return 0;
}

}  // namespace quadplan
