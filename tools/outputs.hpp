// Writing results: a run's summary.json, episodes.jsonl, trajectories/*.csv and scenario.yaml,
// alone (`quadplan run`) or as one folder of many (`quadplan bench`), into the temporary folder
// of an OutputFolder (tools/output_folder.hpp).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "agents/scenario.hpp"
#include "tools/runner.hpp"

namespace quadplan {

// The scenario with its planner (and compare:) sections as they run: every parameter at its value
// (planners/registry.hpp resolved_planner_section). What a run folder's scenario.yaml holds.
Scenario with_resolved_planners(const Scenario& scenario);

// The scenario's planner kind (`uniform` without a planner section).
std::string planner_kind(const Scenario& scenario);
// A YAML node as JSON. YAML scalars carry no type: numbers and booleans are recognised by their
// text, anything else stays a string.
nlohmann::json to_json(const YAML::Node& node);

nlohmann::json summary_json(const Scenario& scenario, const Summary& summary, int threads);
nlohmann::json episode_json(const EpisodeResult& episode);

// Writes `text` to a new file `path`; throws std::runtime_error naming the path and the reason
// (no space, no permission, ...) when it cannot, leaving no partial file.
void write_file(const std::filesystem::path& path, const std::string& text);

// JSON text; strings that are not UTF-8 (file names may be anything) get U+FFFD, not an error.
std::string json_text(const nlohmann::json& json, int indent = -1);

// One run's files (summary.json, episodes.jsonl, trajectories/, scenario.yaml) into `folder`,
// whose parent must exist.
void write_run_contents(const std::filesystem::path& folder, const Scenario& scenario,
                        const std::vector<EpisodeResult>& episodes, const Summary& summary,
                        int threads);

}  // namespace quadplan
