#include "tools/runs/runner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "planners/registry.hpp"
#include "world/random.hpp"

namespace quadplan {
namespace {

class Hasher {
 public:
  void add(double x) {
    auto q = static_cast<std::uint64_t>(std::llround(x * 1e6));
    for (int i = 0; i < 8; ++i, q >>= 8) {
      h_ ^= q & 0xff;
      h_ *= 0x100000001b3ULL;
    }
  }
  void add(const Eigen::Vector3d& v) {
    for (int a = 0; a < 3; ++a) add(v[a]);
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

void record(EpisodeResult& r, const Observation& o, const World& world) {
  r.trajectory.push_back({o.time, o.vehicle.position, o.vehicle.velocity, -1, 0.0, 0.0});
  for (const Obstacle& ob : world.obstacles()) r.obstacle_centers.push_back(ob.center);
}

bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

}  // namespace

EpisodeResult fly_episode(const Scenario& scenario, int index, const EpisodeLayout& layout,
                          Environment& env, Planner& planner) {
  using Clock = std::chrono::steady_clock;
  EpisodeResult r;
  r.index = index;
  r.seed = scenario.seed_of_episode(index);
  const Observation* obs = &env.reset(layout);
  r.start = obs->vehicle.position;
  r.goal = obs->goal;
  for (const Obstacle& ob : env.world().obstacles()) r.obstacle_radii.push_back(ob.radius);
  // With no spheres the clearance is infinite; the records say the box's diagonal instead, the
  // farthest any sphere could be (so a finite clearance is never changed), and stay finite.
  const double no_sphere = (scenario.world.bounds.max - scenario.world.bounds.min).norm();
  r.min_clearance = std::min(env.world().clearance(), no_sphere);
  r.trajectory.reserve(scenario.task.max_steps + 1);
  r.decision_times_s.reserve(scenario.task.max_steps);
  r.obstacle_centers.reserve((scenario.task.max_steps + 1) * r.obstacle_radii.size());
  record(r, *obs, env.world());

  bool planner_failed = false;
  try {
    planner.reset(r.seed);
  } catch (const PlannerError& e) {
    planner_failed = true;
    r.planner_error = e.what();
  }
  const bool continuous = scenario.task.actions == ActionSpace::kContinuous;
  while (!planner_failed) {
    const auto begin = Clock::now();
    int action = -1;
    Eigen::Vector3d direction;
    try {
      if (continuous) {
        direction = planner.decide_direction(*obs);
        if (!direction.allFinite()) {
          throw PlannerError("the planner commanded a direction that is not finite (decision " +
                             std::to_string(obs->step) + ")");
        }
        direction = commanded_direction(direction);
      } else {
        action = planner.decide(*obs);
        direction = action_direction(action);
      }
    } catch (const PlannerError& e) {
      // The episode ends where the planner failed: the last row has no action, as at any end.
      planner_failed = true;
      r.planner_error = e.what();
      break;
    }
    r.decision_times_s.push_back(
        recorded_time(std::chrono::duration<double>(Clock::now() - begin).count()));
    const Eigen::Vector3d before = obs->vehicle.position;
    const StepResult step = env.step(direction);
    obs = &env.observation();
    TrajectoryRow& row = r.trajectory.back();
    row.action = action;
    row.direction = direction;
    row.reward = step.reward;
    row.clearance = std::min(step.clearance, no_sphere);
    r.episode_return += step.reward;
    r.path_length += (obs->vehicle.position - before).norm();
    r.min_clearance = std::min({r.min_clearance, step.min_clearance, no_sphere});
    ++r.steps;
    record(r, *obs, env.world());
    if (step.terminated || step.truncated) {
      r.outcome = step.outcome;
      break;
    }
  }

  if (planner_failed) r.outcome = Outcome::kPlannerError;

  Hasher h;
  for (const TrajectoryRow& row : r.trajectory) {
    h.add(row.time);
    h.add(row.position);
    h.add(row.velocity);
    h.add(row.action);
    if (continuous) h.add(row.direction);  // discrete: the action says it (hashes as before)
  }
  for (const Eigen::Vector3d& c : r.obstacle_centers) h.add(c);
  r.trajectory_hash = h.value();
  check_finite(r);
  return r;
}

EpisodeResult fly_seeded_episode(const Scenario& scenario, int index, Environment& env,
                                 Planner& planner) {
  EpisodeLayout layout;
  try {
    layout = make_layout(scenario.world, scenario.vehicle, scenario.seed_of_episode(index));
  } catch (const LayoutError& e) {
    // Past the episodes check_layouts built up front.
    throw InputError(scenario.error_at(
        e.field(), std::string(e.what()) + " (episode " + std::to_string(index) + ")"));
  }
  return fly_episode(scenario, index, layout, env, planner);
}

namespace {

EpisodeHelpers* registered_helpers = nullptr;

}  // namespace

void set_episode_helpers(EpisodeHelpers* helpers) {
  registered_helpers = helpers;
}

void check_finite(const EpisodeResult& r) {
  const auto fail = [&](const std::string& what) {
    throw std::runtime_error("internal error: episode " + std::to_string(r.index) + ": " + what +
                             " is not finite");
  };
  if (!std::isfinite(r.episode_return)) fail("return");
  if (!std::isfinite(r.path_length)) fail("path_length");
  if (!std::isfinite(r.min_clearance)) fail("min_clearance");
  if (!finite(r.start)) fail("start");
  if (!finite(r.goal)) fail("goal");
  for (std::size_t i = 0; i < r.decision_times_s.size(); ++i) {
    if (!std::isfinite(r.decision_times_s[i])) fail("decision " + std::to_string(i) + ": time");
  }
  for (std::size_t k = 0; k < r.trajectory.size(); ++k) {
    const TrajectoryRow& row = r.trajectory[k];
    const std::string at = "trajectory row " + std::to_string(k) + ": ";
    if (!std::isfinite(row.time)) fail(at + "time");
    if (!finite(row.position)) fail(at + "position");
    if (!finite(row.velocity)) fail(at + "velocity");
    if (!std::isfinite(row.reward)) fail(at + "reward");
    if (!std::isfinite(row.clearance)) fail(at + "clearance");
  }
  for (std::size_t i = 0; i < r.obstacle_radii.size(); ++i) {
    if (!std::isfinite(r.obstacle_radii[i])) fail("obstacle " + std::to_string(i) + ": radius");
  }
  const std::size_t n = r.obstacle_radii.size();
  for (std::size_t j = 0; j < r.obstacle_centers.size(); ++j) {
    if (!finite(r.obstacle_centers[j])) {
      fail("obstacle row " + std::to_string(j / n) + ": obstacle " + std::to_string(j % n) +
           ": centre");
    }
  }
}

int stream_episodes(const Scenario& scenario, const RunOptions& options,
                    const std::function<void(EpisodeResult&&)>& sink) {
  check_layouts(scenario);
  const int first = options.first_episode;
  const int end = options.end_episode < 0 ? scenario.episodes : options.end_episode;
  if (first < 0 || end > scenario.episodes || first > end) {
    throw std::logic_error("stream_episodes: episodes [" + std::to_string(first) + ", " +
                           std::to_string(end) + ") outside the scenario's");
  }
  const int count = end - first;
  const int threads = std::max(1, std::min(options.threads, count));
  // Planners are built here, on one thread: reading the section is not thread-safe.
  std::vector<std::unique_ptr<Planner>> planners;
  for (int t = 0; t < threads; ++t) {
    planners.push_back(options.planner_factory
                           ? options.planner_factory()
                           : make_planner(scenario.planner, scenario, threads));  // trees in all
  }
  check_resources(scenario, planners[0]->clearance_source() == ClearanceSource::kMap);

  // Finished episodes wait here until every one before them is handed over.
  std::map<int, EpisodeResult> waiting;
  int next_out = first;
  std::mutex out_mutex;
  std::atomic<int> next{first}, done{0};
  std::exception_ptr failure;
  // Every finished episode, flown here or by a helper, comes through here.
  const auto deliver = [&](EpisodeResult&& result) {
    const int finished = ++done;
    if (options.on_episode_done) options.on_episode_done(finished, count);
    std::lock_guard<std::mutex> lock(out_mutex);
    waiting.emplace(result.index, std::move(result));
    for (auto it = waiting.begin(); it != waiting.end() && it->first == next_out;
         it = waiting.erase(it), ++next_out) {
      sink(std::move(it->second));
    }
  };
  auto work = [&](int t) {
    try {
      Environment env(scenario);
      env.set_clearance_source(planners[t]->clearance_source());
      for (int i = next++; i < end; i = next++) {
        if (options.stop != nullptr && *options.stop) break;
        deliver(fly_seeded_episode(scenario, i, env, *planners[t]));
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(out_mutex);
      if (!failure) failure = std::current_exception();
      next = end;  // stop the other workers
    }
  };
  EpisodeHelpers* helpers = registered_helpers;
  if (helpers != nullptr)
    helpers->begin(scenario, options.threads, next, end, options.stop, deliver);
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) workers.emplace_back(work, t);
  work(0);
  for (auto& w : workers) w.join();
  if (helpers != nullptr) {
    try {
      helpers->end();
    } catch (...) {
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  return next_out - first;
}

std::vector<EpisodeResult> run_episodes(const Scenario& scenario, const RunOptions& options) {
  std::vector<EpisodeResult> results;
  stream_episodes(scenario, options, [&](EpisodeResult&& e) { results.push_back(std::move(e)); });
  return results;
}

EpisodeResult run_episode(const Scenario& scenario, int index,
                          const std::function<std::unique_ptr<Planner>()>& planner_factory) {
  // Episodes 0..index share the layout checks that run_episodes would make.
  Scenario upto = scenario;
  upto.episodes = index + 1;
  check_layouts(upto);
  const std::unique_ptr<Planner> planner =
      planner_factory ? planner_factory() : make_planner(upto.planner, upto);
  check_resources(upto, planner->clearance_source() == ClearanceSource::kMap);
  Environment env(upto);
  env.set_clearance_source(planner->clearance_source());
  return fly_seeded_episode(upto, index, env, *planner);
}

std::pair<double, double> wilson_interval(int successes, int trials) {
  if (trials <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054, n = trials, p = successes / n;
  const double centre = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double half = z / (1 + z * z / n) * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

namespace {

// The sketch's buckets: 1% wide from 1 ns; a time past the last (~10^4 s) counts in it.
constexpr double kSketchMin = 1e-9;    // s
constexpr double kSketchGamma = 1.01;  // each bucket's upper over lower edge
constexpr int kSketchBuckets = 3010;   // gamma^3010 = 1.0e13: up to 10^4 s
const double kLogGamma = std::log(kSketchGamma);

}  // namespace

void DecisionTimeSketch::add(double seconds) {
  if (buckets_.empty()) buckets_.assign(kSketchBuckets, 0);
  const double steps =
      seconds > kSketchMin ? std::ceil(std::log(seconds / kSketchMin) / kLogGamma) : 0;
  ++buckets_[static_cast<std::size_t>(std::min<double>(steps, kSketchBuckets - 1))];
  ++count_;
  sum_ += seconds;
}

void DecisionTimeSketch::merge(const DecisionTimeSketch& other) {
  if (other.buckets_.empty()) return;
  if (buckets_.empty()) buckets_.assign(kSketchBuckets, 0);
  for (int b = 0; b < kSketchBuckets; ++b) buckets_[b] += other.buckets_[b];
  count_ += other.count_;
  sum_ += other.sum_;
}

double DecisionTimeSketch::quantile(double q) const {
  if (count_ == 0) return 0.0;
  // The rank a sorted list of the times gives: ceil(q n), counted from 1.
  const long long rank = std::max<long long>(1, static_cast<long long>(std::ceil(q * count_)));
  long long seen = 0;
  for (int b = 0; b < kSketchBuckets; ++b) {
    seen += buckets_[b];
    if (seen < rank) continue;
    if (b == 0) return kSketchMin;
    // The bucket's value nearest, in ratio, to both its edges.
    return kSketchMin * std::pow(kSketchGamma, b) * 2 / (1 + kSketchGamma);
  }
  return kSketchMin * std::pow(kSketchGamma, kSketchBuckets - 1);
}

void SummaryBuilder::add(const EpisodeResult& e) {
  Summary& s = sums_;
  ++s.episodes;
  s.successes += e.outcome == Outcome::kReached;
  s.collisions += e.outcome == Outcome::kCollision;
  s.timeouts += e.outcome == Outcome::kTimeLimit;
  s.out_of_bounds += e.outcome == Outcome::kOutOfBounds;
  s.planner_errors += e.outcome == Outcome::kPlannerError;
  s.mean_steps += e.steps;
  s.mean_return += e.episode_return;
  s.mean_path_length += e.path_length;
  for (const double t : e.decision_times_s) times_.add(t);
}

Summary SummaryBuilder::summary(double wall_time_s) const {
  Summary s = sums_;
  s.wall_time_s = wall_time_s;
  if (s.episodes > 0) {
    s.success_fraction = static_cast<double>(s.successes) / s.episodes;
    s.mean_steps /= s.episodes;
    s.mean_return /= s.episodes;
    s.mean_path_length /= s.episodes;
  }
  std::tie(s.success_ci95_low, s.success_ci95_high) = wilson_interval(s.successes, s.episodes);
  if (times_.count() > 0) s.mean_decision_time_s = times_.sum() / times_.count();
  s.p50_decision_time_s = times_.quantile(0.5);
  s.p99_decision_time_s = times_.quantile(0.99);
  return s;
}

Summary summarize(const std::vector<EpisodeResult>& episodes, double wall_time_s) {
  SummaryBuilder builder;
  for (const EpisodeResult& e : episodes) builder.add(e);
  return builder.summary(wall_time_s);
}

double recorded_time(double seconds) {
  if (!(seconds > 0) || !std::isfinite(seconds)) return seconds;
  const double scale = std::pow(10.0, 3 - std::floor(std::log10(seconds)));
  return std::round(seconds * scale) / scale;
}

std::string hash_hex(std::uint64_t hash) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(hash));
  return buffer;
}

std::uint64_t combined_hash(const std::vector<EpisodeResult>& episodes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const EpisodeResult& e : episodes) h = mix64(h ^ e.trajectory_hash);
  return h;
}

}  // namespace quadplan
