// Always hovers: the baseline that proves the pipeline (and that doing nothing fails).
#include "planners/registry.hpp"

namespace quadplan {
namespace {

class HoverPlanner final : public Planner {
 public:
  int decide(const Observation&) override { return kHover; }
};

}  // namespace

std::unique_ptr<Planner> make_hover(const ConfigNode&) {
  return std::make_unique<HoverPlanner>();
}

}  // namespace quadplan
