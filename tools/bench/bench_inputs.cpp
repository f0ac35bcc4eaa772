// What `quadplan bench` reads: its command line, the --sweep text and the compare list's checks.
#include <set>

#include "agents/scenario_text.hpp"
#include "planners/registry.hpp"
#include "tools/bench/bench_command.hpp"
#include "tools/bench/bench_page.hpp"
#include "tools/runs/outputs.hpp"

namespace quadplan {

void check_bench_scenario(const Scenario& scenario) {
  if (scenario.compare.empty()) {
    throw InputError(scenario.error_at(
        "compare",
        "missing; quadplan bench compares the planners listed there, e.g. compare: [{label: "
        "still, kind: hover}, {label: deep, kind: uniform, depth: 4}]"));
  }
  for (const ConfigNode& section : scenario.compare) {
    make_planner(section, scenario);
    // Each label names a folder next to these files.
    const std::string label = planner_label(section);
    const std::set<std::string> taken = {"table.md",
                                         "bench.json",
                                         kBenchPage,
                                         kStillsFolder,
                                         std::string(kSuccessPlot) + ".png",
                                         std::string(kSuccessPlot) + ".svg",
                                         std::string(kDecisionTimePlot) + ".png",
                                         std::string(kDecisionTimePlot) + ".svg"};
    if (taken.count(label)) {
      section.child("label").fail("'" + label + "' is taken by the bench's own file; rename it");
    }
  }
  check_layouts(scenario);
}

Sweep parse_sweep(const std::string& text) {
  const auto bad = [&](const std::string& message) {
    throw InputError("--sweep " + text + ": " + message);
  };
  const auto equals = text.find('=');
  if (equals == std::string::npos) bad("expected key.path=v1,v2,...");
  Sweep sweep;
  sweep.key = trim(text.substr(0, equals));
  if (sweep.key.empty()) bad("empty key; expected key.path=v1,v2,...");
  std::set<std::string> seen;
  for (const std::string& part : split_top_level(text.substr(equals + 1), bad)) {
    const std::string value = trim(part);
    if (value.empty()) bad("empty value; expected key.path=v1,v2,...");
    // Each value names a folder, DIR/<key.path>=<value>.
    for (const char c : value) {
      if (c == '/' || static_cast<unsigned char>(c) < 0x20) {
        bad("value '" + value + "' cannot name a folder (it holds '/' or a control character)");
      }
    }
    if (!seen.insert(value).second) bad("value '" + value + "' given twice");
    sweep.values.push_back(value);
  }
  return sweep;
}

CLI::App* add_bench_command(CLI::App& app, BenchArgs& args) {
  CLI::App* bench = app.add_subcommand(
      "bench", "run every planner of the scenario's compare: list on the same episodes");
  bench->add_option("scenario", args.scenario, "scenario file (YAML) with a compare: list")
      ->required();
  bench->add_option("--out", args.out, "output folder (default out/<scenario name>-bench)");
  bench->add_option("--episodes", args.episodes, "number of episodes")->check(CLI::PositiveNumber);
  bench->add_option("--threads", args.threads, "worker threads per planner run")
      ->check(CLI::Range(1, 256));
  bench->add_option("--set", args.sets, "override a field: key.path=value (repeatable)");
  bench->add_option("--sweep", args.sweep,
                    "repeat the comparison for each value: key.path=v1,v2,...");
  bench->add_flag("--force", args.force, "replace a non-empty output folder");
  bench->add_flag("--quiet", args.quiet, "no progress bar");
  add_scale_options(*bench, args.shard, args.trajectories, args.resume);
  bench->add_flag("--plot", args.plot,
                  "also plots (success, decision time: PNG and SVG) and stills for index.html");
  return bench;
}

}  // namespace quadplan
