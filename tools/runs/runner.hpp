// Runs a scenario's episodes, in parallel if asked, with results identical for any thread count:
// each episode depends only on its own seed.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "agents/environment.hpp"
#include "agents/scenario.hpp"
#include "planners/planner.hpp"
#include "world/obstacles.hpp"

namespace quadplan {

// The vehicle at one decision: the state the planner saw, what it chose and what it got.
struct TrajectoryRow {
  double time = 0.0;  // s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  int action = -1;         // -1 on the final row and with task.actions: continuous
  double reward = 0.0;     // reward of the step that followed
  double clearance = 0.0;  // m at the end of that step; the box's diagonal with no spheres
  // The acceleration direction flown (commanded_direction of the planner's; an action's own
  // direction when discrete); zero on the final row.
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
};

struct EpisodeResult {
  int index = 0;
  std::uint64_t seed = 0;
  Outcome outcome = Outcome::kRunning;
  int steps = 0;
  double episode_return = 0.0;
  double path_length = 0.0;    // m
  double min_clearance = 0.0;  // m, over every physics step; the box's diagonal with no spheres
  std::vector<double> decision_times_s;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  std::vector<TrajectoryRow> trajectory;  // steps + 1 rows
  std::vector<double> obstacle_radii;
  std::vector<Eigen::Vector3d> obstacle_centers;  // (steps + 1) x obstacles, row-major
  std::uint64_t trajectory_hash = 0;              // of the rows and obstacle centres
  std::string planner_error;  // with Outcome::kPlannerError: why, and the planner's last stderr
  bool success() const { return outcome == Outcome::kReached; }
};

struct Summary {
  int episodes = 0;
  int successes = 0;
  int collisions = 0;
  int timeouts = 0;
  int out_of_bounds = 0;
  int planner_errors = 0;  // episodes the planner itself ended (Outcome::kPlannerError)
  double success_fraction = 0.0;
  double success_ci95_low = 0.0;  // Wilson score interval
  double success_ci95_high = 0.0;
  double mean_decision_time_s = 0.0;  // over every decision of every episode
  double p50_decision_time_s = 0.0;
  double p99_decision_time_s = 0.0;
  double mean_steps = 0.0;
  double mean_return = 0.0;
  double mean_path_length = 0.0;  // m
  double wall_time_s = 0.0;
};

struct RunOptions {
  int threads = 1;
  int first_episode = 0;  // the episodes run: [first_episode, end_episode)
  int end_episode = -1;   // -1: the scenario's episodes
  // When set (a signal asked to stop), no new episode starts; those in flight finish.
  const std::atomic<bool>* stop = nullptr;
  // Called from worker threads after each finished episode, with the count done so far.
  std::function<void(int done, int total)> on_episode_done;
  // When set, each worker's planner comes from here instead of the scenario's section (a planner
  // object from Python, say); called once per worker, on the calling thread.
  std::function<std::unique_ptr<Planner>()> planner_factory;
};

// Runs the episodes of the scenario with its planner and hands each to `sink` in index order, one
// call at a time, as soon as it and every episode before it have finished: what is held in
// memory does not grow with the number of episodes. Returns how many were handed over (fewer
// than asked only when stopped). Throws InputError for a bad planner section or an impossible
// layout, before any episode runs. Under mpirun the episodes are spread over the ranks
// (tools/mpi/mpi_runner.hpp) with the same result.
int stream_episodes(const Scenario& scenario, const RunOptions& options,
                    const std::function<void(EpisodeResult&&)>& sink);
// Flies some of a run's episodes in other processes (the MPI ranks of tools/mpi/mpi_runner.cpp).
// For the length of one stream_episodes, they take episodes from `next` (the counter the local
// threads take theirs from) while it is below `end`, and hand each one they finish to `deliver`,
// from a thread of their own.
class EpisodeHelpers {
 public:
  virtual ~EpisodeHelpers() = default;
  virtual void begin(const Scenario& scenario, int threads, std::atomic<int>& next, int end,
                     const std::atomic<bool>* stop,
                     std::function<void(EpisodeResult&&)> deliver) = 0;
  // Waits until every episode they took is delivered, then throws what failed there, if anything.
  virtual void end() = 0;
};
// Registers the helpers every later stream_episodes uses (nullptr: none).
void set_episode_helpers(EpisodeHelpers* helpers);

// Flies episode `index` of the scenario in `env` with `planner`, both built for it, exactly as
// stream_episodes does.
EpisodeResult fly_seeded_episode(const Scenario& scenario, int index, Environment& env,
                                 Planner& planner);

// stream_episodes into a vector.
std::vector<EpisodeResult> run_episodes(const Scenario& scenario, const RunOptions& options);
// Flies `layout` as episode `index` of the scenario (its seed drives the planner) in `env`, which
// `planner` drives: what run_episodes does for each episode once its layout is drawn.
EpisodeResult fly_episode(const Scenario& scenario, int index, const EpisodeLayout& layout,
                          Environment& env, Planner& planner);
// Runs episode `index` alone, exactly as run_episodes would (same seed, same planner state), with
// the planner `planner_factory` makes when given (as RunOptions::planner_factory).
EpisodeResult run_episode(const Scenario& scenario, int index,
                          const std::function<std::unique_ptr<Planner>()>& planner_factory = {});
// Throws std::runtime_error ("internal error: episode 3: trajectory row 12: velocity is not
// finite") if anything the run would write is NaN or infinite. run_one calls it per episode.
void check_finite(const EpisodeResult& episode);
Summary summarize(const std::vector<EpisodeResult>& episodes, double wall_time_s);

// Decision times pooled over any number of episodes in fixed memory, and mergeable: counts in
// logarithmic buckets 1% wide, so a quantile is within 0.5% of the exact one (the DDSketch idea,
// Masson et al. 2019). The run's p50 and p99 come from it.
class DecisionTimeSketch {
 public:
  void add(double seconds);
  void merge(const DecisionTimeSketch& other);
  long long count() const { return count_; }
  double sum() const { return sum_; }
  // The q-quantile (the value of rank ceil(q n) among n, as a sorted list gives), to 0.5%.
  double quantile(double q) const;

 private:
  std::vector<long long> buckets_;  // bucket b holds times in (gamma^(b-1), gamma^b] * kMin
  long long count_ = 0;
  double sum_ = 0.0;
};

// A run's summary built one episode at a time (in any order): what summarize, the streamed run
// folder, resume and merge share.
class SummaryBuilder {
 public:
  void add(const EpisodeResult& episode);  // reads outcome, steps, return, path, decision times
  Summary summary(double wall_time_s) const;

 private:
  Summary sums_;  // counts, and sums where the summary holds means
  DecisionTimeSketch times_;
};

// Decision times as recorded: 4 significant digits (the clock's noise is larger), so the
// episodes file holds what the summary was computed from.
double recorded_time(double seconds);

// FNV-1a over positions rounded to micrometres: a golden value for determinism tests.
std::uint64_t combined_hash(const std::vector<EpisodeResult>& episodes);
// A hash as 16 hex digits, as the run folder and summaries write it.
std::string hash_hex(std::uint64_t hash);

// Wilson score interval of a binomial proportion at 95%.
std::pair<double, double> wilson_interval(int successes, int trials);

}  // namespace quadplan
