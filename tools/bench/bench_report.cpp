#include "tools/bench/bench_report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "agents/config_node.hpp"
#include "agents/message_text.hpp"
#include "tools/plots/plot.hpp"
#include "tools/runs/run_folder.hpp"
#include "tools/runs/run_folder_input.hpp"

namespace quadplan {
namespace fs = std::filesystem;
namespace {

constexpr std::uintmax_t kMaxBenchJson = 64u << 20;  // bytes: 1000s of planners x values

// The field `key` of `object`, of the JSON type `is` accepts; `where` names it in messages.
const nlohmann::json& field(const nlohmann::json& object, const char* key, const fs::path& file,
                            int line, bool (nlohmann::json::*is)() const noexcept,
                            const char* expected, const std::string& where = "") {
  const std::string name = where.empty() ? key : where + "." + key;
  if (!object.is_object() || !object.contains(key)) bad_input(file, line, name + ": missing");
  const nlohmann::json& value = object[key];
  if (!(value.*is)()) bad_input(file, line, name + ": expected " + expected);
  return value;
}

// bench.json's fields, checked by the reader of every file quadplan reads back
// (tools/runs/run_folder_input.hpp); `where` names the enclosing object.
JsonFields fields_of(const nlohmann::json& o, const fs::path& file, const std::string& where) {
  return JsonFields(o, file.string(), where.empty() ? "" : where + ".");
}

double number(const nlohmann::json& o, const char* key, const fs::path& file, int /*line*/,
              const std::string& where = "") {
  return fields_of(o, file, where).number(key);
}

int whole(const nlohmann::json& o, const char* key, const fs::path& file, int /*line*/,
          const std::string& where = "") {
  return static_cast<int>(fields_of(o, file, where).whole(key, 0, 1 << 30));
}

std::string text(const nlohmann::json& o, const char* key, const fs::path& file, int /*line*/,
                 const std::string& where = "") {
  return fields_of(o, file, where).text(key);
}

std::string checked_text(std::string value, const std::string& name, const fs::path& file,
                         int /*line*/) {
  return quadplan::checked_text(std::move(value), file.string(), name);
}

// The run record (revision, machine, date, command), shown to people and written into OMPL's
// logs: an object whose text is made printable (control characters as \xNN), so no line of it
// can start a line of another format.
nlohmann::json checked_record(const nlohmann::json& json, const fs::path& file) {
  if (!json.contains("record")) return nlohmann::json::object();
  nlohmann::json record = json["record"];
  if (!record.is_object()) bad_input(file, 0, "record: expected an object");
  for (auto& [key, value] : record.items()) {
    if (value.is_string()) value = printable(value.get<std::string>());
  }
  return record;
}

// A planner's resolved section: an object whose names and text values become lines of OMPL's
// logs and cells of its database, so they are checked as text.
nlohmann::json checked_parameters(const nlohmann::json& planner, const fs::path& file,
                                  const std::string& where) {
  if (!planner.contains("parameters")) return nlohmann::json::object();
  const nlohmann::json& parameters = planner["parameters"];
  const std::string at = where + ".parameters";
  if (!parameters.is_object()) bad_input(file, 0, at + ": expected an object");
  for (const auto& [key, value] : parameters.items()) {
    checked_text(key, at, file, 0);
    if (value.is_string()) checked_text(value.get<std::string>(), at + "." + key, file, 0);
  }
  return parameters;
}

// An optional string field: `fallback` when absent.
std::string optional_text(const nlohmann::json& o, const char* key, const fs::path& file,
                          const std::string& fallback) {
  return o.contains(key) ? text(o, key, file, 0) : fallback;
}

nlohmann::json read_json_file(const fs::path& file, const std::string& missing_hint) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) bad_input(file, 0, "missing" + missing_hint);
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec || size > kMaxBenchJson) bad_input(file, 0, "cannot read, or larger than 64 MiB");
  std::ifstream in(file);
  nlohmann::json json = nlohmann::json::parse(in, nullptr, false);
  if (json.is_discarded() || !json.is_object()) bad_input(file, 0, "not a JSON object");
  return json;
}

// A planner label or swept folder must stay inside the bench folder.
void check_relative(const std::string& name, const fs::path& file, const std::string& where) {
  const fs::path p(name);
  if (p.is_absolute() || name.find("..") != std::string::npos || name.find('\0') != name.npos) {
    bad_input(file, 0, where + ": '" + name + "' does not name a folder inside the bench");
  }
}

std::vector<BenchPlanner> read_planners(const nlohmann::json& list, const fs::path& bench_dir,
                                        const std::string& folder, const fs::path& file,
                                        const std::string& where) {
  std::vector<BenchPlanner> planners;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const nlohmann::json& p = list[i];
    const std::string at = where + "[" + std::to_string(i) + "]";
    BenchPlanner planner;
    planner.label = p["label"].get<std::string>();  // checked by read_bench_layout
    planner.kind = text(p, "kind", file, 0, at);
    planner.parameters = checked_parameters(p, file, at);
    planner.episodes = whole(p, "episodes", file, 0, at);
    planner.successes = whole(p, "successes", file, 0, at);
    planner.success_fraction = number(p, "success_fraction", file, 0, at);
    const auto& ci =
        field(p, "success_ci95", file, 0, &nlohmann::json::is_array, "[low, high]", at);
    if (ci.size() != 2 || !ci[0].is_number() || !ci[1].is_number()) {
      bad_input(file, 0, at + ".success_ci95: expected [low, high]");
    }
    planner.ci_low = ci[0].get<double>();
    planner.ci_high = ci[1].get<double>();
    if (planner.episodes == 0 || planner.successes > planner.episodes ||
        !(planner.ci_low <= planner.success_fraction &&
          planner.success_fraction <= planner.ci_high)) {
      bad_input(file, 0, at + ": episodes, successes and success_ci95 disagree");
    }
    planner.mean_decision_time = number(p, "mean_decision_time_s", file, 0, at);
    planner.p99_decision_time = number(p, "p99_decision_time_s", file, 0, at);
    planner.wall_time = number(p, "wall_time_s", file, 0, at);
    planner.run_dir = bench_dir / folder / planner.label;
    planner.runs =
        read_episode_records(planner.run_dir / run_folder::kEpisodesFile, planner.episodes);
    planners.push_back(std::move(planner));
  }
  return planners;
}

}  // namespace

bool is_bench_folder(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "bench.json", ec);
}

std::vector<EpisodeRecord> read_episode_records(const fs::path& file, int expected) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) bad_input(file, 0, "missing");
  // The run folder's own reader, bounded by its scenario.yaml.
  const Scenario scenario = load_run_scenario(file.parent_path());
  std::vector<EpisodeRecord> records;
  for_each_episode_line(file, scenario, [&](const EpisodeLine& line) {
    if (static_cast<int>(records.size()) >= expected) {
      bad_input(file, line.line, "more than the " + std::to_string(expected) + " episodes counted");
    }
    const EpisodeResult& e = line.episode;
    EpisodeRecord r;
    r.index = e.index;
    r.outcome = outcome_name(e.outcome);
    r.steps = e.steps;
    r.episode_return = e.episode_return;
    r.path_length = e.path_length;
    r.min_clearance = e.min_clearance;
    double sum = 0.0, max = 0.0;
    for (const double t : e.decision_times_s) {
      sum += t;
      max = std::max(max, t);
    }
    r.planning_time = sum;
    r.mean_decision_time = e.decision_times_s.empty() ? 0.0 : sum / e.decision_times_s.size();
    r.max_decision_time = max;
    records.push_back(std::move(r));
  });
  if (static_cast<int>(records.size()) != expected) {
    bad_input(file, 0,
              "holds " + std::to_string(records.size()) + " episodes, its summary counts " +
                  std::to_string(expected));
  }
  std::sort(records.begin(), records.end(),
            [](const EpisodeRecord& a, const EpisodeRecord& b) { return a.index < b.index; });
  return records;
}

BenchLayout read_bench_layout(const fs::path& dir) {
  BenchLayout layout;
  const fs::path file = dir / "bench.json";
  layout.json = read_json_file(file, " (is this a quadplan bench folder?)");
  const nlohmann::json& json = layout.json;
  const auto add = [&](std::string value, std::string folder, const nlohmann::json& planners,
                       const std::string& where) {
    if (!planners.is_array() || planners.empty()) {
      bad_input(file, 0, where + ": expected a non-empty array");
    }
    for (std::size_t i = 0; i < planners.size(); ++i) {
      const std::string at = where + "[" + std::to_string(i) + "]";
      check_relative(text(planners[i], "label", file, 0, at), file, at + ".label");
    }
    layout.points.push_back({std::move(value), std::move(folder), planners});
  };
  if (json.contains("sweep")) {
    const nlohmann::json& sweep = json["sweep"];
    const auto& results =
        field(sweep, "results", file, 0, &nlohmann::json::is_array, "an array", "sweep");
    if (results.empty()) bad_input(file, 0, "sweep.results: empty");
    for (std::size_t i = 0; i < results.size(); ++i) {
      const std::string at = "sweep.results[" + std::to_string(i) + "]";
      if (!results[i].is_object() || !results[i].contains("value"))
        bad_input(file, 0, at + ".value: missing");
      const nlohmann::json& value = results[i]["value"];
      const std::string folder = text(results[i], "folder", file, 0, at);
      check_relative(folder, file, at + ".folder");
      add(value.is_string() ? checked_text(value.get<std::string>(), at + ".value", file, 0)
                            : value.dump(),
          folder, results[i].value("planners", nlohmann::json()), at + ".planners");
    }
  } else {
    if (!json.contains("planners")) bad_input(file, 0, "planners: missing");
    add("", "", json["planners"], "planners");
  }
  return layout;
}

std::vector<fs::path> BenchLayout::run_folders() const {
  std::vector<fs::path> folders;
  for (const Point& point : points) {
    for (const nlohmann::json& p : point.planners) {
      folders.push_back(fs::path(point.folder) / p["label"].get<std::string>());
    }
  }
  return folders;
}

BenchData read_bench(const fs::path& given) {
  std::error_code ec;
  if (!fs::is_directory(given, ec))
    bad_input(given, 0, "no such folder (a quadplan bench --out folder)");
  BenchData bench;
  bench.dir = fs::absolute(given).lexically_normal();
  const fs::path file = bench.dir / "bench.json";
  const BenchLayout layout = read_bench_layout(bench.dir);
  const nlohmann::json& json = layout.json;
  bench.scenario = text(json, "scenario", file, 0);
  bench.scenario_file = optional_text(json, "scenario_file", file, "");
  // Seeds are unsigned 64-bit; kept in SQLite's signed integer by the results database.
  bench.seed = static_cast<long long>(fields_of(json, file, "").unsigned_whole("seed"));
  bench.episodes = whole(json, "episodes", file, 0);
  bench.record = checked_record(json, file);
  if (json.contains("sweep")) bench.sweep_key = text(json["sweep"], "key", file, 0, "sweep");
  for (std::size_t i = 0; i < layout.points.size(); ++i) {
    const BenchLayout::Point& point = layout.points[i];
    const std::string at =
        bench.sweep_key.empty() ? "planners" : "sweep.results[" + std::to_string(i) + "].planners";
    bench.points.push_back({point.value, point.folder,
                            read_planners(point.planners, bench.dir, point.folder, file, at)});
  }
  // The episode's time limit, from the first planner's resolved scenario.
  const Scenario first = load_run_scenario(bench.points.front().planners.front().run_dir);
  bench.time_limit = first.task.max_steps / first.task.decision_rate;
  return bench;
}

// ---- plots ----------------------------------------------------------------------------------
namespace {

// Every swept value a number? Then the x axis is that number, else the values' positions.
bool numeric_values(const BenchData& bench) {
  for (const BenchPointData& p : bench.points) {
    char* end = nullptr;
    const double v = std::strtod(p.value.c_str(), &end);
    if (p.value.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) return false;
  }
  return true;
}

double number_of(const BenchPointData& point) {
  return std::strtod(point.value.c_str(), nullptr);
}

// The planners' labels in order of first appearance (a sweep may change the compare list).
std::vector<std::string> labels_of(const BenchData& bench) {
  std::vector<std::string> labels;
  for (const BenchPointData& p : bench.points) {
    for (const BenchPlanner& r : p.planners) {
      if (std::find(labels.begin(), labels.end(), r.label) == labels.end())
        labels.push_back(r.label);
    }
  }
  return labels;
}

std::string title_of(const BenchData& bench, const std::string& what) {
  std::ostringstream t;
  t << what << ": " << bench.scenario << ", " << bench.episodes << " episodes per planner"
    << (bench.sweep_key.empty() ? "" : " and value");
  return t.str();
}

std::string success_script(const BenchData& bench) {
  std::ostringstream s;
  s.precision(10);
  const std::vector<std::string> labels = labels_of(bench);
  s << "set title " << gnuplot_quoted(title_of(bench, "Success")) << " noenhanced\n"
    << "set ylabel 'success fraction (Wilson 95% interval)'\nset yrange [0:1.05]\n"
    << "set grid ytics\nset key outside right top noenhanced\n";
  if (bench.sweep_key.empty()) {
    s << "set xlabel 'planner (bar: success fraction; whiskers: Wilson 95% interval)'\n";
  }
  if (bench.sweep_key.empty()) {
    s << "$d << EOD\n";
    for (std::size_t i = 0; i < bench.points[0].planners.size(); ++i) {
      const BenchPlanner& p = bench.points[0].planners[i];
      s << i << ' ' << p.success_fraction << ' ' << p.ci_low << ' ' << p.ci_high << '\n';
    }
    s << "EOD\nset xtics (";
    for (std::size_t i = 0; i < bench.points[0].planners.size(); ++i) {
      s << (i ? ", " : "") << gnuplot_quoted(bench.points[0].planners[i].label) << ' ' << i;
    }
    s << ") noenhanced\nset xrange [-0.6:" << bench.points[0].planners.size() - 0.4 << "]\n"
      << "set style fill solid 0.5 border -1\nset boxwidth 0.6\nunset key\n"
      << "plot $d using 1:2:($1+1) with boxes lc variable, "
         "$d using 1:2:3:4 with yerrorbars lc black pt 7 ps 0.8 lw 1.5\n";
    return s.str();
  }
  const bool numeric = numeric_values(bench);
  s << "set xlabel " << gnuplot_quoted(bench.sweep_key) << " noenhanced\n";
  if (!numeric) {
    s << "set xtics (";
    for (std::size_t i = 0; i < bench.points.size(); ++i) {
      s << (i ? ", " : "") << gnuplot_quoted(bench.points[i].value) << ' ' << i;
    }
    s << ") noenhanced\nset xrange [-0.3:" << bench.points.size() - 0.7 << "]\n";
  } else {
    // The data's own range (gnuplot would widen it to whole tics), with a margin for the dodge.
    s << "set autoscale xfix\nset offsets graph 0.04, graph 0.04, 0, 0\n";
  }
  // Planners with equal values would hide one another: each is moved a little sideways (at most
  // 1% of the x range each side), with its own point and dash types.
  double lowest = 0.0, highest = static_cast<double>(bench.points.size()) - 1.0;
  if (numeric) {
    lowest = highest = number_of(bench.points.front());
    for (const BenchPointData& point : bench.points) {
      lowest = std::min(lowest, number_of(point));
      highest = std::max(highest, number_of(point));
    }
  }
  const double spread = labels.size() > 1 ? 0.02 * std::max(highest - lowest, 1e-9) : 0.0;
  const auto dodge = [&](std::size_t l) {
    return labels.size() > 1 ? spread * (static_cast<double>(l) / (labels.size() - 1) - 0.5) : 0.0;
  };
  for (std::size_t l = 0; l < labels.size(); ++l) {
    s << "$p" << l << " << EOD\n";
    for (std::size_t i = 0; i < bench.points.size(); ++i) {
      for (const BenchPlanner& p : bench.points[i].planners) {
        if (p.label != labels[l]) continue;
        s << (numeric ? number_of(bench.points[i]) : static_cast<double>(i)) + dodge(l);
        s << ' ' << p.success_fraction << ' ' << p.ci_low << ' ' << p.ci_high << '\n';
      }
    }
    s << "EOD\n";
  }
  s << "set style fill transparent solid 0.15 noborder\nplot ";
  for (std::size_t l = 0; l < labels.size(); ++l) {
    s << (l ? ", " : "") << "$p" << l << " using 1:3:4 with filledcurves lc " << l + 1
      << " notitle, $p" << l << " using 1:2 with linespoints lw 2 pt " << 5 + 2 * (l % 4)
      << " ps 1.2 dt " << l % 5 + 1 << " lc " << l + 1 << " title " << gnuplot_quoted(labels[l]);
  }
  s << '\n';
  return s.str();
}

std::string decision_script(const BenchData& bench) {
  std::ostringstream s;
  s.precision(10);
  const std::vector<std::string> labels = labels_of(bench);
  std::string what = "Decision time per episode";
  if (!bench.sweep_key.empty()) what += " (all values of " + bench.sweep_key + ")";
  s << "set title " << gnuplot_quoted(title_of(bench, what)) << " noenhanced\n"
    << "set ylabel 'mean decision time of an episode (us)'\nset logscale y\nset grid ytics\n"
    << "set xlabel 'planner (box: quartiles; whiskers: to 1.5 x the interquartile range; "
       "points: beyond)'\n"
    << "unset key\nset style fill solid 0.4 border -1\nset boxwidth 0.5\n"
    << "set style boxplot outliers pointtype 7\nset pointsize 0.4\n";
  s << "set xtics (";
  for (std::size_t l = 0; l < labels.size(); ++l) {
    s << (l ? ", " : "") << gnuplot_quoted(labels[l]) << ' ' << l;
  }
  s << ") noenhanced\nset xrange [-0.6:" << labels.size() - 0.4 << "]\n";
  for (std::size_t l = 0; l < labels.size(); ++l) {
    s << "$t" << l << " << EOD\n";
    for (const BenchPointData& point : bench.points) {
      for (const BenchPlanner& p : point.planners) {
        if (p.label != labels[l]) continue;
        // Log scale: a time below 1 ns (a hover's) is drawn at 1 ns.
        for (const EpisodeRecord& r : p.runs)
          s << std::max(r.mean_decision_time * 1e6, 1e-3) << '\n';
      }
    }
    s << "EOD\n";
  }
  s << "plot ";
  for (std::size_t l = 0; l < labels.size(); ++l) {
    s << (l ? ", " : "") << "$t" << l << " using (" << l << "):1 with boxplot lc " << l + 1;
  }
  s << '\n';
  return s.str();
}

}  // namespace

std::vector<std::string> write_bench_plots(const BenchData& bench, const BenchPlotParams& params) {
  std::vector<std::string> written;
  const std::pair<const char*, std::string> plots[] = {{kSuccessPlot, success_script(bench)},
                                                       {kDecisionTimePlot, decision_script(bench)}};
  for (const auto& [name, script] : plots) {
    for (const char* extension : {".png", ".svg"}) {
      const std::string file = std::string(name) + extension;
      plot_file(bench.dir / file, script, params.width, params.height);
      written.push_back(file);
    }
  }
  return written;
}

}  // namespace quadplan
