#include "python/gym_env.hpp"

#include <string>

#include "agents/quadrotor.hpp"
#include "planners/registry.hpp"
#include "tools/frames/render_command.hpp"
#include "world/obstacles.hpp"
#include "world/random.hpp"

namespace quadplan::python {
namespace {

// The planner section says whether the distance map is kept: read from its resolved parameters,
// so that a learned planner's section does not load libtorch just to answer.
bool plans_on_map(const Scenario& scenario) {
  const YAML::Node resolved = resolved_planner_section(scenario.planner);
  return resolved["clearance"] && resolved["clearance"].Scalar() == "map";
}

std::atomic<std::uint64_t> envs_made{0};

}  // namespace

GymEnv::GymEnv(const Scenario& scenario, const GymEnvOptions& options)
    : id_(++envs_made), scenario_(scenario), options_(options), env_(scenario_) {
  const bool map = plans_on_map(scenario_);
  check_resources(scenario_, map);
  env_.set_clearance_source(map ? ClearanceSource::kMap : ClearanceSource::kSpheres);
  spheres_ =
      scenario_.world.obstacles.count + static_cast<int>(scenario_.world.obstacles.placed.size());
  obs_size_ = options_.obs_type == ObsType::kFeatures ? env_.feature_size() : 9 + 7 * spheres_;
  state_.assign(options_.obs_type == ObsType::kState ? obs_size_ : 0, 0.0);
  stream_ = {scenario_.seed, scenario_.first_episode, 1};
  if (!(options_.gamma >= 0.0 && options_.gamma < 1.0)) {
    throw InputError("gamma: must be in [0, 1), got " + std::to_string(options_.gamma));
  }
}

GymEnv::~GymEnv() = default;

void GymEnv::reset(std::uint64_t episode_seed) {
  try {
    env_.reset(episode_seed);
  } catch (const LayoutError& e) {
    throw InputError(scenario_.error_at(
        e.field(), std::string(e.what()) + " (episode seed " + std::to_string(episode_seed) + ")"));
  }
  stream_ = {episode_seed, 1, 1};
  started_episode(episode_seed);
}

void GymEnv::reset_next() {
  const std::uint64_t seed = quadplan::episode_seed(stream_.base, stream_.next);
  const SeedStream after{stream_.base, stream_.next + stream_.stride, stream_.stride};
  reset(seed);
  stream_ = after;
}

void GymEnv::started_episode(std::uint64_t seed) {
  seed_ = seed;
  ++episodes_;
  last_ = StepResult{};
  last_.clearance = env_.world().clearance();
  last_.min_clearance = last_.clearance;
  if (static_cast<int>(env_.world().obstacles().size()) != spheres_) {
    throw std::logic_error("the layout has " + std::to_string(env_.world().obstacles().size()) +
                           " spheres, the scenario " + std::to_string(spheres_));
  }
  if (options_.obs_type == ObsType::kState) write_state();
  if (options_.record) {
    record_ = EpisodeResult{};
    record_.seed = seed;
    record_.start = env_.observation().vehicle.position;
    record_.goal = env_.observation().goal;
    for (const Obstacle& o : env_.world().obstacles()) record_.obstacle_radii.push_back(o.radius);
    record_decision();
  }
}

void GymEnv::check_can_step() const {
  if (!started()) throw InputError("step() before reset()");
  if (done()) {
    throw InputError(std::string("step() after the episode ended (") + outcome_name(last_.outcome) +
                     "): call reset()");
  }
}

const StepResult& GymEnv::step(int action) {
  check_can_step();
  if (continuous()) {
    throw InputError("action " + std::to_string(action) +
                     ": task.actions is continuous: give an acceleration direction of 3 numbers");
  }
  if (action < 0 || action >= kActionCount) {
    throw InputError("action " + std::to_string(action) + ": must be in [0, " +
                     std::to_string(kActionCount) + ")");
  }
  return advance(action, action_direction(action));
}

const StepResult& GymEnv::step_direction(const Eigen::Vector3d& direction) {
  check_can_step();
  if (!continuous()) {
    throw InputError("action: a direction, but task.actions is discrete: give an action in [0, " +
                     std::to_string(kActionCount) + ")");
  }
  if (!direction.allFinite())
    throw InputError("action: a direction of finite numbers, got NaN or inf");
  return advance(-1, commanded_direction(direction));
}

const StepResult& GymEnv::advance(int action, const Eigen::Vector3d& direction) {
  if (options_.record) {
    record_.trajectory.back().action = action;
    record_.trajectory.back().direction = direction;
  }
  last_ = env_.step(direction);
  if (last_.outcome == Outcome::kReached) {
    last_.reward += options_.gamma * goal_value(options_.gamma);
  }
  if (options_.obs_type == ObsType::kState) write_state();
  if (options_.record) {
    ++record_.steps;
    record_decision();
  }
  return last_;
}

const void* GymEnv::obs_data() const {
  if (options_.obs_type == ObsType::kState) return state_.data();
  return env_.observation().features.data();
}

void write_state(const Observation& o, double* x) {
  for (const Eigen::Vector3d* v : {&o.vehicle.position, &o.vehicle.velocity, &o.goal}) {
    for (int a = 0; a < 3; ++a) *x++ = (*v)[a];
  }
  for (const ObstacleView& ob : o.obstacles) {
    for (int a = 0; a < 3; ++a) *x++ = ob.center[a];
    for (int a = 0; a < 3; ++a) *x++ = ob.velocity[a];
    *x++ = ob.radius;
  }
}

void GymEnv::write_state() {
  python::write_state(env_.observation(), state_.data());
}

void GymEnv::record_decision() {
  const Observation& o = env_.observation();
  record_.trajectory.push_back({o.time, o.vehicle.position, o.vehicle.velocity, -1, 0.0, 0.0});
  for (const Obstacle& ob : env_.world().obstacles()) record_.obstacle_centers.push_back(ob.center);
}

render::Image GymEnv::render(const render::RenderParams& params) {
  if (!options_.record) throw InputError("render(): the env was made without render_mode");
  if (!started()) throw InputError("render() before reset()");
  // As `quadplan render --width/--height`: 4096 at 2x supersampling is already 0.5 GB.
  for (const int size : {params.width, params.height}) {
    if (size < 16 || size > 4096) {
      throw InputError("render_size: each must be in [16, 4096] px, got " + std::to_string(size));
    }
  }
  if (!renderer_) renderer_ = std::make_unique<render::SceneRenderer>(params);
  // The camera at the video's end, as for the still `quadplan render` writes (the last frame).
  const Observation& o = env_.observation();
  const render::CameraTarget target{record_.steps > 0 ? 1.0 : 0.0, o.vehicle.position,
                                    o.vehicle.velocity};
  return renderer_->render(episode_scene(scenario_, record_, record_.steps), target);
}

}  // namespace quadplan::python
