#include "agents/scenario_fields.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "agents/scenario_limits.hpp"

namespace quadplan {
namespace {

const std::vector<std::string>& motion_names() {
  static const std::vector<std::string> names(std::begin(kMotionNames), std::end(kMotionNames));
  return names;
}

const std::vector<std::pair<std::string, MotionKind>>& motion_kinds() {
  static const std::vector<std::pair<std::string, MotionKind>> kinds = [] {
    std::vector<std::pair<std::string, MotionKind>> pairs;
    for (std::size_t i = 0; i < std::size(kMotionNames); ++i) {
      pairs.emplace_back(kMotionNames[i], static_cast<MotionKind>(i));
    }
    return pairs;
  }();
  return kinds;
}

// A velocity of a placed sphere: each axis within the obstacle speed limit.
constexpr Limits kVelocity{-limits::kSpeed.hi, limits::kSpeed.hi, "m/s"};
// Where on its circle an orbiting sphere starts.
constexpr Limits kPhase{-1e4, 1e4, "rad"};
// A placed orbit's radius may be 0 (a sphere wedged against the bounds does not move).
constexpr Limits kPlacedOrbitRadius{0, limits::kOrbitRadius.hi, "m"};

void declare_velocity(FieldVisitor& v, std::optional<Eigen::Vector3d>& velocity, const char* doc) {
  v.optional_field(
      "velocity", velocity, nullptr, "drawn",
      [&](FieldVisitor& w, Eigen::Vector3d& value) { w.point("velocity", value, kVelocity, doc); });
}

// The speed of a given velocity, checked against the obstacle speed limit.
void check_velocity_speed(const ConfigNode& node, const Eigen::Vector3d& velocity) {
  const double speed = velocity.norm();
  if (!within(speed, limits::kSpeed)) {
    node.child("velocity")
        .fail("its speed must be in " + limits_text(limits::kSpeed) + ", got " +
              format_number(speed));
  }
}

void check_unit(const ConfigNode& node, const char* key, const Eigen::Vector3d& axis) {
  if (std::abs(axis.norm() - 1.0) > 1e-6) {
    node.child(key).fail("must be a unit vector, got one of length " + format_number(axis.norm()));
  }
}

}  // namespace

void visit_fields(FieldVisitor&, StaticMotion&) {}

void visit_fields(FieldVisitor& v, LinearMotion& m) {
  const ConfigNode* node = v.reading();
  if (node && node->has("speed") && node->has("velocity")) {
    node->child("speed").fail("give speed or velocity, not both (velocity sets the speed)");
  }
  declare_velocity(v, m.velocity, "velocity at t = 0 (it sets the speed)");
  if (!m.velocity) {
    v.number("speed", m.speed, limits::kSpeed, "in a direction drawn per episode");
  } else if (node) {
    check_velocity_speed(*node, *m.velocity);
  }
}

void visit_fields(FieldVisitor& v, OrbitMotion& m) {
  v.number("speed", m.speed, limits::kSpeed, "along the circle");
  v.optional_field("orbit_radius", m.orbit_radius, nullptr, "world.obstacles.orbit_radius",
                   [](FieldVisitor& w, double& value) {
                     w.number("orbit_radius", value, kPlacedOrbitRadius,
                              "the circle's radius, shrunk so the sphere stays in the bounds");
                   });
  v.optional_field("axis_u", m.axis_u, nullptr, "drawn", [](FieldVisitor& w, Eigen::Vector3d& a) {
    w.point("axis_u", a, closed(-1, 1), "unit vector from the centre to the sphere at phase 0");
  });
  v.optional_field("axis_v", m.axis_v, nullptr, "drawn", [](FieldVisitor& w, Eigen::Vector3d& a) {
    w.point("axis_v", a, closed(-1, 1), "unit vector orthogonal to axis_u, the way it goes");
  });
  v.number("phase", m.phase, kPhase, "where on the circle it starts");
  const ConfigNode* node = v.reading();
  if (!node || (!m.axis_u && !m.axis_v)) return;
  if (!m.axis_u || !m.axis_v) {
    node->child(m.axis_u ? "axis_u" : "axis_v").fail("give axis_u and axis_v together");
  }
  check_unit(*node, "axis_u", *m.axis_u);
  check_unit(*node, "axis_v", *m.axis_v);
  if (std::abs(m.axis_u->dot(*m.axis_v)) > 1e-6) {
    node->child("axis_v").fail("must be orthogonal to axis_u (dot product " +
                               format_number(m.axis_u->dot(*m.axis_v)) + ")");
  }
}

void visit_fields(FieldVisitor& v, RandomWalkMotion& m) {
  v.number("speed", m.speed, limits::kSpeed, "the cap on its speed");
  declare_velocity(v, m.velocity, "velocity at t = 0, at most speed");
  v.optional_field("noise_seed", m.noise_seed, nullptr, "drawn",
                   [](FieldVisitor& w, std::uint64_t& value) {
                     w.seed("noise_seed", value, "names the stream of its random accelerations");
                   });
  // A list of maps ({seed: N} each), written only when a search chose some.
  class IntervalSeeds final : public ListFields {
   public:
    explicit IntervalSeeds(std::vector<std::uint64_t>& seeds) : seeds_(seeds) {}
    std::size_t size() const override { return seeds_.size(); }
    void resize(std::size_t size) override { seeds_.resize(size); }
    void visit(FieldVisitor& v, std::size_t index) override {
      v.seed("seed", seeds_[index], "names the noise stream of this decision interval");
    }

   private:
    std::vector<std::uint64_t>& seeds_;
  };
  bool chosen = !m.noise_seeds.empty();
  IntervalSeeds seeds(m.noise_seeds);
  v.optional("noise_seeds", chosen, nullptr, "noise_seed's stream throughout",
             [&](FieldVisitor& w) {
               w.list("noise_seeds",
                      "per decision interval from t = 0, the stream of its random accelerations "
                      "(chosen by stress --method ast); past the list the last stream goes on",
                      seeds);
             });
  const ConfigNode* node = v.reading();
  if (node && m.velocity && m.velocity->norm() > m.speed * (1 + 1e-9)) {
    node->child("velocity")
        .fail("its speed " + format_number(m.velocity->norm()) + " m/s must be at most speed (" +
              format_number(m.speed) + ")");
  }
}

void visit_fields(FieldVisitor& v, PlacedObstacle& p) {
  if (const ConfigNode* node = v.reading(); node && !node->has("center")) node->child("center");
  v.point("center", p.center, limits::kCoordinate,
          "required: its centre (an orbit's: the circle's)");
  v.number("radius", p.radius, limits::kRadius, "");
  v.variant_of("motion", p.motion, motion_names(), "how it moves");
}

void visit_fields(FieldVisitor& v, Bounds& b) {
  v.point("min", b.min, limits::kCoordinate, "the box's lowest corner");
  v.point("max", b.max, limits::kCoordinate, "the box's highest corner, above min on every axis");
}

void visit_fields(FieldVisitor& v, ObstacleFieldConfig& o) {
  v.integer("count", o.count, "spheres", limits::kObstacleCount, "random spheres per episode");
  v.range("radius", o.radius, "m", limits::kRadius, "of each random sphere");
  v.number("clearance", o.clearance, limits::kClearance,
           "kept free of random spheres around start and goal");
  v.choice("motion", o.motion, motion_kinds(), "of the random spheres");
  v.range("speed", o.speed, "m/s", limits::kSpeed, "of each random sphere");
  v.number("orbit_radius", o.orbit_radius, limits::kOrbitRadius,
           "the largest circle an orbiting sphere runs on");
  v.number("walk_time_constant", o.walk_time_constant, limits::kWalkTimeConstant,
           "how fast a random walker's velocity relaxes (Ornstein-Uhlenbeck)");
  v.integer("placement_tries", o.placement_tries, "tries", limits::kPlacementTries,
            "per random sphere before placement gives up");
  v.list_of("placed", "explicit spheres, added to the random ones", o.placed);
}

void visit_fields(FieldVisitor& v, WorldConfig& w) {
  v.section("bounds", "the box everything stays in",
            [&](FieldVisitor& b) { visit_fields(b, w.bounds); });
  v.section("obstacles", "the sphere obstacles",
            [&](FieldVisitor& o) { visit_fields(o, w.obstacles); });
  v.number("physics_rate", w.physics_rate, limits::kPhysicsRate, "physics steps per second");
  v.number("map_resolution", w.map_resolution, limits::kMapResolution,
           "the occupancy map's voxel edge");
  v.number("map_max_distance", w.map_max_distance, limits::kMapMaxDistance,
           "the distance map's cap, at least task.safety_distance + vehicle.radius");
  static const std::vector<std::pair<std::string, MapDistances>> distances = {
      {"on_demand", MapDistances::kOnDemand}, {"field", MapDistances::kField}};
  v.choice("map_distances", w.map_distances, distances,
           "how the distance map answers, the same numbers either way: on_demand (each asked "
           "voxel from the nearby spheres' voxels) or field (a whole field repaired at every "
           "decision)");
}

void visit_fields(FieldVisitor& v, VehicleConfig& c) {
  v.point("start", c.start, limits::kCoordinate, "where it starts, at rest");
  v.optional_field("goal", c.goal, "random", "random", [](FieldVisitor& w, Eigen::Vector3d& goal) {
    w.point("goal", goal, limits::kCoordinate,
            "what it must reach; random: drawn per episode in the bounds");
  });
  v.number("min_goal_distance", c.min_goal_distance, limits::kMinGoalDistance,
           "from the start, for random goals");
  v.number("radius", c.radius, limits::kVehicleRadius, "its collision sphere");
  v.number("mass", c.mass, limits::kMass, "");
  v.vector_range("friction", c.friction, c.friction_max, "1/s", limits::kFriction,
                 "linear friction theta per axis; {min, max}: drawn per episode and axis");
  v.optional_field("true_friction", c.true_friction, nullptr, "drawn",
                   [](FieldVisitor& w, Eigen::Vector3d& theta) {
                     w.vector3("true_friction", theta, "1/s", limits::kFriction,
                               "the episode's true theta; planners still see friction");
                   });
  v.number("beta", c.beta, limits::kBeta, "acceleration per unit action");
}

void visit_fields(FieldVisitor& v, TaskConfig& t) {
  v.number("decision_rate", t.decision_rate, limits::kDecisionRate,
           "decisions per second; physics_rate / decision_rate must be whole");
  v.integer("max_steps", t.max_steps, "decisions", limits::kMaxSteps, "per episode");
  v.number("goal_tolerance", t.goal_tolerance, limits::kGoalTolerance,
           "reached within this distance of the goal");
  v.number("safety_distance", t.safety_distance, limits::kSafetyDistance,
           "clearance below which the reward is 0");
  static const std::vector<std::pair<std::string, ActionSpace>> spaces = {
      {"discrete", ActionSpace::kDiscrete}, {"continuous", ActionSpace::kContinuous}};
  v.choice("actions", t.actions, spaces,
           "what the planner commands: discrete (the seed's 7 actions) or continuous (an "
           "acceleration direction of length at most 1; plugin, process and Python planners only)");
}

void visit_fields(FieldVisitor& v, SensorConfig& s) {
  v.integer("rays", s.rays, "", limits::kRays, "range-sensing directions over the sphere");
  v.number("range", s.range, limits::kSensorRange, "how far a ray sees");
  static const std::vector<std::pair<std::string, SensorSource>> sources = {
      {"spheres", SensorSource::kSpheres}, {"map", SensorSource::kMap}};
  v.choice("source", s.source, sources,
           "what rays hit: spheres (exact) or map (the OctoMap's voxels, the seed's sensor)");
}

void visit_fields(FieldVisitor& v, Scenario& s) {
  v.text("name", s.name, "the file name without its extension",
         "names the output folder out/<name>/");
  v.seed("seed", s.seed, "every episode's randomness derives from it");
  v.integer("episodes", s.episodes, "", limits::kEpisodes, "how many to fly");
  v.integer("first_episode", s.first_episode, "", limits::kFirstEpisode,
            "the episodes flown are first_episode, first_episode + 1, ... of the seed");
  v.section("world", "", [&](FieldVisitor& w) { visit_fields(w, s.world); });
  v.section("vehicle", "", [&](FieldVisitor& w) { visit_fields(w, s.vehicle); });
  v.section("task", "", [&](FieldVisitor& w) { visit_fields(w, s.task); });
  v.section("sensor", "", [&](FieldVisitor& w) { visit_fields(w, s.sensor); });
}

}  // namespace quadplan
