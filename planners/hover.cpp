// Always hovers: the baseline that proves the pipeline (and that doing nothing fails).
#include "planners/registry.hpp"

namespace quadplan {
namespace {

class HoverPlanner final : public Planner {
 public:
  int decide(const Observation&) override { return kHover; }
};

struct HoverParams {
  void visit(FieldVisitor&) {}
};

}  // namespace

PlannerKind hover_planner() {
  return declared_planner<HoverParams>("hover",
                                       "always hovers: the baseline that proves the pipeline",
                                       [](const HoverParams&) -> std::unique_ptr<Planner> {
                                         return std::make_unique<HoverPlanner>();
                                       });
}

}  // namespace quadplan
