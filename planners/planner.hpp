// A planner picks one of the quadrotor's discrete actions from an observation. To add one:
// derive from Planner, implement decide(), add one line to planners/registry.cpp.
#pragma once

#include <cstdint>
#include <string>

#include "agents/environment.hpp"

namespace quadplan {

class Planner {
 public:
  virtual ~Planner() = default;
  // Called at the start of each episode; `seed` feeds any randomness the planner has.
  virtual void reset(std::uint64_t seed) { (void)seed; }
  // The action to hold for the next decision period.
  virtual int decide(const Observation& observation) = 0;
  // Where the planning model takes clearance from; the environment refreshes the map for kMap.
  virtual ClearanceSource clearance_source() const { return ClearanceSource::kSpheres; }
  // Throws InputError when the planner cannot drive this scenario (a learned model trained for
  // another sensor, say). Called once before any episode.
  virtual void check_scenario(const Scenario& scenario) const { (void)scenario; }
  // Planning-model steps simulated by the last decide(), for budgets and benchmarks.
  virtual std::int64_t model_steps() const { return 0; }
};

}  // namespace quadplan
