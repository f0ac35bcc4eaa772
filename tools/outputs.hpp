// Writing a run's results: summary.json, episodes.jsonl, trajectories/*.csv. The folder appears
// complete or not at all: everything is written into a sibling temporary folder, then renamed.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "agents/scenario.hpp"
#include "tools/runner.hpp"

namespace quadplan {

// Throws InputError if `dir` exists and is not an empty folder, unless `force`.
void check_output_dir(const std::filesystem::path& dir, bool force);

nlohmann::json summary_json(const Scenario& scenario, const Summary& summary, int threads);
nlohmann::json episode_json(const EpisodeResult& episode);

void write_run(const std::filesystem::path& dir, const Scenario& scenario,
               const std::vector<EpisodeResult>& episodes, const Summary& summary, int threads);

// The summary as an aligned text table, for the terminal.
std::string summary_table(const Scenario& scenario, const Summary& summary);

}  // namespace quadplan
