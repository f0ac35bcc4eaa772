// The run folder's reader; its names and its writer are in run_folder.cpp.
#include "tools/run_folder.hpp"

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

namespace quadplan {
namespace fs = std::filesystem;
using namespace run_folder;
namespace {

[[noreturn]] void bad(const fs::path& file, int line, const std::string& what) {
  throw InputError(file.string() + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
}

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

// The file's lines, empty ones included (line i + 1 is element i). Refuses a file larger than
// the limit allows before reading it, and stops at the first line too long or too many.
std::vector<std::string> lines_of(const fs::path& file, const LineLimit& limit) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) bad(file, 0, "missing (is this a quadplan run folder?)");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) bad(file, 0, "cannot read: " + ec.message());
  if (size > limit.bytes()) {
    bad(file, 0,
        "too large: " + std::to_string(size) + " bytes; it should hold " + limit.expected +
            ", lines of at most " + std::to_string(limit.length) + " characters (at most " +
            std::to_string(limit.bytes()) + " bytes)");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) bad(file, 0, std::string("cannot read: ") + std::strerror(errno));
  std::vector<std::string> lines;
  std::uintmax_t filled = 0;
  std::string line;
  auto end_line = [&] {
    if (!line.empty() && ++filled > limit.lines) {
      bad(file, static_cast<int>(lines.size()) + 1,
          "more lines than expected: it should hold " + limit.expected);
    }
    lines.push_back(std::move(line));
    line.clear();
  };
  std::streambuf* buffer = in.rdbuf();
  // The size was checked above, but the file may still grow while it is read.
  std::uintmax_t read = 0;
  for (int c = buffer->sbumpc(); c != std::char_traits<char>::eof(); c = buffer->sbumpc()) {
    if (++read > limit.bytes()) bad(file, 0, "too large: it grew while being read");
    if (c == '\n') {
      end_line();
    } else if (line.size() >= limit.length) {
      bad(file, static_cast<int>(lines.size()) + 1,
          "line longer than " + std::to_string(limit.length) + " characters");
    } else {
      line.push_back(static_cast<char>(c));
    }
  }
  if (in.bad()) bad(file, 0, std::string("cannot read: ") + std::strerror(errno));
  if (!line.empty()) end_line();
  return lines;
}

const nlohmann::json& field(const nlohmann::json& j, const char* key, const fs::path& file,
                            int line) {
  if (!j.contains(key)) bad(file, line, std::string(key) + ": missing");
  return j[key];
}

Eigen::Vector3d vector_field(const nlohmann::json& j, const char* key, const fs::path& file,
                             int line) {
  const nlohmann::json& v = field(j, key, file, line);
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
      !v[2].is_number()) {
    bad(file, line, std::string(key) + ": expected [x, y, z], got " + v.dump());
  }
  const Eigen::Vector3d x(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  if (!x.allFinite()) bad(file, line, std::string(key) + ": expected finite numbers");
  return x;
}

double number_field(const nlohmann::json& j, const char* key, const fs::path& file, int line) {
  const nlohmann::json& v = field(j, key, file, line);
  if (!v.is_number()) bad(file, line, std::string(key) + ": expected a number, got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x)) bad(file, line, std::string(key) + ": expected a finite number");
  return x;
}

// The writer's 16 hex digits.
std::uint64_t hash_field(const nlohmann::json& j, const char* key, const fs::path& file, int line) {
  const nlohmann::json& v = field(j, key, file, line);
  const std::string* text = v.is_string() ? v.get_ptr<const std::string*>() : nullptr;
  std::uint64_t x = 0;
  if (text != nullptr && text->size() == 16) {
    const char* end = text->data() + text->size();
    const auto [stop, error] = std::from_chars(text->data(), end, x, 16);
    if (error == std::errc() && stop == end) return x;
  }
  bad(file, line, std::string(key) + ": expected 16 hexadecimal digits, got " + v.dump());
}

// A whole number in [lo, hi]; `hi_is` says where the upper bound comes from.
long long integer_field(const nlohmann::json& j, const char* key, const fs::path& file, int line,
                        long long lo, long long hi, const std::string& hi_is) {
  const nlohmann::json& v = field(j, key, file, line);
  if (!v.is_number_integer()) {
    bad(file, line, std::string(key) + ": expected a whole number, got " + v.dump());
  }
  const bool above =
      v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi);
  const long long x = above ? hi : v.get<long long>();
  if (x < lo) {
    bad(file, line, std::string(key) + ": must be >= " + std::to_string(lo) + ", got " + v.dump());
  }
  if (above || x > hi) {
    bad(file, line,
        std::string(key) + ": must be at most " + std::to_string(hi) + " (" + hi_is + "), got " +
            v.dump());
  }
  return x;
}

std::uint64_t seed_field(const nlohmann::json& j, const fs::path& file, int line) {
  const nlohmann::json& v = field(j, episode_key::kSeed, file, line);
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0)) {
    bad(file, line, "seed: expected a whole number >= 0, got " + v.dump());
  }
  return v.get<std::uint64_t>();
}

// One CSV file with an exact header; every row has that many fields. At most `rows` rows.
struct Csv {
  fs::path file;
  std::vector<std::vector<std::string>> rows;  // row i is on line lines_[i]
  std::vector<std::string> header;

  Csv(const fs::path& f, const std::string& expected_header, std::uintmax_t max_rows,
      const std::string& rows_are)
      : file(f) {
    const std::vector<std::string> lines =
        lines_of(f, {max_rows + 1, kMaxCsvLine, "a header and " + rows_are});
    if (lines.empty() || lines[0] != expected_header) {
      bad(f, 1, "header: expected '" + expected_header + "'");
    }
    header = split(expected_header);
    for (std::size_t i = 1; i < lines.size(); ++i) {
      if (lines[i].empty()) continue;
      rows.push_back(split(lines[i]));
      lines_.push_back(static_cast<int>(i) + 1);
      if (rows.back().size() != header.size()) {
        bad(f, static_cast<int>(i) + 1,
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
      bad(file, line(row), header[column] + ": expected a number, got '" + text + "'");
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
  EpisodeResult e;
  e.index = static_cast<int>(integer_field(
      j, key::kIndex, jsonl, line, 0, s.episodes - 1,
      std::string("episodes in ") + kScenarioFile + " is " + std::to_string(s.episodes)));
  e.seed = seed_field(j, jsonl, line);
  e.steps = static_cast<int>(integer_field(j, key::kSteps, jsonl, line, 0, s.task.max_steps,
                                           std::string("task.max_steps in ") + kScenarioFile));
  e.start = vector_field(j, key::kStart, jsonl, line);
  e.goal = vector_field(j, key::kGoal, jsonl, line);
  const nlohmann::json& outcome = field(j, key::kOutcome, jsonl, line);
  e.outcome = Outcome::kRunning;
  for (Outcome o :
       {Outcome::kReached, Outcome::kCollision, Outcome::kOutOfBounds, Outcome::kTimeLimit}) {
    if (outcome.is_string() && outcome.get<std::string>() == outcome_name(o)) e.outcome = o;
  }
  if (e.outcome == Outcome::kRunning) bad(jsonl, line, "outcome: unknown " + outcome.dump());
  e.episode_return = number_field(j, key::kReturn, jsonl, line);
  e.path_length = number_field(j, key::kPathLength, jsonl, line);
  e.min_clearance = number_field(j, key::kMinClearance, jsonl, line);
  e.trajectory_hash = hash_field(j, key::kTrajectoryHash, jsonl, line);
  const nlohmann::json& times = field(j, key::kDecisionTimes, jsonl, line);
  if (!times.is_array() || times.size() != static_cast<std::size_t>(e.steps)) {
    bad(jsonl, line,
        std::string(key::kDecisionTimes) + ": expected " + std::to_string(e.steps) +
            " numbers (one per step)");
  }
  for (const nlohmann::json& t : times) {
    if (!t.is_number() || !std::isfinite(t.get<double>()) || t.get<double>() < 0) {
      bad(jsonl, line,
          std::string(key::kDecisionTimes) + ": expected numbers >= 0, got " + t.dump());
    }
    e.decision_times_s.push_back(t.get<double>());
  }
  return e;
}

EpisodeResult read_episode(const fs::path& dir, const Scenario& s, const nlohmann::json& j,
                           int line) {
  const fs::path jsonl = dir / kEpisodesFile;
  const std::string where = jsonl.filename().string() + ":" + std::to_string(line);
  EpisodeResult e = read_episode_line(jsonl, s, j, line);

  // steps <= task.max_steps, so the row counts (and the files' sizes) are bounded.
  const std::uintmax_t decisions = static_cast<std::uintmax_t>(e.steps) + 1;
  const Csv t(dir / trajectory_file(e.index), kTrajectoryHeader, decisions,
              std::to_string(decisions) + " rows (steps + 1 in " + where + ")");
  if (t.rows.size() != decisions) {
    bad(t.file, 0,
        "expected " + std::to_string(decisions) + " rows (steps + 1 in " + jsonl.string() +
            "), got " + std::to_string(t.rows.size()));
  }
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    TrajectoryRow row;
    if (t.number(r, 0) != static_cast<double>(r))
      bad(t.file, t.line(r), "step: expected " + std::to_string(r));
    row.time = t.number(r, 1);
    row.position = {t.number(r, 2), t.number(r, 3), t.number(r, 4)};
    row.velocity = {t.number(r, 5), t.number(r, 6), t.number(r, 7)};
    // The last row is the final state: no action there, hence no reward or clearance.
    const bool last = r + 1 == t.rows.size();
    row.action = last ? -1 : action_index(t.rows[r][8]);
    if (!last && row.action < 0) {
      bad(t.file, t.line(r), "action: unknown action '" + t.rows[r][8] + "'");
    }
    if (!last) {
      row.reward = t.number(r, 9);
      row.clearance = t.number(r, 10);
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
  const Csv o(dir / obstacles_file(e.index), kObstaclesHeader, expected, rows_are);
  if (o.rows.size() != expected) {
    bad(o.file, 0, "expected " + rows_are + ", got " + std::to_string(o.rows.size()));
  }
  for (std::size_t r = 0; r < o.rows.size(); ++r) {
    if (o.number(r, 0) != static_cast<double>(r / n)) {
      bad(o.file, o.line(r), "step: expected " + std::to_string(r / n));
    }
    if (o.number(r, 2) != static_cast<double>(r % n)) {
      bad(o.file, o.line(r), "obstacle: expected " + std::to_string(r % n));
    }
    e.obstacle_centers.push_back({o.number(r, 3), o.number(r, 4), o.number(r, 5)});
    if (r < n) {
      const double radius = o.number(r, 6);
      if (!(radius > 0)) bad(o.file, o.line(r), "radius: must be > 0");
      e.obstacle_radii.push_back(radius);
    }
  }
  return e;
}

}  // namespace

Scenario load_run_scenario(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir.string() + ": --from: no such folder (a quadplan run --out folder)");
  }
  const fs::path file = dir / kScenarioFile;
  if (!fs::is_regular_file(file, ec)) bad(file, 0, "missing (is this a quadplan run folder?)");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) bad(file, 0, "cannot read: " + ec.message());
  if (size > kMaxScenarioBytes) {
    bad(file, 0,
        "too large: " + std::to_string(size) + " bytes (a run's scenario.yaml is at most " +
            std::to_string(kMaxScenarioBytes) + ")");
  }
  return load_scenario(file.string());
}

std::vector<EpisodeResult> load_run_episodes(const fs::path& dir, const std::vector<int>& indices) {
  // scenario.yaml bounds everything else: episodes, steps per episode, obstacles.
  const Scenario scenario = load_run_scenario(dir);
  const fs::path jsonl = dir / kEpisodesFile;
  const std::vector<std::string> lines = lines_of(
      jsonl,
      {static_cast<std::uintmax_t>(scenario.episodes), max_json_line(scenario),
       std::to_string(scenario.episodes) + " lines, one per episode (episodes in scenario.yaml)"});
  std::vector<nlohmann::json> listed;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    nlohmann::json j = nlohmann::json::parse(lines[i], nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      bad(jsonl, static_cast<int>(i) + 1, "not a JSON object");
    }
    j["_line"] = static_cast<int>(i) + 1;
    listed.push_back(std::move(j));
  }
  if (listed.empty()) bad(jsonl, 0, "no episodes");
  std::vector<EpisodeResult> episodes;
  if (indices.empty()) {
    std::map<int, int> seen;  // index -> line
    for (const auto& j : listed) {
      const int line = j["_line"].get<int>();
      episodes.push_back(read_episode(dir, scenario, j, line));
      const auto [at, fresh] = seen.emplace(episodes.back().index, line);
      if (!fresh) {
        bad(jsonl, line,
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
  std::ifstream in(jsonl, std::ios::binary);
  if (!in) bad(jsonl, 0, "missing (is this a quadplan run folder?)");
  const std::size_t limit = max_json_line(scenario);
  EpisodeLine entry;
  std::string text;
  std::uintmax_t offset = 0;
  int listed = 0;
  for (int line = 1;; ++line) {
    text.clear();
    bool ended = false;
    std::streambuf* buffer = in.rdbuf();
    for (int c = buffer->sbumpc(); c != std::char_traits<char>::eof(); c = buffer->sbumpc()) {
      if (c == '\n') {
        ended = true;
        break;
      }
      if (text.size() >= limit) {
        bad(jsonl, line, "line longer than " + std::to_string(limit) + " characters");
      }
      text.push_back(static_cast<char>(c));
    }
    if (!ended && text.empty()) return;
    // A kill while the line was written leaves it without its newline: not an episode yet.
    if (!ended && drop_cut_line) return;
    offset += text.size() + (ended ? 1 : 0);
    if (text.empty()) continue;
    if (++listed > scenario.episodes) {
      bad(jsonl, line,
          "more lines than expected: it should hold at most " + std::to_string(scenario.episodes) +
              " (episodes in scenario.yaml)");
    }
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) bad(jsonl, line, "not a JSON object");
    entry.text = text;
    entry.episode = read_episode_line(jsonl, scenario, j, line);
    entry.line = line;
    entry.end_offset = offset;
    visit(entry);
  }
}

}  // namespace quadplan
