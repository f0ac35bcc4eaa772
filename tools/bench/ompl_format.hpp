// quadplan's results in the terms of OMPL's benchmark formats (ompl/ompl:
// doc/markdown/benchmark.md): the run columns, a run or bench folder read as experiments, and
// the log format. The SQLite database is tools/bench/results_db.cpp's.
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

// One experiment (a point of `bench`) in OMPL's log format.
std::string ompl_log(const BenchData& bench, const BenchPointData& point);

// The run columns quadplan writes, in order: name as in the log (OMPL's database replaces the
// spaces by '_') and type.
struct RunColumn {
  const char* name;
  const char* type;  // BOOLEAN, INTEGER or REAL
};
const std::vector<RunColumn>& run_columns();

// The pieces of an experiment both formats write (tools/bench/ompl_format.cpp).
namespace ompl {
// OMPL's status enum plays this part: the episode's outcome as an index into these.
extern const char* const kOutcomes[4];
int outcome_index(const std::string& outcome);
std::string file_text(const std::filesystem::path& file);
std::string experiment_name(const BenchData& bench, const BenchPointData& point);
std::string record_text(const BenchData& bench, const char* key, const std::string& fallback);
std::string version_of(const BenchData& bench);  // "quadplan_version-git_revision"
std::string cpuinfo_of(const BenchData& bench);
double total_time(const BenchPointData& point);  // s, over its planners
// The planner's resolved parameters, one "name = value" each (OMPL's common properties).
std::vector<std::pair<std::string, std::string>> settings_of(const BenchPlanner& p);
std::string settings_text(const BenchPlanner& p);  // the same as one JSON object
// One row's values as text, in run_columns() order.
std::vector<std::string> run_values(const EpisodeRecord& r);
std::string column_name(const RunColumn& c);  // as OMPL's database names it: spaces as '_'
}  // namespace ompl

}  // namespace quadplan
