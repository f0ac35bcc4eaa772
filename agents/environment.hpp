// The episode as a reinforcement-learning environment: reset(seed) gives an observation,
// step(action) holds the action for one decision period of physics steps.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "agents/planning_model.hpp"
#include "agents/scenario.hpp"
#include "world/world.hpp"

namespace quadplan {

// kPlannerError: the planner itself failed (a planner process that exited, hung or answered
// garbage; planners/process.cpp); the environment never ends an episode so.
enum class Outcome { kRunning, kReached, kCollision, kOutOfBounds, kTimeLimit, kPlannerError };
inline constexpr Outcome kEndOutcomes[] = {Outcome::kReached, Outcome::kCollision,
                                           Outcome::kOutOfBounds, Outcome::kTimeLimit,
                                           Outcome::kPlannerError};
const char* outcome_name(Outcome outcome);

struct ObstacleView {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();    // m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s
  double radius = 0.0;                                 // m
};

// What the learned features are divided by, so a planner can build the same features for a
// predicted state.
struct FeatureScales {
  double speed = 1.0;     // m/s, the terminal speed
  double distance = 1.0;  // m, the box diagonal
  double range = 10.0;    // m, the sensor range
};

struct Observation {
  int step = 0;       // decisions taken so far
  double time = 0.0;  // s
  VehicleState vehicle;
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  std::vector<ObstacleView> obstacles;  // every obstacle, for model-based planners
  // For learned planners, fixed size 6 + rays: velocity / terminal speed, (goal - position) /
  // box diagonal, range readings / sensor range.
  std::vector<float> features;
  FeatureScales scales;
  // The planning model at this decision; valid until the next step() or reset().
  const PlanningContext* planning = nullptr;

  PlanningModel model() const {
    return PlanningModel(planning, vehicle.position, vehicle.velocity);
  }
};

struct StepResult {
  double reward = 0.0;      // in [0, 1]
  bool terminated = false;  // reached, collision or out of bounds
  bool truncated = false;   // time limit
  Outcome outcome = Outcome::kRunning;
  double clearance = 0.0;      // m at the end of the period (FCL)
  double min_clearance = 0.0;  // m, smallest over the period's physics steps
};

// What the goal is worth once reached to a learner that discounts by gamma in [0, 1): the goal
// state is absorbing with reward 1 per step, as in the planning model, so reaching is never worth
// less than hovering near it (1 / (1 + distance) < 1 per step). `quadplan train`'s targets and
// the Python env's reward (python/gym_env.hpp) both take it from here.
double goal_value(double gamma);

class Environment {
 public:
  explicit Environment(const Scenario& scenario);
  ~Environment();

  // Starts episode with seed `episode_seed` (see world/random.hpp). Throws LayoutError.
  const Observation& reset(std::uint64_t episode_seed);
  const Observation& reset(const EpisodeLayout& layout);
  // Holds one of the discrete actions for a decision period.
  StepResult step(int action) { return step(action_direction(action)); }
  // Holds the acceleration beta * commanded_direction(direction) (finite) for a decision period:
  // step(k) is step(action_direction(k)) exactly.
  StepResult step(const Eigen::Vector3d& direction);

  const Observation& observation() const { return observation_; }
  // Planners that plan on the distance map need it refreshed every decision.
  void set_clearance_source(ClearanceSource source);
  // Called inside step() after every physics step, once the episode-end rules have judged it,
  // with the world as it is then (render --frames physics draws each one). Empty (the default):
  // nothing is called.
  using PhysicsObserver = std::function<void(const World&)>;
  void set_physics_observer(PhysicsObserver observer) { physics_observer_ = std::move(observer); }
  int physics_steps_per_decision() const { return physics_steps_; }
  double decision_period() const { return period_; }
  int feature_size() const;
  const World& world() const { return *world_; }
  const TaskConfig& task() const { return task_; }

 private:
  void observe();

  TaskConfig task_;
  std::unique_ptr<World> world_;
  int physics_steps_ = 1;
  double period_ = 0.2;
  double speed_scale_ = 1.0;     // m/s, normalises velocity features
  double distance_scale_ = 1.0;  // m, normalises the goal offset
  double sensor_range_ = 10.0;
  Outcome outcome_ = Outcome::kRunning;
  PlanningContext context_;
  Observation observation_;
  std::vector<double> ranges_;
  PhysicsObserver physics_observer_;
};

}  // namespace quadplan
