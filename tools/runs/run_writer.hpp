// Writing a run folder (tools/runs/run_folder.hpp) as the episodes finish: each episode's files and
// its episodes.jsonl line go to disk at once, in index order, so memory stays flat in the number
// of episodes and a run stopped at any moment (SIGKILL included) can be resumed from its
// temporary folder. The same writer serves a whole run, one shard of it (--shard K/N) and a
// resumed run; `quadplan merge` (tools/bench/merge_command.hpp) joins shards into the folder a
// whole run writes.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "agents/scenario.hpp"
#include "tools/runs/runner.hpp"

namespace quadplan {

// Which episodes keep their trajectory files (--trajectories): the episodes file lists them all.
enum class KeptTrajectories { kAll, kFailures, kNone };
KeptTrajectories parse_kept_trajectories(const std::string& text);  // all, failures, none
const char* kept_trajectories_name(KeptTrajectories kept);
bool keeps_trajectory(KeptTrajectories kept, const EpisodeResult& episode);

// Shard `index` of `count` (0 <= index < count) flies one contiguous block of the episodes.
struct Shard {
  int index = 0;
  int count = 1;
  bool whole() const { return count == 1; }
};
// "K/N"; throws InputError naming `option` ("--shard 3/2: ...").
Shard parse_shard(const std::string& text, const std::string& option = "--shard");
// The block [first, end) of `episodes` that `shard` flies: sizes differ by at most one.
std::pair<int, int> shard_episodes(int episodes, const Shard& shard);

struct RunWriterOptions {
  int threads = 1;  // recorded in summary.json
  KeptTrajectories trajectories = KeptTrajectories::kAll;
  Shard shard;
};

class RunWriter {
 public:
  // Starts the run folder `folder` (created, its parent must exist; scenario.yaml first). With
  // `resume`, a folder that already holds the start of this run is continued after its last
  // complete episode instead: a different scenario, planner, quadplan revision, shard or
  // --trajectories is refused with InputError naming what differs, and a line cut short by a
  // kill is dropped (that episode flies again).
  RunWriter(std::filesystem::path folder, const Scenario& scenario, const RunWriterOptions& options,
            bool resume);
  ~RunWriter();
  RunWriter(const RunWriter&) = delete;
  RunWriter& operator=(const RunWriter&) = delete;

  int first_episode() const { return first_; }
  int next_episode() const { return next_; }  // the first episode not written yet
  int end_episode() const { return end_; }
  int resumed_episodes() const { return resumed_; }  // found written by an earlier process

  // Writes episode next_episode(): its trajectory files (if kept), then its line, flushed.
  void write(const EpisodeResult& episode);
  // Once every episode is written: summary.json. Returns the summary written.
  Summary finish(double wall_time_s);

 private:
  void start();
  void resume();

  std::filesystem::path folder_;
  const Scenario& scenario_;
  RunWriterOptions options_;
  int first_ = 0, end_ = 0, next_ = 0, resumed_ = 0;
  std::FILE* episodes_ = nullptr;
  SummaryBuilder summary_;
  int trajectory_group_ = -1;  // the last trajectories/ subfolder made
};

// The summary.json of a whole run or a shard: summary_json, the shard when there is one (its
// index, count and episode block), and the run record.
nlohmann::json run_summary_file(const Scenario& scenario, const Summary& summary,
                                const RunWriterOptions& options);

// The summary of a finished run folder (or shard), recomputed from its episodes.jsonl one line at
// a time; the wall time is its summary.json's.
Summary read_run_summary(const std::filesystem::path& dir, const Scenario& scenario);

// The --shard, --trajectories and --resume options of run and bench.
void add_scale_options(CLI::App& command, std::string& shard, std::string& trajectories,
                       bool& resume);

// The command line as typed, with --resume: what continues a stopped run.
std::string resume_command();

}  // namespace quadplan
