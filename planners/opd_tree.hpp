// Optimistic planning for deterministic systems (Hren & Munos 2008) over any model with
//   double step(int action)    reward in [0, 1]
//   bool terminal()            absorbing from then on
//   double absorbing_reward()  the reward of every step once terminal
// A node's lower bound is the discounted reward of its path, its upper bound that plus
// gamma^depth / (1 - gamma); the leaf with the highest upper bound is expanded (every action
// simulated) and bounds are backed up to the root. Nodes live in one vector reused between
// decisions: no allocation per expansion once it has grown to the budget.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "agents/quadrotor.hpp"
#include "planners/search_budget.hpp"

namespace quadplan {

struct OpdLimits {
  std::int64_t budget = 700;  // planning-model steps per decision (budget / 7 expansions)
  double gamma = 0.9;         // discount per decision, in (0, 1)
  double deadline_ms = 0.0;   // wall-clock limit per decision; 0: none (budget only)
};

template <class Model>
class OpdTree {
 public:
  struct Node {
    Model state;
    int parent = -1;
    int first_child = -1;  // children are contiguous, one per action; -1 for a leaf
    int depth = 0;
    double path = 0.0;   // discounted rewards along the path from the root
    double lower = 0.0;  // the path's value, backed up as the best descendant's
    double upper = 0.0;  // optimistic bound, backed up as a max
  };

  // Grows the tree from `root` within `limits`: afresh, or from the subtree reuse() kept.
  void plan(const Model& root, const OpdLimits& limits) {
    SearchBudget search(limits.budget, limits.deadline_ms);
    gamma_ = limits.gamma;
    steps_ = 0;
    if (!rerooted_) {
      nodes_.clear();
      nodes_.push_back(Node{root, -1, -1, 0, 0.0, 0.0, 1.0 / (1.0 - gamma_)});
      if (root.terminal()) settle(nodes_[0]);
    } else {
      nodes_[0].state = root;  // the observed state replaces the predicted one
    }
    rerooted_ = false;
    budget_ = limits.budget;
    // Exactly what this search may add: push_back never doubles the vector past max_nodes().
    nodes_.reserve(nodes_.size() + static_cast<std::size_t>(limits.budget));
    while (search.allows(steps_, kActionCount)) {
      const int leaf = optimistic_leaf();
      if (leaf < 0) break;  // the best path is exactly known: nothing left to learn
      expand(leaf);
      backup(leaf);
    }
  }

  // The root action with the best lower bound. Ties go to the higher upper bound: inside the
  // safety distance every reward is 0, and this still prefers a branch that may recover over
  // one known to crash. Then the lower action, so hover first.
  int best_action() const {
    const Node& root = nodes_[0];
    if (root.first_child < 0) return kHover;
    int best = 0;
    for (int a = 1; a < kActionCount; ++a) {
      const Node& n = nodes_[root.first_child + a];
      const Node& b = nodes_[root.first_child + best];
      if (n.lower > b.lower || (n.lower == b.lower && n.upper > b.upper)) best = a;
    }
    return best;
  }

  // Keeps the subtree under `action` as the next decision's tree: values re-based on the new
  // root, states moved one period back in time (`period` s) to match the next snapshot. At most
  // the last budget + 1 nodes are kept, the shallowest (breadth first): a node whose children do
  // not fit becomes a leaf that keeps its backed-up bounds (still bounds on its paths' values).
  // Untrimmed, the kept part could grow by up to a budget at every decision.
  void reuse(int action, double period) {
    const Node& root = nodes_[0];
    if (root.first_child < 0) return;
    const int keep = root.first_child + action;
    const double offset = nodes_[keep].path;  // the reward of the step taken
    const std::size_t most = static_cast<std::size_t>(budget_) + 1;
    spare_.clear();
    spare_.reserve(most);
    // Breadth-first copy keeps each node's children contiguous in the new vector.
    spare_.push_back(nodes_[keep]);
    spare_[0].parent = -1;
    for (std::size_t i = 0; i < spare_.size(); ++i) {
      const int old_first = spare_[i].first_child;
      if (old_first >= 0 && spare_.size() + kActionCount > most) {
        spare_[i].first_child = -1;
      } else if (old_first >= 0) {
        spare_[i].first_child = static_cast<int>(spare_.size());
        for (int a = 0; a < kActionCount; ++a) {
          Node child = nodes_[old_first + a];
          child.parent = static_cast<int>(i);
          spare_.push_back(child);
        }
      }
    }
    for (Node& n : spare_) {
      n.depth -= 1;
      n.path = (n.path - offset) / gamma_;
      n.lower = (n.lower - offset) / gamma_;
      n.upper = (n.upper - offset) / gamma_;
      n.state.shift_time(-period);
    }
    std::swap(nodes_, spare_);
    rerooted_ = true;
  }

  // Each root action's share of the nodes below the root (all 0 for an unexpanded root): where
  // the optimistic search spent itself. Walks each node up to the root: no scratch memory.
  void root_node_shares(std::array<double, kActionCount>& shares) const {
    shares.fill(0.0);
    if (nodes_.empty() || nodes_[0].first_child < 0) return;
    const int first = nodes_[0].first_child;
    for (std::size_t i = 1; i < nodes_.size(); ++i) {
      int n = static_cast<int>(i);
      while (nodes_[n].parent != 0) n = nodes_[n].parent;
      shares[n - first] += 1.0;
    }
    for (double& share : shares) share /= static_cast<double>(nodes_.size() - 1);
  }

  std::int64_t model_steps() const { return steps_; }
  const std::vector<Node>& nodes() const { return nodes_; }
  std::size_t capacity() const { return nodes_.capacity() + spare_.capacity(); }  // nodes

  // The most nodes its two vectors hold at once (their capacity), for the memory limit: a fresh
  // search's budget + 1; with reuse, each vector up to a kept part (budget + 1) and a budget more.
  static double max_nodes(std::int64_t budget, bool reuse) {
    const double fresh = static_cast<double>(budget) + 1.0;
    return reuse ? 2.0 * (fresh + static_cast<double>(budget)) : fresh;
  }

 private:
  // A terminal node's future is known: its bounds meet.
  void settle(Node& n) const {
    n.lower += std::pow(gamma_, n.depth) * n.state.absorbing_reward() / (1.0 - gamma_);
    n.upper = n.lower;
  }

  // Follows the children with the highest upper bound down to a leaf; -1 if that leaf is
  // terminal (its exact value beats every bound, so the search is done).
  int optimistic_leaf() const {
    int i = 0;
    while (nodes_[i].first_child >= 0) {
      const int first = nodes_[i].first_child;
      int best = first;
      for (int c = first + 1; c < first + kActionCount; ++c) {
        if (nodes_[c].upper > nodes_[best].upper) best = c;
      }
      i = best;
    }
    return nodes_[i].state.terminal() ? -1 : i;
  }

  void expand(int leaf) {
    const int first = static_cast<int>(nodes_.size());
    nodes_[leaf].first_child = first;
    const int depth = nodes_[leaf].depth + 1;
    const double discount = std::pow(gamma_, depth - 1);
    for (int a = 0; a < kActionCount; ++a) {
      Node child{nodes_[leaf].state, leaf, -1, depth, nodes_[leaf].path, 0.0, 0.0};
      child.path += discount * child.state.step(a);
      child.lower = child.path;
      child.upper = child.lower + discount * gamma_ / (1.0 - gamma_);
      if (child.state.terminal()) settle(child);
      nodes_.push_back(child);
    }
    steps_ += kActionCount;
  }

  void backup(int i) {
    for (; i >= 0; i = nodes_[i].parent) {
      Node& n = nodes_[i];
      double lower = nodes_[n.first_child].lower, upper = nodes_[n.first_child].upper;
      for (int c = n.first_child + 1; c < n.first_child + kActionCount; ++c) {
        lower = std::max(lower, nodes_[c].lower);
        upper = std::max(upper, nodes_[c].upper);
      }
      n.lower = lower;
      n.upper = upper;
    }
  }

  std::vector<Node> nodes_, spare_;
  double gamma_ = 0.9;
  std::int64_t steps_ = 0;
  std::int64_t budget_ = 0;  // the last search's, for reuse()
  bool rerooted_ = false;
};

}  // namespace quadplan
