#include "python/runs.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <stdlib.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>

#include "planners/registry.hpp"
#include "python/conversions.hpp"
#include "python/gym_env.hpp"
#include "tools/bench/bench_command.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/outputs.hpp"
#include "tools/runs/run_folder.hpp"
#include "tools/runs/run_writer.hpp"
#include "tools/runs/runner.hpp"
#include "tools/stress/stress_command.hpp"

namespace quadplan::python {
namespace {

// A worker thread's Python thread state, made at its first call into a Python planner and kept
// until the thread ends. Without it pybind11's gil_scoped_acquire makes and frees one at every
// call on a thread Python did not start, which cost more than the call.
class KeptThreadState {
 public:
  static void keep() { thread_local KeptThreadState kept; }
  KeptThreadState(const KeptThreadState&) = delete;
  KeptThreadState& operator=(const KeptThreadState&) = delete;

 private:
  KeptThreadState() {
    if (PyGILState_GetThisThreadState() != nullptr) return;  // a thread Python knows already
    gil_ = PyGILState_Ensure();                              // this thread's state, GIL held
    saved_ = PyEval_SaveThread();                            // the GIL let go, the state kept
  }
  ~KeptThreadState() {
    if (saved_ == nullptr) return;
    PyEval_RestoreThread(saved_);
    PyGILState_Release(gil_);  // frees the state (and the GIL)
  }
  PyGILState_STATE gil_{};
  PyThreadState* saved_ = nullptr;
};

// A planner object from Python (quadplan.run(planner=...)): decide(observation, info) -> action
// and reset(seed) called with the GIL held, the observation as Env gives it.
class PythonPlanner final : public Planner {
 public:
  PythonPlanner(py::object decide, py::object reset, ObsType obs_type)
      : decide_(std::move(decide)), reset_(std::move(reset)), obs_type_(obs_type) {}
  ~PythonPlanner() override {
    py::gil_scoped_acquire gil;
    decide_ = py::object();
    reset_ = py::object();
  }

  void reset(std::uint64_t seed) override {
    seed_ = seed;
    KeptThreadState::keep();
    py::gil_scoped_acquire gil;
    if (!reset_.is_none()) reset_(seed);
  }

  int decide(const Observation& o) override {
    KeptThreadState::keep();
    py::gil_scoped_acquire gil;
    const py::object action = ask(o);
    // An integer (Python's or numpy's) in range: anything else is the planner's fault.
    if (py::isinstance<py::bool_>(action) || !py::hasattr(action, "__index__")) {
      throw InputError("planner.decide returned " + py::repr(action).cast<std::string>() +
                       ": expected an integer action in [0, " + std::to_string(kActionCount) + ")");
    }
    const long long a = action.attr("__index__")().cast<long long>();
    if (a < 0 || a >= kActionCount) {
      throw InputError("planner.decide returned " + std::to_string(a) + ": not an action in [0, " +
                       std::to_string(kActionCount) + ")");
    }
    return static_cast<int>(a);
  }

  // task.actions: continuous: three finite numbers (a list, a tuple, a numpy array).
  Eigen::Vector3d decide_direction(const Observation& o) override {
    KeptThreadState::keep();
    py::gil_scoped_acquire gil;
    const py::object action = ask(o);
    const auto bad = [&] {
      return InputError("planner.decide returned " + py::repr(action).cast<std::string>() +
                        ": expected an acceleration direction of 3 finite numbers (task.actions "
                        "is continuous)");
    };
    if (py::isinstance<py::str>(action) || py::isinstance<py::bytes>(action)) throw bad();
    py::array_t<double> values;
    try {
      values = py::array_t<double, py::array::forcecast>::ensure(action);
    } catch (const py::error_already_set&) {
      throw bad();
    }
    if (!values || values.ndim() != 1 || values.size() != 3) throw bad();
    const Eigen::Vector3d a(values.at(0), values.at(1), values.at(2));
    if (!a.allFinite()) throw bad();
    return a;
  }

 private:
  // decide(observation, info) with the GIL held.
  py::object ask(const Observation& o) {
    py::array observation;
    if (obs_type_ == ObsType::kFeatures) {
      observation =
          py::array_t<float>(static_cast<py::ssize_t>(o.features.size()), o.features.data());
    } else {
      py::array_t<double> state(static_cast<py::ssize_t>(9 + 7 * o.obstacles.size()));
      write_state(o, state.mutable_data());
      observation = state;
    }
    py::dict info;
    info["step"] = o.step;
    info["time"] = o.time;
    info["seed"] = seed_value(seed_);
    return decide_(observation, info);
  }

  py::object decide_, reset_;
  ObsType obs_type_;
  std::uint64_t seed_ = 0;
};

std::vector<std::string> run_overrides(std::vector<std::string> overrides,
                                       std::optional<int> episodes,
                                       std::optional<std::uint64_t> seed) {
  if (episodes) overrides.push_back("episodes=" + std::to_string(*episodes));
  if (seed) overrides.push_back("seed=" + std::to_string(*seed));
  return overrides;
}

nlohmann::json trajectory_json(const EpisodeResult& e) {
  nlohmann::json rows = nlohmann::json::array();
  for (const TrajectoryRow& r : e.trajectory) {
    rows.push_back({r.time, r.position.x(), r.position.y(), r.position.z(), r.velocity.x(),
                    r.velocity.y(), r.velocity.z(), r.action, r.reward, r.clearance,
                    r.direction.x(), r.direction.y(), r.direction.z()});
  }
  return rows;
}

// The runner's episodes, timed as `quadplan run` times them, with the GIL released. Each is
// handed to `each` as it finishes and dropped: only what the caller keeps stays in memory (an
// episode's obstacle rows are (steps + 1) x spheres).
Summary run_scenario(const Scenario& scenario, int threads,
                     const std::function<void(const EpisodeResult&)>& each = {},
                     std::function<std::unique_ptr<Planner>()> planner_factory = {}) {
  py::gil_scoped_release release;
  RunOptions options;
  options.threads = threads;
  options.planner_factory = std::move(planner_factory);
  SummaryBuilder summary;
  const auto begin = std::chrono::steady_clock::now();
  stream_episodes(scenario, options, [&](EpisodeResult&& e) {
    summary.add(e);
    if (each) each(e);
  });
  return summary.summary(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count());
}

using PlannerFactory = std::function<std::unique_ptr<Planner>()>;
namespace fs = std::filesystem;

// A new folder of its own under the system's temporary folder, removed with everything in it.
class TemporaryFolder {
 public:
  explicit TemporaryFolder(const std::string& prefix) {
    std::string name = (fs::temp_directory_path() / (prefix + "-XXXXXX")).string();
    if (mkdtemp(name.data()) == nullptr) {
      throw std::runtime_error("cannot create a folder in " + fs::temp_directory_path().string() +
                               ": " + std::strerror(errno));
    }
    path_ = name;
  }
  ~TemporaryFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Where a CLI command called from Python writes its folder: `out`, or without it a folder of
// its own under the system's temporary folder (`scratch`, removed with it), where it cannot meet
// anything of the user's.
std::string command_folder(const std::optional<std::string>& out,
                           std::optional<TemporaryFolder>& scratch, const std::string& name) {
  if (out) return *out;
  scratch.emplace("quadplan-" + name);
  return (scratch->path() / name).string();
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The factory of a Python planner, (make, obs_type, name, one_object) as quadplan/__init__.py
// builds it (make() gives a worker's (decide, reset)), and its class name. One object flies every
// episode in turn, so on one thread only (on threads its episodes would interleave); a class
// makes an object per worker.
PlannerFactory python_planner_factory(const py::object& planner, int threads,
                                      std::string& class_name) {
  const auto parts = planner.cast<py::tuple>();
  const ObsType obs_type = obs_type_of(parts[1].cast<std::string>());
  class_name = parts[2].cast<std::string>();
  if (threads != 1 && parts[3].cast<bool>()) {
    throw InputError("threads: a Python planner object runs on one thread, got " +
                     std::to_string(threads) +
                     " (pass its class, or a function making one, for an object per thread)");
  }
  // A handle, not an object: the factory is copied and destroyed where the GIL is released; the
  // caller's `planner` keeps it alive for the call.
  const py::handle make = parts[0];
  return [make, obs_type] {
    py::gil_scoped_acquire gil;
    const auto methods = make().cast<py::tuple>();
    return std::make_unique<PythonPlanner>(methods[0], methods[1], obs_type);
  };
}

}  // namespace

std::string run_json(const std::string& path, const std::vector<std::string>& overrides,
                     std::optional<int> episodes, std::optional<std::uint64_t> seed, int threads,
                     bool trajectories, const py::object& planner,
                     const std::optional<std::string>& out, bool force) {
  if (threads < 1) throw InputError("threads: must be >= 1, got " + std::to_string(threads));
  Scenario scenario = load_scenario(path, run_overrides(overrides, episodes, seed));
  PlannerFactory factory;
  if (planner.is_none()) {
    make_planner(scenario.planner, scenario);  // a bad section fails before anything runs
  } else {
    std::string class_name;
    factory = python_planner_factory(planner, threads, class_name);
    // What the records say ran: the run folder's scenario.yaml and summary.json.
    YAML::Node section(YAML::NodeType::Map);
    section["kind"] = "python";
    section["class"] = class_name;
    scenario.planner = ConfigNode::root(section, scenario.file);
  }
  // With `out`, the CLI's run folder too, complete or not at all (quadplan run --out).
  std::optional<OutputFolder> folder;
  std::optional<RunWriter> writer;
  if (out) {
    folder.emplace(*out, force);
    RunWriterOptions writing;
    writing.threads = threads;
    writer.emplace(folder->staging(), scenario, writing, false);
  }
  nlohmann::json lines = nlohmann::json::array();
  const Summary summary = run_scenario(
      scenario, threads,
      [&](const EpisodeResult& e) {
        if (writer) writer->write(e);
        lines.push_back(episode_json(e));
        if (trajectories) lines.back()["trajectory"] = trajectory_json(e);
      },
      factory);
  if (writer) {
    writer->finish(summary.wall_time_s);
    writer.reset();
    folder->commit();
  }
  nlohmann::json json = summary_json(scenario, summary, threads);
  json["episode_results"] = std::move(lines);
  json["out"] = folder ? nlohmann::json(folder->path().string()) : nlohmann::json(nullptr);
  return json_text(json);
}

std::string bench_json(const std::string& path, const std::vector<std::string>& overrides,
                       std::optional<int> episodes, int threads, const py::object& planner,
                       const std::optional<std::string>& out, bool force) {
  if (threads < 1) throw InputError("threads: must be >= 1, got " + std::to_string(threads));
  if (episodes && *episodes < 1) {
    throw InputError("episodes: must be >= 1, got " + std::to_string(*episodes));
  }
  BenchArgs args;
  args.scenario = path;
  args.sets = overrides;
  args.episodes = episodes.value_or(0);
  args.threads = threads;
  args.force = force;
  args.quiet = true;
  args.report = false;
  if (!planner.is_none()) {
    args.planner_factory = python_planner_factory(planner, threads, args.planner_class);
  }
  std::optional<TemporaryFolder> scratch;
  args.out = command_folder(out, scratch, "bench");
  if (!out) args.trajectories = "none";  // read back and removed: only bench.json is
  {
    py::gil_scoped_release release;
    command_bench(args);
  }
  const fs::path dir = normalized_output_path(args.out);
  nlohmann::json bench = nlohmann::json::parse(read_text(dir / "bench.json"));
  bench["out"] = out ? nlohmann::json(dir.string()) : nlohmann::json(nullptr);
  return json_text(bench);
}

std::string stress_json(const std::string& path, const std::vector<std::string>& overrides,
                        const std::string& method, int episodes, std::optional<std::uint64_t> seed,
                        int threads, const std::string& failure, int keep, bool shrink,
                        const std::vector<std::string>& params, const std::string& label,
                        const std::optional<std::string>& out, bool force,
                        const py::object& planner) {
  StressArgs args;
  args.scenario = path;
  args.sets = overrides;
  args.method = method;
  args.episodes = episodes;
  if (seed) args.seed = std::to_string(*seed);
  args.threads = threads;
  args.failure = failure;
  args.keep = keep;
  args.shrink = shrink;
  args.params = params;
  args.planner = label;
  args.force = force;
  args.quiet = true;
  args.report = false;
  if (episodes < 1) throw InputError("episodes: must be >= 1, got " + std::to_string(episodes));
  if (threads < 1) throw InputError("threads: must be >= 1, got " + std::to_string(threads));
  if (keep < 0) throw InputError("keep: must be >= 0, got " + std::to_string(keep));
  if (!planner.is_none()) {
    args.planner_factory = python_planner_factory(planner, threads, args.planner_class);
  }
  std::optional<TemporaryFolder> scratch;
  args.out = command_folder(out, scratch, "stress");
  {
    py::gil_scoped_release release;
    command_stress(args);
  }
  const fs::path dir = normalized_output_path(args.out);
  nlohmann::json summary = nlohmann::json::parse(read_text(dir / "summary.json"));
  for (nlohmann::json& row : summary["failures"]) {
    row["scenario"] = read_text(dir / row["file"].get<std::string>());
    if (row.contains("shrunk_file")) {
      row["shrunk_scenario"] = read_text(dir / row["shrunk_file"].get<std::string>());
    }
  }
  summary["out"] = out ? nlohmann::json(dir.string()) : nlohmann::json(nullptr);
  return json_text(summary);
}

double native_seconds(const std::string& path, const std::vector<std::string>& overrides,
                      const std::string& obs_type, const std::vector<int>& actions, int num_envs,
                      std::uint64_t seed) {
  const Scenario scenario = load_scenario(path, overrides);
  std::vector<std::unique_ptr<GymEnv>> envs;
  for (int i = 0; i < num_envs; ++i) {
    envs.push_back(std::make_unique<GymEnv>(scenario, GymEnvOptions{obs_type_of(obs_type)}));
  }
  py::gil_scoped_release release;
  const auto begin = std::chrono::steady_clock::now();
  for (int i = 0; i < num_envs; ++i) envs[i]->reset(seed + i);
  for (std::size_t k = 0; k < actions.size(); ++k) {
    GymEnv& env = *envs[k % num_envs];
    env.step(actions[k]);
    if (env.done()) env.reset_next();
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
}

}  // namespace quadplan::python
