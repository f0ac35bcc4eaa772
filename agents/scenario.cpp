#include "agents/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <utility>

#include "agents/scenario_fields.hpp"
#include "agents/scenario_limits.hpp"
#include "agents/scenario_text.hpp"

namespace quadplan {
namespace {

std::string format_vector(const Eigen::Vector3d& v) {
  return "[" + format_number(v.x()) + ", " + format_number(v.y()) + ", " + format_number(v.z()) +
         "]";
}

std::string bounds_text(const Bounds& bounds) {
  return format_vector(bounds.min) + " to " + format_vector(bounds.max);
}

// A label names a folder of `quadplan bench`'s output, so it must be a plain file name.
// What is wrong with `label` as a folder name (empty when nothing); `shown` is how to quote it.
// A scenario's name names one too (out/<name>/), so it follows the same rules.
std::string label_problem(const std::string& label, const std::string& shown) {
  if (label.empty()) return "must not be empty";
  if (label == "." || label == "..") return "must not be '.' or '..' (it names a folder)";
  if (label.size() > limits::kNameBytes) {
    return "must be at most " + std::to_string(limits::kNameBytes) + " bytes, got " +
           std::to_string(label.size()) + " (it names folders such as out/<name>" +
           std::string(limits::kLongestNameSuffix) + ", and a file name holds 255)";
  }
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

// ---- checks across fields ------------------------------------------------------------------

void check_clear_of_placed(const Scenario& s, const Eigen::Vector3d& point,
                           const std::string& path) {
  const auto& placed = s.world.obstacles.placed;
  for (std::size_t i = 0; i < placed.size(); ++i) {
    const double distance = (point - placed[i].center).norm();
    if (distance < placed[i].radius + s.vehicle.radius) {
      throw InputError(
          s.error_at(path, format_vector(point) + " is inside world.obstacles.placed." +
                               std::to_string(i) + " (center " + format_vector(placed[i].center) +
                               ", radius " + format_number(placed[i].radius) +
                               ") with the vehicle radius " + format_number(s.vehicle.radius) +
                               " m: distance to its center " + format_number(distance) + " < " +
                               format_number(placed[i].radius + s.vehicle.radius)));
    }
  }
}

void check_inside_bounds(const Scenario& s, const Eigen::Vector3d& point, const std::string& path) {
  if (!s.world.bounds.contains(point, s.vehicle.radius)) {
    throw InputError(
        s.error_at(path, "must lie inside world.bounds (" + bounds_text(s.world.bounds) +
                             ") with the vehicle radius " + format_number(s.vehicle.radius) +
                             " m to spare, got " + format_vector(point)));
  }
}

// The checks that involve more than one field, after every field is read.
void check_fields(const Scenario& s) {
  const auto fail = [&](const std::string& path, const std::string& message) {
    throw InputError(s.error_at(path, message));
  };
  const WorldConfig& world = s.world;
  static const char* kAxes[] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    if (!(world.bounds.min[axis] < world.bounds.max[axis])) {
      fail("world.bounds", "min must be < max on every axis; " + std::string(kAxes[axis]) + ": " +
                               format_number(world.bounds.min[axis]) +
                               " >= " + format_number(world.bounds.max[axis]));
    }
  }

  const ObstacleFieldConfig& field = world.obstacles;
  if (field.placed.size() + static_cast<std::size_t>(field.count) > limits::kObstacleCount.hi) {
    fail("world.obstacles.placed", "world.obstacles.count + the placed spheres must be at most " +
                                       format_number(limits::kObstacleCount.hi) + " in all, got " +
                                       std::to_string(field.count) + " + " +
                                       std::to_string(field.placed.size()));
  }
  for (std::size_t i = 0; i < field.placed.size(); ++i) {
    // The whole sphere must fit: motions reflect the centre inside [min + r, max - r].
    const PlacedObstacle& p = field.placed[i];
    if (!world.bounds.contains(p.center, p.radius)) {
      fail("world.obstacles.placed." + std::to_string(i) + ".center",
           "the sphere (radius " + format_number(p.radius) + " m) must lie inside world.bounds (" +
               bounds_text(world.bounds) + "), got " + format_vector(p.center));
    }
  }

  // The physics step is explicit in the friction: theta dt past 1 oscillates, past 2 diverges.
  const VehicleConfig& vehicle = s.vehicle;
  const double theta = std::max(vehicle.friction_max.value_or(vehicle.friction).maxCoeff(),
                                vehicle.true_friction.value_or(vehicle.friction).maxCoeff());
  if (theta / world.physics_rate > limits::kFrictionStep) {
    fail("vehicle.friction",
         "theta " + format_number(theta) +
             " 1/s needs world.physics_rate >= " + format_number(theta / limits::kFrictionStep) +
             " Hz (theta / physics_rate <= " + format_number(limits::kFrictionStep) +
             " keeps the physics step stable), got " + format_number(world.physics_rate) + " Hz");
  }
  check_inside_bounds(s, vehicle.start, "vehicle.start");
  check_clear_of_placed(s, vehicle.start, "vehicle.start");
  if (vehicle.goal) {
    check_inside_bounds(s, *vehicle.goal, "vehicle.goal");
    check_clear_of_placed(s, *vehicle.goal, "vehicle.goal");
  }

  const TaskConfig& task = s.task;
  const double ratio = world.physics_rate / task.decision_rate;
  const double whole = std::round(ratio);
  const std::string rates =
      format_number(world.physics_rate) + " / " + format_number(task.decision_rate) + " = ";
  if (whole < 1.0 || std::abs(ratio - whole) > 1e-9 * ratio) {
    fail("task.decision_rate",
         "world.physics_rate / task.decision_rate must be a whole number >= 1 (physics steps "
         "per decision), got " +
             rates + format_number(ratio));
  }
  if (whole > limits::kStepsPerDecision) {
    fail("task.decision_rate",
         "world.physics_rate / task.decision_rate (physics steps per decision) must be at most " +
             format_number(limits::kStepsPerDecision) + ", got " + rates + format_number(whole) +
             "; raise task.decision_rate");
  }

  // The distance map clamps at its cap: below safety + radius it could not tell safe from not.
  const double needed = task.safety_distance + vehicle.radius;
  if (world.map_max_distance < needed) {
    fail("world.map_max_distance",
         "must be at least task.safety_distance + vehicle.radius = " + format_number(needed) +
             " m, got " + format_number(world.map_max_distance));
  }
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
  // A value set where the file aliases a section appears under every alias.
  if (!overrides.empty()) check_shape(document, file, " (with the --set values in place)");
  const ConfigNode root = ConfigNode::root(document, file, override_paths);

  Scenario s;
  s.file = file;
  // Every top-level key first, so a misspelt section is reported before anything else.
  DocFields top_level;
  visit_fields(top_level, s);
  for (const FieldDoc& field : top_level.rows) {
    if (field.section.empty()) root.optional_child(field.name);
  }
  const auto planner = root.optional_child("planner");
  const auto compare = root.optional_child("compare");
  root.finish();

  // The file's stem names the run unless `name` is given; either obeys the same rules.
  s.name = std::filesystem::path(file).stem().string();
  ReadFields reader(root, &s.locations);
  visit_fields(reader, s);
  if (const auto name = root.optional_child("name")) {
    check_label(*name, s.name);
  } else {
    const std::string problem =
        label_problem(s.name, "'" + printable(s.name) + "' (from the file name; set name:)");
    if (!problem.empty()) throw InputError(root.location() + ": name: " + problem);
  }
  if (planner) {
    if (!planner->is_map()) {
      planner->fail("expected a map such as {kind: uniform}, got " + planner->describe());
    }
    s.planner = *planner;
    s.locations["planner"] = planner->location();
  }
  if (compare) {
    s.compare = read_compare(*compare);
    s.locations["compare"] = compare->location();
    for (const ConfigNode& section : s.compare) s.locations[section.path()] = section.location();
  }
  check_fields(s);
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

  if (distance_map && w.map_distances == MapDistances::kField) {  // on demand holds no voxels
    double voxels = 1.0;
    for (int axis = 0; axis < 3; ++axis) {
      voxels *= std::floor(w.bounds.max[axis] / resolution) -
                std::floor(w.bounds.min[axis] / resolution) + 1.0;
    }
    if (voxels > limits::kMapVoxels) {
      fail("world.map_resolution",
           "the distance field (world.map_distances: field, and a planner has clearance: map) "
           "would need " +
               pretty_number(voxels) + " voxels (limit " + pretty_number(limits::kMapVoxels) +
               ", ~7 bytes each); raise world.map_resolution or shrink world.bounds");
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

  // Rays against the spheres cost rays * spheres, bounded by the sphere count's own limit.
  const double scan = s.sensor.rays * std::ceil(s.sensor.range / resolution);
  if (s.sensor.source == SensorSource::kMap && scan > limits::kScanVoxels) {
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
  // An episode's trajectory rows (max_steps + 1) are bounded by task.max_steps's own range.
  const double rows = s.task.max_steps + 1.0;
  if (rows * spheres > limits::kObstacleRows) {
    fail("task.max_steps", "an episode would keep up to " + pretty_number(rows * spheres) +
                               " obstacle rows ((task.max_steps + 1) * spheres; limit " +
                               pretty_number(limits::kObstacleRows) +
                               "); lower task.max_steps or the sphere count");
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

std::string resolved_yaml(const Scenario& scenario) {
  Scenario s = scenario;
  YAML::Node root(YAML::NodeType::Map);
  WriteFields writer(root);
  visit_fields(writer, s);
  if (s.planner) root["planner"] = s.planner->yaml();
  if (!s.compare.empty()) {
    YAML::Node compare(YAML::NodeType::Sequence);
    for (const ConfigNode& section : s.compare) compare.push_back(section.yaml());
    root["compare"] = compare;
  }
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

}  // namespace quadplan
