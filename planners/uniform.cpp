// The seed's uniform look-ahead tree search: every action sequence to `depth`, then the first
// action of the sequence with the best discounted reward sum.
#include "planners/model_view.hpp"
#include "planners/registry.hpp"

namespace quadplan {
namespace {

struct UniformParams {
  int depth = 3;       // decisions looked ahead (7^depth leaves)
  double gamma = 0.9;  // discount per decision, in (0, 1]
  ModelOptions model;  // clearance source, friction knowledge

  void visit(FieldVisitor& v) {
    v.integer("depth", depth, "decisions", closed(1, 8),
              "decisions looked ahead: every action sequence of this length (7^depth leaves)");
    v.number("gamma", gamma, "", above(0, 1), "discount per decision");
    model.visit(v);
  }
  // Every sequence, depth first: no tree, a copy of the model per level on the stack.
  PlannerCost cost() const { return {look_ahead_steps(depth), 0.0, 0.0, "depth"}; }
};

class UniformPlanner final : public Planner {
 public:
  explicit UniformPlanner(const UniformParams& params) : params_(params), view_(params.model) {}

  int decide(const Observation& observation) override {
    steps_ = 0;
    const PlanningModel root = view_.root(observation);
    int best_action = kHover;
    double best_value = -1.0;
    for (int a = 0; a < kActionCount; ++a) {
      PlanningModel child = root;
      const double value = child.step(a) + params_.gamma * best_tail(child, params_.depth - 1);
      ++steps_;
      if (value > best_value) {
        best_value = value;
        best_action = a;
      }
    }
    return best_action;
  }
  ClearanceSource clearance_source() const override { return params_.model.clearance; }
  std::int64_t model_steps() const override { return steps_; }

 private:
  // Best discounted return of `depth` more steps from `node`, by exhaustive search.
  double best_tail(const PlanningModel& node, int depth) {
    if (depth == 0) return 0.0;
    if (node.terminal()) {
      // Absorbing: every further reward is the same (0 after a crash, 1 at the goal).
      PlanningModel copy = node;
      const double r = copy.step(kHover);
      double sum = 0.0, discount = 1.0;
      for (int d = 0; d < depth; ++d, discount *= params_.gamma) sum += discount * r;
      return sum;
    }
    double best = 0.0;
    for (int a = 0; a < kActionCount; ++a) {
      PlanningModel child = node;
      const double value = child.step(a) + params_.gamma * best_tail(child, depth - 1);
      ++steps_;
      best = std::max(best, value);
    }
    return best;
  }

  UniformParams params_;
  ModelView view_;
  std::int64_t steps_ = 0;
};

}  // namespace

PlannerKind uniform_planner() {
  return declared_planner<UniformParams>(
      "uniform", "the seed's uniform look-ahead tree search (the default planner)",
      [](const UniformParams& params) -> std::unique_ptr<Planner> {
        return std::make_unique<UniformPlanner>(params);
      });
}

}  // namespace quadplan
