// What `quadplan plot`, `db`, `export` and bench's index.html read back from a bench folder
// (bench.json and each planner's run folder), and the bench's plots. Everything read is input:
// a missing or malformed file throws InputError naming the file (and line, and field).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace quadplan {

// The episodes.jsonl fields the reports use.
struct EpisodeRecord {
  int index = 0;
  std::string outcome;  // reached, collision, out_of_bounds, time_limit
  int steps = 0;
  double episode_return = 0.0;
  double path_length = 0.0;         // m
  double min_clearance = 0.0;       // m
  double planning_time = 0.0;       // s, the sum of its decision times
  double mean_decision_time = 0.0;  // s
  double max_decision_time = 0.0;   // s
  bool success() const { return outcome == "reached"; }
};

// One planner's run inside a bench.
struct BenchPlanner {
  std::string label;
  std::string kind;
  nlohmann::json parameters;  // the resolved planner section
  int episodes = 0;
  int successes = 0;
  double success_fraction = 0.0;
  double ci_low = 0.0, ci_high = 0.0;  // Wilson 95%
  double mean_decision_time = 0.0;     // s
  double p99_decision_time = 0.0;      // s, over every decision of its episodes
  double wall_time = 0.0;              // s
  std::filesystem::path run_dir;       // absolute
  std::vector<EpisodeRecord> runs;     // from its episodes.jsonl, in index order
};

// The comparison at one swept value (the only one without a sweep).
struct BenchPointData {
  std::string value;   // the swept value as YAML/JSON text; empty without a sweep
  std::string folder;  // relative to the bench folder; empty without a sweep
  std::vector<BenchPlanner> planners;
};

struct BenchData {
  std::filesystem::path dir;  // absolute
  std::string scenario;       // its name
  std::string scenario_file;
  long long seed = 0;
  int episodes = 0;
  double time_limit = 0.0;  // s: task.max_steps / task.decision_rate of the first point
  std::string sweep_key;    // empty without a sweep
  nlohmann::json record;    // the run record (revision, machine, date, command)
  std::vector<BenchPointData> points;
};

// bench.json without the runs: per swept value (one point without a sweep) its folder and its
// planners' entries, each with a label; labels and folders are checked to stay inside the bench.
// What merge walks and read_bench reads. Throws InputError naming bench.json.
struct BenchLayout {
  struct Point {
    std::string value;        // the swept value as YAML/JSON text; empty without a sweep
    std::string folder;       // relative to the bench folder; empty without a sweep
    nlohmann::json planners;  // bench.json's entries, a non-empty array
  };
  nlohmann::json json;  // the whole of bench.json
  std::vector<Point> points;

  std::vector<std::filesystem::path> run_folders() const;  // folder/label, relative to the bench
};
BenchLayout read_bench_layout(const std::filesystem::path& dir);

// Is `dir` a bench folder (it holds bench.json)?
bool is_bench_folder(const std::filesystem::path& dir);

// Reads bench.json and every planner's summary and episodes.jsonl. Throws InputError.
BenchData read_bench(const std::filesystem::path& dir);

// Reads one episodes.jsonl, which must hold `expected` lines. Throws InputError "FILE:LINE: key:".
std::vector<EpisodeRecord> read_episode_records(const std::filesystem::path& file, int expected);

// The bench's plots, written into its folder (each file whole or not at all):
// success.png/.svg (success fraction with its Wilson 95% interval: one line and band per
// planner against the swept value, or bars with whiskers without a sweep) and
// decision_time.png/.svg (box plots of the episodes' mean decision time per planner, log
// scale, pooled over the swept values). Returns the names written. Throws std::runtime_error
// when gnuplot fails.
struct BenchPlotParams {
  int width = 900;   // px, PNG and SVG
  int height = 600;  // px
};
std::vector<std::string> write_bench_plots(const BenchData& bench,
                                           const BenchPlotParams& params = {});

inline constexpr char kSuccessPlot[] = "success";
inline constexpr char kDecisionTimePlot[] = "decision_time";

}  // namespace quadplan
