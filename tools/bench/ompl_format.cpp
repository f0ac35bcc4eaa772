#include "tools/bench/ompl_format.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>

#include "agents/config_node.hpp"
#include "agents/environment.hpp"
#include "tools/runs/run_folder.hpp"
#include "tools/runs/run_folder_input.hpp"

namespace quadplan {
namespace fs = std::filesystem;

namespace {

// Log tokens the EBNF leaves undefined are "strings without whitespace characters".
std::string token(const std::string& text) {
  std::string out;
  for (const unsigned char c : text) out.push_back(std::isspace(c) ? '_' : static_cast<char>(c));
  return out.empty() ? "-" : out;
}

// The shortest text that reads back as the same double: the databases keep every digit.
std::string number_text(double v) {
  char text[32];
  return std::string(text, std::to_chars(text, text + sizeof text, v).ptr);
}

std::string record_text(const BenchData& bench, const char* key, const std::string& fallback) {
  const auto it = bench.record.find(key);
  return it != bench.record.end() && it->is_string() ? it->get<std::string>() : fallback;
}

std::string file_text(const fs::path& file) {
  constexpr std::uintmax_t kMaxText = 16u << 20;  // bytes: scenario.yaml's limit
  return read_input_file(file.parent_path(), file.filename(), kMaxText, "a run's scenario");
}

// The point's scenario as its planners flew it, with its compare list in place of the first
// planner's section, after comments saying what each run property means.
std::string setup_text(const BenchPointData& point) {
  const fs::path file = point.planners.front().run_dir / run_folder::kScenarioFile;
  YAML::Node scenario;
  try {
    scenario = YAML::Load(file_text(file));
  } catch (const YAML::Exception& e) {
    throw InputError(file.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!scenario.IsMap()) throw InputError(file.string() + ": expected a map (a scenario)");
  scenario.remove("planner");
  YAML::Node compare(YAML::NodeType::Sequence);
  for (const BenchPlanner& p : point.planners) {
    YAML::Node section = YAML::Load(p.parameters.is_object() ? p.parameters.dump() : "{}");
    section["label"] = p.label;
    compare.push_back(section);
  }
  scenario["compare"] = compare;
  YAML::Emitter out;
  out << scenario;
  std::string text = "# quadplan: each run is one episode. Its properties:\n";
  for (const RunColumn& c : run_columns()) {
    text += std::string("#   ") + c.name + ": " + c.doc + "\n";
  }
  return text + out.c_str() + "\n";
}

// The swept value as an experiment property of this point; none without a sweep.
std::vector<ompl::Property> properties_of(const BenchData& bench, const BenchPointData& point) {
  if (bench.sweep_key.empty()) return {};
  double number = 0.0;
  const char* begin = point.value.data();
  const char* end = begin + point.value.size();
  const auto [stop, error] = std::from_chars(begin, end, number);
  const bool numeric = error == std::errc() && stop == end && std::isfinite(number);
  // OMPL's reader splits the line at " = ": the value must not hold one.
  std::string value = point.value;
  for (std::size_t at; (at = value.find(" = ")) != std::string::npos;) value.replace(at, 3, "=");
  return {{ompl::property_name(bench.sweep_key), numeric ? "REAL" : "TEXT", value}};
}

std::vector<std::string> run_values(const EpisodeRecord& r) {
  int outcome = -1;
  for (std::size_t i = 0; i < std::size(kEndOutcomes); ++i) {
    if (r.outcome == outcome_name(kEndOutcomes[i])) outcome = static_cast<int>(i);
  }
  return {r.success() ? "1" : "0",          number_text(r.planning_time),
          std::to_string(outcome),          std::to_string(r.steps),
          number_text(r.path_length),       number_text(r.min_clearance),
          number_text(r.episode_return),    number_text(r.mean_decision_time),
          number_text(r.max_decision_time), std::to_string(r.index)};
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
      {"solved", "BOOLEAN", "1 when it reached the goal"},
      {"time", "REAL", "its planning time, the sum of its decision times (s)"},
      {"outcome", "ENUM", "how it ended (the outcome enum)"},
      {"steps", "INTEGER", "decisions taken"},
      {"path length", "REAL", "the distance flown (m)"},
      {"min clearance", "REAL", "the least distance to a sphere over every physics step (m)"},
      {"return", "REAL", "the sum of its rewards"},
      {"mean decision time", "REAL", "its decision times' mean (s)"},
      {"max decision time", "REAL", "its longest decision (s)"},
      {"episode", "INTEGER", "its index in the scenario (its seed derives from it)"}};
  return columns;
}

BenchData read_results_folder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir.string() + ": no such folder (a quadplan run or bench folder)");
  }
  return is_bench_folder(dir) ? read_bench(dir) : read_run_as_bench(dir);
}

namespace ompl {

std::string property_name(const std::string& key) {
  std::string name;
  for (const unsigned char c : key) name.push_back(std::isalnum(c) ? static_cast<char>(c) : '_');
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) name.insert(0, "_");
  return name;
}

std::string column_name(const RunColumn& c) {
  std::string name = c.name;
  for (char& ch : name) {
    if (ch == ' ') ch = '_';
  }
  return name;
}

std::vector<std::string> outcome_enum() {
  std::vector<std::string> names = {"outcome"};
  for (const Outcome o : kEndOutcomes) names.emplace_back(outcome_name(o));
  return names;
}

std::string settings_text(const PlannerRuns& planner) {
  std::string text;
  for (const auto& [name, value] : planner.settings) text += name + " = " + value + "\n;";
  return text;
}

Experiment experiment_of(const BenchData& bench, const BenchPointData& point) {
  Experiment x;
  x.version = token(record_text(bench, "quadplan_version", "unknown") + "-" +
                    record_text(bench, "git_revision", "unknown"));
  x.name = token(bench.scenario);
  x.properties = properties_of(bench, point);
  x.hostname = token(record_text(bench, "hostname", "unknown"));
  x.date = token(record_text(bench, "date", "unknown"));
  x.setup = setup_text(point);
  std::string cpu = record_text(bench, "cpu", "unknown");
  const auto cores = bench.record.find("cores");
  if (cores != bench.record.end() && cores->is_number_integer()) {
    cpu += ", " + std::to_string(cores->get<long long>()) + " cores";
  }
  x.cpuinfo = cpu + "\n";
  x.seed = std::to_string(bench.seed);
  x.time_limit = number_text(bench.time_limit);
  x.memory_limit = "0";
  x.run_count = std::to_string(point.planners.front().episodes);
  double total = 0.0;
  for (const BenchPlanner& p : point.planners) total += p.wall_time;
  x.total_time = number_text(total);
  for (const BenchPlanner& p : point.planners) {
    PlannerRuns planner;
    planner.name = token(p.label);
    planner.settings.emplace_back("kind", token(p.kind));
    if (p.parameters.is_object()) {
      for (const auto& [key, value] : p.parameters.items()) {
        if (key == "label" || key == "kind") continue;
        planner.settings.emplace_back(
            token(key), token(value.is_string() ? value.get<std::string>() : value.dump()));
      }
    }
    for (const EpisodeRecord& r : p.runs) planner.runs.push_back(run_values(r));
    x.planners.push_back(std::move(planner));
  }
  return x;
}

std::string log_text(const Experiment& x) {
  std::ostringstream log;
  log << "quadplan version " << x.version << '\n' << "Experiment " << x.name << '\n';
  if (!x.properties.empty()) {
    log << x.properties.size() << " experiment properties\n";
    for (const Property& p : x.properties)
      log << p.name << ' ' << p.type << " = " << p.value << '\n';
  }
  log << "Running on " << x.hostname << '\n'
      << "Starting at " << x.date << '\n'
      << "<<<|\n"
      << x.setup << "|>>>\n"
      << "<<<|\n"
      << x.cpuinfo << "|>>>\n"
      << x.seed << " is the random seed\n"
      << x.time_limit << " seconds per run\n"
      << x.memory_limit << " MB per run\n"
      << x.run_count << " runs per planner\n"
      << x.total_time << " seconds spent to collect the data\n"
      << "1 enum type\n";
  const std::vector<std::string> outcomes = outcome_enum();
  for (std::size_t i = 0; i < outcomes.size(); ++i) log << (i ? "|" : "") << outcomes[i];
  log << '\n' << x.planners.size() << " planners\n";
  for (const PlannerRuns& p : x.planners) {
    log << p.name << '\n' << p.settings.size() << " common properties\n";
    for (const auto& [name, value] : p.settings) log << name << " = " << value << '\n';
    log << run_columns().size() << " properties for each run\n";
    for (const RunColumn& c : run_columns()) log << c.name << ' ' << c.type << '\n';
    log << p.runs.size() << " runs\n";
    for (const std::vector<std::string>& run : p.runs) {
      for (const std::string& v : run) log << v << "; ";
      log << '\n';
    }
    log << ".\n";
  }
  return log.str();
}

}  // namespace ompl

}  // namespace quadplan
