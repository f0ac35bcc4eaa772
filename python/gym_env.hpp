// One environment as Python's reinforcement-learning libraries see it (the Gymnasium API): an
// observation vector of fixed size, episodes drawn from a stream of seeds, and the episode kept
// for drawing. No Python here: python/module.cpp binds it.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "agents/environment.hpp"
#include "agents/scenario.hpp"
#include "render/scene.hpp"
#include "render/scene_renderer.hpp"
#include "tools/runs/runner.hpp"

namespace quadplan::python {

enum class ObsType {
  kFeatures,  // the learned planners' features: float32, 6 + sensor.rays
  kState,     // position, velocity, goal, then centre, velocity, radius of each sphere: float64
};

// The "state" observation: position, velocity, goal, then centre, velocity, radius of each
// sphere, 9 + 7 * spheres values written from `x` on.
void write_state(const Observation& o, double* x);

struct GymEnvOptions {
  ObsType obs_type = ObsType::kFeatures;
  bool record = false;  // keep the episode's path and spheres, for render()
  // The learner's discount per decision: the step that reaches the goal earns, besides its own
  // reward, gamma * goal_value(gamma), what `quadplan train` bootstraps there (absorbing goal).
  double gamma = 0.99;
  bool copy_obs = true;  // observations handed to Python as copies, not views of one buffer
};

// Which episode seeds reset() without a seed takes: episode_seed(base, next), next += stride.
struct SeedStream {
  std::uint64_t base = 0;
  std::int64_t next = 0;
  std::int64_t stride = 1;
};

class GymEnv {
 public:
  // Throws InputError when the scenario's planner section or its budgets are bad.
  GymEnv(const Scenario& scenario, const GymEnvOptions& options);
  ~GymEnv();

  // Flies the episode with this seed, as the runner does for the episode with that `seed` in
  // episodes.jsonl; later seedless resets continue with episode_seed(seed, 1), (seed, 2), ...
  // Throws InputError (naming the field) when its layout cannot be built.
  void reset(std::uint64_t episode_seed);
  // The stream's next episode; a new env's stream is the scenario's episodes in order.
  void reset_next();
  void set_stream(const SeedStream& stream) { stream_ = stream; }
  // Throws InputError for an action outside [0, kActionCount), a step after the episode ended or
  // (task.actions: continuous) any action index. Its reward is the environment's plus, on
  // reaching the goal, the goal's absorbing value.
  const StepResult& step(int action);
  // task.actions: continuous: the acceleration direction (finite; longer than 1 is scaled to 1),
  // else InputError, as step(int) for a discrete scenario.
  const StepResult& step_direction(const Eigen::Vector3d& direction);
  bool continuous() const { return scenario_.task.actions == ActionSpace::kContinuous; }
  // Frees the renderer; the env stays usable (reset() and render() make what they need again).
  void close() { renderer_.reset(); }

  bool started() const { return episodes_ > 0; }
  bool done() const { return last_.terminated || last_.truncated; }
  const StepResult& last_step() const { return last_; }
  // The current observation as the chosen type's values, obs_size() of them; the storage stays
  // where it is for the env's lifetime.
  const void* obs_data() const;
  int obs_size() const { return obs_size_; }
  ObsType obs_type() const { return options_.obs_type; }
  const GymEnvOptions& options() const { return options_; }
  int spheres() const { return spheres_; }
  std::uint64_t episode_seed() const { return seed_; }
  std::int64_t episodes_started() const { return episodes_; }
  // Unique among the process's envs, even after one is destroyed (an address can be reused).
  std::uint64_t id() const { return id_; }
  const Observation& observation() const { return env_.observation(); }
  Environment& environment() { return env_; }
  const Scenario& scenario() const { return scenario_; }

  // The scene as `quadplan render` draws an episode's decision: the spheres now, the path so far.
  // Throws InputError without options.record, before reset() or for a size outside [16, 4096].
  render::Image render(const render::RenderParams& params);

  // Set while a call from Python uses the env: with the GIL released, two Python threads could
  // otherwise step it at once (module.cpp refuses the second).
  std::atomic<bool> busy{false};

 private:
  void started_episode(std::uint64_t seed);
  void check_can_step() const;
  const StepResult& advance(int action, const Eigen::Vector3d& direction);
  void write_state();
  void record_decision();

  const std::uint64_t id_;
  Scenario scenario_;
  GymEnvOptions options_;
  Environment env_;
  int spheres_ = 0;
  int obs_size_ = 0;
  std::vector<double> state_;
  SeedStream stream_;
  std::uint64_t seed_ = 0;
  std::int64_t episodes_ = 0;
  StepResult last_;
  EpisodeResult record_;  // the rows that render() draws
  std::unique_ptr<render::SceneRenderer> renderer_;
};

}  // namespace quadplan::python
