#include "tools/bench/bench_command.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "agents/scenario.hpp"
#include "agents/scenario_text.hpp"
#include "planners/registry.hpp"
#include "tools/bench/bench_page.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/outputs.hpp"
#include "tools/runs/progress.hpp"
#include "tools/runs/result_table.hpp"
#include "tools/runs/run_folder.hpp"
#include "tools/runs/run_record.hpp"
#include "tools/runs/run_writer.hpp"
#include "tools/runs/runner.hpp"
#include "tools/runs/signal_cleanup.hpp"

namespace quadplan {
namespace fs = std::filesystem;
namespace {

// One compared planner's run.
struct PlannerResult {
  std::string label;
  std::string kind;
  Summary summary;
  nlohmann::json entry;  // its element of bench.json's `planners`
};

// The whole comparison at one value of the sweep (the only one without a sweep).
struct BenchPoint {
  std::string value;   // the swept value as given; empty without a sweep
  std::string folder;  // relative to DIR: "<key.path>=<value>", or "" without a sweep
  Scenario scenario;   // loaded with the --set overrides and this value
  std::vector<PlannerResult> results;
};

// Splits at commas outside brackets, braces and quotes; throws (with `bad`) when they do not
// balance.
std::vector<std::string> split_top_level(const std::string& text,
                                         const std::function<void(const std::string&)>& bad) {
  std::vector<std::string> parts(1);
  std::string closers;  // the brackets still open, innermost last
  char quote = 0;
  for (const char c : text) {
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '\'' || c == '"') {
      quote = c;
    } else if (c == '[' || c == '{') {
      closers.push_back(c == '[' ? ']' : '}');
    } else if (c == ']' || c == '}') {
      if (closers.empty() || closers.back() != c) bad(std::string("unexpected '") + c + "'");
      closers.pop_back();
    } else if (c == ',' && closers.empty()) {
      parts.emplace_back();
      continue;
    }
    parts.back() += c;
  }
  if (quote != 0) bad(std::string("unclosed ") + quote);
  if (!closers.empty()) bad(std::string("missing '") + closers.back() + "'");
  return parts;
}

// ---- loading and checking everything before anything runs -----------------------------------

// --episodes is an override like --set, so it gets the file's checks.
std::vector<std::string> base_overrides(const BenchArgs& args) {
  std::vector<std::string> overrides = args.sets;
  if (args.episodes != 0) overrides.push_back("episodes=" + std::to_string(args.episodes));
  return overrides;
}

// The scenario at one swept value, which goes in as the last override. Messages about it then
// say "--set key.path=value", which the user did not type: they say --sweep instead.
Scenario load_swept(const BenchArgs& args, const std::string& swept) {
  std::vector<std::string> overrides = base_overrides(args);
  overrides.push_back(swept);
  try {
    Scenario scenario = load_scenario(args.scenario, overrides);
    check_bench_scenario(scenario);
    return scenario;
  } catch (const InputError& e) {
    const std::string as_set = "--set " + swept, message = e.what();
    if (message.rfind(as_set, 0) != 0) throw;
    throw InputError("--sweep " + swept + message.substr(as_set.size()));
  }
}

// Every scenario of the bench, loaded and checked: a bad one stops it before anything runs.
std::vector<BenchPoint> load_points(const BenchArgs& args, const std::optional<Sweep>& sweep) {
  std::vector<BenchPoint> points;
  if (!sweep) {
    points.push_back({"", "", load_scenario(args.scenario, base_overrides(args)), {}});
    check_bench_scenario(points.back().scenario);
    return points;
  }
  for (const std::string& value : sweep->values) {
    const std::string swept = sweep->key + "=" + value;
    points.push_back({value, swept, load_swept(args, swept), {}});
  }
  return points;
}

// ---- running --------------------------------------------------------------------------------

// Counts episodes across every run, so one bar covers the whole bench.
struct BenchProgress {
  Progress bar;
  int done_before = 0;  // episodes of the runs already finished
  int total = 0;
};

// What every planner run of the bench shares.
struct BenchRun {
  int threads = 1;
  RunWriterOptions writing;
  bool resume = false;
  const std::atomic<bool>* stop = nullptr;
  std::function<std::unique_ptr<Planner>()> python_planner;  // flies the `kind: python` row
};

nlohmann::json planner_entry(const Scenario& scenario, const ConfigNode& section,
                             const Summary& summary, const RunWriterOptions& writing) {
  nlohmann::json entry = {{"label", planner_label(section)},
                          {"kind", planner_kind(scenario)},
                          {"parameters", to_json(resolved_planner_section(section))}};
  nlohmann::json file = run_summary_file(scenario, summary, writing);
  file.erase("record");
  entry.update(file);
  return entry;
}

// Runs one planner into folder/<label>. Returns nothing when a signal stopped it.
std::optional<PlannerResult> run_planner(const Scenario& point, const ConfigNode& section,
                                         const fs::path& folder, const BenchRun& run,
                                         BenchProgress& progress) {
  // The point's scenario with this planner: `scenario.yaml` then reruns it with `quadplan run`.
  Scenario scenario = point;
  scenario.planner = section;
  scenario.compare.clear();
  PlannerResult result;
  result.label = planner_label(section);
  result.kind = planner_kind(scenario);
  const fs::path dir = folder / result.label;
  const auto [first, end] = shard_episodes(scenario.episodes, run.writing.shard);

  std::error_code ec;
  if (run.resume && fs::exists(dir / run_folder::kSummaryFile, ec) &&
      !fs::exists(dir / kResumeFile, ec)) {
    // Finished before the stop: its summary comes from its files.
    result.summary = read_run_summary(dir, scenario);
  } else {
    RunWriter writer(dir, scenario, run.writing, run.resume);
    RunOptions options;
    options.threads = run.threads;
    options.first_episode = writer.next_episode();
    options.end_episode = end;
    options.stop = run.stop;
    if (result.kind == "python") options.planner_factory = run.python_planner;
    const int before = writer.resumed_episodes();
    options.on_episode_done = [&](int done, int) {
      progress.bar.update(progress.done_before + before + done, progress.total);
    };
    const auto begin = std::chrono::steady_clock::now();
    stream_episodes(scenario, options, [&](EpisodeResult&& e) { writer.write(e); });
    if (run.stop != nullptr && *run.stop) return std::nullopt;
    result.summary = writer.finish(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count());
  }
  progress.done_before += end - first;
  result.entry = planner_entry(scenario, section, result.summary, run.writing);
  return result;
}

// ---- reporting ------------------------------------------------------------------------------

std::string planner_table(const std::vector<PlannerResult>& results) {
  using C = ResultColumn;
  std::vector<ResultRow> rows;
  std::vector<ResultColumn> columns = {C::kSuccess, C::kSuccessCi, C::kCollisions, C::kOutOfBounds,
                                       C::kTimeLimits};
  bool planner_errors = false;
  for (const PlannerResult& r : results) {
    rows.push_back({{r.label, r.kind}, r.summary});
    planner_errors = planner_errors || r.summary.planner_errors > 0;
  }
  if (planner_errors) columns.push_back(C::kPlannerErrors);  // a process planner failed itself
  columns.insert(columns.end(), {C::kMeanDecision, C::kP99Decision, C::kPathLength, C::kMeanSteps});
  return result_table({"label", "kind"}, columns, rows);
}

// Rows: planners; columns: swept values; cells: success fraction. A sweep may change the
// compare list itself, so rows are every label met, and a value without that label shows "-".
std::string success_table(const std::vector<BenchPoint>& points) {
  std::vector<std::string> labels;
  for (const BenchPoint& p : points) {
    for (const PlannerResult& r : p.results) {
      if (std::find(labels.begin(), labels.end(), r.label) == labels.end()) {
        labels.push_back(r.label);
      }
    }
  }
  std::ostringstream out;
  out << "| label |";
  for (const BenchPoint& p : points) out << ' ' << table_cell(p.folder) << " |";
  out << "\n|---|";
  for (std::size_t i = 0; i < points.size(); ++i) out << "---|";
  out << '\n';
  for (const std::string& label : labels) {
    out << "| " << table_cell(label) << " |";
    for (const BenchPoint& p : points) {
      const auto found = std::find_if(p.results.begin(), p.results.end(),
                                      [&](const PlannerResult& r) { return r.label == label; });
      char number[32] = " - |";
      if (found != p.results.end()) {
        std::snprintf(number, sizeof number, " %.3f |", found->summary.success_fraction);
      }
      out << number;
    }
    out << '\n';
  }
  return out.str();
}

std::string point_intro(const BenchPoint& point) {
  const Scenario& s = point.scenario;
  return std::to_string(s.episodes) + " episodes per planner from " + s.file + ", seed " +
         std::to_string(s.seed) + ": every planner flies the same episodes.\n\n";
}

std::string footer() {
  return "\nMachine: " + cpu_model() + ", " + std::to_string(std::thread::hardware_concurrency()) +
         " cores. Command: `" + recorded_command_line() + "`\n";
}

std::string point_markdown(const BenchPoint& point) {
  std::string title = "# quadplan bench: " + point.scenario.name;
  if (!point.folder.empty()) title += ", " + point.folder;
  return title + "\n\n" + point_intro(point) + planner_table(point.results) + footer();
}

std::string sweep_markdown(const std::vector<BenchPoint>& points, const Sweep& sweep) {
  std::string text =
      "# quadplan bench: " + points.front().scenario.name + ", sweeping " + sweep.key + "\n";
  for (const BenchPoint& point : points) {
    text += "\n## " + point.folder + "\n\n" + point_intro(point) + planner_table(point.results);
  }
  text += "\n## Success fraction\n\n" + success_table(points) + footer();
  return text;
}

nlohmann::json planners_json(const BenchPoint& point) {
  nlohmann::json planners = nlohmann::json::array();
  for (const PlannerResult& r : point.results) planners.push_back(r.entry);
  return planners;
}

nlohmann::json bench_json(const std::vector<BenchPoint>& points, const std::optional<Sweep>& sweep,
                          const BenchArgs& args) {
  const Scenario& first = points.front().scenario;
  nlohmann::json json = {
      {"scenario", first.name},     {"scenario_file", first.file}, {"seed", first.seed},
      {"episodes", first.episodes}, {"threads", args.threads},     {"record", run_record()},
  };
  if (!args.shard.empty()) {
    const Shard shard = parse_shard(args.shard);
    const auto [from, end] = shard_episodes(first.episodes, shard);
    json["shard"] = {{"index", shard.index},
                     {"count", shard.count},
                     {"first_episode", from},
                     {"end_episode", end}};
  }
  if (!sweep) {
    json["planners"] = planners_json(points.front());
    return json;
  }
  nlohmann::json values = nlohmann::json::array(), results = nlohmann::json::array();
  for (const BenchPoint& point : points) {
    const nlohmann::json value = to_json(YAML::Load(point.value));
    values.push_back(value);
    results.push_back(
        {{"value", value}, {"folder", point.folder}, {"planners", planners_json(point)}});
  }
  json["sweep"] = {{"key", sweep->key}, {"values", values}, {"results", results}};
  return json;
}

// table.md (and one per swept value) and bench.json into `dir`; returns the top table.
std::string write_bench_reports(const fs::path& dir, const std::vector<BenchPoint>& points,
                                const std::optional<Sweep>& sweep, const nlohmann::json& json) {
  if (sweep) {
    for (const BenchPoint& point : points) {
      write_file(dir / point.folder / "table.md", point_markdown(point));
    }
  }
  const std::string table = sweep ? sweep_markdown(points, *sweep) : point_markdown(points.front());
  write_file(dir / "table.md", table);
  write_file(dir / "bench.json", json_text(json, 2) + "\n");
  return table;
}

}  // namespace

std::string write_merged_bench_reports(const fs::path& dir, const nlohmann::json& shard_bench) {
  nlohmann::json json = shard_bench;
  json.erase("shard");
  json["record"] = run_record();
  // One point per swept value (one without a sweep), its planners in the bench's order.
  std::vector<BenchPoint> points;
  std::vector<nlohmann::json*> entries;  // the planners lists to refill, one per point
  if (json.contains("sweep")) {
    for (nlohmann::json& r : json["sweep"]["results"]) {
      points.push_back({r.value("value", nlohmann::json()).dump(), r["folder"], {}, {}});
      entries.push_back(&r["planners"]);
    }
  } else {
    points.push_back({"", "", {}, {}});
    entries.push_back(&json["planners"]);
  }
  std::optional<Sweep> sweep;
  if (json.contains("sweep")) sweep = Sweep{json["sweep"].value("key", ""), {}};
  for (std::size_t k = 0; k < points.size(); ++k) {
    BenchPoint& point = points[k];
    for (nlohmann::json& entry : *entries[k]) {
      const fs::path run = dir / point.folder / entry["label"].get<std::string>();
      Scenario scenario = load_run_scenario(run);
      scenario.file = json.value("scenario_file", scenario.file);
      PlannerResult result;
      result.label = entry["label"];
      result.kind = entry.value("kind", "");
      result.summary = read_run_summary(run, scenario);
      nlohmann::json file = summary_json(scenario, result.summary, json.value("threads", 1));
      entry.erase("shard");
      entry.update(file);
      result.entry = entry;
      point.results.push_back(std::move(result));
      point.scenario = scenario;
    }
  }
  return write_bench_reports(dir, points, sweep, json);
}

namespace {

// The Python object as the last row of every point's compare list, once the list is checked
// (a `kind: python` section flies only with its object).
void add_python_row(std::vector<BenchPoint>& points, const std::string& class_name) {
  for (BenchPoint& point : points) {
    for (const ConfigNode& section : point.scenario.compare) {
      if (planner_label(section) == class_name) {
        section.fail("label '" + class_name +
                     "' is the Python planner's row too (its class); rename one");
      }
    }
    YAML::Node row(YAML::NodeType::Map);
    row["label"] = class_name;
    row["kind"] = "python";
    row["class"] = class_name;
    point.scenario.compare.push_back(ConfigNode::root(row, point.scenario.file));
  }
}

}  // namespace

int command_bench(const BenchArgs& args) {
  std::optional<Sweep> sweep;
  if (!args.sweep.empty()) sweep = parse_sweep(args.sweep);
  std::vector<BenchPoint> points = load_points(args, sweep);
  if (args.planner_factory) add_python_row(points, args.planner_class);
  const Scenario& first = points.front().scenario;
  BenchRun run;
  run.threads = args.threads;
  run.python_planner = args.planner_factory;
  run.writing.threads = args.threads;
  run.writing.trajectories = parse_kept_trajectories(args.trajectories);
  if (!args.shard.empty()) run.writing.shard = parse_shard(args.shard);
  std::string default_out = first.name + "-bench";
  if (!run.writing.shard.whole()) {
    default_out += "-shard-" + std::to_string(run.writing.shard.index) + "-of-" +
                   std::to_string(run.writing.shard.count);
  }
  // Signals now stop the bench and keep what it wrote, for --resume.
  StopOnSignal stop;
  run.stop = &stop.flag();
  OutputFolder out(args.out.empty() ? fs::path("out") / default_out : fs::path(args.out),
                   args.force, args.resume);
  run.resume = out.resumed();
  // Marks the temporary folder as a bench's start: only --resume continues it.
  if (!fs::exists(out.staging() / kResumeFile)) {
    write_file_whole(out.staging() / kResumeFile, "{\"format\": \"quadplan-bench\"}\n");
  }

  BenchProgress progress{Progress(!args.quiet)};
  for (const BenchPoint& point : points) {
    const auto [from, end] = shard_episodes(point.scenario.episodes, run.writing.shard);
    progress.total += (end - from) * static_cast<int>(point.scenario.compare.size());
  }
  std::string table;
  const fs::path temp = out.staging();
  for (BenchPoint& point : points) {
    const fs::path folder = temp / point.folder;
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) fs::create_directory(folder);
    for (const ConfigNode& section : point.scenario.compare) {
      std::optional<PlannerResult> result =
          run_planner(point.scenario, section, folder, run, progress);
      if (!result) {
        out.keep();
        std::cerr << "quadplan: stopped; what the bench wrote is kept in "
                  << display_path(out.staging()) << "\ncontinue with: " << resume_command() << "\n";
        return 128 + stop.signal();
      }
      point.results.push_back(std::move(*result));
    }
  }
  table = write_bench_reports(temp, points, sweep, bench_json(points, sweep, args));
  write_bench_report(temp, args.plot);
  fs::remove(temp / kResumeFile);
  out.commit();
  if (args.report) {
    std::cout << table;
    std::cout << "results in " << display_path(out.path()) << "/\n";
  }
  return 0;
}

}  // namespace quadplan
