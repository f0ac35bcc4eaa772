// `quadplan stress`: the search for a planner's failures (tools/stress/stress.hpp) as a command,
// with its output folder: summary.json, failures/NNNN.yaml (and NNNN-min.yaml), progress.csv,
// failures.png and, when asked, renders of the most severe failures.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "planners/planner.hpp"

namespace quadplan {

struct StressArgs {
  std::string scenario;
  std::string method = "random";
  int episodes = 1000;  // the simulation budget, shrinking not included
  std::string seed;     // 0 to 2^64 - 1, checked as the seed field is; empty: the scenario's
  int threads = 1;
  std::string failure = "collision,out_of_bounds";
  bool shrink = false;
  int shrink_episodes = 200;        // at most, per failure
  int render = 0;                   // the most severe failures drawn (PNG, MP4)
  int keep = 20;                    // the most severe distinct failures saved
  std::string planner;              // a compare: label
  std::vector<std::string> params;  // the method's, key=value
  std::string out;
  std::vector<std::string> sets;
  bool force = false;
  bool quiet = false;
  bool report = true;  // print the table and where the results are (not from Python)
  // From Python (quadplan.stress(planner=obj)): each worker's planner instead of the scenario's,
  // recorded as {kind: python, class: planner_class} in summary.json and the failure files.
  std::function<std::unique_ptr<Planner>()> planner_factory;
  std::string planner_class;
};

CLI::App* add_stress_command(CLI::App& app, StressArgs& args);
// Throws InputError for bad input before any episode flies or anything is written.
int command_stress(const StressArgs& args);

}  // namespace quadplan
