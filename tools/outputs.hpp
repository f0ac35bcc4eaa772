// Writing results: a run's summary.json, episodes.jsonl, trajectories/*.csv and scenario.yaml,
// alone (`quadplan run`) or as one folder of many (`quadplan bench`). An output folder appears
// complete or not at all: everything is written into a sibling temporary folder, then renamed.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "agents/scenario.hpp"
#include "tools/runner.hpp"

namespace quadplan {

// Throws InputError if `dir` exists and is not an empty folder, unless `force`.
void check_output_dir(const std::filesystem::path& dir, bool force);

// The scenario's planner kind (`uniform` without a planner section).
std::string planner_kind(const Scenario& scenario);
// A YAML node as JSON. YAML scalars carry no type: numbers and booleans are recognised by their
// text, anything else stays a string.
nlohmann::json to_json(const YAML::Node& node);

nlohmann::json summary_json(const Scenario& scenario, const Summary& summary, int threads);
nlohmann::json episode_json(const EpisodeResult& episode);

// Writes `text` to `path`; throws std::runtime_error when it cannot.
void write_file(const std::filesystem::path& path, const std::string& text);

// Makes `dir` appear complete or not at all: `fill` writes into a fresh sibling temporary folder,
// which then replaces `dir` (check it first with check_output_dir). On an exception the temporary
// folder is removed and `dir` is left as it was.
void write_atomically(const std::filesystem::path& dir,
                      const std::function<void(const std::filesystem::path&)>& fill);

// One run's files (summary.json, episodes.jsonl, trajectories/, scenario.yaml) into `folder`.
void write_run_contents(const std::filesystem::path& folder, const Scenario& scenario,
                        const std::vector<EpisodeResult>& episodes, const Summary& summary,
                        int threads);
// write_run_contents into `dir`, atomically.
void write_run(const std::filesystem::path& dir, const Scenario& scenario,
               const std::vector<EpisodeResult>& episodes, const Summary& summary, int threads);

// The summary as an aligned text table, for the terminal.
std::string summary_table(const Scenario& scenario, const Summary& summary);

}  // namespace quadplan
