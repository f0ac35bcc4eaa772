// MCTS with UCT selection (Kocsis & Szepesvari 2006) on the planning model. The budget counts
// every model step, rollouts included, in the same unit as OPD's.
#include <cmath>

#include "planners/model_view.hpp"
#include "planners/registry.hpp"
#include "world/random.hpp"

namespace quadplan {
namespace {

struct MctsParams {
  std::int64_t budget = 700;  // planning-model steps per decision, rollouts included
  double gamma = 0.9;         // discount per decision, in (0, 1)
  // UCT constant c on values normalised to [0, 1]. Siblings differ little here (rewards are
  // 1 / (1 + distance)), so c = 1 spreads visits almost evenly; 0.3 lets values decide.
  double exploration = 0.3;
  bool random_rollout = true;  // `rollout: random | hover`
  int rollout_horizon = 10;    // model steps per rollout
  ModelOptions model;          // clearance source, friction knowledge
};

class MctsPlanner final : public Planner {
 public:
  explicit MctsPlanner(const MctsParams& params) : params_(params), view_(params.model) {
    nodes_.reserve(static_cast<std::size_t>(params.budget) + 1);
  }

  void reset(std::uint64_t seed) override { rng_ = Rng(seed, 0x6d637473); }

  int decide(const Observation& observation) override {
    nodes_.clear();
    nodes_.push_back(Node{view_.root(observation), -1, {}, 0, 0.0, 0.0});
    nodes_[0].children.fill(-1);
    steps_ = 0;
    // Every iteration normally costs a step; the iteration cap ends a search whose every
    // branch is terminal (nothing left to simulate).
    for (std::int64_t iteration = 0; steps_ < params_.budget && iteration < params_.budget;
         ++iteration) {
      int leaf = select();
      if (!nodes_[leaf].state.terminal()) leaf = expand(leaf);
      const double tail = rollout(nodes_[leaf].state);
      backup(leaf, tail);
    }
    return most_visited_root_action();
  }
  ClearanceSource clearance_source() const override { return params_.model.clearance; }
  std::int64_t model_steps() const override { return steps_; }

 private:
  struct Node {
    PlanningModel state;
    int parent = -1;
    std::array<int, kActionCount> children{};  // -1: not tried yet
    int visits = 0;
    double value_sum = 0.0;  // sum of the discounted returns seen from this node
    double reward = 0.0;     // reward of the step into this node
  };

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
        const Node& child = nodes_[c];
        // Normalise returns (at most 1 / (1 - gamma)) to [0, 1] so c means the same for any gamma.
        const double value =
            (child.reward + params_.gamma * child.value_sum / child.visits) * (1.0 - params_.gamma);
        const double score =
            value +
            params_.exploration * std::sqrt(std::log(static_cast<double>(n.visits)) / child.visits);
        if (score > best_score) {
          best_score = score;
          best = c;
        }
      }
      i = best;
    }
  }

  // Tries the first untried action of `i`; returns the new child.
  int expand(int i) {
    int a = 0;
    while (nodes_[i].children[a] >= 0) ++a;
    Node child{nodes_[i].state, i, {}, 0, 0.0, 0.0};
    child.children.fill(-1);
    child.reward = child.state.step(a);
    ++steps_;
    const int c = static_cast<int>(nodes_.size());
    nodes_[i].children[a] = c;
    nodes_.push_back(child);
    return c;
  }

  // Discounted return of a rollout from `start` (the node's own reward excluded).
  double rollout(PlanningModel state) {
    double sum = 0.0, discount = 1.0;
    for (int k = 0; k < params_.rollout_horizon && steps_ < params_.budget; ++k) {
      if (state.terminal()) {  // absorbing: the rest of the horizon is known without stepping
        const int left = params_.rollout_horizon - k;
        sum += discount * state.absorbing_reward() * (1 - std::pow(params_.gamma, left)) /
               (1 - params_.gamma);
        break;
      }
      const int action = params_.random_rollout ? rng_.below(kActionCount) : kHover;
      sum += discount * state.step(action);
      ++steps_;
      discount *= params_.gamma;
    }
    return sum;
  }

  // `tail` is the return after node i; each node stores returns measured from itself.
  void backup(int i, double tail) {
    double ret = tail;
    for (; i >= 0; i = nodes_[i].parent) {
      Node& n = nodes_[i];
      n.visits += 1;
      n.value_sum += ret;
      ret = n.reward + params_.gamma * ret;
    }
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

  MctsParams params_;
  ModelView view_;
  std::vector<Node> nodes_;
  Rng rng_;
  std::int64_t steps_ = 0;
};

}  // namespace

std::unique_ptr<Planner> make_mcts(const ConfigNode& section) {
  MctsParams params;
  params.budget = section.positive_int("budget", static_cast<int>(params.budget));
  params.gamma = section.positive("gamma", params.gamma);
  if (params.gamma >= 1.0) section.child("gamma").fail("must be in (0, 1)");
  params.exploration = section.non_negative("exploration", params.exploration);
  params.random_rollout = section.choice("rollout", "random", {"random", "hover"}) == "random";
  params.rollout_horizon = section.non_negative_int("rollout_horizon", params.rollout_horizon);
  params.model = read_model_options(section);
  return std::make_unique<MctsPlanner>(params);
}

}  // namespace quadplan
