#include "tools/stress/stress.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <numbers>
#include <sstream>
#include <thread>
#include <unordered_set>
#include <unsupported/Eigen/SpecialFunctions>

#include "planners/registry.hpp"

namespace quadplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Phi^-1 of a uniform in [0, 1): the ends moved in by 2^-54, so x stays finite (|x| < 8.3).
double normal_of(double u) {
  const double eps = 0x1.0p-54;
  return Eigen::numext::ndtri(std::clamp(u, eps, 1.0 - eps));
}

// Phi, kept below 1 (a uniform is in [0, 1)).
double uniform_of(double x) {
  return std::min(0.5 * std::erfc(-x / std::sqrt(2.0)), std::nextafter(1.0, 0.0));
}

}  // namespace

bool CulpritTilt::active() const {
  return slots > 0 && std::any_of(by_quantity.begin(), by_quantity.end(),
                                  [](const SiteGaussian& g) { return !g.is_prior(); });
}

const SiteGaussian& Proposal::at(std::uint64_t site) const {
  static const SiteGaussian prior;
  const auto found = sites.find(site);
  return found == sites.end() ? prior : found->second;
}

namespace {

// Its own stream of the episode seed, apart from the layout's.
constexpr std::uint64_t kCulpritChoiceStream = 77;

// log N(x; mean, sd) - log N(x; 0, 1)
double log_ratio(const SiteGaussian& g, double x) {
  const double z = (x - g.mean) / g.sd;
  return -0.5 * z * z + 0.5 * x * x - std::log(g.sd);
}

}  // namespace

ProposalVariates::ProposalVariates(std::uint64_t episode_seed, const Proposal& proposal)
    : seeded_(episode_seed), proposal_(proposal) {
  draws_.reserve(512);
  Rng choice(episode_seed, kCulpritChoiceStream);
  from_prior_ = proposal.defensive > 0 && choice.uniform() < proposal.defensive;
  if (proposal.culprit.active()) {
    culprit_ = choice.below(proposal.culprit.slots);
    culprit_log_ratio_.assign(proposal.culprit.slots, 0.0);
  }
}

double ProposalVariates::tilted(const DrawSite& site, double z) {
  // Only the accepted draw of each site is kept (what a refit reads): a placement try that is
  // refused draws its sphere's sites again, and an episode may make millions of tries. The tries
  // of one sphere come one after another, so the site is found among the last few draws.
  SiteDraw* record = nullptr;
  for (auto d = draws_.rbegin();
       d != draws_.rend() && d->site.stream == site.stream && d->site.slot == site.slot; ++d) {
    if (d->site.quantity == site.quantity) {
      record = &*d;
      break;
    }
  }
  if (record == nullptr && !proposal_.point.empty()) {
    const auto fixed = proposal_.point.find(site.key());
    if (fixed != proposal_.point.end()) {
      draws_.push_back({site, fixed->second, fixed->second});
      return fixed->second;
    }
  }
  const bool random_sphere = culprit_ >= 0 && site.stream == kLayoutStream &&
                             site.slot < static_cast<int>(culprit_log_ratio_.size());
  const SiteGaussian& tilt =
      random_sphere ? proposal_.culprit.by_quantity[static_cast<std::size_t>(site.quantity)]
                    : proposal_.at(site.key());
  const SiteGaussian prior;
  const bool untilted = from_prior_ || (random_sphere && site.slot != culprit_);
  const SiteGaussian& g = untilted ? prior : tilt;
  const double x = g.mean + g.sd * z;
  // The tilt's density at x whether or not it drew x (the mixtures' densities need both), for
  // every draw made: the weight counts refused tries too.
  if (random_sphere) {
    culprit_log_ratio_[site.slot] += log_ratio(tilt, x);
  } else if (!tilt.is_prior()) {
    sites_log_ratio_ += log_ratio(tilt, x);
  }
  if (record != nullptr) {
    record->x = x;
  } else {
    draws_.push_back({site, x, x});
  }
  return x;
}

double ProposalVariates::uniform(const DrawSite& site) {
  const double u = seeded_.uniform(site);
  const double z = normal_of(u);
  const double x = tilted(site, z);
  return x == z ? u : uniform_of(x);  // untilted: the stream's number itself
}

double ProposalVariates::normal(const DrawSite& site) {
  return tilted(site, seeded_.normal(site));
}

double ProposalVariates::log_weight() const {
  // log tilted / prior of the draws: the per-site part, times the culprit mixture's mean ratio
  // over which sphere it chose (by log-sum-exp).
  double log_ratio = sites_log_ratio_;
  if (!culprit_log_ratio_.empty()) {
    const double top = *std::max_element(culprit_log_ratio_.begin(), culprit_log_ratio_.end());
    double sum = 0.0;
    for (const double r : culprit_log_ratio_) sum += std::exp(r - top);
    log_ratio += top + std::log(sum / static_cast<double>(culprit_log_ratio_.size()));
  }
  // prior / (a prior + (1 - a) tilted), in logs.
  const double a = proposal_.defensive;
  if (a <= 0) return -log_ratio;
  const double b = std::log1p(-a) + log_ratio;
  const double top = std::max(std::log(a), b);
  return -(top + std::log(std::exp(std::log(a) - top) + std::exp(b - top)));
}

double prior_log_density(const std::vector<SiteDraw>& draws) {
  const double log_sqrt_2pi = 0.5 * std::log(2 * std::numbers::pi);
  double sum = 0.0;
  for (const SiteDraw& d : draws) sum -= 0.5 * d.x * d.x + log_sqrt_2pi;
  return sum;
}

bool more_severe(const StressEpisode& a, const StressEpisode& b) {
  if (a.robustness != b.robustness) return a.robustness < b.robustness;
  return a.index < b.index;
}

namespace {

StressHelpers* stress_helpers = nullptr;

// The random sphere nearest the vehicle at the decision it came closest to any sphere (the
// spheres placed by hand come first in the layout).
int culprit_of(const EpisodeResult& r, int placed) {
  const std::size_t n = r.obstacle_radii.size();
  if (n == 0 || r.trajectory.size() < 2) return -1;
  // Row k's clearance is at the end of its step, where row k + 1 is; the last row has none.
  std::size_t step = 0;
  for (std::size_t k = 0; k + 1 < r.trajectory.size(); ++k) {
    if (r.trajectory[k].clearance < r.trajectory[step].clearance) step = k;
  }
  const std::size_t row = step + 1;
  int nearest = -1;
  double gap = kInf;
  for (std::size_t i = 0; i < n; ++i) {
    const double d =
        (r.obstacle_centers[row * n + i] - r.trajectory[row].position).norm() - r.obstacle_radii[i];
    if (d < gap) {
      gap = d;
      nearest = static_cast<int>(i);
    }
  }
  return nearest >= placed ? nearest - placed : -1;
}

}  // namespace

void set_stress_helpers(StressHelpers* helpers) {
  stress_helpers = helpers;
}

void apply_noise_seeds(const Proposal& proposal, EpisodeLayout& layout) {
  std::size_t walk = 0;
  for (Obstacle& o : layout.obstacles) {
    auto* m = std::get_if<RandomWalkMotion>(&o.motion);
    if (m == nullptr) continue;
    if (!proposal.noise_seeds.empty()) {
      m->noise_seeds.clear();
      for (const std::uint64_t seed : proposal.noise_seeds)
        m->noise_seeds.push_back(Rng::key(seed, walk));
    }
    ++walk;
  }
}

namespace {

// The seed an episode's layout is drawn with.
std::uint64_t layout_seed(const Scenario& scenario, int index, const Proposal& proposal) {
  return scenario.seed_of_episode(proposal.layout_episode >= 0 ? proposal.layout_episode : index);
}

}  // namespace

EpisodeLayout stress_layout(const Scenario& scenario, int index, const Proposal& proposal) {
  const std::uint64_t seed = layout_seed(scenario, index, proposal);
  ProposalVariates variates(seed, proposal);
  EpisodeLayout layout = make_layout(scenario.world, scenario.vehicle, seed, variates);
  apply_noise_seeds(proposal, layout);
  return layout;
}

StressEpisode fly_stress_episode(const Scenario& scenario, const FailureKinds& failure, int index,
                                 const Proposal& proposal, Environment& env, Planner& planner) {
  StressEpisode e;
  e.index = index;
  const std::uint64_t seed = layout_seed(scenario, index, proposal);
  ProposalVariates variates(seed, proposal);
  EpisodeLayout layout;
  try {
    layout = make_layout(scenario.world, scenario.vehicle, seed, variates);
  } catch (const LayoutError&) {
    // The proposal's draws found no room for the spheres: no episode, never a failure (under
    // the prior this has probability ~0: the loader checked the first episodes).
    e.layout_refused = true;
    e.robustness = kInf;
    e.log_weight = variates.log_weight();
    e.draws = std::move(variates.draws());
    e.log_likelihood = prior_log_density(e.draws);
    return e;
  }
  apply_noise_seeds(proposal, layout);
  const EpisodeResult r = fly_episode(scenario, index, layout, env, planner);
  e.outcome = r.outcome;
  e.steps = r.steps;
  e.robustness = robustness(scenario, r, failure);
  e.failed = failure.contains(r.outcome);
  e.log_weight = variates.log_weight();
  e.trajectory_hash = r.trajectory_hash;
  e.obstacles = static_cast<int>(layout.obstacles.size());
  e.draws = std::move(variates.draws());
  e.noise_log_likelihood = env.world().noise_log_density();
  e.log_likelihood = prior_log_density(e.draws) + e.noise_log_likelihood;
  e.culprit = culprit_of(r, static_cast<int>(scenario.world.obstacles.placed.size()));
  if (e.failed) {
    e.layout = std::move(layout);
    // What its replay is checked against (a planner that is not deterministic diverges).
    for (int k = 0; k < r.steps; ++k) e.directions.push_back(r.trajectory[k].direction);
  }
  return e;
}

namespace {

// The budget and its bookkeeping: episodes flown in index order, the failures kept.
class Search final : public StressSearch {
 public:
  Search(const Scenario& scenario, const StressOptions& options)
      : scenario_(scenario), options_(options) {
    threads_ = std::max(1, std::min(options.threads, options.episodes));
    for (int t = 0; t < threads_; ++t) {
      planners_.push_back(options.planner_factory ? options.planner_factory()
                                                  : make_planner(scenario.planner, scenario,
                                                                 threads_));  // trees in all
    }
    check_resources(scenario, planners_[0]->clearance_source() == ClearanceSource::kMap);
    for (int t = 0; t < threads_; ++t) {
      envs_.push_back(std::make_unique<Environment>(scenario));
      envs_.back()->set_clearance_source(planners_[t]->clearance_source());
    }
    if (stress_helpers != nullptr) stress_helpers->begin(scenario, options.failure, threads_);
  }
  ~Search() override {
    if (stress_helpers != nullptr) stress_helpers->end();
  }

  int remaining() const override { return options_.episodes - result_.episodes_simulated; }
  int random_spheres() const override { return scenario_.world.obstacles.count; }

  std::uint64_t seed() const override { return scenario_.seed; }
  int decisions() const override { return scenario_.task.max_steps; }

  std::vector<StressEpisode> fly(int count, const Proposal& proposal) override {
    return fly_batch(std::clamp(count, 0, remaining()), {proposal});
  }

  std::vector<StressEpisode> fly_each(const std::vector<Proposal>& proposals) override {
    const int count = std::min(static_cast<int>(proposals.size()), remaining());
    return fly_batch(count, proposals);
  }

  void note_level(double level) override {
    if (!result_.progress.empty()) result_.progress.back().level = level;
  }

  StressResult finish(FailureEstimate estimate, bool keep_most_likely) {
    result_.distinct_failures = static_cast<int>(failure_hashes_.size());
    if (most_likely_ && options_.keep > 0 && keep_most_likely) {
      std::vector<StressEpisode>& kept = result_.kept;
      const auto found = std::find_if(kept.begin(), kept.end(), [&](const StressEpisode& k) {
        return k.trajectory_hash == most_likely_->trajectory_hash;
      });
      if (found == kept.end()) kept.push_back(std::move(*most_likely_));
      result_.most_likely = found == kept.end() ? static_cast<int>(kept.size()) - 1
                                                : static_cast<int>(found - kept.begin());
    }
    result_.estimate = std::move(estimate);
    return std::move(result_);
  }

 private:
  // Episodes first, first + 1, ... of the budget, episode k from proposals[k] (or proposals[0]
  // for all), in this process's threads and the helpers'.
  std::vector<StressEpisode> fly_batch(int count, const std::vector<Proposal>& proposals) {
    const auto proposal_of = [&](int k) -> const Proposal& {
      return proposals.size() == 1 ? proposals[0] : proposals[k];
    };
    const int first = result_.episodes_simulated;
    std::vector<StressEpisode> batch(count);
    std::atomic<int> next{0};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    const auto done = [&] {
      if (options_.on_episode_done) options_.on_episode_done(++done_, options_.episodes);
    };
    auto work = [&](int t) {
      try {
        for (int k = next++; k < count; k = next++) {
          batch[k] = fly_stress_episode(scenario_, options_.failure, first + k, proposal_of(k),
                                        *envs_[t], *planners_[t]);
          done();
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = count;
      }
    };
    if (stress_helpers != nullptr && count > 0) {
      // An episode flown elsewhere comes without its layout: a failure's is drawn again here.
      stress_helpers->fly(proposals, first, count, next, [&](StressEpisode&& e) {
        const int k = e.index - first;
        if (e.failed) e.layout = stress_layout(scenario_, e.index, proposal_of(k));
        batch[k] = std::move(e);
        done();
      });
    }
    std::vector<std::thread> workers;
    for (int t = 1; t < std::min(threads_, count); ++t) workers.emplace_back(work, t);
    work(0);
    for (auto& w : workers) w.join();
    if (stress_helpers != nullptr && count > 0) {
      try {
        stress_helpers->wait();
      } catch (...) {
        if (!failure) failure = std::current_exception();
      }
    }
    if (failure) std::rethrow_exception(failure);
    account(batch);
    return batch;
  }

  // In index order, so the bookkeeping is the same for any thread count.
  void account(const std::vector<StressEpisode>& batch) {
    for (const StressEpisode& e : batch) {
      ++result_.episodes_simulated;
      result_.decisions += e.steps;
      result_.layouts_refused += e.layout_refused;
      best_ = std::min(best_, e.robustness);
      if (!e.failed) continue;
      ++result_.failures_found;
      failure_hashes_.insert(e.trajectory_hash);
      if (!most_likely_ || e.log_likelihood > most_likely_->log_likelihood) {
        most_likely_ = e;
        most_likely_->draws.clear();
      }
      if (result_.episodes_to_first_failure == 0) {
        result_.episodes_to_first_failure = result_.episodes_simulated;
      }
      keep(e);
    }
    result_.progress.push_back({result_.episodes_simulated, result_.failures_found, best_,
                                std::numeric_limits<double>::quiet_NaN()});
  }

  // The `keep` most severe failures with distinct trajectories.
  void keep(const StressEpisode& e) {
    std::vector<StressEpisode>& kept = result_.kept;
    for (StressEpisode& k : kept) {
      if (k.trajectory_hash != e.trajectory_hash) continue;
      if (more_severe(e, k)) k = e;
      return;
    }
    if (static_cast<int>(kept.size()) >= options_.keep &&
        (kept.empty() || !more_severe(e, kept.back()))) {
      return;
    }
    StressEpisode copy = e;
    copy.draws.clear();  // the layout is what a kept failure needs
    kept.insert(std::upper_bound(kept.begin(), kept.end(), copy, more_severe), std::move(copy));
    if (static_cast<int>(kept.size()) > options_.keep) kept.pop_back();
  }

  const Scenario& scenario_;
  const StressOptions& options_;
  int threads_ = 1;
  std::vector<std::unique_ptr<Planner>> planners_;
  std::vector<std::unique_ptr<Environment>> envs_;
  std::atomic<int> done_{0};
  double best_ = kInf;
  std::unordered_set<std::uint64_t> failure_hashes_;
  std::optional<StressEpisode> most_likely_;  // the failure of the highest log_likelihood
  StressResult result_;
};

}  // namespace

StressResult run_stress(const Scenario& scenario, StressMethod& method,
                        const StressOptions& options) {
  Search search(scenario, options);
  FailureEstimate estimate = method.search(search);
  return search.finish(std::move(estimate), method.keeps_most_likely());
}

}  // namespace quadplan
