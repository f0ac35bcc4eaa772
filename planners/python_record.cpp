// `python`: the record of a planner object from Python (quadplan.run, bench and stress with
// planner=obj), as summary.json and the failure files of a stress search name it. The object
// cannot be rebuilt from a file, so the kind flies only from Python, with planner= again.
#include "planners/registry.hpp"

namespace quadplan {

PlannerKind python_planner() {
  PlannerKind row;
  row.kind = "python";
  row.doc =
      "a planner object from Python (quadplan.run, bench, stress with planner=): flown "
      "from Python only";
  row.make = [](const ConfigNode& section, ActionSpace) -> std::unique_ptr<Planner> {
    section.fail(
        "kind python: a planner object from Python; fly this file from Python with "
        "quadplan.run(FILE, planner=YourPlanner())");
  };
  row.continuous_actions = true;  // as the object decides: quadplan.run checks its answers
  row.resolve = [](const ConfigNode& section) {
    YAML::Node map(YAML::NodeType::Map);
    map["class"] = section.string("class", "");
    return map;
  };
  row.cost = [](const ConfigNode& section) {
    section.string("class", "");
    return PlannerCost{};
  };
  row.parameters = [] {
    return std::vector<FieldDoc>{{"", "class", "\"\"", "", "a text",
                                  "the object's class (Python's __qualname__), for the record"}};
  };
  return row;
}

}  // namespace quadplan
