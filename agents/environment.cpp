#include "agents/environment.hpp"

#include <algorithm>
#include <cmath>

#include "agents/scenario_limits.hpp"

#include "world/random.hpp"

namespace quadplan {

double goal_value(double gamma) {
  return 1.0 / (1.0 - gamma);
}

const char* outcome_name(Outcome outcome) {
  switch (outcome) {
    case Outcome::kRunning:
      return "running";
    case Outcome::kReached:
      return "reached";
    case Outcome::kCollision:
      return "collision";
    case Outcome::kOutOfBounds:
      return "out_of_bounds";
    case Outcome::kTimeLimit:
      return "time_limit";
    case Outcome::kPlannerError:
      return "planner_error";
  }
  return "?";
}

Environment::Environment(const Scenario& scenario)
    : task_(scenario.task),
      world_(std::make_unique<World>(scenario.world, scenario.vehicle, scenario.sensor)),
      physics_steps_(std::max(1, static_cast<int>(std::lround(scenario.world.physics_rate /
                                                              scenario.task.decision_rate)))),
      sensor_range_(scenario.sensor.range) {
  period_ = physics_steps_ / scenario.world.physics_rate;
  const VehicleConfig& vehicle = scenario.vehicle;
  // Terminal speed beta / theta; a frictionless axis would make it infinite, so floor theta.
  speed_scale_ = vehicle.beta / std::max(0.1, vehicle.friction.minCoeff());
  distance_scale_ = (scenario.world.bounds.max - scenario.world.bounds.min).norm();
  ranges_.resize(scenario.sensor.rays);

  context_.friction_min = vehicle.friction;
  context_.friction_max = vehicle.friction_max.value_or(vehicle.friction);
  context_.period = period_;
  context_.beta = vehicle.beta;
  context_.goal_tolerance = task_.goal_tolerance;
  context_.safety_distance = task_.safety_distance;
  context_.vehicle_radius = vehicle.radius;
  context_.inner_bounds.min = (scenario.world.bounds.min.array() + vehicle.radius).matrix();
  context_.inner_bounds.max = (scenario.world.bounds.max.array() - vehicle.radius).matrix();
  context_.map = &world_->map();
}

Environment::~Environment() = default;

void Environment::set_clearance_source(ClearanceSource source) {
  context_.clearance_source = source;
  world_->enable_distance_map(source == ClearanceSource::kMap);
}

int Environment::feature_size() const {
  return 6 + static_cast<int>(ranges_.size());
}

const Observation& Environment::reset(std::uint64_t episode_seed) {
  return reset(make_layout(world_->config(), world_->vehicle_config(), episode_seed));
}

const Observation& Environment::reset(const EpisodeLayout& layout) {
  world_->reset(layout);
  context_.friction = world_->friction();
  context_.model = DiscreteModel::exact(context_.friction, context_.beta, period_);
  outcome_ = Outcome::kRunning;
  observation_.step = 0;
  observe();
  return observation_;
}

StepResult Environment::step(const Eigen::Vector3d& direction) {
  StepResult result;
  const Eigen::Vector3d accel = world_->vehicle_config().beta * commanded_direction(direction);
  const Eigen::Vector3d& goal = world_->goal();
  result.min_clearance = world_->clearance();
  world_->begin_decision(static_cast<std::size_t>(observation_.step));
  for (int i = 0; i < physics_steps_ && outcome_ == Outcome::kRunning; ++i) {
    world_->step(accel);
    if (world_->vehicle_collides()) {
      outcome_ = Outcome::kCollision;
    } else if (!world_->vehicle_in_bounds()) {
      outcome_ = Outcome::kOutOfBounds;
    } else if ((world_->vehicle().position - goal).norm() <= task_.goal_tolerance) {
      outcome_ = Outcome::kReached;
    }
    result.min_clearance = std::min(result.min_clearance, world_->clearance());
    if (physics_observer_) physics_observer_(*world_);
  }
  ++observation_.step;
  if (outcome_ == Outcome::kRunning && observation_.step >= task_.max_steps) {
    outcome_ = Outcome::kTimeLimit;
  }

  result.clearance = world_->clearance();
  const double distance = (world_->vehicle().position - goal).norm();
  const bool safe = result.clearance >= task_.safety_distance && outcome_ != Outcome::kCollision;
  result.reward = safe ? 1.0 / (1.0 + distance) : 0.0;
  result.outcome = outcome_;
  result.terminated = outcome_ == Outcome::kReached || outcome_ == Outcome::kCollision ||
                      outcome_ == Outcome::kOutOfBounds;
  result.truncated = outcome_ == Outcome::kTimeLimit;
  if (outcome_ == Outcome::kRunning) world_->sync_map();
  observe();
  return result;
}

void Environment::observe() {
  Observation& o = observation_;
  const World& w = *world_;
  o.time = w.time();
  o.vehicle = w.vehicle();
  o.goal = w.goal();
  const auto& obstacles = w.obstacles();
  o.obstacles.resize(obstacles.size());
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    o.obstacles[i] = {obstacles[i].center, obstacles[i].velocity, obstacles[i].radius};
  }

  o.scales = {speed_scale_, distance_scale_, sensor_range_};
  w.range_scan(ranges_);
  o.features.resize(feature_size());
  for (int a = 0; a < 3; ++a) {
    o.features[a] = static_cast<float>(o.vehicle.velocity[a] / speed_scale_);
    o.features[3 + a] = static_cast<float>((o.goal[a] - o.vehicle.position[a]) / distance_scale_);
  }
  for (std::size_t i = 0; i < ranges_.size(); ++i) {
    o.features[6 + i] = static_cast<float>(ranges_[i] / sensor_range_);
  }

  PlanningContext& c = context_;
  c.goal = o.goal;
  const std::size_t n = obstacles.size();
  for (auto* v : {&c.cx, &c.cy, &c.cz, &c.vx, &c.vy, &c.vz, &c.reach}) v->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ObstacleView& ob = o.obstacles[i];
    c.cx[i] = static_cast<float>(ob.center.x());
    c.cy[i] = static_cast<float>(ob.center.y());
    c.cz[i] = static_cast<float>(ob.center.z());
    c.vx[i] = static_cast<float>(ob.velocity.x());
    c.vy[i] = static_cast<float>(ob.velocity.y());
    c.vz[i] = static_cast<float>(ob.velocity.z());
    c.reach[i] = static_cast<float>(ob.radius + c.vehicle_radius);
  }
  o.planning = &context_;
}

void check_layouts(const Scenario& scenario) {
  const double spheres =
      std::max(1.0, scenario.world.obstacles.count +
                        static_cast<double>(scenario.world.obstacles.placed.size()));
  const int checked = static_cast<int>(std::min<double>(
      {static_cast<double>(scenario.episodes), static_cast<double>(limits::kLayoutCheckEpisodes),
       std::max(1.0, limits::kLayoutSpheres / spheres)}));
  for (int i = 0; i < checked; ++i) {
    try {
      make_layout(scenario.world, scenario.vehicle, scenario.seed_of_episode(i));
    } catch (const LayoutError& e) {
      throw InputError(scenario.error_at(
          e.field(), std::string(e.what()) + " (episode " + std::to_string(i) + ")"));
    }
  }
}

}  // namespace quadplan
