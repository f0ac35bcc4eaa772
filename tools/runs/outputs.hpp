// What the commands' outputs share beyond the run folder (tools/runs/run_folder.hpp): files written
// whole or not at all, JSON text, the resolved planner sections.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "agents/scenario.hpp"
#include "agents/yaml_json.hpp"
#include "tools/runs/runner.hpp"

namespace quadplan {

// The scenario with its planner (and compare:) sections as they run: every parameter at its value
// (planners/registry.hpp resolved_planner_section). What a run folder's scenario.yaml holds.
Scenario with_resolved_planners(const Scenario& scenario);

// The scenario's planner kind (`uniform` without a planner section).
std::string planner_kind(const Scenario& scenario);
// Writes `text` to a new file `path`; throws std::runtime_error naming the path and the reason
// (no space, no permission, ...) when it cannot, leaving no partial file.
void write_file(const std::filesystem::path& path, const std::string& text);
// The same, whole or not at all even under SIGKILL: written to `path`.partial (one a killed
// writer left is replaced), then renamed into place. For the markers a resume trusts.
void write_file_whole(const std::filesystem::path& path, const std::string& text);

// JSON text; strings that are not UTF-8 (file names may be anything) get U+FFFD, not an error.
std::string json_text(const nlohmann::json& json, int indent = -1);

}  // namespace quadplan
