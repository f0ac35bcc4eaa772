// The stress methods, one row each: `random` (Monte Carlo from the prior), `cem` (the
// cross-entropy method for rare events, with an importance-sampling estimate) and `subset`
// (subset simulation, tools/stress/subset.cpp) and `ast` (adaptive stress testing of the random
// walks' noise, tools/stress/ast.cpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "tools/stress/method_row.hpp"

namespace quadplan {
namespace {

constexpr double kZ95 = 1.959963984540054;

FailureEstimate monte_carlo(int failures, int episodes) {
  FailureEstimate e;
  e.estimator = "monte_carlo";
  e.episodes = episodes;
  e.failures = failures;
  e.estimate = episodes > 0 ? static_cast<double>(failures) / episodes : 0.0;
  std::tie(e.ci_low, e.ci_high) = wilson_interval(failures, episodes);
  return e;
}

int count_failures(const std::vector<StressEpisode>& batch) {
  return static_cast<int>(
      std::count_if(batch.begin(), batch.end(), [](const StressEpisode& e) { return e.failed; }));
}

// ---- random -------------------------------------------------------------------------------

struct RandomParams {
  int batch = 100;  // episodes per row of progress.csv

  void visit(FieldVisitor& v) {
    v.integer("batch", batch, "episodes", closed(1, 1e6), "episodes per row of progress.csv");
  }
};

class RandomMethod final : public StressMethod {
 public:
  static constexpr const char* kName = "random";
  explicit RandomMethod(const RandomParams& params) : params_(params) {}

  FailureEstimate search(StressSearch& search) override {
    const Proposal prior;
    int failures = 0, flown = 0;
    while (search.remaining() > 0) {
      const auto batch = search.fly(params_.batch, prior);
      failures += count_failures(batch);
      flown += static_cast<int>(batch.size());
    }
    return monte_carlo(failures, flown);
  }

 private:
  RandomParams params_;
};

// ---- cem ----------------------------------------------------------------------------------

struct CemParams {
  int batch = 100;                   // episodes per iteration
  double elite_fraction = 0.1;       // of a batch refitted on
  double smoothing = 0.7;            // weight of the new fit against the old proposal
  std::string proposal = "culprit";  // culprit (random spheres as a mixture) or sites
  std::string fit = "mean_sd";       // mean_sd or mean (sd stays 1)
  double search_budget = 0.5;        // at most this fraction of the budget for iterations
  double min_sd = 0.2;               // floor of a fitted sd
  double significance = 3.0;         // standard errors a fitted mean (or sd) must differ by
  double defensive = 0.1;            // fraction of episodes drawn from the prior

  void visit(FieldVisitor& v) {
    v.integer("batch", batch, "episodes", closed(10, 1e6), "episodes flown per iteration");
    v.number("elite_fraction", elite_fraction, "", above(0, 0.5),
             "fraction of a batch (the least robust) the proposal is refitted on");
    v.number("smoothing", smoothing, "", above(0, 1),
             "weight of the new fit against the previous proposal (1: no smoothing)");
    v.choice("proposal", proposal, {"culprit", "sites"},
             "culprit: one random sphere per episode (a uniform mixture over which) draws from "
             "one fitted Gaussian per quantity, other draws per site; sites: every draw site "
             "its own Gaussian");
    v.choice("fit", fit, {"mean_sd", "mean"},
             "what is fitted per Gaussian: mean and sd, or the "
             "mean alone (sd 1)");
    v.number("search_budget", search_budget, "", open(0, 1),
             "largest fraction of --episodes spent on iterations; the rest estimates P(failure)");
    v.number("min_sd", min_sd, "", closed(0.01, 1), "smallest fitted sd");
    v.number("significance", significance, "", closed(0, 10),
             "a Gaussian leaves the prior only where the elites' mean (or sd) differs from it by "
             "this many standard errors; 0: always");
    v.number("defensive", defensive, "", closed(0, 0.9),
             "fraction of each batch drawn from the prior (a defensive mixture: every likelihood "
             "ratio at most 1 / defensive); 0: none");
  }
};

class CemMethod final : public StressMethod {
 public:
  static constexpr const char* kName = "cem";
  explicit CemMethod(const CemParams& params) : params_(params) {}

  FailureEstimate search(StressSearch& search) override {
    const int budget = search.remaining();
    if (budget < 2 * params_.batch) {
      throw InputError("--episodes " + std::to_string(budget) +
                       ": cem needs at least two batches (" + std::to_string(2 * params_.batch) +
                       " episodes with --param batch=" + std::to_string(params_.batch) + ")");
    }
    const int search_limit =
        std::min(budget - params_.batch, static_cast<int>(params_.search_budget * budget));
    Proposal proposal;
    proposal.defensive = params_.defensive;
    int iterations = 0, used = 0;
    std::optional<FailureEstimate> from_prior;  // the first batch is Monte Carlo
    double level = std::numeric_limits<double>::infinity();
    while (used + params_.batch <= search_limit) {
      std::vector<StressEpisode> batch = search.fly(params_.batch, proposal);
      used += static_cast<int>(batch.size());
      if (!from_prior)
        from_prior = monte_carlo(count_failures(batch), static_cast<int>(batch.size()));
      ++iterations;
      std::vector<double> r;
      for (const StressEpisode& e : batch) r.push_back(e.robustness);
      const auto k =
          static_cast<std::size_t>(std::max(1.0, std::ceil(params_.elite_fraction * r.size())) - 1);
      std::nth_element(r.begin(), r.begin() + k, r.end());
      level = std::max(r[k], 0.0);
      search.note_level(level);
      std::vector<const StressEpisode*> elites;
      for (const StressEpisode& e : batch) {
        if (e.robustness <= level) elites.push_back(&e);
      }
      refit(proposal, elites, search.random_spheres());
      if (level <= 0.0) break;
    }

    // The estimate: the rest of the budget from the final proposal, each failure weighted by its
    // likelihood ratio (plain importance sampling: both densities are normalised).
    double sum = 0.0, sum_sq = 0.0, weight_sum = 0.0, weight_sq = 0.0;
    double failing_weight_sq = 0.0, largest_failing_weight = 0.0;
    int failures = 0, n = 0;
    while (search.remaining() > 0) {
      for (const StressEpisode& e : search.fly(params_.batch, proposal)) {
        const double w = std::exp(e.log_weight);
        const double y = e.failed ? w : 0.0;
        sum += y;
        sum_sq += y * y;
        if (e.failed) {
          failing_weight_sq += w * w;
          largest_failing_weight = std::max(largest_failing_weight, w);
        }
        weight_sum += w;
        weight_sq += w * w;
        failures += e.failed;
        ++n;
      }
    }
    FailureEstimate e;
    e.estimator = "importance_sampling";
    e.episodes = n;
    e.estimate = sum / n;
    const double variance = std::max(0.0, sum_sq / n - e.estimate * e.estimate) / (n - 1);
    e.failures = failures;
    e.ci_low = std::max(0.0, e.estimate - kZ95 * std::sqrt(variance));
    e.ci_high = std::min(1.0, e.estimate + kZ95 * std::sqrt(variance));
    const auto [mc_low, mc_high] =
        wilson_interval(static_cast<int>(std::lround(e.estimate * budget)), budget);
    // No failure gives a zero sample variance, an interval [0, 0] that would claim certainty.
    // The search may simply have missed the failure region, so the bound is the one Monte Carlo
    // would give with no failure in the whole budget: weaker than any importance-sampling claim.
    if (failures == 0) e.ci_high = mc_high;
    // What the weights say about the estimate: a few heavy failures (from the prior's defensive
    // share, where the proposal does not reach) deciding it. They cannot show a failure mode no
    // episode reached: on tests/data/cones-three.yaml at 3000 episodes, of 92 intervals in 200
    // that missed the exact value, a rule "one failure carries over 20%" flagged 28, and 93 of
    // the 108 that covered it (docs/stress-testing.md). So they are reported, not judged.
    const double failure_ess = failing_weight_sq > 0 ? sum * sum / failing_weight_sq : 0.0;
    const double largest_share = sum > 0 ? largest_failing_weight / sum : 0.0;
    e.details = {
        {"self_normalised", false},
        {"iterations", iterations},
        {"search_episodes", used},
        {"final_level", level},
        {"estimation_failures", failures},
        {"effective_sample_size", weight_sq > 0 ? weight_sum * weight_sum / weight_sq : 0.0},
        {"mean_weight", weight_sum / n},
        {"monte_carlo_first_batch",
         {{"estimate", from_prior ? from_prior->estimate : 0.0},
          {"ci95", {from_prior ? from_prior->ci_low : 0.0, from_prior ? from_prior->ci_high : 1.0}},
          {"episodes", from_prior ? from_prior->episodes : 0}}},
        {"monte_carlo_ci95_at_budget", {mc_low, mc_high}},
        {"failure_weights", {{"effective_count", failure_ess}, {"largest_share", largest_share}}},
        {"tilted_sites", proposal.sites.size()},
        {"most_tilted", most_tilted(proposal, 10)},
        {"culprit", culprit_json(proposal.culprit)},
    };
    return e;
  }

 private:
  struct Moments {
    double w = 0.0, wx = 0.0, wxx = 0.0, ww = 0.0;
    DrawSite site;

    void add(double weight, double x) {
      w += weight;
      wx += weight * x;
      wxx += weight * x * x;
      ww += weight * weight;
    }
  };

  // The fit of one Gaussian to weighted draws, left at the prior where it is not significant,
  // then smoothed against `old`; nullopt when that is the prior again.
  std::optional<SiteGaussian> fitted(const Moments& m, const SiteGaussian& old) const {
    SiteGaussian fit;
    if (m.w > 0) {
      const double n_eff = m.w * m.w / m.ww;
      const double mean = m.wx / m.w;
      const double sd = std::sqrt(std::max(0.0, m.wxx / m.w - mean * mean));
      if (std::abs(mean) * std::sqrt(n_eff) > params_.significance) fit.mean = mean;
      if (params_.fit == "mean_sd" && n_eff > 1 &&
          std::abs(std::log(std::max(sd, 1e-12))) * std::sqrt(2 * n_eff) > params_.significance) {
        fit.sd = std::max(sd, params_.min_sd);
      }
    } else {
      fit = old;
    }
    const double a = params_.smoothing;
    const SiteGaussian next{a * fit.mean + (1 - a) * old.mean, a * fit.sd + (1 - a) * old.sd};
    if (std::abs(next.mean) < 0.02 && std::abs(next.sd - 1) < 0.02) return std::nullopt;
    return next;
  }

  // The cross-entropy step: each Gaussian fitted to the elites' draws weighted by their
  // likelihood ratios. With the culprit proposal the random spheres' Gaussians are fitted to the
  // draws of each elite's culprit (the sphere it came closest to) only.
  void refit(Proposal& proposal, const std::vector<const StressEpisode*>& elites,
             int random_spheres) const {
    if (elites.empty()) return;
    const bool culprit = params_.proposal == "culprit" && random_spheres > 0;
    double top = -std::numeric_limits<double>::infinity();
    for (const StressEpisode* e : elites) top = std::max(top, e->log_weight);
    std::map<std::uint64_t, Moments> sites;  // ordered: the same proposal on any machine
    std::vector<Moments> quantities(static_cast<std::size_t>(DrawQuantity::kCount));
    for (const StressEpisode* e : elites) {
      const double w = std::exp(e->log_weight - top);
      for (const SiteDraw& d : e->draws) {
        if (culprit && d.site.stream == kLayoutStream) {
          if (d.site.slot == e->culprit)
            quantities[static_cast<std::size_t>(d.site.quantity)].add(w, d.x);
          continue;
        }
        Moments& m = sites[d.site.key()];
        m.site = d.site;
        m.add(w, d.x);
      }
    }
    for (const auto& [key, m] : sites) {
      const std::optional<SiteGaussian> next = fitted(m, proposal.at(key));
      if (next) {
        proposal.sites[key] = *next;
        proposal.names[key] = m.site.name();
      } else {
        proposal.sites.erase(key);
        proposal.names.erase(key);
      }
    }
    if (!culprit) return;
    proposal.culprit.slots = random_spheres;
    for (std::size_t q = 0; q < quantities.size(); ++q) {
      proposal.culprit.by_quantity[q] =
          fitted(quantities[q], proposal.culprit.by_quantity[q]).value_or(SiteGaussian{});
    }
  }

  static nlohmann::json culprit_json(const CulpritTilt& culprit) {
    nlohmann::json tilts = nlohmann::json::array();
    for (std::size_t q = 0; q < culprit.by_quantity.size(); ++q) {
      const SiteGaussian& g = culprit.by_quantity[q];
      if (g.is_prior()) continue;
      const std::string name = DrawSite{kLayoutStream, 0, DrawQuantity(q)}.name();
      tilts.push_back(
          {{"quantity", name.substr(name.find(": ") + 2)}, {"mean", g.mean}, {"sd", g.sd}});
    }
    return tilts;
  }

  static nlohmann::json most_tilted(const Proposal& proposal, std::size_t count) {
    std::vector<std::pair<double, std::uint64_t>> order;
    for (const auto& [key, g] : proposal.sites) {
      order.emplace_back(std::abs(g.mean) + std::abs(std::log(g.sd)), key);
    }
    std::sort(order.begin(), order.end(), std::greater<>());
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t i = 0; i < order.size() && i < count; ++i) {
      const SiteGaussian& g = proposal.sites.at(order[i].second);
      list.push_back(
          {{"site", proposal.names.at(order[i].second)}, {"mean", g.mean}, {"sd", g.sd}});
    }
    return list;
  }

  CemParams params_;
};

}  // namespace

const std::vector<StressMethodKind>& stress_methods() {
  static const std::vector<StressMethodKind> rows = {
      declared_method<RandomParams, RandomMethod>(
          "random",
          "episodes from the scenario's own distribution; Monte Carlo estimate with "
          "Wilson's 95% interval"),
      declared_method<CemParams, CemMethod>(
          "cem",
          "cross-entropy method for rare events on the draws, then an importance-sampling "
          "estimate from the final proposal"),
      subset_method(),
      ast_method(),
  };
  return rows;
}

const StressMethodKind& stress_method(const std::string& name) {
  std::string known;
  for (const StressMethodKind& row : stress_methods()) {
    if (row.name == name) return row;
    known += (known.empty() ? "" : ", ") + row.name;
  }
  throw InputError("--method " + printable(name) + ": unknown method (known: " + known + ")");
}

ConfigNode method_params(const std::vector<std::string>& params) {
  return key_value_section(params, "--param");
}

}  // namespace quadplan
