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

struct GreedyParams {
  ModelOptions options;  // clearance source, friction knowledge

  void visit(FieldVisitor& v) { options.visit(v); }
  PlannerCost cost() const { return {static_cast<double>(kActionCount), 0.0, 0.0, ""}; }
};

}  // namespace

PlannerKind greedy_planner() {
  return declared_planner<GreedyParams>(
      "greedy", "one-step look-ahead: the action with the best immediate reward",
      [](const GreedyParams& params) -> std::unique_ptr<Planner> {
        return std::make_unique<GreedyPlanner>(params.options);
      });
}

}  // namespace quadplan
