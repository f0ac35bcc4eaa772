// `quadplan schema --markdown`: the reference tables of scenarios/README.md, generated from the
// field declarations (agents/scenario_fields.cpp) and the planner registry.
#pragma once

#include <string>

namespace quadplan {

// "fields": the scenario sections' tables; "planners": one table per planner kind.
std::string markdown_reference(const std::string& part);

}  // namespace quadplan
