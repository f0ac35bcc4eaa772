// The run folder's reader; its names and its writer are in run_folder.cpp.
#include "tools/runs/run_folder.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "agents/config_node.hpp"
#include "agents/quadrotor.hpp"
#include "tools/runs/run_folder_input.hpp"

namespace quadplan {
namespace fs = std::filesystem;
using namespace run_folder;
namespace {

constexpr std::size_t kMaxCsvLine = 1024;  // characters; a recorded row takes about 150
// Characters of an episodes.jsonl line: about 400, and up to 24 per decision time.
std::size_t max_json_line(const Scenario& s) {
  return 4096 + 24 * static_cast<std::size_t>(std::max(0, s.task.max_steps));
}
constexpr std::uintmax_t kMaxScenarioBytes = 16u << 20;

// What a file may hold: at most `lines` non-empty lines of at most `length` characters each;
// `expected` says what they are, for the messages ("a header and 21 rows (...)").
struct LineLimit {
  std::uintmax_t lines = 0;
  std::size_t length = 0;
  std::string expected;
  std::uintmax_t bytes() const {
    const std::uintmax_t per_line = length + 1;
    return lines > std::numeric_limits<std::uintmax_t>::max() / per_line
               ? std::numeric_limits<std::uintmax_t>::max()
               : lines * per_line;
  }
};

// The file's lines, empty ones included (line i + 1 is element i), from the regular file
// `relative` inside `dir` (tools/runs/run_folder_input.hpp). Refuses a file larger than the limit
// allows before reading it, and stops at the first line too long or too many. With `raw`, the bytes
// read are appended there too.
std::vector<std::string> lines_of(const fs::path& dir, const fs::path& relative,
                                  const LineLimit& limit, std::string* raw = nullptr) {
  InputFile in(dir, relative);
  const fs::path& file = in.path();
  if (in.size() > limit.bytes()) {
    bad_input(file, 0,
              "too large: " + std::to_string(in.size()) + " bytes; it should hold " +
                  limit.expected + ", lines of at most " + std::to_string(limit.length) +
                  " characters (at most " + std::to_string(limit.bytes()) + " bytes)");
  }
  std::vector<std::string> lines;
  std::uintmax_t filled = 0;
  std::string line;
  auto end_line = [&] {
    if (!line.empty() && ++filled > limit.lines) {
      bad_input(file, static_cast<int>(lines.size()) + 1,
                "more lines than expected: it should hold " + limit.expected);
    }
    lines.push_back(std::move(line));
    line.clear();
  };
  // The size was checked above, but the file may still grow while it is read.
  std::uintmax_t read = 0;
  char buffer[1 << 16];
  while (const std::size_t got = in.read(buffer, sizeof buffer)) {
    read += got;
    if (read > limit.bytes()) bad_input(file, 0, "too large: it grew while being read");
    if (raw != nullptr) raw->append(buffer, got);
    for (std::size_t i = 0; i < got; ++i) {
      const char c = buffer[i];
      if (c == '\n') {
        end_line();
      } else if (line.size() >= limit.length) {
        bad_input(file, static_cast<int>(lines.size()) + 1,
                  "line longer than " + std::to_string(limit.length) + " characters");
      } else {
        line.push_back(c);
      }
    }
  }
  if (!line.empty()) end_line();
  return lines;
}

Eigen::Vector3d vector_field(const JsonFields& f, const char* key) {
  const nlohmann::json& v = f.get(key);
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
      !v[2].is_number()) {
    f.bad(key, "expected [x, y, z], got " + v.dump());
  }
  const Eigen::Vector3d x(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  if (!x.allFinite()) f.bad(key, "expected finite numbers, got " + v.dump());
  return x;
}

// The writer's 16 hex digits.
std::uint64_t hash_field(const JsonFields& f, const char* key) {
  const nlohmann::json& v = f.get(key);
  const std::string* text = v.is_string() ? v.get_ptr<const std::string*>() : nullptr;
  std::uint64_t x = 0;
  if (text != nullptr && text->size() == 16) {
    const char* end = text->data() + text->size();
    const auto [stop, error] = std::from_chars(text->data(), end, x, 16);
    if (error == std::errc() && stop == end) return x;
  }
  f.bad(key, "expected 16 hexadecimal digits, got " + v.dump());
}

// One CSV file with an exact header; every row has that many fields. At most `rows` rows.
struct Csv {
  fs::path file;
  std::vector<std::vector<std::string>> rows;  // row i is on line lines_[i]
  std::vector<std::string> header;

  Csv(const fs::path& dir, const fs::path& relative, const std::string& expected_header,
      std::uintmax_t max_rows, const std::string& rows_are, std::string* raw)
      : file(dir / relative) {
    const fs::path& f = file;
    const std::vector<std::string> lines =
        lines_of(dir, relative, {max_rows + 1, kMaxCsvLine, "a header and " + rows_are}, raw);
    if (lines.empty() || lines[0] != expected_header) {
      bad_input(f, 1, "header: expected '" + expected_header + "'");
    }
    header = split(expected_header);
    for (std::size_t i = 1; i < lines.size(); ++i) {
      if (lines[i].empty()) continue;
      rows.push_back(split(lines[i]));
      lines_.push_back(static_cast<int>(i) + 1);
      if (rows.back().size() != header.size()) {
        bad_input(f, static_cast<int>(i) + 1,
                  "expected " + std::to_string(header.size()) + " fields, got " +
                      std::to_string(rows.back().size()));
      }
    }
  }
  static std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> fields;
    std::stringstream in(line);
    for (std::string field; std::getline(in, field, ',');) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    return fields;
  }
  double number(std::size_t row, std::size_t column) const {
    const std::string& text = rows[row][column];
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(text, &used);
    } catch (const std::exception&) {
      used = std::string::npos;
    }
    if (used != text.size() || !std::isfinite(v)) {
      bad_input(file, line(row), header[column] + ": expected a number, got '" + text + "'");
    }
    return v;
  }
  int line(std::size_t row) const { return lines_[row]; }

 private:
  std::vector<int> lines_;
};

int action_index(const std::string& name) {
  for (int a = 0; a < kActionCount; ++a) {
    if (name == action_name(a)) return a;
  }
  return -1;
}

// What one episodes.jsonl line says (no trajectory: that is in the episode's files).
EpisodeResult read_episode_line(const fs::path& jsonl, const Scenario& s, const nlohmann::json& j,
                                int line) {
  namespace key = episode_key;
  const JsonFields f(j, jsonl.string() + ":" + std::to_string(line));
  EpisodeResult e;
  e.index = static_cast<int>(
      f.whole(key::kIndex, 0, s.episodes - 1,
              std::string("episodes in ") + kScenarioFile + " is " + std::to_string(s.episodes)));
  e.seed = f.unsigned_whole(key::kSeed);
  e.steps = static_cast<int>(
      f.whole(key::kSteps, 0, s.task.max_steps, std::string("task.max_steps in ") + kScenarioFile));
  e.start = vector_field(f, key::kStart);
  e.goal = vector_field(f, key::kGoal);
  const nlohmann::json& outcome = f.get(key::kOutcome);
  e.outcome = Outcome::kRunning;
  for (Outcome o : kEndOutcomes) {
    if (outcome.is_string() && outcome.get<std::string>() == outcome_name(o)) e.outcome = o;
  }
  if (e.outcome == Outcome::kRunning) f.bad(key::kOutcome, "unknown " + outcome.dump());
  if (e.outcome == Outcome::kPlannerError) e.planner_error = f.text_or(key::kPlannerError, "");
  e.episode_return = f.number(key::kReturn);
  e.path_length = f.number(key::kPathLength);
  e.min_clearance = f.number(key::kMinClearance);
  e.trajectory_hash = hash_field(f, key::kTrajectoryHash);
  // One per step.
  e.decision_times_s = f.numbers(key::kDecisionTimes, static_cast<std::size_t>(e.steps), 0.0);
  return e;
}

}  // namespace

void read_episode_files(const fs::path& dir, const Scenario& s, EpisodeResult& e, int line,
                        EpisodeFileTexts* texts) {
  const fs::path jsonl = dir / kEpisodesFile;
  const std::string where = jsonl.filename().string() + ":" + std::to_string(line);
  e.trajectory.clear();
  e.obstacle_centers.clear();
  e.obstacle_radii.clear();

  // steps <= task.max_steps, so the row counts (and the files' sizes) are bounded.
  const std::uintmax_t decisions = static_cast<std::uintmax_t>(e.steps) + 1;
  const bool continuous = s.task.actions == ActionSpace::kContinuous;
  const Csv t(dir, trajectory_file(e.index), trajectory_header(s.task.actions), decisions,
              std::to_string(decisions) + " rows (steps + 1 in " + where + ")",
              texts ? &texts->trajectory : nullptr);
  if (t.rows.size() != decisions) {
    bad_input(t.file, 0,
              "expected " + std::to_string(decisions) + " rows (steps + 1 in " + jsonl.string() +
                  ":" + std::to_string(line) + "), got " + std::to_string(t.rows.size()));
  }
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    TrajectoryRow row;
    if (t.number(r, 0) != static_cast<double>(r))
      bad_input(t.file, t.line(r), "step: expected " + std::to_string(r));
    row.time = t.number(r, 1);
    row.position = {t.number(r, 2), t.number(r, 3), t.number(r, 4)};
    row.velocity = {t.number(r, 5), t.number(r, 6), t.number(r, 7)};
    // The last row is the final state: no action there, hence no reward or clearance.
    const bool last = r + 1 == t.rows.size();
    std::size_t column = 8;
    if (!last && continuous) {
      row.direction = {t.number(r, 8), t.number(r, 9), t.number(r, 10)};
      if (row.direction.norm() > 1 + 1e-9) {
        bad_input(t.file, t.line(r), "ax, ay, az: a direction longer than 1");
      }
      column = 11;
    } else if (!last) {
      row.action = action_index(t.rows[r][8]);
      if (row.action < 0) {
        bad_input(t.file, t.line(r), "action: unknown action '" + t.rows[r][8] + "'");
      }
      row.direction = action_direction(row.action);
      column = 9;
    }
    if (!last) {
      row.reward = t.number(r, column);
      row.clearance = t.number(r, column + 1);
    }
    e.trajectory.push_back(row);
  }

  // Every layout has the scenario's random spheres and its placed ones (or fails to be made).
  const std::uintmax_t n =
      static_cast<std::uintmax_t>(s.world.obstacles.count) + s.world.obstacles.placed.size();
  const std::uintmax_t expected = n * decisions;
  const std::string rows_are = std::to_string(expected) + " rows (a row for each of the " +
                               std::to_string(n) + " obstacles of scenario.yaml at each of the " +
                               std::to_string(decisions) + " decisions)";
  const Csv o(dir, obstacles_file(e.index), kObstaclesHeader, expected, rows_are,
              texts ? &texts->obstacles : nullptr);
  if (o.rows.size() != expected) {
    bad_input(o.file, 0, "expected " + rows_are + ", got " + std::to_string(o.rows.size()));
  }
  for (std::size_t r = 0; r < o.rows.size(); ++r) {
    if (o.number(r, 0) != static_cast<double>(r / n)) {
      bad_input(o.file, o.line(r), "step: expected " + std::to_string(r / n));
    }
    if (o.number(r, 2) != static_cast<double>(r % n)) {
      bad_input(o.file, o.line(r), "obstacle: expected " + std::to_string(r % n));
    }
    e.obstacle_centers.push_back({o.number(r, 3), o.number(r, 4), o.number(r, 5)});
    if (r < n) {
      const double radius = o.number(r, 6);
      if (!(radius > 0)) bad_input(o.file, o.line(r), "radius: must be > 0");
      e.obstacle_radii.push_back(radius);
    }
  }
}

namespace {

EpisodeResult read_episode(const fs::path& dir, const Scenario& s, const nlohmann::json& j,
                           int line) {
  EpisodeResult e = read_episode_line(dir / kEpisodesFile, s, j, line);
  read_episode_files(dir, s, e, line);
  return e;
}

}  // namespace

Scenario load_run_scenario(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir.string() + ": --from: no such folder (a quadplan run --out folder)");
  }
  const fs::path file = dir / kScenarioFile;
  // A regular file inside the folder (no link, no FIFO), of a bounded size; read by its path.
  const InputFile in(dir, kScenarioFile);
  if (in.size() > kMaxScenarioBytes) {
    bad_input(file, 0,
              "too large: " + std::to_string(in.size()) +
                  " bytes (a run's scenario.yaml is at most " + std::to_string(kMaxScenarioBytes) +
                  ")");
  }
  return load_scenario(file.string());
}

std::vector<EpisodeResult> load_run_episodes(const fs::path& dir, const std::vector<int>& indices) {
  // scenario.yaml bounds everything else: episodes, steps per episode, obstacles.
  const Scenario scenario = load_run_scenario(dir);
  const fs::path jsonl = dir / kEpisodesFile;
  const std::vector<std::string> lines = lines_of(
      dir, kEpisodesFile,
      {static_cast<std::uintmax_t>(scenario.episodes), max_json_line(scenario),
       std::to_string(scenario.episodes) + " lines, one per episode (episodes in scenario.yaml)"});
  std::vector<nlohmann::json> listed;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    nlohmann::json j = nlohmann::json::parse(lines[i], nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      bad_input(jsonl, static_cast<int>(i) + 1, "not a JSON object");
    }
    j["_line"] = static_cast<int>(i) + 1;
    listed.push_back(std::move(j));
  }
  if (listed.empty()) bad_input(jsonl, 0, "no episodes");
  std::vector<EpisodeResult> episodes;
  if (indices.empty()) {
    std::map<int, int> seen;  // index -> line
    for (const auto& j : listed) {
      const int line = j["_line"].get<int>();
      episodes.push_back(read_episode(dir, scenario, j, line));
      const auto [at, fresh] = seen.emplace(episodes.back().index, line);
      if (!fresh) {
        bad_input(jsonl, line,
                  "index: " + std::to_string(at->first) + " is listed twice (also on line " +
                      std::to_string(at->second) + ")");
      }
    }
    return episodes;
  }
  for (int index : indices) {
    const auto it = std::find_if(listed.begin(), listed.end(), [&](const nlohmann::json& j) {
      return j.contains(episode_key::kIndex) && j[episode_key::kIndex] == index;
    });
    if (it == listed.end()) {
      throw InputError("--episode " + std::to_string(index) + ": not in " + jsonl.string() +
                       " (it lists " + std::to_string(listed.size()) + " episodes, indices " +
                       listed.front().value(episode_key::kIndex, nlohmann::json()).dump() + " to " +
                       listed.back().value(episode_key::kIndex, nlohmann::json()).dump() + ")");
    }
    episodes.push_back(read_episode(dir, scenario, *it, (*it)["_line"].get<int>()));
  }
  return episodes;
}

void for_each_episode_line(const fs::path& jsonl, const Scenario& scenario,
                           const std::function<void(const EpisodeLine&)>& visit,
                           bool drop_cut_line) {
  // A regular file (a FIFO would block the reader), read in blocks.
  InputFile in(jsonl.parent_path(), jsonl.filename());
  std::vector<char> block(1 << 16);
  std::size_t at = 0, filled = 0;
  const auto next_char = [&]() -> int {
    if (at == filled) {
      filled = in.read(block.data(), block.size());
      at = 0;
      if (filled == 0) return -1;
    }
    return static_cast<unsigned char>(block[at++]);
  };
  const std::size_t limit = max_json_line(scenario);
  EpisodeLine entry;
  std::string text;
  std::uintmax_t offset = 0;
  int listed = 0;
  for (int line = 1;; ++line) {
    text.clear();
    bool ended = false;
    for (int c = next_char(); c >= 0; c = next_char()) {
      if (c == '\n') {
        ended = true;
        break;
      }
      if (text.size() >= limit) {
        bad_input(jsonl, line, "line longer than " + std::to_string(limit) + " characters");
      }
      text.push_back(static_cast<char>(c));
    }
    if (!ended && text.empty()) return;
    // A kill while the line was written leaves it without its newline: not an episode yet.
    if (!ended && drop_cut_line) return;
    offset += text.size() + (ended ? 1 : 0);
    if (text.empty()) continue;
    if (++listed > scenario.episodes) {
      bad_input(jsonl, line,
                "more lines than expected: it should hold at most " +
                    std::to_string(scenario.episodes) + " (episodes in scenario.yaml)");
    }
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) bad_input(jsonl, line, "not a JSON object");
    entry.text = text;
    entry.episode = read_episode_line(jsonl, scenario, j, line);
    entry.line = line;
    entry.end_offset = offset;
    visit(entry);
  }
}

}  // namespace quadplan
