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

 private:
  MctsLimits limits_;
  ModelView view_;
  MctsTree<PlanningModel> tree_;
  Rng rng_;
};

}  // namespace

std::unique_ptr<Planner> make_mcts(const ConfigNode& section) {
  MctsLimits limits;
  limits.budget = section.positive_int("budget", static_cast<int>(limits.budget));
  limits.gamma = section.positive("gamma", limits.gamma);
  if (limits.gamma >= 1.0) section.child("gamma").fail("must be in (0, 1)");
  limits.exploration = section.non_negative("exploration", limits.exploration);
  limits.random_rollout = section.choice("rollout", "random", {"random", "hover"}) == "random";
  limits.rollout_horizon = section.non_negative_int("rollout_horizon", limits.rollout_horizon);
  limits.deadline_ms = section.non_negative("deadline_ms", limits.deadline_ms);
  return std::make_unique<MctsPlanner>(limits, read_model_options(section));
}

}  // namespace quadplan
