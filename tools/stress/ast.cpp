// `ast`: adaptive stress testing (Lee et al., JAIR 2020) of the random walks' noise. One layout
// (the least robust of a few prior episodes) is flown again and again while Monte Carlo tree
// search picks the seed of each decision interval's noise (the seed-action simulator: each seed
// gives normals the prior would, so every episode stays a legal draw and a pure function of its
// seeds). The reward is AST's: how likely the noise was, minus how far the episode stayed from
// failing, with a bonus on failure. The result: the most likely failure found.
#include <algorithm>
#include <cmath>
#include <limits>

#include "tools/stress/method_row.hpp"

namespace quadplan {
namespace {

// Its own stream of the scenario seed: the seeds the tree tries and the rollouts' seeds.
constexpr std::uint64_t kSeedStream = 0xa57;

struct AstParams {
  int probe_episodes = 100;     // prior episodes; the layout is one of theirs
  int batch = 8;                // rollouts chosen before they fly (in parallel)
  double exploration = 1.0;     // UCB constant, in the reward's units
  double widening = 1.0;        // progressive widening: children <= widening * visits^alpha
  double widening_power = 0.5;  // alpha
  double miss_weight = 1.0;     // reward per metre of robustness left (1 / m)
  double failure_bonus = 10.0;  // reward of failing

  void visit(FieldVisitor& v) {
    v.integer("probe_episodes", probe_episodes, "episodes", closed(1, 1e6),
              "episodes from the prior first; the layout searched is their most likely failure's "
              "or, with none, their least robust episode's");
    v.integer("batch", batch, "episodes", closed(1, 1024),
              "rollouts chosen (with virtual visits) before they fly in parallel");
    v.number("exploration", exploration, "", closed(0, 1e6),
             "UCB exploration constant, in units of the reward");
    v.number("widening", widening, "", above(0, 1e6),
             "progressive widening: a node keeps at most widening * visits^widening_power "
             "children (seeds)");
    v.number("widening_power", widening_power, "", open(0, 1), "the widening's exponent");
    v.number("miss_weight", miss_weight, "1/m", closed(0, 1e6),
             "reward lost per metre of robustness an episode that does not fail keeps");
    v.number("failure_bonus", failure_bonus, "", closed(0, 1e9), "reward of a failure");
  }
};

class AstMethod final : public StressMethod {
 public:
  static constexpr const char* kName = "ast";
  explicit AstMethod(const AstParams& params) : params_(params) {}
  bool keeps_most_likely() const override { return true; }

  FailureEstimate search(StressSearch& search) override {
    const int probes = params_.probe_episodes;
    if (search.remaining() <= probes) {
      throw InputError("--episodes " + std::to_string(search.remaining()) +
                       ": ast needs more than its probe episodes (--param probe_episodes=" +
                       std::to_string(probes) + ")");
    }
    if (search.decisions() <= 0) throw InputError("ast: the scenario has no decision interval");
    const std::vector<StressEpisode> probe = search.fly(probes, Proposal{});
    // The layout: the most likely failure among the probe's, else its least robust episode.
    const StressEpisode* start = &*std::min_element(probe.begin(), probe.end(), more_severe);
    for (const StressEpisode& e : probe) {
      if (e.failed && (!start->failed || e.log_likelihood > start->log_likelihood)) start = &e;
    }
    const int probe_failures = static_cast<int>(
        std::count_if(probe.begin(), probe.end(), [](const StressEpisode& e) { return e.failed; }));
    Rng rng(search.seed(), kSeedStream);
    const int horizon = search.decisions();
    // The log-likelihood in the probe's units: a z-score, whatever the number of normals drawn.
    double sum = 0.0, sum_sq = 0.0;
    for (const StressEpisode& p : probe) {
      sum += p.log_likelihood;
      sum_sq += p.log_likelihood * p.log_likelihood;
    }
    mean_ = sum / probes;
    scale_ = std::max(1.0, std::sqrt(std::max(0.0, sum_sq / probes - mean_ * mean_)));

    nodes_.assign(1, Node{});
    const StressEpisode* best = nullptr;
    StressEpisode most_likely;
    int iterations = 0, failures = 0;
    double best_reward = -std::numeric_limits<double>::infinity();
    while (search.remaining() > 0) {
      const int count = std::min(params_.batch, search.remaining());
      std::vector<std::vector<int>> paths;
      std::vector<Proposal> proposals;
      for (int b = 0; b < count; ++b) {
        std::vector<int> path = select(rng, horizon);
        Proposal p;
        p.layout_episode = start->index;
        for (std::size_t d = 1; d < path.size(); ++d) p.noise_seeds.push_back(nodes_[path[d]].seed);
        while (static_cast<int>(p.noise_seeds.size()) < horizon)
          p.noise_seeds.push_back(rng.next());
        for (const int n : path) ++nodes_[n].visits;  // virtual: the batch's others go elsewhere
        paths.push_back(std::move(path));
        proposals.push_back(std::move(p));
      }
      const std::vector<StressEpisode> flown = search.fly_each(proposals);
      for (std::size_t k = 0; k < flown.size(); ++k) {
        const StressEpisode& e = flown[k];
        const double r = reward(e);
        for (const int n : paths[k]) nodes_[n].total += r;
        ++iterations;
        if (r > best_reward) best_reward = r;
        if (!e.failed) continue;
        ++failures;
        if (best == nullptr || e.log_likelihood > most_likely.log_likelihood) {
          most_likely = e;
          best = &most_likely;
        }
      }
    }

    // No estimate of P(failure): the search is not a sampler of the prior. What stands for one
    // is the probe's Monte Carlo fraction.
    FailureEstimate e;
    e.estimator = "monte_carlo";
    e.episodes = probes;
    e.failures = probe_failures;
    e.estimate = static_cast<double>(probe_failures) / probes;
    std::tie(e.ci_low, e.ci_high) = wilson_interval(probe_failures, probes);
    e.details = {
        {"estimate_from", "the probe episodes only (the tree search is not a sampler)"},
        {"layout_episode", start->index},
        {"layout_robustness", start->robustness},
        {"iterations", iterations},
        {"tree_nodes", nodes_.size()},
        {"search_failures", failures},
        {"best_reward", best_reward},
        {"most_likely_failure",
         best == nullptr ? nlohmann::json(nullptr)
                         : nlohmann::json{{"episode", best->index},
                                          {"log_likelihood", best->log_likelihood},
                                          {"noise_log_likelihood", best->noise_log_likelihood},
                                          {"trajectory_hash", hash_hex(best->trajectory_hash)},
                                          {"robustness", best->robustness}}},
    };
    return e;
  }

 private:
  struct Node {
    std::uint64_t seed = 0;  // of the interval this node chose (none at the root)
    int depth = 0;           // intervals chosen up to and including this one
    int visits = 0;
    double total = 0.0;  // summed reward
    std::vector<int> children;
  };

  // AST's reward: the log-likelihood (in the probe's standard deviations: thousands of normals
  // spread it by tens), less miss_weight per metre an episode kept from failing, plus
  // failure_bonus for a failure.
  double reward(const StressEpisode& e) const {
    return (e.log_likelihood - mean_) / scale_ - params_.miss_weight * std::max(e.robustness, 0.0) +
           (e.failed ? params_.failure_bonus : 0.0);
  }

  // From the root: widen a node that may have another child, else descend by UCB. Returns the
  // path of node indices (root first).
  std::vector<int> select(Rng& rng, int horizon) {
    std::vector<int> path = {0};
    for (;;) {
      Node& node = nodes_[path.back()];
      if (node.depth >= horizon) return path;
      const double allowed =
          params_.widening * std::pow(std::max(1, node.visits), params_.widening_power);
      if (static_cast<double>(node.children.size()) < allowed) {
        Node child;
        child.seed = rng.next();
        child.depth = node.depth + 1;
        nodes_.push_back(child);
        const int index = static_cast<int>(nodes_.size()) - 1;
        nodes_[path.back()].children.push_back(index);
        path.push_back(index);
        return path;
      }
      int chosen = node.children.front();
      double top = -std::numeric_limits<double>::infinity();
      const double log_n = std::log(std::max(1, node.visits));
      for (const int c : node.children) {
        const Node& child = nodes_[c];
        const double mean = child.visits > 0 ? child.total / child.visits : 0.0;
        const double ucb =
            mean + params_.exploration * std::sqrt(log_n / std::max(1, child.visits));
        if (ucb > top) {
          top = ucb;
          chosen = c;
        }
      }
      path.push_back(chosen);
    }
  }

  AstParams params_;
  std::vector<Node> nodes_;
  double mean_ = 0.0, scale_ = 1.0;  // of the probe's log-likelihoods
};

}  // namespace

StressMethodKind ast_method() {
  return declared_method<AstParams, AstMethod>(
      "ast",
      "adaptive stress testing: Monte Carlo tree search over the random walks' noise seeds per "
      "decision on one layout, for the most likely failure");
}

}  // namespace quadplan
