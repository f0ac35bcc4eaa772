// A planner picks one of the quadrotor's discrete actions from an observation (or, in a scenario
// with task.actions: continuous, an acceleration direction). To add one: derive from Planner,
// implement decide(), add one line to planners/registry.cpp.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "agents/environment.hpp"

namespace quadplan {

// Thrown by reset() or decide() of a planner that runs outside quadplan's control (another
// process) when it fails: it exited, hung past its timeout or answered garbage. The episode then
// ends with Outcome::kPlannerError and what() in its record; the run goes on.
class PlannerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Planner {
 public:
  virtual ~Planner() = default;
  // Called at the start of each episode; `seed` feeds any randomness the planner has.
  virtual void reset(std::uint64_t seed) { (void)seed; }
  // The action to hold for the next decision period.
  virtual int decide(const Observation& observation) = 0;
  // With task.actions: continuous, the acceleration direction a (|a| <= 1; longer ones are
  // scaled to 1) to hold instead; called in place of decide(). Only kinds whose registry row
  // says continuous_actions are asked.
  virtual Eigen::Vector3d decide_direction(const Observation& observation) {
    return action_direction(decide(observation));
  }
  // Where the planning model takes clearance from; the environment refreshes the map for kMap.
  virtual ClearanceSource clearance_source() const { return ClearanceSource::kSpheres; }
  // Throws InputError when the planner cannot drive this scenario (a learned model trained for
  // another sensor, say). Called once before any episode.
  virtual void check_scenario(const Scenario& scenario) const { (void)scenario; }
  // Planning-model steps simulated by the last decide(), for budgets and benchmarks.
  virtual std::int64_t model_steps() const { return 0; }
  // How the last decide()'s search divided itself among the root actions (shares summing to 1:
  // MCTS's visits, OPD's expanded nodes), the soft target a distilled student imitates
  // (AlphaZero's visit counts). False for a planner that does not search.
  virtual bool search_shares(std::array<double, kActionCount>& shares) const {
    (void)shares;
    return false;
  }
};

}  // namespace quadplan
