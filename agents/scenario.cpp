#include "agents/scenario.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include "agents/scenario_limits.hpp"
#include "agents/scenario_text.hpp"

namespace quadplan {
namespace {

std::string format_vector(const Eigen::Vector3d& v) {
  return "[" + format_number(v.x()) + ", " + format_number(v.y()) + ", " + format_number(v.z()) +
         "]";
}

std::string format_range(const Range& r) {
  return "[" + format_number(r.lo) + ", " + format_number(r.hi) + "]";
}

// How a value was written, for "got ..." in messages about a checked number or range.
std::string written(const ConfigNode& node, const Range& value) {
  if (node.is_scalar()) return node.yaml().Scalar();
  if (node.is_sequence() && node.size() == 2 && node.yaml()[0].IsScalar() &&
      node.yaml()[1].IsScalar()) {
    return "[" + node.yaml()[0].Scalar() + ", " + node.yaml()[1].Scalar() + "]";
  }
  return format_range(value);
}

const std::set<std::string> kMotionNames = {"static", "linear", "orbit", "random_walk"};

MotionKind parse_motion(const std::string& name) {
  if (name == "linear") return MotionKind::kLinear;
  if (name == "orbit") return MotionKind::kOrbit;
  if (name == "random_walk") return MotionKind::kRandomWalk;
  return MotionKind::kStatic;
}

std::string motion_name(MotionKind kind) {
  switch (kind) {
    case MotionKind::kLinear:
      return "linear";
    case MotionKind::kOrbit:
      return "orbit";
    case MotionKind::kRandomWalk:
      return "random_walk";
    case MotionKind::kStatic:
      break;
  }
  return "static";
}

// ---- checks ---------------------------------------------------------------------------------

[[noreturn]] void fail_at(const std::string& location, const std::string& path,
                          const std::string& message) {
  throw InputError(location + ": " + path + ": " + message);
}

// The map under `key` of `parent`; an empty one (located at the parent) when absent.
ConfigNode section(const ConfigNode& parent, const std::string& key) {
  if (!parent.has(key)) {
    YAML::Node parent_yaml = parent.yaml();  // shares the document's node
    parent_yaml[key] = YAML::Node(YAML::NodeType::Map);
  }
  ConfigNode node = parent.child(key);
  if (!node.is_map()) node.fail("expected a map, got " + node.describe());
  return node;
}

// Where `key` of `parent` is, or the parent when the file does not give it.
std::string field_location(const ConfigNode& parent, const std::string& key) {
  return parent.has(key) ? parent.child(key).location() : parent.location();
}

std::uint64_t read_seed(const ConfigNode& root, std::uint64_t fallback) {
  const auto node = root.optional_child("seed");
  if (!node) return fallback;
  const YAML::Node& yaml = node->yaml();
  if (!yaml.IsScalar() || yaml.Tag() == "!") {
    node->fail("expected a non-negative integer, got " + node->describe());
  }
  std::string text = yaml.Scalar();
  if (!text.empty() && text[0] == '+') {
    text.erase(0, 1);
    if (text.empty() || text[0] == '-' || text[0] == '+') {
      node->fail("expected a non-negative integer, got " + node->describe());
    }
  }
  std::uint64_t value = 0;
  const auto parsed = std::from_chars(text.data(), text.data() + text.size(), value);
  if (parsed.ptr == text.data() + text.size() && parsed.ec == std::errc()) return value;
  if (parsed.ptr == text.data() + text.size() && parsed.ec == std::errc::result_out_of_range) {
    node->fail("must be at most " + std::to_string(std::numeric_limits<std::uint64_t>::max()) +
               ", got " + yaml.Scalar());
  }
  long long negative = 0;
  const auto signed_parse = std::from_chars(text.data(), text.data() + text.size(), negative);
  if (signed_parse.ptr == text.data() + text.size() && !text.empty() && text[0] == '-') {
    node->fail("must be >= 0, got " + yaml.Scalar());
  }
  node->fail("expected a non-negative integer, got " + node->describe());
}

// A number or [min, max], both ends within `limits`.
Range read_range(const ConfigNode& section, const std::string& key, Range fallback,
                 const Limits& limits) {
  const auto node = section.optional_child(key);
  if (!node) return fallback;
  const Range range = node->as_range();
  node->check_limits(range.lo, limits, written(*node, range));
  node->check_limits(range.hi, limits, written(*node, range));
  return range;
}

// [x, y, z] with each item within `limits`, blamed on the item.
Eigen::Vector3d read_vector(const ConfigNode& node, const Limits& limits) {
  const Eigen::Vector3d v = node.as_vector3();
  for (int axis = 0; axis < 3; ++axis) {
    if (!within(v[axis], limits)) node.element(axis).as_ranged(limits);
  }
  return v;
}

std::string bounds_text(const Bounds& bounds) {
  return format_vector(bounds.min) + " to " + format_vector(bounds.max);
}

void read_world(const ConfigNode& root, Scenario& s) {
  WorldConfig& world = s.world;
  const ConfigNode node = section(root, "world");
  const ConfigNode bounds = section(node, "bounds");
  const ConfigNode obstacles = section(node, "obstacles");

  if (const auto min = bounds.optional_child("min")) {
    world.bounds.min = read_vector(*min, limits::kCoordinate);
  }
  if (const auto max = bounds.optional_child("max")) {
    world.bounds.max = read_vector(*max, limits::kCoordinate);
  }
  bounds.finish();
  static const char* kAxes[] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    if (!(world.bounds.min[axis] < world.bounds.max[axis])) {
      bounds.fail("min must be < max on every axis; " + std::string(kAxes[axis]) + ": " +
                  format_number(world.bounds.min[axis]) +
                  " >= " + format_number(world.bounds.max[axis]));
    }
  }

  world.physics_rate = node.ranged("physics_rate", world.physics_rate, limits::kPhysicsRate);
  world.map_resolution =
      node.ranged("map_resolution", world.map_resolution, limits::kMapResolution);
  world.map_max_distance =
      node.ranged("map_max_distance", world.map_max_distance, limits::kMapMaxDistance);

  ObstacleFieldConfig& field = world.obstacles;
  field.count = obstacles.ranged_int("count", field.count, limits::kObstacleCount);
  field.radius = read_range(obstacles, "radius", field.radius, limits::kRadius);
  field.clearance = obstacles.ranged("clearance", field.clearance, limits::kClearance);
  field.motion = parse_motion(obstacles.choice("motion", motion_name(field.motion), kMotionNames));
  field.speed = read_range(obstacles, "speed", field.speed, limits::kSpeed);
  field.orbit_radius = obstacles.ranged("orbit_radius", field.orbit_radius, limits::kOrbitRadius);
  field.walk_time_constant =
      obstacles.ranged("walk_time_constant", field.walk_time_constant, limits::kWalkTimeConstant);
  field.placement_tries =
      obstacles.ranged_int("placement_tries", field.placement_tries, limits::kPlacementTries);

  if (const auto placed = obstacles.optional_child("placed")) {
    if (!placed->is_sequence()) {
      placed->fail("expected a list of {center, radius, motion, speed}, got " + placed->describe());
    }
    if (placed->size() + static_cast<std::size_t>(field.count) > limits::kObstacleCount.hi) {
      placed->fail("world.obstacles.count + the placed spheres must be at most " +
                   format_number(limits::kObstacleCount.hi) + " in all, got " +
                   std::to_string(field.count) + " + " + std::to_string(placed->size()));
    }
    for (std::size_t i = 0; i < placed->size(); ++i) {
      const ConfigNode entry = placed->element(i);
      if (!entry.is_map()) {
        entry.fail("expected a map {center, radius, motion, speed}, got " + entry.describe());
      }
      PlacedObstacle p;
      const ConfigNode center = entry.child("center");
      p.center = read_vector(center, limits::kCoordinate);
      p.radius = entry.ranged("radius", p.radius, limits::kRadius);
      p.motion = parse_motion(entry.choice("motion", motion_name(p.motion), kMotionNames));
      const auto speed = entry.optional_child("speed");
      p.speed = entry.ranged("speed", p.speed, limits::kSpeed);
      if (const auto velocity = entry.optional_child("velocity")) {
        if (p.motion != MotionKind::kLinear) {
          velocity->fail("only allowed with motion: linear (this obstacle is " +
                         motion_name(p.motion) + ")");
        }
        if (speed) speed->fail("give speed or velocity, not both (velocity sets the speed)");
        p.velocity = read_vector(*velocity, {-limits::kSpeed.hi, limits::kSpeed.hi, "m/s"});
        p.speed = p.velocity->norm();
        if (!within(p.speed, limits::kSpeed)) {
          velocity->fail("its speed must be in " + limits_text(limits::kSpeed) + ", got " +
                         format_number(p.speed));
        }
      }
      entry.finish();
      // The whole sphere must fit: motions reflect the centre inside [min + r, max - r].
      if (!world.bounds.contains(p.center, p.radius)) {
        center.fail("the sphere (radius " + format_number(p.radius) +
                    " m) must lie inside world.bounds (" + bounds_text(world.bounds) + "), got " +
                    format_vector(p.center));
      }
      field.placed.push_back(p);
    }
  }
  obstacles.finish();
  node.finish();

  s.locations["world"] = node.location();
  s.locations["world.bounds"] = bounds.location();
  s.locations["world.physics_rate"] = field_location(node, "physics_rate");
  s.locations["world.map_resolution"] = field_location(node, "map_resolution");
  s.locations["world.map_max_distance"] = field_location(node, "map_max_distance");
  s.locations["world.obstacles"] = obstacles.location();
  for (const char* key : {"count", "radius", "clearance", "motion", "speed", "orbit_radius",
                          "walk_time_constant", "placement_tries", "placed"}) {
    s.locations[std::string("world.obstacles.") + key] = field_location(obstacles, key);
  }
}

void check_clear_of_placed(const Scenario& s, const Eigen::Vector3d& point,
                           const std::string& location, const std::string& path) {
  const auto& placed = s.world.obstacles.placed;
  for (std::size_t i = 0; i < placed.size(); ++i) {
    const double distance = (point - placed[i].center).norm();
    if (distance < placed[i].radius + s.vehicle.radius) {
      fail_at(location, path,
              format_vector(point) + " is inside world.obstacles.placed." + std::to_string(i) +
                  " (center " + format_vector(placed[i].center) + ", radius " +
                  format_number(placed[i].radius) + ") with the vehicle radius " +
                  format_number(s.vehicle.radius) + " m: distance to its center " +
                  format_number(distance) + " < " +
                  format_number(placed[i].radius + s.vehicle.radius));
    }
  }
}

void check_inside_bounds(const Scenario& s, const Eigen::Vector3d& point,
                         const std::string& location, const std::string& path) {
  if (!s.world.bounds.contains(point, s.vehicle.radius)) {
    fail_at(location, path,
            "must lie inside world.bounds (" + bounds_text(s.world.bounds) +
                ") with the vehicle radius " + format_number(s.vehicle.radius) +
                " m to spare, got " + format_vector(point));
  }
}

// A theta value: a number (the same on every axis) or [x, y, z], each >= 0.
Eigen::Vector3d read_theta(const ConfigNode& node) {
  if (node.is_scalar()) return Eigen::Vector3d::Constant(node.as_ranged(limits::kFriction));
  return read_vector(node, limits::kFriction);
}

// `friction`: a fixed theta, or {min, max} to draw theta per episode and axis in that range.
void read_friction(const ConfigNode& node, VehicleConfig& vehicle) {
  if (!node.is_map()) {
    vehicle.friction = read_theta(node);
    vehicle.friction_max.reset();
    return;
  }
  // Both read before finish(), so a misspelt key is reported as such, not as a missing one.
  const auto min = node.optional_child("min");
  const auto max = node.optional_child("max");
  node.finish();
  const Eigen::Vector3d lo = read_theta(min ? *min : node.child("min"));
  const ConfigNode max_node = max ? *max : node.child("max");
  const Eigen::Vector3d hi = read_theta(max_node);
  static const char* kAxes[] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    if (!(lo[axis] <= hi[axis])) {
      max_node.fail("must be >= min on every axis; " + std::string(kAxes[axis]) + ": " +
                    format_number(hi[axis]) + " < " + format_number(lo[axis]));
    }
  }
  vehicle.friction = lo;
  vehicle.friction_max = hi;
}

void read_vehicle(const ConfigNode& root, Scenario& s) {
  VehicleConfig& vehicle = s.vehicle;
  const ConfigNode node = section(root, "vehicle");
  if (const auto start = node.optional_child("start")) {
    vehicle.start = read_vector(*start, limits::kCoordinate);
  }
  if (const auto goal = node.optional_child("goal")) {
    if (goal->is_scalar() && goal->as_string() == "random") {
      vehicle.goal.reset();
    } else if (goal->is_sequence()) {
      vehicle.goal = read_vector(*goal, limits::kCoordinate);
    } else {
      goal->fail("expected [x, y, z] or random, got " + goal->describe());
    }
  }
  vehicle.min_goal_distance =
      node.ranged("min_goal_distance", vehicle.min_goal_distance, limits::kMinGoalDistance);
  vehicle.radius = node.ranged("radius", vehicle.radius, limits::kVehicleRadius);
  vehicle.mass = node.ranged("mass", vehicle.mass, limits::kMass);
  if (const auto friction = node.optional_child("friction")) read_friction(*friction, vehicle);
  vehicle.beta = node.ranged("beta", vehicle.beta, limits::kBeta);
  node.finish();

  // The physics step is explicit in the friction: theta dt past 1 oscillates, past 2 diverges.
  const double theta = vehicle.friction_max.value_or(vehicle.friction).maxCoeff();
  if (theta / s.world.physics_rate > limits::kFrictionStep) {
    fail_at(field_location(node, "friction"), "vehicle.friction",
            "theta " + format_number(theta) +
                " 1/s needs world.physics_rate >= " + format_number(theta / limits::kFrictionStep) +
                " Hz (theta / physics_rate <= " + format_number(limits::kFrictionStep) +
                " keeps the physics step stable), got " + format_number(s.world.physics_rate) +
                " Hz");
  }

  const std::string start_location = field_location(node, "start");
  const std::string goal_location = field_location(node, "goal");
  check_inside_bounds(s, vehicle.start, start_location, "vehicle.start");
  check_clear_of_placed(s, vehicle.start, start_location, "vehicle.start");
  if (vehicle.goal) {
    check_inside_bounds(s, *vehicle.goal, goal_location, "vehicle.goal");
    check_clear_of_placed(s, *vehicle.goal, goal_location, "vehicle.goal");
  }

  s.locations["vehicle"] = node.location();
  for (const char* key :
       {"start", "goal", "min_goal_distance", "radius", "mass", "friction", "beta"}) {
    s.locations[std::string("vehicle.") + key] = field_location(node, key);
  }
}

void read_task(const ConfigNode& root, Scenario& s) {
  TaskConfig& task = s.task;
  const ConfigNode node = section(root, "task");
  task.decision_rate = node.ranged("decision_rate", task.decision_rate, limits::kDecisionRate);
  task.max_steps = node.ranged_int("max_steps", task.max_steps, limits::kMaxSteps);
  task.goal_tolerance = node.ranged("goal_tolerance", task.goal_tolerance, limits::kGoalTolerance);
  task.safety_distance =
      node.ranged("safety_distance", task.safety_distance, limits::kSafetyDistance);
  node.finish();

  const double ratio = s.world.physics_rate / task.decision_rate;
  const double whole = std::round(ratio);
  if (whole < 1.0 || std::abs(ratio - whole) > 1e-9 * ratio) {
    fail_at(field_location(node, "decision_rate"), "task.decision_rate",
            "world.physics_rate / task.decision_rate must be a whole number >= 1 (physics steps "
            "per decision), got " +
                format_number(s.world.physics_rate) + " / " + format_number(task.decision_rate) +
                " = " + format_number(ratio));
  }
  if (whole > limits::kStepsPerDecision) {
    fail_at(
        field_location(node, "decision_rate"), "task.decision_rate",
        "world.physics_rate / task.decision_rate (physics steps per decision) must be at most " +
            format_number(limits::kStepsPerDecision) + ", got " +
            format_number(s.world.physics_rate) + " / " + format_number(task.decision_rate) +
            " = " + format_number(whole) + "; raise task.decision_rate");
  }

  // The distance map clamps at its cap: below safety + radius it could not tell safe from not.
  const double needed = task.safety_distance + s.vehicle.radius;
  if (s.world.map_max_distance < needed) {
    fail_at(s.locations.at("world.map_max_distance"), "world.map_max_distance",
            "must be at least task.safety_distance + vehicle.radius = " + format_number(needed) +
                " m, got " + format_number(s.world.map_max_distance));
  }

  s.locations["task"] = node.location();
  for (const char* key : {"decision_rate", "max_steps", "goal_tolerance", "safety_distance"}) {
    s.locations[std::string("task.") + key] = field_location(node, key);
  }
}

void read_sensor(const ConfigNode& root, Scenario& s) {
  const ConfigNode node = section(root, "sensor");
  s.sensor.rays = node.ranged_int("rays", s.sensor.rays, limits::kRays);
  s.sensor.range = node.ranged("range", s.sensor.range, limits::kSensorRange);
  node.finish();
  s.locations["sensor"] = node.location();
  s.locations["sensor.rays"] = field_location(node, "rays");
  s.locations["sensor.range"] = field_location(node, "range");
}

// A label names a folder of `quadplan bench`'s output, so it must be a plain file name.
// What is wrong with `label` as a folder name (empty when nothing); `shown` is how to quote it.
// A scenario's name names one too (out/<name>/), so it follows the same rules.
std::string label_problem(const std::string& label, const std::string& shown) {
  if (label.empty()) return "must not be empty";
  if (label == "." || label == "..") return "must not be '.' or '..' (it names a folder)";
  if (invalid_utf8_at(label) != std::string::npos) {
    return "must be UTF-8 text (it names a folder), got " + shown;
  }
  for (const char c : label) {
    if (c == '/' || c == '\\' || static_cast<unsigned char>(c) < 0x20 ||
        static_cast<unsigned char>(c) == 0x7f) {
      return "must not contain '/', '\\' or control characters (it names a folder), got " + shown;
    }
  }
  return "";
}

void check_label(const ConfigNode& node, const std::string& label) {
  const std::string shown =
      invalid_utf8_at(label) == std::string::npos ? node.describe() : "'" + printable(label) + "'";
  if (const std::string problem = label_problem(label, shown); !problem.empty()) {
    node.fail(problem);
  }
}

// Whether any planner section asks for the distance map (`clearance: map`; see
// planners/model_view.cpp). Read without marking the key as used: the registry judges it.
bool wants_distance_map(const Scenario& s) {
  const auto asks = [](const ConfigNode& section) {
    const YAML::Node clearance = section.yaml()["clearance"];
    return clearance.IsDefined() && clearance.IsScalar() && clearance.Scalar() == "map";
  };
  if (s.planner && asks(*s.planner)) return true;
  return std::any_of(s.compare.begin(), s.compare.end(), asks);
}

// `compare`: planner sections for `quadplan bench`. Only the labels are read here; the planner
// registry reads (and judges) the rest of each section, as it does for `planner`.
std::vector<ConfigNode> read_compare(const ConfigNode& node) {
  const std::string expected =
      "expected a non-empty list of planner sections such as "
      "[{label: fast, kind: uniform, depth: 2}, ...], got ";
  if (!node.is_sequence() || node.size() == 0) node.fail(expected + node.describe());
  std::vector<ConfigNode> sections;
  std::map<std::string, std::size_t> first_index;  // label -> where it was first given
  for (std::size_t i = 0; i < node.size(); ++i) {
    const ConfigNode entry = node.element(i);
    if (!entry.is_map()) {
      entry.fail("expected a map such as {label: fast, kind: uniform}, got " + entry.describe());
    }
    const ConfigNode label_node = entry.child("label");
    const std::string label = label_node.as_string();
    check_label(label_node, label);
    if (const auto [first, inserted] = first_index.emplace(label, i); !inserted) {
      label_node.fail("duplicate label '" + label + "' (first given at compare." +
                      std::to_string(first->second) + ".label)");
    }
    sections.push_back(entry);
  }
  return sections;
}

// ---- emitting -------------------------------------------------------------------------------

void emit_number(YAML::Emitter& out, double value) {
  out << format_number(value);
}

void emit_vector(YAML::Emitter& out, const Eigen::Vector3d& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) emit_number(out, v[i]);
  out << YAML::EndSeq;
}

void emit_range(YAML::Emitter& out, const Range& r) {
  if (r.lo == r.hi) {
    emit_number(out, r.lo);
  } else {
    out << YAML::Flow << YAML::BeginSeq;
    emit_number(out, r.lo);
    emit_number(out, r.hi);
    out << YAML::EndSeq;
  }
}

void emit_key_number(YAML::Emitter& out, const char* key, double value) {
  out << YAML::Key << key << YAML::Value;
  emit_number(out, value);
}

}  // namespace

// ---- public ---------------------------------------------------------------------------------

Scenario load_scenario(const std::string& file, const std::vector<std::string>& overrides) {
  YAML::Node document = read_document(file);
  if (!document.IsMap()) {
    const ConfigNode top = ConfigNode::root(document, file);
    top.fail("expected a map of sections (world, vehicle, task, sensor, planner, ...), got " +
             top.describe());
  }
  std::map<std::string, std::string> override_paths;
  for (const auto& text : overrides) apply_override(document, text, override_paths);
  if (int line = 0; nesting_depth(document, line) > limits::kNesting) {
    throw InputError(file + ":" + std::to_string(line) + ": " +
                     nesting_message(limits::kNesting + 1));
  }
  const ConfigNode root = ConfigNode::root(document, file, override_paths);

  Scenario s;
  s.file = file;
  // Every top-level key first, so a misspelt section is reported before anything else.
  if (const auto name = root.optional_child("name")) {
    s.name = name->as_string();
    check_label(*name, s.name);
  } else {
    // The file's stem names the run: it obeys the same rules, blamed on the missing key.
    s.name = std::filesystem::path(file).stem().string();
    const std::string problem =
        label_problem(s.name, "'" + printable(s.name) + "' (from the file name; set name:)");
    if (!problem.empty()) fail_at(root.location(), "name", problem);
  }
  s.seed = read_seed(root, s.seed);
  s.episodes = root.ranged_int("episodes", s.episodes, limits::kEpisodes);
  for (const char* key : {"world", "vehicle", "task", "sensor"}) section(root, key);
  if (const auto planner = root.optional_child("planner")) {
    if (!planner->is_map()) {
      planner->fail("expected a map such as {kind: uniform}, got " + planner->describe());
    }
    s.planner = *planner;
    s.locations["planner"] = planner->location();
  }
  if (const auto compare = root.optional_child("compare")) {
    s.compare = read_compare(*compare);
    s.locations["compare"] = compare->location();
    for (const ConfigNode& section : s.compare) s.locations[section.path()] = section.location();
  }
  root.finish();

  read_world(root, s);
  read_vehicle(root, s);
  read_task(root, s);
  read_sensor(root, s);
  s.locations["name"] = field_location(root, "name");
  s.locations["seed"] = field_location(root, "seed");
  s.locations["episodes"] = field_location(root, "episodes");
  check_resources(s, wants_distance_map(s));
  return s;
}

void check_resources(const Scenario& s, bool distance_map) {
  const auto fail = [&](const std::string& key, const std::string& message) {
    throw InputError(s.error_at(key, message));
  };
  const WorldConfig& w = s.world;
  const double resolution = w.map_resolution;

  // OctoMap addresses 32767 voxels each way from the origin; rays reach sensor.range past the box.
  const double coordinate =
      std::max(w.bounds.min.cwiseAbs().maxCoeff(), w.bounds.max.cwiseAbs().maxCoeff());
  const double reach = limits::kMapKeyReach * resolution;
  if (coordinate + s.sensor.range >= reach) {
    fail("world.map_resolution",
         "at " + pretty_number(resolution) + " m the map's 16-bit keys reach " +
             pretty_number(reach) + " m from the origin, but world.bounds reach " +
             pretty_number(coordinate) + " m, and sensor.range " + pretty_number(s.sensor.range) +
             " m past that; raise world.map_resolution to " +
             pretty_number(std::ceil((coordinate + s.sensor.range) / reach * resolution * 1000.0) /
                           1000.0) +
             " m or more, or bring world.bounds nearer the origin");
  }

  if (distance_map) {
    double voxels = 1.0;
    for (int axis = 0; axis < 3; ++axis) {
      voxels *= std::floor(w.bounds.max[axis] / resolution) -
                std::floor(w.bounds.min[axis] / resolution) + 1.0;
    }
    if (voxels > limits::kMapVoxels) {
      fail("world.map_resolution",
           "the distance map (a planner has clearance: map) would need " + pretty_number(voxels) +
               " voxels (limit " + pretty_number(limits::kMapVoxels) +
               ", ~26 bytes each); raise world.map_resolution or shrink world.bounds");
    }
  }

  const ObstacleFieldConfig& field = w.obstacles;
  const double spheres = field.count + static_cast<double>(field.placed.size());
  const auto sphere_voxels = [&](double radius) {
    const double cells = radius / resolution + 1.0;
    return 4.0 / 3.0 * 3.14159265358979 * cells * cells * cells;
  };
  double covered = field.count * sphere_voxels(field.radius.hi);
  for (const PlacedObstacle& p : field.placed) covered += sphere_voxels(p.radius);
  if (covered > limits::kSphereVoxels) {
    fail("world.map_resolution",
         "the spheres would cover up to " + pretty_number(covered) +
             " voxels of the occupancy map (limit " + pretty_number(limits::kSphereVoxels) +
             "); raise world.map_resolution, or use fewer or smaller spheres");
  }

  const double scan = s.sensor.rays * std::ceil(s.sensor.range / resolution);
  if (scan > limits::kScanVoxels) {
    fail("sensor.rays", "one range scan would step through up to " + pretty_number(scan) +
                            " voxels (rays * range / world.map_resolution; limit " +
                            pretty_number(limits::kScanVoxels) +
                            "); use fewer rays, a shorter sensor.range or a coarser map");
  }

  const double per_decision = std::round(w.physics_rate / s.task.decision_rate);
  const double episode_steps = s.task.max_steps * per_decision;
  if (episode_steps > limits::kEpisodePhysicsSteps) {
    fail("task.max_steps", "an episode would take up to " + pretty_number(episode_steps) +
                               " physics steps (max_steps * physics_rate / decision_rate; limit " +
                               pretty_number(limits::kEpisodePhysicsSteps) +
                               "); lower task.max_steps or world.physics_rate");
  }
  if (spheres * episode_steps > limits::kEpisodeObstacleSteps) {
    fail("world.obstacles.count",
         "an episode would make up to " + pretty_number(spheres * episode_steps) +
             " sphere moves (spheres * physics steps; limit " +
             pretty_number(limits::kEpisodeObstacleSteps) +
             "); use fewer spheres, or lower task.max_steps or world.physics_rate");
  }
  if (s.episodes * spheres > limits::kLayoutSpheres) {
    fail("episodes", "the run would lay out " + pretty_number(s.episodes * spheres) +
                         " spheres before its first episode (episodes * spheres; limit " +
                         pretty_number(limits::kLayoutSpheres) +
                         "); run fewer episodes or use fewer spheres");
  }
  const double rows = s.episodes * (s.task.max_steps + 1.0);
  if (rows > limits::kTrajectoryRows) {
    fail("episodes", "the run would keep up to " + pretty_number(rows) +
                         " trajectory rows (episodes * (task.max_steps + 1); limit " +
                         pretty_number(limits::kTrajectoryRows) +
                         "); run fewer episodes or lower task.max_steps");
  }
  if (rows * spheres > limits::kObstacleRows) {
    fail("episodes", "the run would keep up to " + pretty_number(rows * spheres) +
                         " obstacle rows (episodes * (task.max_steps + 1) * spheres; limit " +
                         pretty_number(limits::kObstacleRows) +
                         "); run fewer episodes, or lower task.max_steps or the sphere count");
  }
}

std::string Scenario::error_at(const std::string& key_path, const std::string& message) const {
  std::string location;
  for (std::string path = key_path;;) {
    if (const auto found = locations.find(path); found != locations.end()) {
      location = found->second;
      break;
    }
    const auto dot = path.rfind('.');
    if (dot == std::string::npos) break;
    path.erase(dot);
  }
  if (location.empty()) location = file;
  if (location.empty()) return key_path + ": " + message;
  return location + ": " + key_path + ": " + message;
}

std::string resolved_yaml(const Scenario& s) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << YAML::DoubleQuoted << s.name;
  out << YAML::Key << "seed" << YAML::Value << std::to_string(s.seed);
  out << YAML::Key << "episodes" << YAML::Value << std::to_string(s.episodes);

  const WorldConfig& w = s.world;
  out << YAML::Key << "world" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "bounds" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "min" << YAML::Value;
  emit_vector(out, w.bounds.min);
  out << YAML::Key << "max" << YAML::Value;
  emit_vector(out, w.bounds.max);
  out << YAML::EndMap;
  emit_key_number(out, "physics_rate", w.physics_rate);
  emit_key_number(out, "map_resolution", w.map_resolution);
  emit_key_number(out, "map_max_distance", w.map_max_distance);
  const ObstacleFieldConfig& o = w.obstacles;
  out << YAML::Key << "obstacles" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "count" << YAML::Value << std::to_string(o.count);
  out << YAML::Key << "radius" << YAML::Value;
  emit_range(out, o.radius);
  emit_key_number(out, "clearance", o.clearance);
  out << YAML::Key << "motion" << YAML::Value << motion_name(o.motion);
  out << YAML::Key << "speed" << YAML::Value;
  emit_range(out, o.speed);
  emit_key_number(out, "orbit_radius", o.orbit_radius);
  emit_key_number(out, "walk_time_constant", o.walk_time_constant);
  out << YAML::Key << "placement_tries" << YAML::Value << std::to_string(o.placement_tries);
  out << YAML::Key << "placed" << YAML::Value;
  if (o.placed.empty()) {
    out << YAML::Flow << YAML::BeginSeq << YAML::EndSeq;
  } else {
    out << YAML::BeginSeq;
    for (const PlacedObstacle& p : o.placed) {
      out << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "center" << YAML::Value;
      emit_vector(out, p.center);
      emit_key_number(out, "radius", p.radius);
      out << YAML::Key << "motion" << YAML::Value << motion_name(p.motion);
      if (p.velocity) {
        out << YAML::Key << "velocity" << YAML::Value;
        emit_vector(out, *p.velocity);
      } else {
        emit_key_number(out, "speed", p.speed);
      }
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;  // obstacles
  out << YAML::EndMap;  // world

  const VehicleConfig& v = s.vehicle;
  out << YAML::Key << "vehicle" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "start" << YAML::Value;
  emit_vector(out, v.start);
  out << YAML::Key << "goal" << YAML::Value;
  if (v.goal) {
    emit_vector(out, *v.goal);
  } else {
    out << "random";
  }
  emit_key_number(out, "min_goal_distance", v.min_goal_distance);
  emit_key_number(out, "radius", v.radius);
  emit_key_number(out, "mass", v.mass);
  out << YAML::Key << "friction" << YAML::Value;
  if (v.friction_max) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "min" << YAML::Value;
    emit_vector(out, v.friction);
    out << YAML::Key << "max" << YAML::Value;
    emit_vector(out, *v.friction_max);
    out << YAML::EndMap;
  } else {
    emit_vector(out, v.friction);
  }
  emit_key_number(out, "beta", v.beta);
  out << YAML::EndMap;

  const TaskConfig& t = s.task;
  out << YAML::Key << "task" << YAML::Value << YAML::BeginMap;
  emit_key_number(out, "decision_rate", t.decision_rate);
  out << YAML::Key << "max_steps" << YAML::Value << std::to_string(t.max_steps);
  emit_key_number(out, "goal_tolerance", t.goal_tolerance);
  emit_key_number(out, "safety_distance", t.safety_distance);
  out << YAML::EndMap;

  out << YAML::Key << "sensor" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rays" << YAML::Value << std::to_string(s.sensor.rays);
  emit_key_number(out, "range", s.sensor.range);
  out << YAML::EndMap;

  if (s.planner) out << YAML::Key << "planner" << YAML::Value << s.planner->yaml();
  if (!s.compare.empty()) {
    out << YAML::Key << "compare" << YAML::Value << YAML::BeginSeq;
    for (const ConfigNode& section : s.compare) out << section.yaml();
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace quadplan
