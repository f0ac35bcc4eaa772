// Results in OMPL's benchmark formats (ompl/ompl: doc/markdown/benchmark.md), so that Planner
// Arena, ompl_benchmark_statistics.py and plain sqlite3 read quadplan's benches:
// - `quadplan db --out results.db DIR...` writes or appends the SQLite schema: one experiment
//   per run folder and per swept value of a bench, one plannerConfigs row per planner and
//   settings, one runs row per episode;
// - `quadplan export --ompl-log BENCH_DIR` writes one log file per experiment in OMPL's
//   benchmark log format.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "tools/bench/bench_report.hpp"
#include "tools/bench/ompl_format.hpp"

namespace quadplan {

struct DbArgs {
  std::string out;                // the database: created, or appended to when it is OMPL's
  std::vector<std::string> dirs;  // run or bench folders
};

struct ExportArgs {
  std::string bench;  // the bench folder
  bool ompl_log = true;
  std::string out;  // folder for the logs; empty: out/<scenario>-ompl-log
  bool force = false;
};

CLI::App* add_db_command(CLI::App& app, DbArgs& args);
CLI::App* add_export_command(CLI::App& app, ExportArgs& args);

// Throw InputError (exit 2) for a bad folder or a file that is not an OMPL benchmark database.
int command_db(const DbArgs& args);
int command_export(const ExportArgs& args);

}  // namespace quadplan
