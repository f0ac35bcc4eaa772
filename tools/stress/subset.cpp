// `subset`: subset simulation on the episode's draws (Au & Beck 2001), then Markov chains inside
// the failure region for distinct failures. Every draw of every sphere takes part: no culprit or
// site needs to be guessed, as cem's proposals must.
#include "tools/stress/subset.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_set>

#include "tools/stress/method_row.hpp"

namespace quadplan {

double pcn_move(double x, double z, double step) {
  return std::sqrt(1.0 - step * step) * x + step * z;
}

Proposal pcn_neighbour(const StressEpisode& from, double step, Rng& rng) {
  Proposal p;
  p.point.reserve(from.draws.size());
  for (const SiteDraw& d : from.draws)
    p.point[d.site.key()] = pcn_move(d.first, rng.normal(), step);
  return p;
}

LevelStatistics level_statistics(const std::vector<std::vector<bool>>& chains) {
  LevelStatistics s;
  std::size_t longest = 0;
  int set = 0;
  for (const auto& chain : chains) {
    s.samples += static_cast<int>(chain.size());
    set += static_cast<int>(std::count(chain.begin(), chain.end(), true));
    longest = std::max(longest, chain.size());
  }
  if (s.samples == 0) return s;
  const double p = static_cast<double>(set) / s.samples;
  s.probability = p;
  const double variance = p * (1 - p);
  if (variance > 0) {
    double gamma = 0.0;
    for (std::size_t lag = 1; lag < longest; ++lag) {
      double pairs = 0.0, both = 0.0;
      for (const auto& chain : chains) {
        for (std::size_t l = 0; l + lag < chain.size(); ++l) {
          pairs += 1;
          both += chain[l] && chain[l + lag];
        }
      }
      if (pairs == 0) break;
      const double rho = (both / pairs - p * p) / variance;
      gamma += 2.0 * (1.0 - static_cast<double>(lag) * chains.size() / s.samples) * rho;
    }
    s.correlation_factor = std::max(0.0, gamma);
  }
  s.cov_squared = p > 0 ? (1 - p) / (s.samples * p) * (1 + s.correlation_factor)
                        : std::numeric_limits<double>::infinity();
  return s;
}

SubsetEstimate combine_levels(const std::vector<LevelStatistics>& levels, int episodes) {
  constexpr double kZ95 = 1.959963984540054;
  SubsetEstimate e;
  if (levels.empty()) return e;
  double above = 1.0, cov_sum = 0.0, cov_squared = 0.0;  // over the levels before the last
  for (std::size_t i = 0; i + 1 < levels.size(); ++i) {
    above *= levels[i].probability;
    cov_sum += std::sqrt(levels[i].cov_squared);
    cov_squared += levels[i].cov_squared;
  }
  const LevelStatistics& last = levels.back();
  e.cov = e.cov_uncorrelated = std::numeric_limits<double>::infinity();
  if (last.probability <= 0) {
    e.ci_high = wilson_interval(0, std::max(1, episodes)).second;
    return e;
  }
  e.estimate = above * last.probability;
  e.cov = cov_sum + std::sqrt(last.cov_squared);
  e.cov_uncorrelated = std::sqrt(cov_squared + last.cov_squared);
  const double sigma = std::sqrt(std::log1p(e.cov * e.cov));
  e.ci_low = e.estimate * std::exp(-kZ95 * sigma);
  e.ci_high = std::min(1.0, e.estimate * std::exp(kZ95 * sigma));
  return e;
}

namespace {

constexpr double kUnset = std::numeric_limits<double>::infinity();  // no level yet

nlohmann::json finite_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}
// The adaptive step aims at this acceptance, the optimum of random-walk proposals in many
// dimensions that Papaioannou et al. (2015) use for conditional sampling in subset simulation.
constexpr double kTargetAcceptance = 0.44;
constexpr double kFirstStep = 0.6;
constexpr double kAdaptGain = 0.5;
constexpr int kLeastLevel = 100;          // episodes of an automatic level
constexpr int kFewestLevelEpisodes = 10;  // of a level given
// Its own stream of the scenario seed: the z's of the chains' moves, one stream per move.
constexpr std::uint64_t kMoveStream = 0x5b5e7;

struct SubsetParams {
  int level_episodes = 0;  // episodes per level (the first from the prior); 0: auto
  double p0 = 0.1;         // fraction of a level kept as the next level's seeds
  double step = 0.0;       // the pCN step; 0: adaptive

  void visit(FieldVisitor& v) {
    v.integer("level_episodes", level_episodes, "episodes", closed(0, 1e6),
              "episodes per level, the first from the prior, each next one from Markov chains "
              "conditioned on staying below the level; 0: a tenth of --episodes, at least 100. "
              "The estimate's bias falls as 1 / level_episodes (docs/stress-testing.md)");
    v.number("p0", p0, "", open(0, 0.5),
             "fraction of a level (the least robust) kept as seeds: the conditional probability "
             "of each level");
    v.number(
        "step", step, "", closed(0, 1),
        "step s of the chains' preconditioned Crank-Nicolson moves x' = sqrt(1 - s^2) x + s z; "
        "0: adaptive, from 0.6 towards 0.44 acceptance");
  }
};

class SubsetMethod final : public StressMethod {
 public:
  static constexpr const char* kName = "subset";
  explicit SubsetMethod(const SubsetParams& params) : params_(params) {}

  FailureEstimate search(StressSearch& search) override {
    const int n = params_.level_episodes > 0 ? params_.level_episodes
                                             : std::max(kLeastLevel, search.remaining() / 10);
    if (n < kFewestLevelEpisodes) {
      throw InputError("--param level_episodes=" + std::to_string(n) + ": a level needs at least " +
                       std::to_string(kFewestLevelEpisodes) + " episodes (0: automatic)");
    }
    if (search.remaining() < n) {
      throw InputError("--episodes " + std::to_string(search.remaining()) +
                       ": subset needs at least one level (" + std::to_string(n) +
                       " episodes with --param level_episodes=" + std::to_string(n) + ")");
    }
    seed_ = search.seed();
    budget_ = search.remaining();
    step_ = params_.step > 0 ? params_.step : kFirstStep;
    const int seeds = std::clamp(static_cast<int>(std::lround(params_.p0 * n)), 1, n);

    // A level: its samples (the pool) and the chains of pool indices that made them.
    std::vector<StressEpisode> pool = search.fly(n, Proposal{});
    std::vector<std::vector<int>> chains(pool.size());
    for (std::size_t i = 0; i < pool.size(); ++i) chains[i] = {static_cast<int>(i)};
    std::vector<LevelStatistics> levels;
    nlohmann::json level_rows = nlohmann::json::array();
    double acceptance = kUnset;  // of the level being built; none for the first
    double threshold = kUnset;
    for (;;) {
      // The level's samples with their multiplicity: a chain that stayed put counts its state
      // again, as the conditional distribution it samples does.
      std::vector<int> order;
      for (const auto& chain : chains) order.insert(order.end(), chain.begin(), chain.end());
      std::stable_sort(order.begin(), order.end(),
                       [&](int a, int b) { return more_severe(pool[a], pool[b]); });
      const double next = std::max(pool[order[seeds - 1]].robustness, 0.0);
      const bool last = next <= 0 || search.remaining() < n - seeds;
      const double below = last ? 0.0 : next;
      std::vector<std::vector<bool>> set(chains.size());
      for (std::size_t c = 0; c < chains.size(); ++c) {
        for (const int i : chains[c]) set[c].push_back(pool[i].robustness <= below);
      }
      levels.push_back(level_statistics(set));
      level_rows.push_back(
          {{"level_m", threshold == kUnset ? nlohmann::json(nullptr) : nlohmann::json(threshold)},
           {"next_level_m", below},
           {"probability", levels.back().probability},
           {"chains", chains.size()},
           {"episodes", levels.back().samples},
           {"acceptance",
            acceptance == kUnset ? nlohmann::json(nullptr) : nlohmann::json(acceptance)},
           {"correlation_factor", levels.back().correlation_factor},
           {"cov", std::sqrt(levels.back().cov_squared)}});
      if (last) break;
      threshold = next;
      search.note_level(threshold);
      // The next level: chains from the `seeds` least robust samples, n samples in all.
      std::vector<StressEpisode> grown;
      std::vector<std::vector<int>> grown_chains(seeds);
      std::vector<int> length(seeds, n / seeds);
      for (int c = 0; c < n % seeds; ++c) ++length[c];
      for (int c = 0; c < seeds; ++c) {
        grown.push_back(pool[order[c]]);
        grown_chains[c] = {c};
      }
      int accepted = 0, proposed = 0;
      const auto stays = [&](const StressEpisode& e) { return e.robustness <= threshold; };
      for (int t = 1; t < length[0]; ++t) {
        std::vector<int> moving;
        for (int c = 0; c < seeds; ++c) {
          if (length[c] > t) moving.push_back(c);
        }
        const auto [a, p] = step_chains(search, grown, grown_chains, moving, stays);
        accepted += a;
        proposed += p;
      }
      acceptance = proposed > 0 ? static_cast<double>(accepted) / proposed : 0.0;
      pool = std::move(grown);
      chains = std::move(grown_chains);
    }
    const int estimate_episodes = search_episodes(search);
    const SubsetEstimate combined = combine_levels(levels, budget_);

    // The rest of the budget: chains inside the failure region, from the failures found (or,
    // without one, below the last level until one is found).
    const nlohmann::json region = explore_failures(search, pool, seeds);

    FailureEstimate e;
    e.estimator = "subset_simulation";
    e.episodes = estimate_episodes;
    e.failures = static_cast<int>(
        std::count_if(pool.begin(), pool.end(), [](const StressEpisode& s) { return s.failed; }));
    e.estimate = combined.estimate;
    e.ci_low = combined.ci_low;
    e.ci_high = combined.ci_high;
    e.details = {{"levels", level_rows},
                 {"reached_failure", levels.back().probability > 0},
                 {"cov", finite_or_null(combined.cov)},
                 {"cov_uncorrelated", finite_or_null(combined.cov_uncorrelated)},
                 {"interval", "lognormal from cov, the levels taken as fully correlated"},
                 {"step", step_},
                 {"failure_region", region}};
    return e;
  }

 private:
  // Episodes flown so far (the budget less what remains; the search started at its first).
  int search_episodes(const StressSearch& search) const { return budget_ - search.remaining(); }

  // One move of each chain in `moving`: its neighbour flown, kept when it `stays`, else the
  // chain repeats its state. Returns (accepted, proposed) and adapts the step.
  template <class Stays>
  std::pair<int, int> step_chains(StressSearch& search, std::vector<StressEpisode>& pool,
                                  std::vector<std::vector<int>>& chains,
                                  const std::vector<int>& moving, const Stays& stays) {
    std::vector<Proposal> proposals;
    for (const int c : moving) {
      Rng rng(seed_, kMoveStream + moves_++);
      proposals.push_back(pcn_neighbour(pool[chains[c].back()], step_, rng));
    }
    std::vector<StressEpisode> flown = search.fly_each(proposals);
    int accepted = 0;
    for (std::size_t k = 0; k < flown.size(); ++k) {
      std::vector<int>& chain = chains[moving[k]];
      if (stays(flown[k])) {
        ++accepted;
        pool.push_back(std::move(flown[k]));
        chain.push_back(static_cast<int>(pool.size()) - 1);
      } else {
        chain.push_back(chain.back());
      }
    }
    const int proposed = static_cast<int>(flown.size());
    if (proposed > 0) adapt(static_cast<double>(accepted) / proposed);
    return {accepted, proposed};
  }

  // After each round of moves, the step towards the target acceptance: steps shrink as the
  // levels close in on the failure region (a cone of a few milliradians needs steps of that
  // size). The gain is fixed: a level's chains are adaptive, the price of following a region
  // that shrinks by p0 at every level.
  void adapt(double acceptance) {
    if (params_.step > 0) return;
    step_ = std::clamp(step_ * std::exp(kAdaptGain * (acceptance - kTargetAcceptance)), 1e-4, 1.0);
  }

  nlohmann::json explore_failures(StressSearch& search, const std::vector<StressEpisode>& last,
                                  int seeds) {
    const int before = search.remaining();
    std::vector<StressEpisode> pool;
    std::unordered_set<std::uint64_t> seen;
    for (const StressEpisode& e : last) {
      if (e.failed && seen.insert(e.trajectory_hash).second) pool.push_back(e);
    }
    double target = 0.0;  // failing
    if (pool.empty()) {
      // No failure yet: chains below the last level's best `seeds`, until one fails.
      std::vector<const StressEpisode*> order;
      for (const StressEpisode& e : last) order.push_back(&e);
      std::sort(order.begin(), order.end(),
                [](const StressEpisode* a, const StressEpisode* b) { return more_severe(*a, *b); });
      for (int c = 0; c < seeds && c < static_cast<int>(order.size()); ++c)
        pool.push_back(*order[c]);
      target = pool.empty() ? 0.0 : pool.back().robustness;
    }
    if (pool.empty()) return {{"episodes", 0}};
    const int count = seeds;  // chains, several from one failure when few are known
    std::vector<std::vector<int>> chains(count);
    for (int c = 0; c < count; ++c) chains[c] = {c % static_cast<int>(pool.size())};
    std::vector<int> moving(count);
    std::iota(moving.begin(), moving.end(), 0);
    int accepted = 0, proposed = 0;
    while (search.remaining() > 0) {
      if (static_cast<int>(moving.size()) > search.remaining()) moving.resize(search.remaining());
      const auto [a, p] = step_chains(search, pool, chains, moving, [&](const StressEpisode& e) {
        return e.robustness <= target;
      });
      accepted += a;
      proposed += p;
      if (target > 0) {
        // The first failure: every chain restarts from it, now conditioned on failing.
        const auto failed =
            std::find_if(pool.begin(), pool.end(), [](const StressEpisode& e) { return e.failed; });
        if (failed != pool.end()) {
          target = 0.0;
          const int at = static_cast<int>(failed - pool.begin());
          for (auto& chain : chains) chain.push_back(at);
        }
      }
    }
    return {{"episodes", before - search.remaining()},
            {"acceptance", proposed > 0 ? static_cast<double>(accepted) / proposed : 0.0}};
  }

  SubsetParams params_;
  std::uint64_t seed_ = 0;
  int budget_ = 0;
  double step_ = kFirstStep;
  std::uint64_t moves_ = 0;  // chain moves made: each draws from its own stream
};

}  // namespace

StressMethodKind subset_method() {
  return declared_method<SubsetParams, SubsetMethod>(
      "subset",
      "subset simulation on the draws (Markov chains below falling levels of robustness), then "
      "chains inside the failure region; estimate p0^(m-1) P_m with its coefficient of variation");
}

}  // namespace quadplan
