#include "tools/render_command.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "agents/config_node.hpp"
#include "agents/quadrotor.hpp"
#include "planners/registry.hpp"
#include "render/png_writer.hpp"
#include "render/video_writer.hpp"
#include "tools/output_folder.hpp"
#include "tools/progress.hpp"
#include "world/obstacles.hpp"
#include "world/world.hpp"

namespace quadplan {
namespace fs = std::filesystem;
namespace {

std::optional<render::VideoFormat> video_format(const std::string& name) {
  if (name == "mp4") return render::VideoFormat::kMp4;
  if (name == "gif") return render::VideoFormat::kGif;
  return std::nullopt;
}

// One frame: the vehicle and the obstacles at that instant, and the last decision before it.
struct Frame {
  Eigen::Vector3d position, velocity;
  std::vector<Eigen::Vector3d> obstacles;
  int decision = 0;
};

Frame decision_frame(const EpisodeResult& e, int k) {
  const std::size_t n = e.obstacle_radii.size();
  return {e.trajectory[k].position,
          e.trajectory[k].velocity,
          {e.obstacle_centers.begin() + k * n, e.obstacle_centers.begin() + (k + 1) * n},
          k};
}

std::vector<Frame> decision_frames(const EpisodeResult& e) {
  std::vector<Frame> frames;
  for (int k = 0; k < static_cast<int>(e.trajectory.size()); ++k) {
    frames.push_back(decision_frame(e, k));
  }
  return frames;
}

// Replays the recorded actions in a fresh world built from the episode's seed, exactly as the
// environment stepped it, keeping every physics step. The replay must meet every recorded
// decision state: a mismatch (an edited scenario, another build's physics) is an error, not a
// wrong video.
std::vector<Frame> physics_frames(const Scenario& s, const EpisodeResult& e) {
  World world(s.world, s.vehicle, s.sensor);
  world.reset(make_layout(s.world, s.vehicle, e.seed));
  const int per_decision =
      static_cast<int>(std::lround(s.world.physics_rate / s.task.decision_rate));
  std::vector<Frame> frames;
  auto keep = [&](int decision) {
    Frame f{world.vehicle().position, world.vehicle().velocity, {}, decision};
    for (const Obstacle& o : world.obstacles()) f.obstacles.push_back(o.center);
    frames.push_back(std::move(f));
  };
  keep(0);
  for (int k = 0; k < e.steps; ++k) {
    const Eigen::Vector3d accel = s.vehicle.beta * action_direction(e.trajectory[k].action);
    for (int i = 0; i < per_decision; ++i) {
      world.step(accel);
      keep(k);
      // The environment stops stepping at the end of the episode, mid-decision if need be.
      if (world.vehicle_collides() || !world.vehicle_in_bounds() ||
          (world.vehicle().position - e.goal).norm() <= s.task.goal_tolerance) {
        break;
      }
    }
    frames.back().decision = k + 1;
    if ((frames.back().position - e.trajectory[k + 1].position).norm() > 1e-6) {
      throw InputError("episode " + std::to_string(e.index) + ": decision " +
                       std::to_string(k + 1) +
                       ": replaying the recorded actions does not reach the recorded position; "
                       "was the scenario changed after the run?");
    }
  }
  return frames;
}

render::Scene frame_scene(const Scenario& s, const EpisodeResult& e, const Frame& f, bool halo) {
  render::Scene scene;
  scene.bounds = s.world.bounds;
  scene.obstacle_centers = f.obstacles;
  scene.obstacle_radii = e.obstacle_radii;
  scene.starts = {e.start};
  scene.goals = {e.goal};
  scene.goal_radius = s.task.goal_tolerance;
  scene.paths.emplace_back();
  auto& path = scene.paths[0].points;
  for (int i = 0; i <= f.decision; ++i) path.push_back(e.trajectory[i].position);
  if ((path.back() - f.position).norm() > 1e-9) path.push_back(f.position);
  scene.vehicle_position = f.position;
  scene.vehicle_velocity = f.velocity;
  scene.vehicle_radius = s.vehicle.radius;
  // The clearance counts from the vehicle's surface: an obstacle inside the halo is closer than
  // the safety distance.
  if (halo) scene.halo_radius = s.vehicle.radius + s.task.safety_distance;
  return scene;
}

// Distinct hues, none of them the obstacles' red, the goals' black or the start's green.
const Eigen::Vector3f kPalette[] = {
    {0.10f, 0.25f, 0.95f}, {1.00f, 0.50f, 0.05f}, {0.58f, 0.40f, 0.74f}, {0.09f, 0.75f, 0.81f},
    {0.55f, 0.34f, 0.29f}, {0.89f, 0.47f, 0.76f}, {0.74f, 0.74f, 0.13f}, {0.10f, 0.10f, 0.45f},
    {0.40f, 0.60f, 1.00f}, {0.45f, 0.45f, 0.45f}};

std::string episode_stem(int index) {
  return "episode-" + std::to_string(index);
}

// --- Reading a run folder -------------------------------------------------------------------
// Everything here is input: what is read stays bounded by what the run's scenario.yaml says the
// files hold (episodes, task.max_steps, obstacles), whatever the files themselves contain.

[[noreturn]] void bad(const fs::path& file, int line, const std::string& what) {
  throw InputError(file.string() + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
}

constexpr std::size_t kMaxCsvLine = 1024;    // characters; a recorded row takes about 150
constexpr std::size_t kMaxJsonLine = 16384;  // characters; a recorded episode takes about 400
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
  const nlohmann::json& v = field(j, "seed", file, line);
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

EpisodeResult read_episode(const fs::path& dir, const Scenario& s, const nlohmann::json& j,
                           int line) {
  const fs::path jsonl = dir / "episodes.jsonl";
  const std::string where = jsonl.filename().string() + ":" + std::to_string(line);
  EpisodeResult e;
  e.index =
      static_cast<int>(integer_field(j, "index", jsonl, line, 0, s.episodes - 1,
                                     "episodes in scenario.yaml is " + std::to_string(s.episodes)));
  e.seed = seed_field(j, jsonl, line);
  e.steps = static_cast<int>(integer_field(j, "steps", jsonl, line, 0, s.task.max_steps,
                                           "task.max_steps in scenario.yaml"));
  e.start = vector_field(j, "start", jsonl, line);
  e.goal = vector_field(j, "goal", jsonl, line);
  const nlohmann::json& outcome = field(j, "outcome", jsonl, line);
  e.outcome = Outcome::kRunning;
  for (Outcome o :
       {Outcome::kReached, Outcome::kCollision, Outcome::kOutOfBounds, Outcome::kTimeLimit}) {
    if (outcome.is_string() && outcome.get<std::string>() == outcome_name(o)) e.outcome = o;
  }
  if (e.outcome == Outcome::kRunning) bad(jsonl, line, "outcome: unknown " + outcome.dump());
  char name[32];
  std::snprintf(name, sizeof name, "episode-%04d", e.index);

  // steps <= task.max_steps, so the row counts (and the files' sizes) are bounded.
  const std::uintmax_t decisions = static_cast<std::uintmax_t>(e.steps) + 1;
  const Csv t(dir / "trajectories" / (std::string(name) + ".csv"),
              "step,time,x,y,z,vx,vy,vz,action,reward,clearance", decisions,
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
    const bool last = r + 1 == t.rows.size();
    row.action = last ? -1 : action_index(t.rows[r][8]);
    if (!last && row.action < 0) {
      bad(t.file, t.line(r), "action: unknown action '" + t.rows[r][8] + "'");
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
  const Csv o(dir / "trajectories" / (std::string(name) + "-obstacles.csv"),
              "step,time,obstacle,x,y,z,radius", expected, rows_are);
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

render::Scene episode_scene(const Scenario& scenario, const EpisodeResult& e, int k) {
  return frame_scene(scenario, e, decision_frame(e, k), false);
}

void render_episode(const Scenario& s, const EpisodeResult& e, const fs::path& dir,
                    const EpisodeVideo& how, const std::function<void(int, int)>& progress) {
  const std::vector<Frame> frames = how.physics_frames ? physics_frames(s, e) : decision_frames(e);
  render::SceneRenderer renderer(how.params);
  const int count = static_cast<int>(frames.size());
  auto target = [&](int i) {
    const double phase = count > 1 ? static_cast<double>(i) / (count - 1) : 0.0;
    return render::CameraTarget{phase, frames[i].position, frames[i].velocity};
  };
  auto draw = [&](int i) {
    return renderer.render(frame_scene(s, e, frames[i], how.halo), target(i));
  };
  fs::create_directory(dir);  // inside a temporary folder: never recreate one a signal removed
  const std::string stem = episode_stem(e.index);
  if (const auto format = video_format(how.video)) {
    const double real_time = how.physics_frames ? s.world.physics_rate : s.task.decision_rate;
    render::VideoWriter writer(dir / (stem + "." + how.video), *format, how.params.width,
                               how.params.height, how.fps > 0 ? how.fps : real_time);
    for (int i = 0; i < count; ++i) {
      writer.add_frame(draw(i));
      if (progress) progress(i + 1, count + 1);
    }
    writer.finish();
  }
  render::write_png(dir / (stem + ".png"), draw(count - 1));
  if (progress) progress(count + 1, count + 1);
}

void render_run(const fs::path& dir, const Scenario& scenario,
                const std::vector<EpisodeResult>& episodes, int count, bool show_progress) {
  count = std::min(count, static_cast<int>(episodes.size()));
  if (count <= 0) return;
  int total = 0;
  for (int i = 0; i < count; ++i) total += static_cast<int>(episodes[i].trajectory.size()) + 1;
  Progress progress(show_progress, "frames rendered");
  int before = 0;
  for (int i = 0; i < count; ++i) {
    render_episode(scenario, episodes[i], dir, EpisodeVideo{},
                   [&](int done, int) { progress.update(before + done, total); });
    before += static_cast<int>(episodes[i].trajectory.size()) + 1;
  }
}

render::Scene overlay_scene(const Scenario& s, const std::vector<EpisodeResult>& episodes) {
  render::Scene scene;
  scene.bounds = s.world.bounds;
  scene.goal_radius = s.task.goal_tolerance;
  scene.show_vehicle = false;
  if (!episodes.empty()) {
    const EpisodeResult& first = episodes.front();
    scene.obstacle_radii = first.obstacle_radii;
    scene.obstacle_centers.assign(first.obstacle_centers.begin(),
                                  first.obstacle_centers.begin() + first.obstacle_radii.size());
  }
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    const EpisodeResult& e = episodes[i];
    if (std::find(scene.starts.begin(), scene.starts.end(), e.start) == scene.starts.end()) {
      scene.starts.push_back(e.start);
    }
    scene.goals.push_back(e.goal);
    render::Path path;
    path.color = kPalette[i % std::size(kPalette)];
    for (const TrajectoryRow& row : e.trajectory) path.points.push_back(row.position);
    scene.paths.push_back(std::move(path));
  }
  return scene;
}

Scenario load_run_scenario(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir.string() + ": --from: no such folder (a quadplan run --out folder)");
  }
  const fs::path file = dir / "scenario.yaml";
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
  const fs::path jsonl = dir / "episodes.jsonl";
  const std::vector<std::string> lines = lines_of(
      jsonl,
      {static_cast<std::uintmax_t>(scenario.episodes), kMaxJsonLine,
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
      return j.contains("index") && j["index"] == index;
    });
    if (it == listed.end()) {
      throw InputError("--episode " + std::to_string(index) + ": not in " + jsonl.string() +
                       " (it lists " + std::to_string(listed.size()) + " episodes, indices " +
                       listed.front().value("index", nlohmann::json()).dump() + " to " +
                       listed.back().value("index", nlohmann::json()).dump() + ")");
    }
    episodes.push_back(read_episode(dir, scenario, *it, (*it)["_line"].get<int>()));
  }
  return episodes;
}

CLI::App* add_render_command(CLI::App& app, RenderArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "render",
      "draw an episode (PNG, video): simulated from SCENARIO or read from --from RUN_DIR");
  cmd->add_option("scenario", args.scenario, "scenario file (YAML)");
  cmd->add_option("--from", args.from, "a quadplan run output folder to re-render");
  // Not CLI::NonNegativeNumber: its message names the largest double, 309 digits long.
  cmd->add_option("--episode", args.episode, "episode index")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            long long value = 0;
            const char* end = text.data() + text.size();
            const auto [stop, error] = std::from_chars(text.data(), end, value);
            if (error == std::errc::result_out_of_range) {
              return "must be at most " + std::to_string(std::numeric_limits<int>::max()) +
                     ", got " + text;
            }
            if (error != std::errc() || stop != end) return "expected a whole number, got " + text;
            if (value < 0) return "must be >= 0, got " + text;
            if (value > std::numeric_limits<int>::max()) {
              return "must be at most " + std::to_string(std::numeric_limits<int>::max()) +
                     ", got " + text;
            }
            return "";
          },
          "INDEX >= 0"));
  cmd->add_flag("--overlay", args.overlay, "every episode in one still (overlay.png)");
  cmd->add_option("--out", args.out, "output folder (default out/<scenario name>-render)");
  // 4096 at 2x supersampling already takes 0.5 GB of framebuffers.
  cmd->add_option("--width", args.width, "image width, px")->check(CLI::Range(16, 4096));
  cmd->add_option("--height", args.height, "image height, px")->check(CLI::Range(16, 4096));
  cmd->add_option("--video", args.video, "video format")
      ->check(CLI::IsMember({"mp4", "gif", "none"}));
  cmd->add_option("--fps", args.fps, "video frame rate (default: real time)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--camera", args.camera, "view")
      ->check(CLI::IsMember({"fixed", "orbit", "chase", "top", "side"}));
  cmd->add_option("--supersample", args.supersample, "anti-aliasing: 2 (default) or 1 (4x faster)")
      ->check(CLI::IsMember({1, 2}));
  cmd->add_option("--frames", args.frames, "a frame at every decision or every physics step")
      ->check(CLI::IsMember({"decision", "physics"}));
  cmd->add_flag("--halo", args.halo, "a translucent safety-distance sphere round the vehicle");
  cmd->add_flag("--quiet", args.quiet, "no progress bar");
  cmd->add_flag("--force", args.force, "replace a non-empty output folder quadplan wrote");
  cmd->add_option("--set", args.sets, "override a field: key.path=value (repeatable)");
  return cmd;
}

int command_render(const RenderArgs& args) {
  if (args.scenario.empty() == args.from.empty()) {
    throw InputError("quadplan render: give either SCENARIO or --from RUN_DIR (see --help)");
  }
  if (!args.from.empty() && !args.sets.empty()) {
    throw InputError("--set: not with --from (the run folder's scenario.yaml is what ran)");
  }
  // Everything is read and checked before anything is simulated or written.
  Scenario scenario;
  std::vector<EpisodeResult> episodes;
  if (!args.from.empty()) {
    scenario = load_run_scenario(args.from);
    episodes = load_run_episodes(
        args.from, args.overlay ? std::vector<int>{} : std::vector<int>{args.episode});
  } else {
    scenario = load_scenario(args.scenario, args.sets);
    make_planner(scenario.planner);  // reject a bad planner section before anything runs
    check_layouts(scenario);
    if (!args.overlay && args.episode >= scenario.episodes) {
      throw InputError("--episode " + std::to_string(args.episode) + ": " + args.scenario +
                       " has " + std::to_string(scenario.episodes) + " episodes (0 to " +
                       std::to_string(scenario.episodes - 1) + ")");
    }
  }
  EpisodeVideo how;
  how.params.width = args.width;
  how.params.height = args.height;
  how.params.supersample = args.supersample;
  how.params.camera.kind = *render::camera_kind(args.camera);
  how.video = args.video;
  how.fps = args.fps;
  how.physics_frames = args.frames == "physics";
  how.halo = args.halo;
  // Like a run folder: claimed now, filled in its temporary sibling, moved into place at the end.
  OutputFolder out(
      args.out.empty() ? fs::path("out") / (scenario.name + "-render") : fs::path(args.out),
      args.force);

  if (args.overlay) {
    if (episodes.empty()) {
      Progress progress(!args.quiet);
      RunOptions options;
      options.on_episode_done = [&](int done, int total) { progress.update(done, total); };
      episodes = run_episodes(scenario, options);
    }
    render::SceneRenderer renderer(how.params);
    render::write_png(out.staging() / "overlay.png",
                      renderer.render(overlay_scene(scenario, episodes)));
    out.commit();
    std::cout << "image in " << display_path(out.path() / "overlay.png") << " (" << episodes.size()
              << " episodes)\n";
    return 0;
  }
  const EpisodeResult episode =
      episodes.empty() ? run_episode(scenario, args.episode) : episodes.front();
  Progress progress(!args.quiet, "frames");
  render_episode(scenario, episode, out.staging(), how,
                 [&](int done, int total) { progress.update(done, total); });
  out.commit();
  const std::string stem = display_path(out.path() / episode_stem(episode.index));
  if (video_format(args.video)) std::cout << "video in " << stem << "." << args.video << "\n";
  std::cout << "image in " << stem << ".png (" << outcome_name(episode.outcome) << " after "
            << episode.steps << " decisions)\n";
  return 0;
}

}  // namespace quadplan
