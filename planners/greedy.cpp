// One-step look-ahead on the planning model: the action with the best immediate reward.
#include "planners/model_view.hpp"
#include "planners/registry.hpp"

namespace quadplan {
namespace {

class GreedyPlanner final : public Planner {
 public:
  explicit GreedyPlanner(const ModelOptions& options) : view_(options) {}

  int decide(const Observation& observation) override {
    const PlanningModel root = view_.root(observation);
    int best_action = kHover;
    double best_reward = -1.0;
    for (int a = 0; a < kActionCount; ++a) {
      PlanningModel child = root;
      const double reward = child.step(a);
      if (reward > best_reward) {  // ties keep the lower action: deterministic
        best_reward = reward;
        best_action = a;
      }
    }
    return best_action;
  }
  ClearanceSource clearance_source() const override { return view_.options().clearance; }
  std::int64_t model_steps() const override { return kActionCount; }

 private:
  ModelView view_;
};

}  // namespace

PlannerKind greedy_planner() {
  return declared_planner<ModelOptions>(
      "greedy", "one-step look-ahead: the action with the best immediate reward",
      [](const ModelOptions& options) -> std::unique_ptr<Planner> {
        return std::make_unique<GreedyPlanner>(options);
      });
}

}  // namespace quadplan
