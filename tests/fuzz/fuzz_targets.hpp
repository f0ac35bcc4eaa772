// The code paths the fuzz harnesses drive, one function per harness, shared with the regression
// test that replays saved inputs (tests/tools/cli/fuzz_regression_test.cpp). Each returns how the
// input ended; any exception other than InputError escapes and is a finding.
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "agents/config_node.hpp"
#include "agents/scenario.hpp"
#include "planners/learning/checkpoint_file.hpp"
#include "planners/registry.hpp"
#include "tests/fuzz/fuzz_input.hpp"
#include "tools/bench/ompl_format.hpp"
#include "tools/frames/render_command.hpp"
#include "tools/runs/outputs.hpp"
#include "tools/runs/run_folder.hpp"
#include "tools/runs/run_folder_input.hpp"

namespace quadplan::fuzz {

// `scenario` harness: the YAML text, then optionally a line `==> --set <==` followed by one
// --set string per line, checked as `quadplan validate` checks them (tools/cli/commands.cpp).
inline const std::string kSetSection = "--set";

inline Outcome run_scenario_input(std::string_view input, const ScratchDir& scratch) {
  const std::vector<Section> sections = split_sections(input, {kSetSection});
  std::vector<std::string> sets;
  // A second `==> --set <==` line adds more strings.
  for (std::size_t i = 1; i < sections.size(); ++i) {
    for (std::string& line : split_lines(sections[i].text)) sets.push_back(std::move(line));
  }
  scratch.reset();
  const std::string file = scratch.write("scenario.yaml", sections[0].text).string();
  try {
    const Scenario scenario = load_scenario(file, sets);
    make_planner(scenario.planner, scenario);
    for (const ConfigNode& section : scenario.compare) make_planner(section, scenario);
    check_layouts(scenario);
    resolved_yaml(with_resolved_planners(scenario));  // as validate prints it
  } catch (const InputError&) {
    return Outcome::input_error;
  }
  return Outcome::accepted;
}

// `run_folder` harness: the files of a `quadplan run` output folder, read as `quadplan render
// --from` reads them (tools/runs/run_folder.hpp), then turned into the scenes it would draw (every
// decision frame of every episode, and the overlay), without drawing them. Files the input has no
// section for are missing from the folder. The sections are named by the files' paths in the
// folder: scenario.yaml, episodes.jsonl, trajectories/0000/episode-0000000.csv and
// trajectories/0000/episode-0000000-obstacles.csv.
inline const std::vector<std::string> kRunFolderFiles = {
    run_folder::kScenarioFile, run_folder::kEpisodesFile,
    run_folder::trajectory_file(0).generic_string(),
    run_folder::obstacles_file(0).generic_string()};

inline Outcome run_run_folder_input(std::string_view input, const ScratchDir& scratch) {
  const std::vector<Section> sections = split_sections(input, kRunFolderFiles);
  const std::filesystem::path& dir = scratch.reset();
  for (std::size_t i = 1; i < sections.size(); ++i)
    scratch.write(sections[i].name, sections[i].text);
  try {
    const Scenario scenario = load_run_scenario(dir);
    const std::vector<EpisodeResult> all = load_run_episodes(dir);
    overlay_scene(scenario, all);
    for (const EpisodeResult& episode : load_run_episodes(dir, {0})) {
      for (int k = 0; k < static_cast<int>(episode.trajectory.size()); ++k) {
        episode_scene(scenario, episode, k);
      }
    }
  } catch (const InputError&) {
    return Outcome::input_error;
  }
  return Outcome::accepted;
}

// `checkpoint` harness: the input is checkpoint.json, the counters `quadplan train --resume`
// reads. The real reader, learning::load_checkpoint (planners/learning/module.cpp), links libtorch,
// whose headers do not compile with clang 14 in C++20 (see tests/fuzz/CMakeLists.txt), so this
// repeats its four JSON lines: parse the file as a stream, then `steps` and `episodes` as long
// long. There a json::exception becomes an InputError, as here; anything else is a finding.
inline Outcome run_checkpoint_input(std::string_view input, const ScratchDir& scratch) {
  scratch.reset();
  const std::filesystem::path file = scratch.write("checkpoint.json", input);
  try {
    // Bounds as a long run would have them: 1e9 steps, at most one episode per step.
    learning::read_checkpoint_counters(file, 1000000000LL, 1000000000LL);
  } catch (const InputError&) {
    return Outcome::input_error;
  }
  return Outcome::accepted;
}

// `results` harness: a bench folder (bench.json, and one planner's run folder `a/`) or a run
// folder (summary.json beside its scenario.yaml and episodes.jsonl), read as `quadplan db`,
// `export` and `plot` read them (tools/bench/ompl_format.hpp, tools/bench/bench_report.hpp), then
// written as OMPL's log. The text read must come out as data: a log line holds no control
// character, so no field can start a line of its own.
inline const std::vector<std::string> kResultsFiles = {
    "bench.json",    "a/scenario.yaml", "a/episodes.jsonl", "a/summary.json",
    "scenario.yaml", "episodes.jsonl",  "summary.json"};

inline Outcome run_results_input(std::string_view input, const ScratchDir& scratch) {
  const std::vector<Section> sections = split_sections(input, kResultsFiles);
  const std::filesystem::path& dir = scratch.reset();
  for (std::size_t i = 1; i < sections.size(); ++i) {
    std::filesystem::create_directories((dir / sections[i].name).parent_path());
    scratch.write(sections[i].name, sections[i].text);
  }
  try {
    for (std::size_t i = 1; i < sections.size(); ++i) {
      // What merge and --resume read of a run's summary.
      if (sections[i].name == "summary.json") read_summary_json(sections[i].text, "summary.json");
    }
    const BenchData bench = read_results_folder(dir);
    for (const BenchPointData& point : bench.points) {
      for (const char c : ompl::log_text(ompl::experiment_of(bench, point))) {
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n') {
          throw std::logic_error("a control character in the OMPL log");
        }
      }
    }
    if (is_bench_folder(dir)) read_bench(dir);  // what plot draws
  } catch (const InputError&) {
    return Outcome::input_error;
  }
  return Outcome::accepted;
}

}  // namespace quadplan::fuzz
