// `quadplan bench`: the planners of a scenario's `compare:` list on exactly the same episodes,
// optionally repeated over the values of one swept field, into one folder written atomically.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "agents/scenario.hpp"
#include "planners/planner.hpp"

namespace quadplan {

struct BenchArgs {
  std::string scenario;
  std::string out;   // empty: out/<scenario name>-bench
  int episodes = 0;  // 0: the scenario's
  int threads = 1;   // episodes run in parallel within each planner's run
  std::vector<std::string> sets;
  std::string sweep;  // "key.path=v1,v2,..."; empty: no sweep
  bool force = false;
  bool quiet = false;
  std::string shard;                 // "K/N"; empty: every episode
  std::string trajectories = "all";  // which episodes keep their trajectory files
  bool resume = false;
  bool plot = false;   // plots and stills too (tools/bench/bench_page.hpp); index.html always
  bool report = true;  // print the table and where the results are
  // A planner object from Python (quadplan.bench(planner=...)): one more row after compare's,
  // labelled and recorded {kind: python, class: planner_class}; one planner per worker.
  std::function<std::unique_ptr<Planner>()> planner_factory;
  std::string planner_class;
};

// Registers the `bench` subcommand, filling `args` when parsed.
CLI::App* add_bench_command(CLI::App& app, BenchArgs& args);

// Runs the bench. Throws InputError for bad input, before anything runs or is written.
int command_bench(const BenchArgs& args);

// Rejects what bench cannot run: no compare list, a bad planner field (or a label that would
// name one of the bench's own files), an impossible layout. Throws InputError.
void check_bench_scenario(const Scenario& scenario);

// Splits "key.path=v1,v2,..." into the key and its values; commas inside brackets, braces or
// quotes belong to the value ("a=[1,2],[3,4]" has two values). Throws InputError.
struct Sweep {
  std::string key;
  std::vector<std::string> values;  // YAML text, trimmed, as given
};
Sweep parse_sweep(const std::string& text);

// For `quadplan merge`: the bench's table.md files and bench.json in `dir`, whose run folders are
// merged already, from a shard's bench.json (its layout: points, labels) and those folders.
// Returns the top table.
std::string write_merged_bench_reports(const std::filesystem::path& dir,
                                       const nlohmann::json& shard_bench);

}  // namespace quadplan
