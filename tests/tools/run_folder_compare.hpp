// The episodes file of a run folder without what the clock decides, for tests comparing runs.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/tools/run_quadplan.hpp"
#include "tools/runs/run_folder.hpp"

namespace quadplan::testing {

inline std::vector<nlohmann::json> episodes_without_times(const std::filesystem::path& dir) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(text_of(dir / run_folder::kEpisodesFile));
  for (std::string line; std::getline(in, line);) {
    nlohmann::json j = nlohmann::json::parse(line);
    for (const char* key :
         {run_folder::episode_key::kDecisionTimes, run_folder::episode_key::kMeanDecisionTime,
          run_folder::episode_key::kMaxDecisionTime}) {
      j.erase(key);
    }
    lines.push_back(j);
  }
  return lines;
}

}  // namespace quadplan::testing
