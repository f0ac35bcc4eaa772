// What counts as a failure (--failure) and how far an episode stayed from one (robustness).
#include <algorithm>
#include <limits>
#include <sstream>

#include "tools/stress/stress.hpp"

namespace quadplan {
namespace {

// The margin of `p` to the box the vehicle's centre must stay in.
double bounds_margin(const Bounds& bounds, double radius, const Eigen::Vector3d& p) {
  const Eigen::Array3d low = p.array() - radius - bounds.min.array();
  const Eigen::Array3d high = bounds.max.array() - (p.array() + radius);
  return std::min(low.minCoeff(), high.minCoeff());
}

}  // namespace

bool FailureKinds::contains(Outcome outcome) const {
  // A planner that broke (Outcome::kPlannerError) failed whatever the kinds asked for.
  return outcome == Outcome::kPlannerError || (collision && outcome == Outcome::kCollision) ||
         (out_of_bounds && outcome == Outcome::kOutOfBounds) ||
         (time_limit && outcome == Outcome::kTimeLimit);
}

std::string FailureKinds::text() const {
  std::string text;
  const auto add = [&](bool on, const char* name) {
    if (!on) return;
    if (!text.empty()) text += ",";
    text += name;
  };
  add(collision, "collision");
  add(out_of_bounds, "out_of_bounds");
  add(time_limit, "time_limit");
  return text;
}

FailureKinds parse_failure_kinds(const std::string& text) {
  FailureKinds kinds{false, false, false};
  std::stringstream in(text);
  std::string item;
  bool any = false;
  while (std::getline(in, item, ',')) {
    bool* flag = item == "collision"       ? &kinds.collision
                 : item == "out_of_bounds" ? &kinds.out_of_bounds
                 : item == "time_limit"    ? &kinds.time_limit
                                           : nullptr;
    if (flag == nullptr) {
      throw InputError("--failure " + text + ": unknown failure kind '" + printable(item) +
                       "' (known: collision, out_of_bounds, time_limit)");
    }
    *flag = true;
    any = true;
  }
  if (!any)
    throw InputError("--failure: give at least one of collision, out_of_bounds, time_limit");
  return kinds;
}

double robustness(const Scenario& scenario, const EpisodeResult& episode,
                  const FailureKinds& failure) {
  double margin = std::numeric_limits<double>::infinity();
  if (failure.collision) margin = std::min(margin, episode.min_clearance);
  if (failure.out_of_bounds) {
    for (const TrajectoryRow& row : episode.trajectory) {
      margin = std::min(
          margin, bounds_margin(scenario.world.bounds, scenario.vehicle.radius, row.position));
    }
  }
  if (failure.time_limit && !episode.trajectory.empty()) {
    const TrajectoryRow& last = episode.trajectory.back();
    if (episode.outcome == Outcome::kReached) {
      const double limit = scenario.task.max_steps / scenario.task.decision_rate;
      const double speed = last.time > 0 ? episode.path_length / last.time : 0.0;
      margin = std::min(margin, (limit - last.time) * speed);
    } else if (episode.outcome == Outcome::kTimeLimit) {
      margin =
          std::min(margin, scenario.task.goal_tolerance - (last.position - episode.goal).norm());
    }
  }
  // The outcome decides; the margins only grade. A failure may end a hair from its line (a
  // collision at clearance 0, a decision before the wall) and a success can graze it.
  const double tiny = 1e-9;
  return failure.contains(episode.outcome) ? std::min(margin, 0.0) : std::max(margin, tiny);
}

}  // namespace quadplan
