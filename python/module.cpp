// The Python module quadplan._core: the C++ environment, vector environment, planners and runner.
// python/quadplan/__init__.py builds the Gymnasium-facing classes on top of it.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "agents/quadrotor.hpp"
#include "agents/scenario.hpp"
#include "planners/registry.hpp"
#include "python/conversions.hpp"
#include "python/gym_env.hpp"
#include "python/runs.hpp"
#include "python/vector_env.hpp"
#include "tools/runs/learning_loader.hpp"

namespace py = pybind11;

namespace quadplan::python {
namespace {

// Holds an env for the length of one call, refusing a second thread meanwhile: the envs are not
// thread-safe, and their calls run with the GIL released.
class Exclusive {
 public:
  explicit Exclusive(std::atomic<bool>& busy) : busy_(busy) {
    if (busy_.exchange(true)) {
      throw InputError("the env is in use by another thread; give each thread its own env");
    }
  }
  ~Exclusive() { busy_ = false; }
  Exclusive(const Exclusive&) = delete;
  Exclusive& operator=(const Exclusive&) = delete;

 private:
  std::atomic<bool>& busy_;
};

// A read-only array over memory that `owner` keeps alive: no copy, overwritten by the next step.
template <class T>
py::array view(const T* data, std::vector<py::ssize_t> shape, py::handle owner) {
  py::array_t<T> a(std::move(shape), {}, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

template <class T>
py::array copy_of(const std::vector<T>& values) {
  return py::array_t<T>(static_cast<py::ssize_t>(values.size()), values.data());
}

// A copy unless the env was made with copy_obs false (then a view the next step overwrites).
template <class T>
py::array obs_array(const T* data, std::vector<py::ssize_t> shape, bool copy, py::handle owner) {
  if (copy) return py::array_t<T>(std::move(shape), data);
  return view(data, std::move(shape), owner);
}

py::array obs_view(const GymEnv& env, py::handle owner) {
  const bool copy = env.options().copy_obs;
  if (env.obs_type() == ObsType::kFeatures) {
    return obs_array(static_cast<const float*>(env.obs_data()), {env.obs_size()}, copy, owner);
  }
  return obs_array(static_cast<const double*>(env.obs_data()), {env.obs_size()}, copy, owner);
}

Autoreset autoreset_of(const std::string& name) {
  if (name == "next_step") return Autoreset::kNextStep;
  if (name == "same_step") return Autoreset::kSameStep;
  throw InputError("autoreset_mode: must be 'next_step' or 'same_step', got '" + name + "'");
}

GymEnvOptions env_options(const std::string& obs_type, bool record, double gamma, bool copy_obs) {
  GymEnvOptions o;
  o.obs_type = obs_type_of(obs_type);
  o.record = record;
  o.gamma = gamma;
  o.copy_obs = copy_obs;
  return o;
}

py::dict step_info(const GymEnv& env) {
  const StepResult& s = env.last_step();
  py::dict info;
  info["outcome"] = outcome_name(s.outcome);
  info["clearance"] = s.clearance;
  info["min_clearance"] = s.min_clearance;
  info["time"] = env.observation().time;
  info["step"] = env.observation().step;
  info["seed"] = seed_value(env.episode_seed());
  return info;
}

py::array image_array(render::Image image) {
  auto* pixels = new std::vector<std::uint8_t>(std::move(image.rgb));
  py::capsule free(pixels, [](void* p) { delete static_cast<std::vector<std::uint8_t>*>(p); });
  return py::array_t<std::uint8_t>({image.height, image.width, 3}, pixels->data(), free);
}

// A planner for Python: built from a section, reset with the episode's seed whenever the env it
// is asked about starts a new episode, as the runner resets it.
class PyPlanner {
 public:
  explicit PyPlanner(std::unique_ptr<Planner> planner) : planner_(std::move(planner)) {}

  int decide(GymEnv& env) {
    const Exclusive hold(env.busy);
    if (!env.started()) throw InputError("decide(): the env has not been reset");
    if (planner_->clearance_source() == ClearanceSource::kMap &&
        env.observation().planning->clearance_source != ClearanceSource::kMap) {
      throw InputError(
          "decide(): this planner plans on the distance map (clearance: map), which the env "
          "keeps only when its scenario's planner has clearance: map (overrides={'planner': "
          "...})");
    }
    if (env.id() != env_) {
      planner_->check_scenario(env.scenario());
      env_ = env.id();
      episode_ = -1;
    }
    if (env.episodes_started() != episode_) {
      if (!reset_by_hand_) planner_->reset(env.episode_seed());
      episode_ = env.episodes_started();
    }
    reset_by_hand_ = false;
    if (env.continuous()) {
      throw InputError(
          "decide(): quadplan's planners command the 7 discrete actions, and this env's "
          "task.actions is continuous");
    }
    return planner_->decide(env.observation());
  }
  // Replaces the reset the next decide() would make.
  void reset(std::uint64_t seed) {
    planner_->reset(seed);
    reset_by_hand_ = true;
  }

 private:
  std::unique_ptr<Planner> planner_;
  std::uint64_t env_ = 0;  // GymEnv::id() of the env it last decided for
  std::int64_t episode_ = -1;
  bool reset_by_hand_ = false;
};

// The section as given from Python (JSON text, which is YAML); errors name it as `planner.KEY`.
std::unique_ptr<Planner> planner_of_text(const std::string& text) {
  YAML::Node root(YAML::NodeType::Map);
  root["planner"] = YAML::Load(text);
  const ConfigNode section =
      ConfigNode::root(root, "quadplan.Planner", {{"planner", "quadplan.Planner(" + text + ")"}})
          .child("planner");
  return make_planner(section);
}

}  // namespace
}  // namespace quadplan::python

PYBIND11_MODULE(_core, m) {
  using namespace quadplan;
  using namespace quadplan::python;
  m.doc() = "quadplan's C++ core; use the quadplan package, not this module";
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  install_learned_planners();
  m.def("set_learning_module_path", &set_learning_module_path);
  m.attr("ACTION_COUNT") = kActionCount;
  py::list actions, outcomes;
  for (int a = 0; a < kActionCount; ++a) actions.append(action_name(a));
  outcomes.append(outcome_name(Outcome::kRunning));  // indexed by the Outcome's value
  for (Outcome o : kEndOutcomes) outcomes.append(outcome_name(o));
  m.attr("ACTIONS") = py::tuple(actions);
  m.attr("OUTCOMES") = py::tuple(outcomes);

  py::class_<GymEnv>(m, "Env")
      .def(py::init([](const std::string& path, const std::vector<std::string>& overrides,
                       const std::string& obs_type, bool record, double gamma, bool copy_obs) {
             return std::make_unique<GymEnv>(load_scenario(path, overrides),
                                             env_options(obs_type, record, gamma, copy_obs));
           }),
           py::arg("scenario_path"), py::arg("overrides"), py::arg("obs_type"), py::arg("record"),
           py::arg("gamma"), py::arg("copy_obs"))
      .def("close",
           [](GymEnv& env) {
             const Exclusive hold(env.busy);
             env.close();
           })
      .def(
          "reset",
          [](py::object self, std::optional<std::uint64_t> seed) {
            GymEnv& env = self.cast<GymEnv&>();
            const Exclusive hold(env.busy);
            {
              py::gil_scoped_release release;
              if (seed)
                env.reset(*seed);
              else
                env.reset_next();
            }
            return py::make_tuple(obs_view(env, self), step_info(env));
          },
          py::arg("seed"))
      .def("step",
           [](py::object self, int action) {
             GymEnv& env = self.cast<GymEnv&>();
             const Exclusive hold(env.busy);
             StepResult s;
             {
               py::gil_scoped_release release;
               s = env.step(action);
             }
             return py::make_tuple(obs_view(env, self), s.reward, s.terminated, s.truncated,
                                   step_info(env));
           })
      .def("step_direction",
           [](py::object self, const std::array<double, 3>& direction) {
             GymEnv& env = self.cast<GymEnv&>();
             const Exclusive hold(env.busy);
             StepResult s;
             {
               py::gil_scoped_release release;
               s = env.step_direction({direction[0], direction[1], direction[2]});
             }
             return py::make_tuple(obs_view(env, self), s.reward, s.terminated, s.truncated,
                                   step_info(env));
           })
      .def_property_readonly("continuous", &GymEnv::continuous)
      .def(
          "render",
          [](GymEnv& env, int width, int height) {
            const Exclusive hold(env.busy);
            render::RenderParams params;
            params.width = width;
            params.height = height;
            render::Image image;
            {
              py::gil_scoped_release release;
              image = env.render(params);
            }
            return image_array(std::move(image));
          },
          py::arg("width"), py::arg("height"))
      .def_property_readonly("obs_size", &GymEnv::obs_size)
      .def_property_readonly("spheres", &GymEnv::spheres)
      .def_property_readonly("episode_seed", &GymEnv::episode_seed)
      .def_property_readonly("name", [](const GymEnv& e) { return e.scenario().name; })
      .def_property_readonly("decision_rate",
                             [](const GymEnv& e) { return e.scenario().task.decision_rate; })
      .def_property_readonly("max_steps",
                             [](const GymEnv& e) { return e.scenario().task.max_steps; })
      .def_property_readonly("rays", [](const GymEnv& e) { return e.scenario().sensor.rays; })
      .def_property_readonly("bounds", [](const GymEnv& e) {
        const Bounds& b = e.scenario().world.bounds;
        return py::make_tuple(std::vector<double>(b.min.data(), b.min.data() + 3),
                              std::vector<double>(b.max.data(), b.max.data() + 3));
      });

  py::class_<VectorEnv>(m, "VectorEnv")
      .def(py::init([](const std::string& path, const std::vector<std::string>& overrides,
                       int num_envs, int threads, const std::string& obs_type, bool record,
                       double gamma, bool copy_obs, const std::string& autoreset) {
             return std::make_unique<VectorEnv>(load_scenario(path, overrides), num_envs, threads,
                                                env_options(obs_type, record, gamma, copy_obs),
                                                autoreset_of(autoreset));
           }),
           py::arg("scenario_path"), py::arg("overrides"), py::arg("num_envs"), py::arg("threads"),
           py::arg("obs_type"), py::arg("record"), py::arg("gamma"), py::arg("copy_obs"),
           py::arg("autoreset_mode"))
      .def("close",
           [](VectorEnv& v) {
             const Exclusive hold(v.busy);
             v.close();
           })
      .def(
          "render",
          [](VectorEnv& v, int i, int width, int height) {
            if (i < 0 || i >= v.num_envs()) throw InputError("render: no env " + std::to_string(i));
            const Exclusive hold(v.busy);
            render::RenderParams params;
            params.width = width;
            params.height = height;
            render::Image image;
            {
              py::gil_scoped_release release;
              image = v.render(i, params);
            }
            return image_array(std::move(image));
          },
          py::arg("i"), py::arg("width"), py::arg("height"))
      .def("reset",
           [](VectorEnv& v, const std::vector<std::uint64_t>& seeds) {
             const Exclusive hold(v.busy);
             py::gil_scoped_release release;
             v.reset(seeds);
           })
      .def("step",
           [](VectorEnv& v, const py::array_t<long long, py::array::forcecast>& actions) {
             if (actions.ndim() != 1) {
               throw InputError("actions: expected a 1-d array of " + std::to_string(v.num_envs()) +
                                " actions");
             }
             const Exclusive hold(v.busy);
             std::vector<int> a(actions.size());
             for (py::ssize_t i = 0; i < actions.size(); ++i) {
               const long long x = actions.at(i);
               if (x < 0 || x >= kActionCount) {
                 throw InputError("actions[" + std::to_string(i) + "] = " + std::to_string(x) +
                                  ": must be in [0, " + std::to_string(kActionCount) + ")");
               }
               a[i] = static_cast<int>(x);
             }
             py::gil_scoped_release release;
             v.step(a);
           })
      .def("step_directions",
           [](VectorEnv& v, const py::array_t<double, py::array::forcecast>& directions) {
             if (directions.ndim() != 2 || directions.shape(1) != 3) {
               throw InputError("actions: expected an (" + std::to_string(v.num_envs()) +
                                ", 3) array of directions");
             }
             const Exclusive hold(v.busy);
             std::vector<Eigen::Vector3d> d(directions.shape(0));
             for (py::ssize_t i = 0; i < directions.shape(0); ++i) {
               d[i] = {directions.at(i, 0), directions.at(i, 1), directions.at(i, 2)};
             }
             py::gil_scoped_release release;
             v.step(d);
           })
      .def_property_readonly("continuous", &VectorEnv::continuous)
      // Copies, or with copy_obs false views over the buffers (the next step overwrites them).
      .def("obs",
           [](py::object self, bool final_rows) {
             VectorEnv& v = self.cast<VectorEnv&>();
             const std::vector<py::ssize_t> shape{v.num_envs(), v.obs_size()};
             const bool copy = v.env(0).options().copy_obs;
             if (v.obs_type() == ObsType::kFeatures) {
               return obs_array((final_rows ? v.final_features() : v.features()).data(), shape,
                                copy, self);
             }
             return obs_array((final_rows ? v.final_state() : v.state()).data(), shape, copy, self);
           })
      // Copies: small, and kept by learners across steps.
      .def("rewards", [](VectorEnv& v) { return copy_of(v.rewards()); })
      .def("terminated", [](VectorEnv& v) { return copy_of(v.terminated()).attr("astype")("?"); })
      .def("truncated", [](VectorEnv& v) { return copy_of(v.truncated()).attr("astype")("?"); })
      .def("outcomes", [](VectorEnv& v) { return copy_of(v.outcomes()); })
      .def("clearances", [](VectorEnv& v) { return copy_of(v.clearances()); })
      .def("times", [](VectorEnv& v) { return copy_of(v.times()); })
      .def("seeds", [](VectorEnv& v) { return copy_of(v.seeds()); })
      .def("final_outcomes", [](VectorEnv& v) { return copy_of(v.final_outcomes()); })
      .def("final_clearances", [](VectorEnv& v) { return copy_of(v.final_clearances()); })
      .def("final_times", [](VectorEnv& v) { return copy_of(v.final_times()); })
      .def("final_seeds", [](VectorEnv& v) { return copy_of(v.final_seeds()); })
      .def_property_readonly("max_steps",
                             [](const VectorEnv& v) { return v.env(0).scenario().task.max_steps; })
      .def_property_readonly(
          "decision_rate",
          [](const VectorEnv& v) { return v.env(0).scenario().task.decision_rate; })
      .def_property_readonly("num_envs", &VectorEnv::num_envs)
      .def_property_readonly("threads", &VectorEnv::threads)
      .def_property_readonly("obs_size", &VectorEnv::obs_size)
      .def_property_readonly("spheres", [](const VectorEnv& v) { return v.env(0).spheres(); })
      .def_property_readonly("rays",
                             [](const VectorEnv& v) { return v.env(0).scenario().sensor.rays; })
      .def_property_readonly("bounds", [](const VectorEnv& v) {
        const Bounds& b = v.env(0).scenario().world.bounds;
        return py::make_tuple(std::vector<double>(b.min.data(), b.min.data() + 3),
                              std::vector<double>(b.max.data(), b.max.data() + 3));
      });

  py::class_<PyPlanner>(m, "Planner")
      .def(py::init([](const std::string& section_json) {
             return std::make_unique<PyPlanner>(planner_of_text(section_json));
           }),
           py::arg("section_json"))
      .def_static(
          "of_scenario",
          [](const std::string& path, const std::vector<std::string>& overrides) {
            const Scenario scenario = load_scenario(path, overrides);
            return std::make_unique<PyPlanner>(make_planner(scenario.planner, scenario));
          },
          py::arg("scenario_path"), py::arg("overrides"))
      .def("decide", &PyPlanner::decide, py::arg("env"))
      .def("reset", &PyPlanner::reset, py::arg("seed"));

  m.def(
      "max_steps", [](const std::string& path) { return load_scenario(path, {}).task.max_steps; },
      py::arg("scenario_path"));
  m.def("run", &run_json, py::arg("scenario_path"), py::arg("overrides"), py::arg("episodes"),
        py::arg("seed"), py::arg("threads"), py::arg("trajectories"), py::arg("planner"),
        py::arg("out"), py::arg("force"));
  m.def("native_seconds", &native_seconds, py::arg("scenario_path"), py::arg("overrides"),
        py::arg("obs_type"), py::arg("actions"), py::arg("num_envs"), py::arg("seed"));
  m.def("bench", &bench_json, py::arg("scenario_path"), py::arg("overrides"), py::arg("episodes"),
        py::arg("threads"), py::arg("planner"), py::arg("out"), py::arg("force"));
  m.def("stress", &stress_json, py::arg("scenario_path"), py::arg("overrides"), py::arg("method"),
        py::arg("episodes"), py::arg("seed"), py::arg("threads"), py::arg("failure"),
        py::arg("keep"), py::arg("shrink"), py::arg("params"), py::arg("label"), py::arg("out"),
        py::arg("force"), py::arg("planner"));
}
