// The runner and bench as Python calls them (quadplan.run, quadplan.bench), and the C++ loop the
// Python benchmark measures the bindings against. Each returns JSON text for the package.
#pragma once

#include <pybind11/pybind11.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace quadplan::python {

namespace py = pybind11;

// `planner`: None (the scenario's section) or a Python planner (quadplan/runs.py builds the
// tuple), which then flies the episodes. With `out`, the run folder `quadplan run --out` writes.
std::string run_json(const std::string& path, const std::vector<std::string>& overrides,
                     std::optional<int> episodes, std::optional<std::uint64_t> seed, int threads,
                     bool trajectories, const py::object& planner,
                     const std::optional<std::string>& out, bool force);
// `quadplan bench`: the compare: rows, then the planner object (when not None) as one more row,
// into `out` (when given) or a temporary folder; bench.json returned with "out".
std::string bench_json(const std::string& path, const std::vector<std::string>& overrides,
                       std::optional<int> episodes, int threads, const py::object& planner,
                       const std::optional<std::string>& out, bool force);
// `quadplan stress` with its folder written to `out` (when given) or to a temporary folder,
// and summary.json returned with each failure's scenario text; the planner object (when not
// None) instead of the scenario's planner.
std::string stress_json(const std::string& path, const std::vector<std::string>& overrides,
                        const std::string& method, int episodes, std::optional<std::uint64_t> seed,
                        int threads, const std::string& failure, int keep, bool shrink,
                        const std::vector<std::string>& params, const std::string& label,
                        const std::optional<std::string>& out, bool force,
                        const py::object& planner);
// The loop a Python benchmark runs over Env (num_envs 1) or VectorEnv, here all in C++ on one
// thread: env i reset with seed + i, stepped with actions[k * num_envs + i], reset from its
// stream when an episode ends. Wall-clock seconds taken.
double native_seconds(const std::string& path, const std::vector<std::string>& overrides,
                      const std::string& obs_type, const std::vector<int>& actions, int num_envs,
                      std::uint64_t seed);

}  // namespace quadplan::python
