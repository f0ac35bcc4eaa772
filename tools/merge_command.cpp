#include "tools/merge_command.hpp"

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
#include "tools/bench_command.hpp"
#include "tools/bench_report.hpp"
#include "tools/output_folder.hpp"
#include "tools/outputs.hpp"
#include "tools/result_table.hpp"
#include "tools/run_folder.hpp"
#include "tools/run_record.hpp"
#include "tools/run_writer.hpp"

namespace quadplan {
namespace fs = std::filesystem;
using namespace run_folder;
namespace {

constexpr std::uintmax_t kMaxSmallFile = 16u << 20;  // bytes of a summary, bench.json or scenario

[[noreturn]] void refuse(const fs::path& shard, const std::string& why) {
  throw InputError(display_path(shard) + ": " + why + "; nothing was merged");
}

std::string small_file(const fs::path& shard, const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) refuse(shard, file.filename().string() + " is missing");
  if (fs::file_size(file, ec) > kMaxSmallFile) refuse(shard, file.string() + " is too large");
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

nlohmann::json json_file(const fs::path& shard, const fs::path& file) {
  nlohmann::json json = nlohmann::json::parse(small_file(shard, file), nullptr, false);
  if (!json.is_object()) refuse(shard, file.string() + " is not a JSON object");
  return json;
}

// One shard's run folder, as its summary.json describes it.
struct RunShard {
  fs::path shard;  // the folder given on the command line (for messages)
  fs::path dir;    // the run folder inside it
  std::string scenario_text;
  nlohmann::json summary;
  int index = 0, count = 1, first = 0, end = 0;
};

RunShard read_run_shard(const fs::path& shard, const fs::path& dir) {
  RunShard s{shard, dir, small_file(shard, dir / kScenarioFile),
             json_file(shard, dir / kSummaryFile)};
  if (s.summary.contains("shard")) {
    const nlohmann::json& k = s.summary["shard"];
    for (const char* key : {"index", "count", "first_episode", "end_episode"}) {
      if (!k.is_object() || !k.value(key, nlohmann::json()).is_number_integer()) {
        refuse(shard, (dir / kSummaryFile).string() + ": shard." + key + ": expected a number");
      }
    }
    s.index = k["index"];
    s.count = k["count"];
    s.first = k["first_episode"];
    s.end = k["end_episode"];
  } else {
    s.end = s.summary.value("episodes", 0);
  }
  return s;
}

std::string revision_of(const nlohmann::json& summary) {
  const nlohmann::json record = summary.value("record", nlohmann::json::object());
  return record.value("quadplan_version", std::string("?")) + " " +
         record.value("git_revision", std::string("?"));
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
    if (revision_of(s.summary) != revision_of(model.summary)) {
      refuse(s.shard, "written by quadplan " + revision_of(s.summary) + ", " +
                          display_path(model.shard) + " by " + revision_of(model.summary));
    }
    if (s.summary.value("trajectories", "all") != model.summary.value("trajectories", "all")) {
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
  const KeptTrajectories kept =
      parse_kept_trajectories(shards.front().summary.value("trajectories", "all"));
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
        for (const fs::path& file : {trajectory_file(next), obstacles_file(next)}) {
          if (next / 1000 != group) {
            fs::create_directory(out / file.parent_path());
            group = next / 1000;
          }
          std::error_code ec;
          if (!fs::copy_file(s.dir / file, out / file, ec)) {
            refuse(s.shard, (s.dir / file).string() + ": cannot copy: " + ec.message());
          }
        }
      }
      lines << line.text << '\n';
      builder.add(line.episode);
      ++next;
    });
    if (next != s.end) {
      refuse(s.shard, jsonl.string() + " holds episodes up to " + std::to_string(next) +
                          ", the shard up to " + std::to_string(s.end));
    }
    wall = std::max(wall, s.summary.value("wall_time_s", 0.0));
  }
  lines.close();
  if (!lines) {
    throw std::runtime_error((out / kEpisodesFile).string() +
                             ": cannot write: " + std::strerror(errno));
  }
  RunWriterOptions options;
  options.threads = shards.front().summary.value("threads", 1);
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
    scenarios.back().file = parts.front().summary.value("scenario_file", scenarios.back().file);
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
