// quadplan stress: searching for the episodes where a planner fails. An episode is a pure
// function of its draws (world/variates.hpp), and each draw's uniform u is Phi(x) of a standard
// normal x under the scenario's own sampler (the prior). A method (tools/stress/stress_methods.cpp)
// flies batches of episodes from proposals over x, one Gaussian per draw site, scores each by its
// robustness (how far it stayed from failing) and estimates P(failure) under the prior.
#pragma once

#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "agents/config_node.hpp"
#include "agents/fields.hpp"
#include "agents/scenario.hpp"
#include "tools/runs/runner.hpp"
#include "world/obstacles.hpp"
#include "world/variates.hpp"

namespace quadplan {

// The outcomes that count as failures; Outcome::kPlannerError (the planner broke) always does.
struct FailureKinds {
  bool collision = true;
  bool out_of_bounds = true;
  bool time_limit = false;

  bool contains(Outcome outcome) const;
  std::string text() const;  // "collision,out_of_bounds"
};
// "collision,out_of_bounds[,time_limit]" in any order; throws InputError naming --failure.
FailureKinds parse_failure_kinds(const std::string& text);

// How far an episode stayed from failing, in metres: the smallest over the episode of the
// clearance to the nearest sphere surface (collision), the margin to the bounds at each decision
// (out_of_bounds) and, for time_limit, the distance the vehicle could still have flown at its
// mean speed when it reached the goal (minus the distance it still had to go when it did not);
// only the kinds counted as failures take part. <= 0 exactly when the outcome is a failure.
double robustness(const Scenario& scenario, const EpisodeResult& episode,
                  const FailureKinds& failure);

// One site's proposal: x ~ N(mean, sd^2). The prior is N(0, 1).
struct SiteGaussian {
  double mean = 0.0;
  double sd = 1.0;
  bool is_prior() const { return mean == 0.0 && sd == 1.0; }
};

// The random spheres are exchangeable: a failure needs *a* sphere in the way, not sphere 13. So
// the culprit tilt is a mixture: one random sphere, chosen uniformly per episode, draws every
// quantity from `by_quantity`; the others keep the prior.
struct CulpritTilt {
  int slots = 0;  // random spheres (world.obstacles.count); 0: no culprit tilt
  std::vector<SiteGaussian> by_quantity =
      std::vector<SiteGaussian>(static_cast<std::size_t>(DrawQuantity::kCount));

  bool active() const;
};

// Independent Gaussians by draw site (DrawSite::key()), a site not listed keeping the prior, and
// the culprit tilt over the random spheres' draws (which then ignore `sites`).
struct Proposal {
  std::unordered_map<std::uint64_t, SiteGaussian> sites;
  std::unordered_map<std::uint64_t, std::string> names;  // of the listed sites, for reports
  CulpritTilt culprit;
  // The defensive mixture (Hesterberg 1995): this fraction of episodes is drawn from the prior,
  // which bounds every likelihood ratio by 1 / defensive (finite variance however narrow a
  // Gaussian gets: a Gaussian narrower than sd 0.71 alone gives weights of infinite variance).
  double defensive = 0.0;
  // An explicit point of the search space (subset simulation's Markov chains): the first draw of
  // each site listed takes this x. A refused placement's later tries and the sites not listed
  // come from the episode seed's stream (as `sites` tilts them). A point is not a density: its
  // sites add nothing to log_weight (a method that flies points does not weight them).
  std::unordered_map<std::uint64_t, double> point;
  // The random walks' noise (adaptive stress testing's seed actions): per decision interval k,
  // a seed; random walk w (in layout order) draws interval k's noise from the stream
  // Rng::key(noise_seeds[k], w) (RandomWalkMotion::noise_seeds). Not a density either: any
  // stream's normals are the prior's.
  std::vector<std::uint64_t> noise_seeds;
  // >= 0: the layout is drawn with this episode's seed, whichever episode is flown (adaptive
  // stress testing flies one layout under many noises).
  int layout_episode = -1;

  const SiteGaussian& at(std::uint64_t site) const;
};

// One draw of an episode: its site and its standard-normal value.
struct SiteDraw {
  DrawSite site;
  double x = 0.0;      // the accepted placement try's (what the layout holds)
  double first = 0.0;  // the first try's: with the seed's stream for the rest, the episode's point
};

// The prior's log density of the draws, sum of log N(x; 0, 1).
double prior_log_density(const std::vector<SiteDraw>& draws);

// An episode's draws from a proposal. Each site's standard normal z comes from the episode seed's
// stream (Phi^-1 of a uniform, or a direction's Box-Muller normal) and, where the proposal tilts
// the site, becomes x = mean + sd * z (common random numbers: under the prior the episode is
// exactly `quadplan run`'s). log_weight() is the log likelihood
// ratio prior / proposal of all draws made (the mixtures summed over: which sphere could have
// been the culprit, and the prior's defensive share).
class ProposalVariates final : public Variates {
 public:
  ProposalVariates(std::uint64_t episode_seed, const Proposal& proposal);
  // x = Phi^-1(u) of the site's uniform, tilted.
  double uniform(const DrawSite& site) override;
  // x = the seeded stream's Box-Muller normal, tilted: a direction's normals are its x.
  double normal(const DrawSite& site) override;

  double log_weight() const;
  // One per site drawn: a refused placement try's draws are replaced by the next try's.
  std::vector<SiteDraw>& draws() { return draws_; }

 private:
  SeededVariates seeded_;
  const Proposal& proposal_;
  // The site's x from its standard normal z, with the weight and the record kept.
  double tilted(const DrawSite& site, double z);

  bool from_prior_ = false;                // a defensive episode: every draw untilted
  int culprit_ = -1;                       // the random sphere the culprit tilt draws this episode
  double sites_log_ratio_ = 0.0;           // log tilt / prior of the per-site tilted draws
  std::vector<double> culprit_log_ratio_;  // per random sphere: log tilt / prior of its draws
  std::vector<SiteDraw> draws_;  // the last (accepted) draw of each site, in first-drawn order
};

// One episode flown by the search.
struct StressEpisode {
  int index = 0;  // its seed is scenario.seed_of_episode(index)
  Outcome outcome = Outcome::kRunning;
  double robustness = 0.0;  // m; <= 0 exactly for a failure
  double log_weight = 0.0;  // log prior / proposal of its draws; 0 under the prior
  // The prior's log density of all its draws: the layout's (prior_log_density) and the random
  // walks' noise (World::noise_log_density).
  double log_likelihood = 0.0;
  double noise_log_likelihood = 0.0;  // the random walks' part of it
  bool failed = false;
  bool layout_refused = false;  // the proposal's draws gave no layout (placement gave up)
  int steps = 0;                // decisions flown
  std::uint64_t trajectory_hash = 0;
  int obstacles = 0;
  std::vector<SiteDraw> draws;
  int culprit = -1;  // the random sphere nearest the vehicle when it came closest to one; -1: none
  std::optional<EpisodeLayout> layout;  // kept for failures only
  // The directions flown (an action's own when discrete), decision by decision: failures only.
  std::vector<Eigen::Vector3d> directions;
};

// An estimate of P(failure) under the scenario's prior.
struct FailureEstimate {
  double estimate = 0.0;
  double ci_low = 0.0;  // 95% interval
  double ci_high = 1.0;
  std::string estimator = "monte_carlo";  // or importance_sampling
  int episodes = 0;                       // the estimate is over
  int failures = 0;  // among those episodes; none: ci_high is Monte Carlo's bound at the budget
  nlohmann::json details = nlohmann::json::object();  // the method's extras
};

// What a method may do with the simulation budget.
class StressSearch {
 public:
  virtual ~StressSearch() = default;
  virtual int remaining() const = 0;       // episodes of the budget not flown yet
  virtual int random_spheres() const = 0;  // world.obstacles.count, the culprit tilt's slots
  virtual std::uint64_t seed() const = 0;  // the scenario's, for a method's own random numbers
  virtual int decisions() const = 0;       // task.max_steps: an episode's decision intervals
  // Flies the next `count` (at most remaining()) episodes from `proposal`, in parallel, with the
  // same result for any thread count; appends a row to the progress table.
  virtual std::vector<StressEpisode> fly(int count, const Proposal& proposal) = 0;
  // The same with one proposal per episode (as many episodes as proposals, up to remaining()).
  virtual std::vector<StressEpisode> fly_each(const std::vector<Proposal>& proposals) = 0;
  // The elite threshold of the batch flown last (m), for the progress table.
  virtual void note_level(double level) = 0;
};

class StressMethod {
 public:
  virtual ~StressMethod() = default;
  virtual FailureEstimate search(StressSearch& search) = 0;
  // Whether the failure of the highest log_likelihood is kept besides the most severe (a method
  // that searches for likely failures, as ast does).
  virtual bool keeps_most_likely() const { return false; }
};

// A method's row: its name, doc and declared parameters (agents/fields.hpp), as planners have.
// Adding a method: its row function in tools/stress/stress_methods.cpp and one line in its table.
struct StressMethodKind {
  std::string name;
  std::string doc;  // one line
  std::function<std::unique_ptr<StressMethod>(const ConfigNode& params)> make;
  std::function<YAML::Node(const ConfigNode& params)> resolve;  // every parameter at its value
  std::function<std::vector<FieldDoc>()> parameters;
};
const std::vector<StressMethodKind>& stress_methods();
// The row named `name`; InputError naming --method otherwise.
const StressMethodKind& stress_method(const std::string& name);
// The --param key=value texts as a parameter section (values read as YAML scalars); messages
// about a value name its --param.
ConfigNode method_params(const std::vector<std::string>& params);

// The smallest robustness first, then the index: the order failures are kept in.
bool more_severe(const StressEpisode& a, const StressEpisode& b);

struct StressOptions {
  int episodes = 1000;  // the simulation budget, shrinking not included
  int threads = 1;
  FailureKinds failure;
  int keep = 20;  // the most severe distinct failures kept (with their layouts)
  std::function<void(int done, int total)> on_episode_done;  // from worker threads
  // When set, each worker's planner comes from here instead of the scenario's section (a planner
  // object from Python); called once per worker, on the calling thread. Not under mpirun.
  std::function<std::unique_ptr<Planner>()> planner_factory;
};

struct ProgressRow {
  int episodes = 0;              // flown so far
  int failures = 0;              // found so far
  double best_robustness = 0.0;  // m, the smallest so far
  double level = 0.0;            // m, the method's elite threshold for this batch (NaN: none)
};

struct StressResult {
  FailureEstimate estimate;
  int episodes_simulated = 0;
  long long decisions = 0;            // over every episode flown: the work, whatever its length
  int failures_found = 0;             // episodes of the failure kinds among those flown
  int distinct_failures = 0;          // of those, with distinct trajectories (hash)
  int episodes_to_first_failure = 0;  // the count flown up to the first failure; 0: none
  int layouts_refused = 0;
  // The `keep` most severe distinct failures, most severe first, then (for a method that
  // keeps_most_likely) the most likely failure, the highest log_likelihood, if not one of them.
  std::vector<StressEpisode> kept;
  int most_likely = -1;  // its index in kept; -1: none kept as such
  std::vector<ProgressRow> progress;
};

// Episode `index` of the search, drawn from `proposal` and flown in `env` by `planner` (both
// built for the scenario): a pure function of the scenario, the failure kinds, the index and the
// proposal, so any thread or MPI rank may fly it. A failure keeps its layout.
StressEpisode fly_stress_episode(const Scenario& scenario, const FailureKinds& failure, int index,
                                 const Proposal& proposal, Environment& env, Planner& planner);
// Gives the layout's random walks the proposal's noise seeds.
void apply_noise_seeds(const Proposal& proposal, EpisodeLayout& layout);
// The layout fly_stress_episode flew, drawn again (for a failure flown elsewhere).
EpisodeLayout stress_layout(const Scenario& scenario, int index, const Proposal& proposal);

// Where a search's batches may also fly besides this process's threads: the other MPI ranks
// (tools/mpi/mpi_stress.cpp). The search's threads and the helpers take episodes from one counter.
class StressHelpers {
 public:
  virtual ~StressHelpers() = default;
  // A search starts; its planner and failure kinds hold until end().
  virtual void begin(const Scenario& scenario, const FailureKinds& failure, int threads) = 0;
  // Helpers fly batch offsets k taken from `next` (below `count`) as episodes first + k from
  // proposals[k] (proposals[0] when there is one for all), handing each to `deliver` (on a
  // thread of theirs) until the counter runs out.
  virtual void fly(const std::vector<Proposal>& proposals, int first, int count,
                   std::atomic<int>& next, std::function<void(StressEpisode&&)> deliver) = 0;
  // Waits until every episode of the batch they took is delivered; throws what failed there.
  virtual void wait() = 0;
  virtual void end() = 0;
};
// Registers the helpers every later run_stress uses (nullptr: none).
void set_stress_helpers(StressHelpers* helpers);

// Runs the method on the scenario's planner with the budget. Throws InputError for a bad planner
// section before any episode flies.
StressResult run_stress(const Scenario& scenario, StressMethod& method,
                        const StressOptions& options);

}  // namespace quadplan
