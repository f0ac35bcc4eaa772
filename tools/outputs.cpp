#include "tools/outputs.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "agents/config_node.hpp"
#include "planners/registry.hpp"
#include "tools/run_record.hpp"

namespace quadplan {
namespace fs = std::filesystem;
namespace {

std::string trajectory_csv(const EpisodeResult& e) {
  std::ostringstream out;
  out << std::setprecision(9);
  out << "step,time,x,y,z,vx,vy,vz,action,reward,clearance\n";
  for (std::size_t k = 0; k < e.trajectory.size(); ++k) {
    const TrajectoryRow& r = e.trajectory[k];
    out << k << ',' << r.time << ',' << r.position.x() << ',' << r.position.y() << ','
        << r.position.z() << ',' << r.velocity.x() << ',' << r.velocity.y() << ',' << r.velocity.z()
        << ',';
    if (r.action >= 0)
      out << action_name(r.action) << ',' << r.reward << ',' << r.clearance;
    else
      out << ",,";
    out << '\n';
  }
  return out.str();
}

std::string obstacles_csv(const EpisodeResult& e) {
  std::ostringstream out;
  out << std::setprecision(9);
  out << "step,time,obstacle,x,y,z,radius\n";
  const std::size_t n = e.obstacle_radii.size();
  for (std::size_t k = 0; k < e.trajectory.size(); ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d& c = e.obstacle_centers[k * n + i];
      out << k << ',' << e.trajectory[k].time << ',' << i << ',' << c.x() << ',' << c.y() << ','
          << c.z() << ',' << e.obstacle_radii[i] << '\n';
    }
  }
  return out.str();
}

std::string hex(std::uint64_t v) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(v));
  return buffer;
}

}  // namespace

Scenario with_resolved_planners(const Scenario& scenario) {
  Scenario resolved = scenario;
  resolved.planner = ConfigNode::root(resolved_planner_section(scenario.planner), scenario.file);
  for (ConfigNode& section : resolved.compare) {
    section = ConfigNode::root(resolved_planner_section(section), scenario.file);
  }
  return resolved;
}

std::string planner_kind(const Scenario& scenario) {
  if (!scenario.planner || !scenario.planner->yaml()["kind"]) return "uniform";
  return scenario.planner->yaml()["kind"].as<std::string>("?");
}

void write_file(const fs::path& path, const std::string& text) {
  std::FILE* file = std::fopen(path.c_str(), "wbx");
  const auto fail = [&](int error) {
    if (file != nullptr) std::fclose(file);
    std::error_code ignored;
    if (error != EEXIST) fs::remove(path, ignored);
    throw std::runtime_error(path.string() + ": cannot write: " + std::strerror(error));
  };
  if (file == nullptr) fail(errno);
  if (std::fwrite(text.data(), 1, text.size(), file) != text.size() || std::fflush(file) != 0) {
    fail(errno);
  }
  const int closed = std::fclose(file);
  file = nullptr;
  if (closed != 0) fail(errno);
}

std::string json_text(const nlohmann::json& json, int indent) {
  return json.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json to_json(const YAML::Node& node) {
  if (node.IsMap()) {
    nlohmann::json object = nlohmann::json::object();
    for (const auto& item : node) object[item.first.as<std::string>()] = to_json(item.second);
    return object;
  }
  if (node.IsSequence()) {
    nlohmann::json array = nlohmann::json::array();
    for (const auto& item : node) array.push_back(to_json(item));
    return array;
  }
  if (!node.IsScalar()) return nullptr;
  const std::string text = node.Scalar();
  if (text == "true" || text == "false") return text == "true";
  std::istringstream in(text);
  double number;
  if (in >> number && in.eof()) return number;
  return text;
}

nlohmann::json summary_json(const Scenario& scenario, const Summary& s, int threads) {
  return {
      {"scenario", scenario.name},
      {"scenario_file", scenario.file},
      {"planner", planner_kind(scenario)},
      {"planner_config", to_json(resolved_planner_section(scenario.planner))},
      {"seed", scenario.seed},
      {"threads", threads},
      {"episodes", s.episodes},
      {"successes", s.successes},
      {"collisions", s.collisions},
      {"timeouts", s.timeouts},
      {"out_of_bounds", s.out_of_bounds},
      {"success_fraction", s.success_fraction},
      {"success_ci95", {s.success_ci95_low, s.success_ci95_high}},
      {"mean_decision_time_s", s.mean_decision_time_s},
      {"p50_decision_time_s", s.p50_decision_time_s},
      {"p99_decision_time_s", s.p99_decision_time_s},
      {"mean_steps", s.mean_steps},
      {"mean_return", s.mean_return},
      {"mean_path_length_m", s.mean_path_length},
      {"wall_time_s", s.wall_time_s},
  };
}

nlohmann::json episode_json(const EpisodeResult& e) {
  double mean = 0.0, max = 0.0;
  for (double t : e.decision_times_s) {
    mean += t;
    max = std::max(max, t);
  }
  if (!e.decision_times_s.empty()) mean /= e.decision_times_s.size();
  return {
      {"index", e.index},
      {"seed", e.seed},
      {"outcome", outcome_name(e.outcome)},
      {"steps", e.steps},
      {"return", e.episode_return},
      {"path_length", e.path_length},
      {"min_clearance", e.min_clearance},
      {"mean_decision_time_s", mean},
      {"max_decision_time_s", max},
      {"start", {e.start.x(), e.start.y(), e.start.z()}},
      {"goal", {e.goal.x(), e.goal.y(), e.goal.z()}},
      {"trajectory_hash", hex(e.trajectory_hash)},
  };
}

void write_run_contents(const fs::path& folder, const Scenario& scenario,
                        const std::vector<EpisodeResult>& episodes, const Summary& summary,
                        int threads) {
  // Not create_directories: a temporary folder removed on a signal must stay removed.
  fs::create_directory(folder);
  fs::create_directory(folder / "trajectories");
  nlohmann::json summary_file = summary_json(scenario, summary, threads);
  summary_file["record"] = run_record();
  write_file(folder / "summary.json", json_text(summary_file, 2) + "\n");
  std::string lines;
  for (const EpisodeResult& e : episodes) lines += json_text(episode_json(e)) + "\n";
  write_file(folder / "episodes.jsonl", lines);
  for (const EpisodeResult& e : episodes) {
    char name[32];
    std::snprintf(name, sizeof name, "episode-%04d", e.index);
    write_file(folder / "trajectories" / (std::string(name) + ".csv"), trajectory_csv(e));
    write_file(folder / "trajectories" / (std::string(name) + "-obstacles.csv"), obstacles_csv(e));
  }
  write_file(folder / "scenario.yaml", resolved_yaml(with_resolved_planners(scenario)));
}

}  // namespace quadplan
