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

 private:
  OpdParams params_;
  ModelView view_;
  OpdTree<PlanningModel> tree_;
};

}  // namespace

OpdLimits read_opd_limits(const ConfigNode& section, OpdLimits limits) {
  limits.budget = section.positive_int("budget", static_cast<int>(limits.budget));
  if (limits.budget < kActionCount) {
    section.child("budget").fail("must be at least " + std::to_string(kActionCount) +
                                 " (one expansion), got " + std::to_string(limits.budget));
  }
  limits.gamma = section.positive("gamma", limits.gamma);
  if (limits.gamma >= 1.0) section.child("gamma").fail("must be in (0, 1)");
  limits.deadline_ms = section.non_negative("deadline_ms", limits.deadline_ms);
  return limits;
}

std::unique_ptr<Planner> make_opd(const ConfigNode& section) {
  OpdParams params;
  params.limits = read_opd_limits(section, params.limits);
  params.reuse_subtree = section.boolean("reuse_subtree", params.reuse_subtree);
  params.model = read_model_options(section);
  return std::make_unique<OpdPlanner>(params);
}

}  // namespace quadplan
