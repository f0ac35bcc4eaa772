// quadplan's results in the terms of OMPL's benchmark formats (ompl/ompl:
// doc/markdown/benchmark.md, and the reader of ompl_benchmark_statistics.py that turns logs into
// Planner Arena's database): a run or bench folder read as experiments, each experiment as the
// text its log holds, and the log. The SQLite database is tools/bench/results_db.cpp's.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "tools/bench/bench_report.hpp"

namespace quadplan {

// A run folder (summary.json, episodes.jsonl, scenario.yaml) or a bench folder, read as a
// bench: a run is one point with one planner. Throws InputError.
BenchData read_results_folder(const std::filesystem::path& dir);

// The run columns quadplan writes, in order: name as in the log (OMPL's database replaces the
// spaces by '_'), type and what it means (said in the experiment's setup text too).
struct RunColumn {
  const char* name;
  const char* type;  // BOOLEAN, ENUM, INTEGER or REAL
  const char* doc;
};
const std::vector<RunColumn>& run_columns();

namespace ompl {

// An experiment property (the swept field of a bench point): OMPL's reader adds it as a column
// of `experiments`, so Planner Arena offers a sweep as one problem with a parameter.
struct Property {
  std::string name;   // an SQL identifier: property_name() of the field's key path
  std::string type;   // REAL for a number, else TEXT
  std::string value;  // as swept
};

struct PlannerRuns {
  std::string name;                                           // one line: the label
  std::vector<std::pair<std::string, std::string>> settings;  // the resolved parameters
  std::vector<std::vector<std::string>> runs;  // run_columns()' values as text; "" for none
};

// One experiment with every value as the text its log holds, which is what OMPL's reader stores
// from that log: `quadplan db` stores these same texts in the same typed columns, so the two
// databases agree value for value and type for type.
struct Experiment {
  std::string version;  // one token; the log's first line is "quadplan version <version>"
  std::string name;     // one token: the scenario's name (every point of a sweep shares it)
  std::vector<Property> properties;
  std::string hostname, date;  // one token each
  std::string setup;           // the point's scenario with its compare list; ends with '\n'
  std::string cpuinfo;         // ends with '\n'
  std::string seed, time_limit, memory_limit, run_count, total_time;  // one token each
  std::vector<PlannerRuns> planners;

  std::string stored_version() const { return "quadplan " + version; }  // as OMPL's reader joins
};

Experiment experiment_of(const BenchData& bench, const BenchPointData& point);
std::string log_text(const Experiment& experiment);
// A planner's settings as OMPL's reader stores them: each "name = value" line with its newline,
// then ';'.
std::string settings_text(const PlannerRuns& planner);
// An experiment property's column name for a key path: every character outside [A-Za-z0-9_]
// becomes '_' ("world.obstacles.count" -> "world_obstacles_count"), and a leading digit gets a
// '_' before it.
std::string property_name(const std::string& key);
std::string column_name(const RunColumn& c);  // as OMPL's database names it: spaces as '_'
// The outcome enum: its name, then each outcome's name at its value (kEndOutcomes' order).
std::vector<std::string> outcome_enum();

}  // namespace ompl

}  // namespace quadplan
