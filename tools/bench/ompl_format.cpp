#include "tools/bench/ompl_format.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "agents/config_node.hpp"
#include "tools/runs/run_folder.hpp"
#include "tools/runs/run_folder_input.hpp"

namespace quadplan {
namespace fs = std::filesystem;

namespace ompl {

const char* const kOutcomes[4] = {"reached", "collision", "out_of_bounds", "time_limit"};

int outcome_index(const std::string& outcome) {
  for (int i = 0; i < 4; ++i) {
    if (outcome == kOutcomes[i]) return i;
  }
  return -1;  // read_episode_records accepts only those four
}

std::string file_text(const fs::path& file) {
  constexpr std::uintmax_t kMaxText = 16u << 20;  // bytes: scenario.yaml's limit
  return read_input_file(file.parent_path(), file.filename(), kMaxText, "a run's scenario");
}

std::string experiment_name(const BenchData& bench, const BenchPointData& point) {
  return point.folder.empty() ? bench.scenario : bench.scenario + " " + point.folder;
}

std::string record_text(const BenchData& bench, const char* key, const std::string& fallback) {
  const auto it = bench.record.find(key);
  return it != bench.record.end() && it->is_string() ? it->get<std::string>() : fallback;
}

std::string version_of(const BenchData& bench) {
  return record_text(bench, "quadplan_version", "unknown") + "-" +
         record_text(bench, "git_revision", "unknown");
}

std::string cpuinfo_of(const BenchData& bench) {
  std::string cpu = record_text(bench, "cpu", "unknown");
  const auto cores = bench.record.find("cores");
  if (cores != bench.record.end() && cores->is_number_integer()) {
    cpu += ", " + std::to_string(cores->get<long long>()) + " cores";
  }
  return cpu;
}

double total_time(const BenchPointData& point) {
  double total = 0.0;
  for (const BenchPlanner& p : point.planners) total += p.wall_time;
  return total;
}

// The planner's resolved parameters, one "name = value" each (OMPL's common properties).
std::vector<std::pair<std::string, std::string>> settings_of(const BenchPlanner& p) {
  std::vector<std::pair<std::string, std::string>> settings = {{"kind", p.kind}};
  if (p.parameters.is_object()) {
    for (const auto& [key, value] : p.parameters.items()) {
      if (key == "label" || key == "kind") continue;
      settings.emplace_back(key, value.is_string() ? value.get<std::string>() : value.dump());
    }
  }
  return settings;
}

std::string settings_text(const BenchPlanner& p) {
  nlohmann::json json = p.parameters.is_object() ? p.parameters : nlohmann::json::object();
  json["kind"] = p.kind;
  return json.dump();
}

// One row's values as text, in run_columns() order; "" for none.
std::vector<std::string> run_values(const EpisodeRecord& r) {
  auto real = [](double v) {
    char text[40];
    std::snprintf(text, sizeof text, "%.9g", v);
    return std::string(text);
  };
  return {
      r.success() ? "1" : "0", real(r.mean_decision_time), std::to_string(outcome_index(r.outcome)),
      std::to_string(r.steps), real(r.path_length),        real(r.min_clearance),
      real(r.episode_return),  real(r.max_decision_time),  std::to_string(r.index)};
}

std::string column_name(const RunColumn& c) {
  std::string name = c.name;
  for (char& ch : name) {
    if (ch == ' ') ch = '_';
  }
  return name;
}

}  // namespace ompl

using namespace ompl;

namespace {

// Log tokens the EBNF leaves undefined are "strings without whitespace characters".
std::string token(const std::string& text) {
  std::string out;
  for (const unsigned char c : text) out.push_back(std::isspace(c) ? '_' : static_cast<char>(c));
  return out.empty() ? "-" : out;
}

// ---- reading a run folder as a one-planner bench ---------------------------------------------

[[noreturn]] void bad(const fs::path& file, const std::string& what) {
  throw InputError(file.string() + ": " + what);
}

BenchData read_run_as_bench(const fs::path& given) {
  BenchData bench;
  bench.dir = fs::absolute(given).lexically_normal();
  const fs::path file = bench.dir / run_folder::kSummaryFile;
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(file, ec))) {
    bad(file, "missing (neither a run folder nor a bench folder: no summary.json, no bench.json)");
  }
  // Every field checked (tools/runs/run_folder_input.hpp): "FILE: field: what is wrong".
  const SummaryFile summary = read_summary_file(bench.dir);
  const Scenario scenario = load_run_scenario(bench.dir);
  if (summary.episodes != scenario.episodes) {
    bad(file, "episodes: " + std::to_string(summary.episodes) + ", but scenario.yaml has " +
                  std::to_string(scenario.episodes));
  }
  bench.scenario = scenario.name;
  bench.scenario_file = summary.scenario_file;
  bench.seed = scenario.seed;
  bench.episodes = scenario.episodes;
  bench.time_limit = scenario.task.max_steps / scenario.task.decision_rate;
  bench.record = summary.record;
  BenchPlanner p;
  p.kind = summary.planner;
  p.parameters = summary.planner_config;
  p.label = p.parameters.contains("label") && p.parameters["label"].is_string()
                ? p.parameters["label"].get<std::string>()
                : p.kind;
  p.episodes = scenario.episodes;
  p.wall_time = summary.wall_time_s;
  p.ci_low = summary.ci_low;
  p.ci_high = summary.ci_high;
  p.run_dir = bench.dir;
  p.runs = read_episode_records(bench.dir / run_folder::kEpisodesFile, scenario.episodes);
  for (const EpisodeRecord& r : p.runs) p.successes += r.success();
  p.success_fraction = static_cast<double>(p.successes) / p.episodes;
  double decision = 0.0;
  for (const EpisodeRecord& r : p.runs) decision += r.mean_decision_time;
  p.mean_decision_time = decision / p.episodes;  // per episode: the decision count is not kept
  bench.points.push_back({"", "", {p}});
  return bench;
}

}  // namespace

const std::vector<RunColumn>& run_columns() {
  static const std::vector<RunColumn> columns = {
      {"solved", "BOOLEAN"},   {"time", "REAL"},
      {"outcome", "INTEGER"},  {"steps", "INTEGER"},
      {"path length", "REAL"}, {"min clearance", "REAL"},
      {"return", "REAL"},      {"max decision time", "REAL"},
      {"episode", "INTEGER"}};
  return columns;
}

BenchData read_results_folder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir.string() + ": no such folder (a quadplan run or bench folder)");
  }
  return is_bench_folder(dir) ? read_bench(dir) : read_run_as_bench(dir);
}

std::string ompl_log(const BenchData& bench, const BenchPointData& point) {
  std::ostringstream log;
  log.precision(9);
  log << "quadplan version " << token(version_of(bench)) << '\n'
      << "Experiment " << token(experiment_name(bench, point)) << '\n';
  // The swept value, when a number, as an experiment property.
  char* end = nullptr;
  const double value = std::strtod(point.value.c_str(), &end);
  if (!point.value.empty() && *end == '\0' && std::isfinite(value)) {
    log << "1 experiment properties\n" << token(bench.sweep_key) << " REAL=" << value << '\n';
  }
  log << "Running on " << token(record_text(bench, "hostname", "unknown")) << '\n'
      << "Starting at " << token(record_text(bench, "date", "unknown")) << '\n'
      << "<<<|\n"
      << file_text(point.planners.front().run_dir / run_folder::kScenarioFile);
  if (log.str().back() != '\n') log << '\n';
  log << "|>>>\n<<<|\n"
      << cpuinfo_of(bench) << "\n|>>>\n"
      << bench.seed << " is the random seed\n"
      << bench.time_limit << " seconds per run\n"
      << 0.0 << " MB per run\n"
      << point.planners.front().episodes << " runs per planner\n"
      << total_time(point) << " seconds spent to collect the data\n"
      << "1 enum type\noutcome";
  for (const char* o : kOutcomes) log << '|' << o;
  log << '\n' << point.planners.size() << " planners\n";
  for (const BenchPlanner& p : point.planners) {
    const auto settings = settings_of(p);
    log << token(p.label) << '\n' << settings.size() << " common properties\n";
    for (const auto& [name, value] : settings) log << name << " = " << token(value) << '\n';
    log << run_columns().size() << " properties for each run\n";
    for (const RunColumn& c : run_columns()) log << c.name << ' ' << c.type << '\n';
    log << p.runs.size() << " runs\n";
    for (const EpisodeRecord& r : p.runs) {
      for (const std::string& v : run_values(r)) log << v << "; ";
      log << '\n';
    }
    log << ".\n";
  }
  return log.str();
}

}  // namespace quadplan
