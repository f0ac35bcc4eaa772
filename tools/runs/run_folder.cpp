// The run folder's names and its writer; the reader is in run_folder_reader.cpp.
#include "tools/runs/run_folder.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "planners/registry.hpp"
#include "tools/runs/outputs.hpp"
#include "tools/runs/run_record.hpp"

namespace quadplan {
namespace fs = std::filesystem;
namespace run_folder {
namespace {

fs::path episode_stem(int index) {
  char group[16], name[32];
  std::snprintf(group, sizeof group, "%04d", index / 1000);
  std::snprintf(name, sizeof name, "episode-%07d", index);
  return fs::path(group) / name;
}

}  // namespace

fs::path trajectory_file(int index) {
  return fs::path(kTrajectoriesFolder) / (episode_stem(index).string() + ".csv");
}

fs::path obstacles_file(int index) {
  return fs::path(kTrajectoriesFolder) / (episode_stem(index).string() + "-obstacles.csv");
}

const char* trajectory_header(ActionSpace actions) {
  return actions == ActionSpace::kContinuous ? kContinuousTrajectoryHeader : kTrajectoryHeader;
}

}  // namespace run_folder

using namespace run_folder;

std::string trajectory_csv(const EpisodeResult& e, ActionSpace actions) {
  std::ostringstream out;
  out << std::setprecision(9);
  out << trajectory_header(actions) << '\n';
  const bool continuous = actions == ActionSpace::kContinuous;
  for (std::size_t k = 0; k < e.trajectory.size(); ++k) {
    const TrajectoryRow& r = e.trajectory[k];
    out << k << ',' << r.time << ',' << r.position.x() << ',' << r.position.y() << ','
        << r.position.z() << ',' << r.velocity.x() << ',' << r.velocity.y() << ',' << r.velocity.z()
        << ',';
    if (k + 1 == e.trajectory.size()) {
      out << (continuous ? ",,,," : ",,");  // the final state: no decision there
    } else {
      if (continuous) {
        for (int a = 0; a < 3; ++a) {
          char text[32];
          *std::to_chars(text, text + sizeof text - 1, r.direction[a]).ptr = '\0';
          out << text << ',';
        }
      } else {
        out << action_name(r.action) << ',';
      }
      out << r.reward << ',' << r.clearance;
    }
    out << '\n';
  }
  return out.str();
}

std::string obstacles_csv(const EpisodeResult& e) {
  std::ostringstream out;
  out << std::setprecision(9);
  out << kObstaclesHeader << '\n';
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
      {"planner_errors", s.planner_errors},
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
  namespace key = episode_key;
  double mean = 0.0, max = 0.0;
  for (double t : e.decision_times_s) {
    mean += t;
    max = std::max(max, t);
  }
  if (!e.decision_times_s.empty()) mean /= e.decision_times_s.size();
  nlohmann::json line = {
      {key::kIndex, e.index},
      {key::kSeed, e.seed},
      {key::kOutcome, outcome_name(e.outcome)},
      {key::kSteps, e.steps},
      {key::kReturn, e.episode_return},
      {key::kPathLength, e.path_length},
      {key::kMinClearance, e.min_clearance},
      {key::kMeanDecisionTime, mean},
      {key::kMaxDecisionTime, max},
      {key::kStart, {e.start.x(), e.start.y(), e.start.z()}},
      {key::kGoal, {e.goal.x(), e.goal.y(), e.goal.z()}},
      {key::kTrajectoryHash, hash_hex(e.trajectory_hash)},
      {key::kDecisionTimes, e.decision_times_s},
  };
  if (e.outcome == Outcome::kPlannerError) line[key::kPlannerError] = e.planner_error;
  return line;
}

}  // namespace quadplan
