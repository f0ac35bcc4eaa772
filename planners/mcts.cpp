// MCTS with UCT selection on the planning model (mcts_tree.hpp).
#include "planners/mcts_tree.hpp"
#include "planners/model_view.hpp"
#include "planners/registry.hpp"

namespace quadplan {
namespace {

class MctsPlanner final : public Planner {
 public:
  MctsPlanner(const MctsLimits& limits, const ModelOptions& model)
      : limits_(limits), view_(model) {}

  void reset(std::uint64_t seed) override { rng_ = Rng(seed, 0x6d637473); }

  int decide(const Observation& observation) override {
    tree_.plan(view_.root(observation), limits_, rng_);
    return tree_.most_visited_root_action();
  }
  ClearanceSource clearance_source() const override { return view_.options().clearance; }
  std::int64_t model_steps() const override { return tree_.model_steps(); }
  bool search_shares(std::array<double, kActionCount>& shares) const override {
    tree_.root_visit_shares(shares);
    return true;
  }

 private:
  MctsLimits limits_;
  ModelView view_;
  MctsTree<PlanningModel> tree_;
  Rng rng_;
};

struct MctsParams {
  MctsLimits limits;
  ModelOptions model;  // clearance source, friction knowledge

  void visit(FieldVisitor& v) {
    v.integer("budget", limits.budget, "model steps", closed(1, 1e8),
              "planning-model steps per decision, rollouts included");
    v.number("gamma", limits.gamma, "", open(0, 1), "discount per decision");
    v.number("exploration", limits.exploration, "", closed(0, 100),
             "UCT constant c, on values normalised to [0, 1]");
    v.choice("rollout", limits.random_rollout, {{"random", true}, {"hover", false}},
             "what rollouts do: random actions, or hover");
    v.integer("rollout_horizon", limits.rollout_horizon, "model steps", closed(0, 10000),
              "model steps per rollout");
    v.number("deadline_ms", limits.deadline_ms, "ms", closed(0, 1e6),
             "wall-clock limit per decision; 0: none (the budget alone). Not reproducible");
    model.visit(v);
  }
  // Every model step counts against the budget, rollouts included.
  PlannerCost cost() const {
    return {static_cast<double>(limits.budget), MctsTree<PlanningModel>::max_nodes(limits.budget),
            sizeof(MctsTree<PlanningModel>::Node), "budget"};
  }
};

}  // namespace

PlannerKind mcts_planner() {
  return declared_planner<MctsParams>(
      "mcts", "Monte Carlo tree search with UCT selection on the planning model",
      [](const MctsParams& params) -> std::unique_ptr<Planner> {
        return std::make_unique<MctsPlanner>(params.limits, params.model);
      });
}

}  // namespace quadplan
