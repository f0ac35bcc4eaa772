// Subset simulation (Au & Beck 2001) on the episode's standard-normal draws: the pieces the
// `subset` method (subset.cpp) is built from, apart so that tests can check each.
#pragma once

#include <cstdint>
#include <vector>

#include "tools/stress/stress.hpp"

namespace quadplan {

// A preconditioned Crank-Nicolson move of one standard normal: sqrt(1 - step^2) x + step z with
// z ~ N(0, 1) leaves N(0, 1) invariant (and reversible), so a chain that accepts a move exactly
// when the episode stays below the level samples the prior conditioned on that level, in any
// number of dimensions.
double pcn_move(double x, double z, double step);

// The point next to `from`: each of its sites' first-try draws moved by pcn_move, with the z's
// from `rng`. Sites it never drew, and a refused placement's later tries, come from the new
// episode's own stream: independent draws from the prior, which the chain's target allows.
Proposal pcn_neighbour(const StressEpisode& from, double step, Rng& rng);

// One level's samples as indicators (below the next level, or failing), arranged in the chains
// that made them, each chain in its order.
struct LevelStatistics {
  int samples = 0;
  double probability = 0.0;  // the fraction of samples that are set
  // Au & Beck's gamma: 2 sum_k (1 - k chains / samples) rho(k), the indicators' correlation
  // within chains at lag k; floored at 0 (a negative sample correlation from a few chains
  // would claim a precision that independent samples do not have).
  double correlation_factor = 0.0;
  double cov_squared = 0.0;  // (1 - p) / (samples p) (1 + gamma); infinite when p = 0
};
LevelStatistics level_statistics(const std::vector<std::vector<bool>>& chains);

// The estimate, the product of the levels' probabilities, with its 95% interval. The levels'
// estimates are correlated (each level's chains start from the last one's samples), by an
// amount Au & Beck leave open; their coefficient of variation is bounded by the sum of the
// levels' (fully correlated), and the interval uses that bound, lognormal (the product of
// positive factors is skewed). Measured on closed forms, the uncorrelated figure (the root of
// the summed squares) under-covers: 175 of 200 on tests/data/cone-far.yaml. A last level with
// no failure gives 0 with Monte Carlo's bound for no failure in all `episodes`: chains that did
// not reach the failure region may also not have mixed (on paper-table1-moving's mcts-7000 the
// product of ten levels claimed 1e-9 where 2000 episodes then found failures at 3.7e-4), so a
// search that found none knows no more than Monte Carlo does.
struct SubsetEstimate {
  double estimate = 0.0;
  double cov = 0.0;               // the bound: sum of the levels' (infinite with no failure)
  double cov_uncorrelated = 0.0;  // sqrt of the sum of their squares
  double ci_low = 0.0;
  double ci_high = 1.0;
};
SubsetEstimate combine_levels(const std::vector<LevelStatistics>& levels, int episodes);

}  // namespace quadplan
