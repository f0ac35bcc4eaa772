// Reading a `quadplan run` folder back (render --from): every file is input, bounded by what the
// run's scenario.yaml says it holds.
#pragma once

#include <filesystem>
#include <vector>

#include "agents/scenario.hpp"
#include "tools/runner.hpp"

namespace quadplan {

// Reads what `quadplan run` wrote into `dir` (scenario.yaml, episodes.jsonl, trajectories/): the
// episodes listed by `indices`, or all when empty. Throws InputError naming the file, line and
// field for anything missing or malformed.
Scenario load_run_scenario(const std::filesystem::path& dir);
std::vector<EpisodeResult> load_run_episodes(const std::filesystem::path& dir,
                                             const std::vector<int>& indices = {});

}  // namespace quadplan
