#include "tools/cli/schema_command.hpp"

#include <cctype>
#include <vector>

#include "agents/config_node.hpp"
#include "agents/scenario_fields.hpp"
#include "planners/registry.hpp"
#include "tools/stress/stress.hpp"

namespace quadplan {
namespace {

std::string table(const std::vector<FieldDoc>& rows) {
  std::string text = "| field | default | unit | range | meaning |\n|---|---|---|---|---|\n";
  for (const FieldDoc& f : rows) {
    const std::string shown = f.default_text.empty() ? "" : "`" + f.default_text + "`";
    text +=
        "| `" + f.name + "` | " + shown + " | " + f.unit + " | " + f.range + " | " + f.doc + " |\n";
  }
  return text;
}

std::string field_reference() {
  Scenario defaults;
  DocFields docs;
  visit_fields(docs, defaults);
  // The planner sections are declared by the registry (below).
  docs.rows.push_back({"", "planner", "{kind: uniform}", "", "map",
                       "what `quadplan run` flies: see [planner](#planner)"});
  docs.rows.push_back({"", "compare", "", "", "list of maps",
                       "what `quadplan bench` flies: see [compare](#compare)"});
  std::vector<std::string> sections;  // in the order they are declared
  for (const FieldDoc& row : docs.rows) {
    if (std::find(sections.begin(), sections.end(), row.section) == sections.end()) {
      sections.push_back(row.section);
    }
  }
  std::string text;
  for (const std::string& section : sections) {
    std::vector<FieldDoc> rows;
    for (const FieldDoc& row : docs.rows) {
      if (row.section == section) rows.push_back(row);
    }
    text += "### " + (section.empty() ? std::string("top level") : "`" + section + "`") + "\n\n";
    text += table(rows) + "\n";
  }
  return text;
}

// One kind's heading, its doc as a sentence and its parameter table.
std::string kind_reference(const std::string& name, std::string doc,
                           const std::vector<FieldDoc>& fields) {
  doc[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(doc[0])));
  return "### `" + name + "`\n\n" + doc + ".\n\n" +
         (fields.empty() ? "No parameters.\n\n" : table(fields) + "\n");
}

std::string planner_reference() {
  std::string text;
  for (const PlannerKind& row : planner_registry()) {
    text += kind_reference(row.kind, row.doc, row.parameters());
  }
  return text;
}

std::string stress_reference() {
  std::string text;
  for (const StressMethodKind& row : stress_methods()) {
    text += kind_reference(row.name, row.doc, row.parameters());
  }
  return text;
}

}  // namespace

std::string markdown_reference(const std::string& part) {
  if (part == "fields") return field_reference();
  if (part == "planners") return planner_reference();
  if (part == "stress") return stress_reference();
  throw InputError("--part " + part + ": must be fields, planners or stress");
}

}  // namespace quadplan
