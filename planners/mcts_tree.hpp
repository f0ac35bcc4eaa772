// Monte-Carlo tree search with UCT selection (Kocsis & Szepesvari 2006) over any model with
// step(int) -> reward in [0, 1], terminal() and absorbing_reward() (see opd_tree.hpp). The budget
// counts every model step, rollouts included, in the same unit as OPD's. Nodes live in one
// vector reused between decisions.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "agents/quadrotor.hpp"
#include "planners/search_budget.hpp"
#include "world/random.hpp"

namespace quadplan {

struct MctsLimits {
  std::int64_t budget = 700;  // planning-model steps per decision, rollouts included
  double gamma = 0.9;         // discount per decision, in (0, 1)
  // UCT constant c on values normalised to [0, 1]. Siblings differ little here (rewards are
  // 1 / (1 + distance)), so c = 1 spreads visits almost evenly; 0.3 lets values decide.
  double exploration = 0.3;
  bool random_rollout = true;  // else rollouts hover
  int rollout_horizon = 10;    // model steps per rollout
  double deadline_ms = 0.0;    // wall-clock limit per decision; 0: none (budget only)
};

template <class Model>
class MctsTree {
 public:
  struct Node {
    Model state;
    int parent = -1;
    std::array<int, kActionCount> children;  // -1: not tried yet
    int visits = 0;
    double value_sum = 0.0;  // sum of the discounted returns seen after this node
    double reward = 0.0;     // reward of the step into this node
  };

  // Runs the search from `root`; `rng` drives the random rollouts.
  void plan(const Model& root, const MctsLimits& limits, Rng& rng) {
    limits_ = limits;
    nodes_.clear();
    nodes_.reserve(static_cast<std::size_t>(limits.budget) + 1);
    nodes_.push_back(make_node(root, -1));
    steps_ = 0;
    // Every iteration normally costs a step; the iteration cap ends a search whose every
    // branch is terminal (nothing left to simulate).
    SearchBudget search(limits.budget, limits.deadline_ms);
    for (std::int64_t iteration = 0; search.allows(steps_, 1) && iteration < limits.budget;
         ++iteration) {
      iterate(rng);
    }
  }

  // One selection, expansion, rollout and backup.
  void iterate(Rng& rng) {
    int leaf = select();
    if (!nodes_[leaf].state.terminal()) leaf = expand(leaf);
    backup(leaf, rollout(nodes_[leaf].state, rng));
  }

  // Down the tree by UCT while every action of a node has been tried.
  int select() const {
    int i = 0;
    for (;;) {
      const Node& n = nodes_[i];
      if (n.state.terminal()) return i;
      int best = -1;
      double best_score = -1.0;
      for (int a = 0; a < kActionCount; ++a) {
        const int c = n.children[a];
        if (c < 0) return i;  // an untried action: expand here
        const double score = uct(nodes_[c], n.visits);
        if (score > best_score) {
          best_score = score;
          best = c;
        }
      }
      i = best;
    }
  }

  // Mean return from the node's parent through it, normalised to [0, 1] (returns are at most
  // 1 / (1 - gamma)), plus the exploration bonus.
  double uct(const Node& child, int parent_visits) const {
    const double value =
        (child.reward + limits_.gamma * child.value_sum / child.visits) * (1.0 - limits_.gamma);
    return value + limits_.exploration *
                       std::sqrt(std::log(static_cast<double>(parent_visits)) / child.visits);
  }

  int most_visited_root_action() const {
    int best = kHover, best_visits = -1;
    for (int a = 0; a < kActionCount; ++a) {
      const int c = nodes_[0].children[a];
      const int visits = c < 0 ? 0 : nodes_[c].visits;
      if (visits > best_visits) {
        best_visits = visits;
        best = a;
      }
    }
    return best;
  }

  // Each root action's share of the visits below the root (all 0 before any).
  void root_visit_shares(std::array<double, kActionCount>& shares) const {
    double total = 0.0;
    shares.fill(0.0);
    if (nodes_.empty()) return;
    for (int a = 0; a < kActionCount; ++a) {
      const int c = nodes_[0].children[a];
      shares[a] = c < 0 ? 0.0 : nodes_[c].visits;
      total += shares[a];
    }
    for (double& share : shares) share = total > 0.0 ? share / total : 0.0;
  }

  std::int64_t model_steps() const { return steps_; }
  const std::vector<Node>& nodes() const { return nodes_; }

  // The most nodes it holds, for the memory limit: the root and one per iteration, which are at
  // most `budget` (plan() reserves exactly that).
  static double max_nodes(std::int64_t budget) { return static_cast<double>(budget) + 1.0; }

 private:
  static Node make_node(const Model& state, int parent) {
    Node n{state, parent, {}, 0, 0.0, 0.0};
    n.children.fill(-1);
    return n;
  }

  // Tries the first untried action of `i`; returns the new child.
  int expand(int i) {
    int a = 0;
    while (nodes_[i].children[a] >= 0) ++a;
    Node child = make_node(nodes_[i].state, i);
    child.reward = child.state.step(a);
    ++steps_;
    const int c = static_cast<int>(nodes_.size());
    nodes_[i].children[a] = c;
    nodes_.push_back(child);
    return c;
  }

  // Discounted return of a rollout after `state`.
  double rollout(Model state, Rng& rng) {
    double sum = 0.0, discount = 1.0;
    for (int k = 0; k < limits_.rollout_horizon && steps_ < limits_.budget; ++k) {
      if (state.terminal()) {  // absorbing: the rest of the horizon is known without stepping
        const int left = limits_.rollout_horizon - k;
        sum += discount * state.absorbing_reward() * (1 - std::pow(limits_.gamma, left)) /
               (1 - limits_.gamma);
        break;
      }
      const int action = limits_.random_rollout ? rng.below(kActionCount) : kHover;
      sum += discount * state.step(action);
      ++steps_;
      discount *= limits_.gamma;
    }
    return sum;
  }

  // `tail` is the return after node i; each node stores returns measured after itself.
  void backup(int i, double tail) {
    double ret = tail;
    for (; i >= 0; i = nodes_[i].parent) {
      Node& n = nodes_[i];
      n.visits += 1;
      n.value_sum += ret;
      ret = n.reward + limits_.gamma * ret;
    }
  }

  MctsLimits limits_;
  std::vector<Node> nodes_;
  std::int64_t steps_ = 0;
};

}  // namespace quadplan
