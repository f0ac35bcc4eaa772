// The markdown tables of results: `quadplan run`'s (one row, printed) and `quadplan bench`'s (a
// row per planner, table.md), their columns taken from one list.
#pragma once

#include <string>
#include <vector>

#include "agents/scenario.hpp"
#include "tools/runs/runner.hpp"

namespace quadplan {

// The columns a summary gives, in the order tables show them.
enum class ResultColumn {
  kEpisodes,
  kSuccess,
  kSuccessCi,
  kCollisions,
  kOutOfBounds,
  kTimeLimits,
  kPlannerErrors,
  kMeanDecision,
  kP99Decision,
  kPathLength,
  kMeanSteps,
  kWall,
};

struct ResultRow {
  std::vector<std::string> names;  // what the row is: one cell per name header
  Summary summary;
};

// Text for a markdown table cell: a '|' would end the cell, so it is escaped.
std::string table_cell(const std::string& text);

// A markdown table: the name headers, then the columns' headers; a '|' in a name is escaped.
std::string result_table(const std::vector<std::string>& name_headers,
                         const std::vector<ResultColumn>& columns,
                         const std::vector<ResultRow>& rows);

// `quadplan run`'s table: the scenario and its planner, episodes, outcomes, decision times,
// mean steps and wall time.
std::string summary_table(const Scenario& scenario, const Summary& summary);

// `value` with `digits` decimals, as every table and page shows a figure ("%.*f").
std::string fixed(double value, int digits);

}  // namespace quadplan
