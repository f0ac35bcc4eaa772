#include "tools/runs/result_table.hpp"

#include <cstdio>

#include "tools/runs/outputs.hpp"

namespace quadplan {
namespace {

struct ColumnSpec {
  ResultColumn column;
  const char* header;
  std::string (*cell)(const Summary& s);
};

// The one list: each column's header and how its cell is written.
const ColumnSpec kColumns[] = {
    {ResultColumn::kEpisodes, "episodes",
     [](const Summary& s) { return std::to_string(s.episodes); }},
    {ResultColumn::kSuccess, "success",
     [](const Summary& s) { return fixed(s.success_fraction, 3); }},
    {ResultColumn::kSuccessCi, "95% CI",
     [](const Summary& s) {
       return fixed(s.success_ci95_low, 3) + "-" + fixed(s.success_ci95_high, 3);
     }},
    {ResultColumn::kCollisions, "collisions",
     [](const Summary& s) { return std::to_string(s.collisions); }},
    {ResultColumn::kOutOfBounds, "out of bounds",
     [](const Summary& s) { return std::to_string(s.out_of_bounds); }},
    {ResultColumn::kTimeLimits, "time limits",
     [](const Summary& s) { return std::to_string(s.timeouts); }},
    {ResultColumn::kPlannerErrors, "planner errors",
     [](const Summary& s) { return std::to_string(s.planner_errors); }},
    {ResultColumn::kMeanDecision, "mean decision (ms)",
     [](const Summary& s) { return fixed(s.mean_decision_time_s * 1e3, 3); }},
    {ResultColumn::kP99Decision, "p99 decision (ms)",
     [](const Summary& s) { return fixed(s.p99_decision_time_s * 1e3, 3); }},
    {ResultColumn::kPathLength, "mean path length (m)",
     [](const Summary& s) { return fixed(s.mean_path_length, 2); }},
    {ResultColumn::kMeanSteps, "mean steps",
     [](const Summary& s) { return fixed(s.mean_steps, 1); }},
    {ResultColumn::kWall, "wall (s)", [](const Summary& s) { return fixed(s.wall_time_s, 2); }},
};

const ColumnSpec& spec(ResultColumn column) {
  for (const ColumnSpec& c : kColumns) {
    if (c.column == column) return c;
  }
  return kColumns[0];  // not reached: every column is listed
}

}  // namespace

std::string table_cell(const std::string& text) {
  std::string out;
  for (const char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string result_table(const std::vector<std::string>& name_headers,
                         const std::vector<ResultColumn>& columns,
                         const std::vector<ResultRow>& rows) {
  std::string header = "|", rule = "|";
  for (const std::string& name : name_headers) header += " " + name + " |";
  for (const ResultColumn c : columns) header += std::string(" ") + spec(c).header + " |";
  for (std::size_t i = 0; i < name_headers.size() + columns.size(); ++i) rule += "---|";
  std::string text = header + "\n" + rule + "\n";
  for (const ResultRow& row : rows) {
    text += "|";
    // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on " " + std::string.
    for (const std::string& name : row.names) {
      text += ' ';
      text += table_cell(name);
      text += " |";
    }
    for (const ResultColumn c : columns) {
      text += ' ';
      text += spec(c).cell(row.summary);
      text += " |";
    }
    text += "\n";
  }
  return text;
}

std::string summary_table(const Scenario& scenario, const Summary& summary) {
  using C = ResultColumn;
  std::vector<ResultColumn> columns = {C::kEpisodes,   C::kSuccess,     C::kSuccessCi,
                                       C::kCollisions, C::kOutOfBounds, C::kTimeLimits};
  // Only planners outside quadplan (a process) can fail themselves: shown when one did.
  if (summary.planner_errors > 0) columns.push_back(C::kPlannerErrors);
  columns.insert(columns.end(), {C::kMeanDecision, C::kP99Decision, C::kMeanSteps, C::kWall});
  return result_table({"scenario", "planner"}, columns,
                      {{{scenario.name, planner_kind(scenario)}, summary}});
}

std::string fixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

}  // namespace quadplan
