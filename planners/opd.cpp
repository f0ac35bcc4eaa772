// OPD: optimistic planning for deterministic systems on the planning model (opd_tree.hpp).
#include "planners/model_view.hpp"
#include "planners/opd_tree.hpp"
#include "planners/registry.hpp"

namespace quadplan {
namespace {

struct OpdParams {
  OpdLimits limits;            // budget (model steps), gamma, deadline_ms
  bool reuse_subtree = false;  // keep the chosen action's subtree for the next decision
  ModelOptions model;          // clearance source, friction knowledge

  void visit(FieldVisitor& v) {
    visit_opd_limits(v, limits);
    v.boolean("reuse_subtree", reuse_subtree,
              "keep the chosen action's subtree for the next decision");
    model.visit(v);
  }
  PlannerCost cost() const {
    return {static_cast<double>(limits.budget),
            OpdTree<PlanningModel>::max_nodes(limits.budget, reuse_subtree),
            sizeof(OpdTree<PlanningModel>::Node), "budget"};
  }
};

class OpdPlanner final : public Planner {
 public:
  explicit OpdPlanner(const OpdParams& params) : params_(params), view_(params.model) {}

  void reset(std::uint64_t) override { tree_ = OpdTree<PlanningModel>(); }

  int decide(const Observation& observation) override {
    tree_.plan(view_.root(observation), params_.limits);
    const int action = tree_.best_action();
    if (params_.reuse_subtree) tree_.reuse(action, observation.planning->period);
    return action;
  }
  ClearanceSource clearance_source() const override { return params_.model.clearance; }
  std::int64_t model_steps() const override { return tree_.model_steps(); }
  // Not with reuse_subtree: by then the tree is rooted at the next decision.
  bool search_shares(std::array<double, kActionCount>& shares) const override {
    if (params_.reuse_subtree) return false;
    tree_.root_node_shares(shares);
    return true;
  }

 private:
  OpdParams params_;
  ModelView view_;
  OpdTree<PlanningModel> tree_;
};

}  // namespace

void visit_opd_limits(FieldVisitor& v, OpdLimits& limits) {
  v.integer("budget", limits.budget, "model steps", closed(kActionCount, 1e8),
            "planning-model steps per decision (budget / 7 expansions; at least one)");
  v.number("gamma", limits.gamma, "", open(0, 1), "discount per decision");
  v.number("deadline_ms", limits.deadline_ms, "ms", closed(0, 1e6),
           "wall-clock limit per decision; 0: none (the budget alone). Not reproducible");
}

PlannerKind opd_planner() {
  return declared_planner<OpdParams>(
      "opd", "optimistic planning for deterministic systems (OPD) on the planning model",
      [](const OpdParams& params) -> std::unique_ptr<Planner> {
        return std::make_unique<OpdPlanner>(params);
      });
}

}  // namespace quadplan
