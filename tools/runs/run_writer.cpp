#include "tools/runs/run_writer.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "agents/config_node.hpp"
#include "planners/registry.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/outputs.hpp"
#include "tools/runs/run_folder.hpp"
#include "tools/runs/run_folder_input.hpp"
#include "tools/runs/run_record.hpp"

namespace quadplan {
namespace fs = std::filesystem;
using namespace run_folder;
namespace {

// What a resumed run must share with the one it continues, kept in the temporary folder until
// the run finishes (tools/runs/output_folder.hpp's kResumeFile).
nlohmann::json resume_state(const RunWriterOptions& options) {
  const nlohmann::json record = run_record();
  return {{"format", "quadplan-run"},
          {"quadplan_version", record["quadplan_version"]},
          {"git_revision", record["git_revision"]},
          {"shard", {options.shard.index, options.shard.count}},
          {"trajectories", kept_trajectories_name(options.trajectories)}};
}

// A file of the run's own, read back as input (tools/runs/run_folder_input.hpp).
std::string read_text(const fs::path& dir, const char* name) {
  constexpr std::uintmax_t kMaxText = 16u << 20;  // bytes: scenario.yaml's limit
  return read_input_file(dir, name, kMaxText, std::string("what quadplan writes as ") + name);
}

// The first line where two texts differ, for "--resume: ... differs" messages.
std::string first_difference(const std::string& was, const std::string& now) {
  std::istringstream a(was), b(now);
  std::string x, y;
  for (int line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(a, x));
    const bool more_b = static_cast<bool>(std::getline(b, y));
    if (!more_a && !more_b) return "";
    if (x != y || more_a != more_b) {
      return "line " + std::to_string(line) + ": '" + (more_a ? x : "") + "' there, '" +
             (more_b ? y : "") + "' now";
    }
  }
}

}  // namespace

KeptTrajectories parse_kept_trajectories(const std::string& text) {
  if (text == "all") return KeptTrajectories::kAll;
  if (text == "failures") return KeptTrajectories::kFailures;
  if (text == "none") return KeptTrajectories::kNone;
  throw InputError("--trajectories " + text + ": expected all, failures or none");
}

const char* kept_trajectories_name(KeptTrajectories kept) {
  switch (kept) {
    case KeptTrajectories::kAll:
      return "all";
    case KeptTrajectories::kFailures:
      return "failures";
    case KeptTrajectories::kNone:
      return "none";
  }
  return "all";
}

bool keeps_trajectory(KeptTrajectories kept, const EpisodeResult& episode) {
  return kept == KeptTrajectories::kAll ||
         (kept == KeptTrajectories::kFailures && !episode.success());
}

Shard parse_shard(const std::string& text, const std::string& option) {
  const auto bad = [&](const std::string& why) {
    throw InputError(option + " " + text + ": " + why);
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos) bad("expected K/N, shard K (from 0) of N");
  Shard shard;
  try {
    std::size_t used_k = 0, used_n = 0;
    const std::string k = text.substr(0, slash), n = text.substr(slash + 1);
    shard.index = std::stoi(k, &used_k);
    shard.count = std::stoi(n, &used_n);
    if (used_k != k.size() || used_n != n.size()) bad("expected K/N, two whole numbers");
  } catch (const std::logic_error&) {
    bad("expected K/N, two whole numbers");
  }
  if (shard.count < 1) bad("N must be >= 1");
  if (shard.index < 0 || shard.index >= shard.count) {
    bad("K must be from 0 to " + std::to_string(shard.count - 1));
  }
  return shard;
}

std::pair<int, int> shard_episodes(int episodes, const Shard& shard) {
  const auto edge = [&](int k) {
    return static_cast<int>(static_cast<long long>(episodes) * k / shard.count);
  };
  return {edge(shard.index), edge(shard.index + 1)};
}

nlohmann::json run_summary_file(const Scenario& scenario, const Summary& summary,
                                const RunWriterOptions& options) {
  nlohmann::json json = summary_json(scenario, summary, options.threads);
  if (!options.shard.whole()) {
    const auto [first, end] = shard_episodes(scenario.episodes, options.shard);
    json["shard"] = {{"index", options.shard.index},
                     {"count", options.shard.count},
                     {"first_episode", first},
                     {"end_episode", end}};
  }
  if (options.trajectories != KeptTrajectories::kAll) {
    json["trajectories"] = kept_trajectories_name(options.trajectories);
  }
  json["record"] = run_record();
  return json;
}

RunWriter::RunWriter(fs::path folder, const Scenario& scenario, const RunWriterOptions& options,
                     bool resume)
    : folder_(std::move(folder)), scenario_(scenario), options_(options) {
  std::tie(first_, end_) = shard_episodes(scenario.episodes, options.shard);
  next_ = first_;
  std::error_code ec;
  if (resume && fs::exists(folder_ / kResumeFile, ec)) {
    this->resume();
    return;
  }
  // Inside a resumed temporary folder, a run stopped before its start was written: ours.
  if (resume && fs::exists(folder_, ec)) fs::remove_all(folder_);
  start();
}

RunWriter::~RunWriter() {
  if (episodes_ != nullptr) std::fclose(episodes_);
}

void RunWriter::start() {
  // Not create_directories: a temporary folder removed on a signal must stay removed.
  std::error_code ec;
  if (!fs::is_directory(folder_, ec)) fs::create_directory(folder_);
  fs::create_directory(folder_ / kTrajectoriesFolder);
  write_file(folder_ / kScenarioFile, resolved_yaml(with_resolved_planners(scenario_)));
  episodes_ = std::fopen((folder_ / kEpisodesFile).c_str(), "wx");
  if (episodes_ == nullptr) {
    throw std::runtime_error((folder_ / kEpisodesFile).string() +
                             ": cannot create: " + std::strerror(errno));
  }
  // The marker last, and whole (write_file_whole): a kill at any moment leaves
  // either no marker, and the start is made again, or one that --resume reads with everything
  // it names. (Written first, a kill before episodes.jsonl existed left a folder that neither
  // --resume nor a new run would take.)
  write_file_whole(folder_ / kResumeFile, json_text(resume_state(options_), 2) + "\n");
}

void RunWriter::resume() {
  const std::string where = display_path(folder_) + ": --resume: ";
  const nlohmann::json was = nlohmann::json::parse(read_text(folder_, kResumeFile), nullptr, false);
  const nlohmann::json now = resume_state(options_);
  if (!was.is_object() || !was.contains("format") || was["format"] != "quadplan-run") {
    throw InputError(where + kResumeFile + " is not quadplan's; remove the folder to start over");
  }
  for (const char* key : {"quadplan_version", "git_revision", "shard", "trajectories"}) {
    if (was.value(key, nlohmann::json()) != now[key]) {
      const std::string what = std::string(key) == "git_revision"   ? "the quadplan revision"
                               : std::string(key) == "shard"        ? "--shard"
                               : std::string(key) == "trajectories" ? "--trajectories"
                                                                    : "the quadplan version";
      throw InputError(where + what + " differs: " + was.value(key, nlohmann::json()).dump() +
                       " there, " + now[key].dump() +
                       " now (resume with the same build and options, or remove the folder)");
    }
  }
  const std::string planned = resolved_yaml(with_resolved_planners(scenario_));
  const std::string written = read_text(folder_, kScenarioFile);
  if (planned != written) {
    const Scenario old = load_scenario((folder_ / kScenarioFile).string());
    const bool planner = to_json(resolved_planner_section(old.planner)) !=
                         to_json(resolved_planner_section(scenario_.planner));
    throw InputError(where + (planner ? "the planner differs" : "the scenario differs") + " (" +
                     kScenarioFile + " " + first_difference(written, planned) +
                     "); resume with the same scenario and options, or remove the folder");
  }

  // The episodes already written: a prefix of the block, in order; a cut last line is dropped.
  const fs::path jsonl = folder_ / kEpisodesFile;
  std::uintmax_t good = 0;
  for_each_episode_line(
      jsonl, scenario_,
      [&](const EpisodeLine& line) {
        if (line.episode.index != next_) {
          throw InputError(jsonl.string() + ":" + std::to_string(line.line) + ": index: expected " +
                           std::to_string(next_) + ", got " + std::to_string(line.episode.index) +
                           "; this folder cannot be resumed");
        }
        // The kept part is checked as render --from and merge check it: a truncated or missing
        // trajectory file is refused, never covered by a fresh marker.
        if (keeps_trajectory(options_.trajectories, line.episode)) {
          EpisodeResult episode = line.episode;
          try {
            read_episode_files(folder_, scenario_, episode, line.line);
          } catch (const InputError& e) {
            throw InputError(std::string(e.what()) + "; " + display_path(folder_) +
                             " cannot be resumed (remove it to start over)");
          }
        }
        summary_.add(line.episode);
        ++next_;
        good = line.end_offset;
      },
      /*drop_cut_line=*/true);
  if (next_ > end_) throw InputError(jsonl.string() + ": more episodes than this run has");
  fs::resize_file(jsonl, good);
  resumed_ = next_ - first_;
  episodes_ = std::fopen(jsonl.c_str(), "a");
  if (episodes_ == nullptr) {
    throw std::runtime_error(jsonl.string() + ": cannot open: " + std::strerror(errno));
  }
}

void RunWriter::write(const EpisodeResult& e) {
  if (e.index != next_) {
    throw std::logic_error("RunWriter: episode " + std::to_string(e.index) + " written, " +
                           std::to_string(next_) + " expected");
  }
  if (keeps_trajectory(options_.trajectories, e)) {
    const int group = e.index / 1000;
    const fs::path file = folder_ / trajectory_file(e.index);
    if (group != trajectory_group_) {
      std::error_code ec;
      fs::create_directory(file.parent_path(), ec);
      if (ec) {
        throw std::runtime_error(file.parent_path().string() + ": cannot create: " + ec.message());
      }
      trajectory_group_ = group;
    }
    // A file left by a killed run is this episode's, flown again.
    std::error_code ec;
    fs::remove(file, ec);
    fs::remove(folder_ / obstacles_file(e.index), ec);
    write_file(file, trajectory_csv(e, scenario_.task.actions));
    write_file(folder_ / obstacles_file(e.index), obstacles_csv(e));
  }
  // The line comes last and is flushed: once it is in the file, the episode is done for good
  // (a kill of the process loses nothing the kernel has; a power cut may).
  const std::string line = json_text(episode_json(e)) + "\n";
  if (std::fwrite(line.data(), 1, line.size(), episodes_) != line.size() ||
      std::fflush(episodes_) != 0) {
    throw std::runtime_error((folder_ / kEpisodesFile).string() +
                             ": cannot write: " + std::strerror(errno));
  }
  summary_.add(e);
  ++next_;
}

Summary RunWriter::finish(double wall_time_s) {
  if (next_ != end_) {
    throw std::logic_error("RunWriter: finished at episode " + std::to_string(next_) + " of " +
                           std::to_string(end_));
  }
  if (std::fclose(episodes_) != 0) {
    episodes_ = nullptr;
    throw std::runtime_error((folder_ / kEpisodesFile).string() +
                             ": cannot write: " + std::strerror(errno));
  }
  episodes_ = nullptr;
  const Summary summary = summary_.summary(wall_time_s);
  write_file(folder_ / kSummaryFile,
             json_text(run_summary_file(scenario_, summary, options_), 2) + "\n");
  fs::remove(folder_ / kResumeFile);
  return summary;
}

Summary read_run_summary(const fs::path& dir, const Scenario& scenario) {
  SummaryBuilder builder;
  for_each_episode_line(dir / kEpisodesFile, scenario,
                        [&](const EpisodeLine& line) { builder.add(line.episode); });
  const double wall = read_summary_file(dir).wall_time_s;
  return builder.summary(wall);
}

void add_scale_options(CLI::App& command, std::string& shard, std::string& trajectories,
                       bool& resume) {
  command.add_option("--shard", shard,
                     "fly only shard K of N (K from 0): a contiguous block of the episodes, "
                     "joined later by quadplan merge");
  command.add_option("--trajectories", trajectories,
                     "which episodes keep trajectory files: all (default), failures, none");
  command.add_flag("--resume", resume,
                   "continue the run a stop or a kill left in the --out folder's .partial");
}

std::string resume_command() {
  const std::string& line = recorded_command_line();
  const bool has = line.find(" --resume") != std::string::npos;
  return has ? line : line + " --resume";
}

void write_run_contents(const fs::path& folder, const Scenario& scenario,
                        const std::vector<EpisodeResult>& episodes, double wall_time_s,
                        int threads) {
  RunWriterOptions options;
  options.threads = threads;
  RunWriter writer(folder, scenario, options, /*resume=*/false);
  for (const EpisodeResult& e : episodes) writer.write(e);
  writer.finish(wall_time_s);
}

}  // namespace quadplan
