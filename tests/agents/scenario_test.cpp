// Scenario loading: the shipped files, defaults, one row per bad input with its exact location,
// --set overrides, and the resolved YAML round trip.
#include "agents/scenario.hpp"
#include "agents/scenario_fields.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include "tests/agents/alias_bomb.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace quadplan {
namespace {

namespace fs = std::filesystem;

std::string source_path(const std::string& relative) {
  return std::string(QUADPLAN_SOURCE_DIR) + "/" + relative;
}

// A fresh directory per test for the YAML files it writes.
class ScenarioTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "quadplan_scenario_test_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  fs::path dir_;
};

// The message of the InputError that loading throws, or a marker when it loads.
std::string load_error(const std::string& file, const std::vector<std::string>& overrides = {}) {
  try {
    load_scenario(file, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "<loaded without error>";
}

// A placed sphere as its declared fields write it: equal text, equal sphere.
std::string placed_yaml(PlacedObstacle placed) {
  YAML::Node map(YAML::NodeType::Map);
  WriteFields writer(map);
  visit_fields(writer, placed);
  YAML::Emitter out;
  out << map;
  return out.c_str();
}

void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.episodes, b.episodes);
  EXPECT_EQ(a.world.bounds.min, b.world.bounds.min);
  EXPECT_EQ(a.world.bounds.max, b.world.bounds.max);
  EXPECT_EQ(a.world.physics_rate, b.world.physics_rate);
  EXPECT_EQ(a.world.map_resolution, b.world.map_resolution);
  EXPECT_EQ(a.world.map_max_distance, b.world.map_max_distance);
  const auto& oa = a.world.obstacles;
  const auto& ob = b.world.obstacles;
  EXPECT_EQ(oa.count, ob.count);
  EXPECT_EQ(oa.radius.lo, ob.radius.lo);
  EXPECT_EQ(oa.radius.hi, ob.radius.hi);
  EXPECT_EQ(oa.clearance, ob.clearance);
  EXPECT_EQ(oa.motion, ob.motion);
  EXPECT_EQ(oa.speed.lo, ob.speed.lo);
  EXPECT_EQ(oa.speed.hi, ob.speed.hi);
  EXPECT_EQ(oa.orbit_radius, ob.orbit_radius);
  EXPECT_EQ(oa.walk_time_constant, ob.walk_time_constant);
  EXPECT_EQ(oa.placement_tries, ob.placement_tries);
  ASSERT_EQ(oa.placed.size(), ob.placed.size());
  for (std::size_t i = 0; i < oa.placed.size(); ++i) {
    EXPECT_EQ(oa.placed[i].center, ob.placed[i].center) << i;
    EXPECT_EQ(oa.placed[i].radius, ob.placed[i].radius) << i;
    EXPECT_EQ(placed_yaml(oa.placed[i]), placed_yaml(ob.placed[i])) << i;
  }
  EXPECT_EQ(a.vehicle.start, b.vehicle.start);
  EXPECT_EQ(a.vehicle.goal, b.vehicle.goal);
  EXPECT_EQ(a.vehicle.min_goal_distance, b.vehicle.min_goal_distance);
  EXPECT_EQ(a.vehicle.radius, b.vehicle.radius);
  EXPECT_EQ(a.vehicle.mass, b.vehicle.mass);
  EXPECT_EQ(a.vehicle.friction, b.vehicle.friction);
  EXPECT_EQ(a.vehicle.friction_max, b.vehicle.friction_max);
  EXPECT_EQ(a.vehicle.beta, b.vehicle.beta);
  EXPECT_EQ(a.task.decision_rate, b.task.decision_rate);
  EXPECT_EQ(a.task.max_steps, b.task.max_steps);
  EXPECT_EQ(a.task.goal_tolerance, b.task.goal_tolerance);
  EXPECT_EQ(a.task.safety_distance, b.task.safety_distance);
  EXPECT_EQ(a.sensor.rays, b.sensor.rays);
  EXPECT_EQ(a.sensor.range, b.sensor.range);
  ASSERT_EQ(a.planner.has_value(), b.planner.has_value());
  if (a.planner) {
    EXPECT_EQ(YAML::Dump(a.planner->yaml()), YAML::Dump(b.planner->yaml()));
  }
  ASSERT_EQ(a.compare.size(), b.compare.size());
  for (std::size_t i = 0; i < a.compare.size(); ++i) {
    EXPECT_EQ(YAML::Dump(a.compare[i].yaml()), YAML::Dump(b.compare[i].yaml())) << i;
  }
}

// ---- shipped scenarios ----------------------------------------------------------------------

TEST(ShippedScenarios, DefaultLoads) {
  const Scenario s = load_scenario(source_path("scenarios/default.yaml"));
  EXPECT_EQ(s.name, "default");
  EXPECT_EQ(s.episodes, 5);
  EXPECT_EQ(s.world.bounds.min, Eigen::Vector3d(-10, -10, 0));
  EXPECT_EQ(s.world.bounds.max, Eigen::Vector3d(10, 10, 10));
  EXPECT_EQ(s.world.obstacles.count, 15);
  EXPECT_EQ(s.world.obstacles.motion, MotionKind::kLinear);
  EXPECT_EQ(s.world.obstacles.speed.hi, 0.5);
  EXPECT_EQ(s.vehicle.start, Eigen::Vector3d(-7, -7, 2));
  ASSERT_TRUE(s.vehicle.goal.has_value());
  EXPECT_EQ(*s.vehicle.goal, Eigen::Vector3d(7, 7, 6));
  ASSERT_TRUE(s.planner.has_value());
  EXPECT_EQ(s.planner->string("kind", ""), "uniform");
  EXPECT_EQ(s.planner->positive_int("depth", 0), 3);
  EXPECT_EQ(s.planner->child("gamma").as_number(), 0.9);
  s.planner->finish();
}

TEST(ShippedScenarios, PaperLoads) {
  const Scenario s = load_scenario(source_path("scenarios/paper.yaml"));
  EXPECT_EQ(s.episodes, 100);
  EXPECT_EQ(s.vehicle.start, Eigen::Vector3d::Zero());
  EXPECT_FALSE(s.vehicle.goal.has_value());
  EXPECT_EQ(s.vehicle.min_goal_distance, 8.0);
  EXPECT_EQ(s.world.bounds.min, Eigen::Vector3d(-10, -10, -10));
  EXPECT_EQ(s.world.obstacles.count, 30);
  EXPECT_EQ(s.world.obstacles.motion, MotionKind::kStatic);
  EXPECT_EQ(s.world.obstacles.radius.lo, 0.5);
  EXPECT_EQ(s.world.obstacles.radius.hi, 1.2);
  EXPECT_EQ(s.world.obstacles.clearance, 2.0);
  EXPECT_TRUE(s.world.obstacles.placed.empty());
  EXPECT_EQ(s.task.decision_rate, 5.0);
  EXPECT_EQ(s.task.max_steps, 150);
  ASSERT_TRUE(s.planner.has_value());
  EXPECT_EQ(s.planner->string("kind", ""), "uniform");
}

TEST(ShippedScenarios, MovingLoads) {
  const Scenario s = load_scenario(source_path("scenarios/moving.yaml"));
  EXPECT_EQ(s.episodes, 20);
  EXPECT_EQ(s.world.obstacles.count, 25);
  EXPECT_EQ(s.world.obstacles.motion, MotionKind::kLinear);
  EXPECT_EQ(s.world.obstacles.speed.lo, 0.2);
  EXPECT_EQ(s.world.obstacles.speed.hi, 1.0);
  ASSERT_EQ(s.world.obstacles.placed.size(), 2u);
  EXPECT_EQ(motion_kind(s.world.obstacles.placed[0].motion), MotionKind::kOrbit);
  EXPECT_EQ(motion_kind(s.world.obstacles.placed[1].motion), MotionKind::kRandomWalk);
  EXPECT_FALSE(s.vehicle.goal.has_value());
}

TEST(ShippedScenarios, TinyLoads) {
  const Scenario s = load_scenario(source_path("tests/data/tiny.yaml"));
  EXPECT_EQ(s.episodes, 2);
  EXPECT_EQ(s.world.obstacles.count, 3);
  EXPECT_EQ(s.task.max_steps, 20);
  ASSERT_TRUE(s.planner.has_value());
  EXPECT_EQ(s.planner->string("kind", ""), "hover");
}

TEST_F(ScenarioTest, ReadmeExampleLoads) {
  std::ifstream in(source_path("scenarios/README.md"));
  const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto section = readme.find("## Write your own scenario");
  ASSERT_NE(section, std::string::npos);
  const auto begin = readme.find("```yaml\n", section);
  ASSERT_NE(begin, std::string::npos);
  const auto end = readme.find("```", begin + 8);
  ASSERT_NE(end, std::string::npos);
  const Scenario s =
      load_scenario(write("corridor.yaml", readme.substr(begin + 8, end - begin - 8)));
  EXPECT_EQ(s.name, "corridor");
  EXPECT_EQ(s.world.obstacles.placed.size(), 4u);
}

// ---- defaults -------------------------------------------------------------------------------

TEST_F(ScenarioTest, EmptyMapTakesEveryDefault) {
  const Scenario s = load_scenario(write("all_defaults.yaml", "{}\n"));
  Scenario expected;
  expected.name = "all_defaults";  // the file's stem
  expected.planner.reset();
  expect_same(s, expected);
  EXPECT_EQ(s.file, (dir_ / "all_defaults.yaml").string());
  EXPECT_FALSE(s.planner.has_value());
}

TEST_F(ScenarioTest, PartialSectionsKeepTheOtherDefaults) {
  const Scenario s = load_scenario(write("partial.yaml",
                                         "world:\n"
                                         "  obstacles: {count: 4, radius: 0.7}\n"
                                         "vehicle:\n"
                                         "  friction: 0.5\n"
                                         "  goal: random\n"));
  EXPECT_EQ(s.world.obstacles.count, 4);
  EXPECT_EQ(s.world.obstacles.radius.lo, 0.7);
  EXPECT_EQ(s.world.obstacles.radius.hi, 0.7);
  EXPECT_EQ(s.world.obstacles.clearance, ObstacleFieldConfig{}.clearance);
  EXPECT_EQ(s.world.physics_rate, WorldConfig{}.physics_rate);
  EXPECT_EQ(s.vehicle.friction, Eigen::Vector3d::Constant(0.5));
  EXPECT_FALSE(s.vehicle.friction_max.has_value());  // a number: fixed
  EXPECT_FALSE(s.vehicle.goal.has_value());
  EXPECT_EQ(s.vehicle.start, VehicleConfig{}.start);
  EXPECT_EQ(s.task.max_steps, TaskConfig{}.max_steps);
  EXPECT_EQ(s.sensor.rays, SensorConfig{}.rays);
}

TEST_F(ScenarioTest, PlacedObstaclesTakeTheirDefaultsAndVelocity) {
  const Scenario s = load_scenario(write("placed.yaml",
                                         "world:\n"
                                         "  obstacles:\n"
                                         "    placed:\n"
                                         "      - {center: [3, 0, 2]}\n"
                                         "      - {center: [-3, 0, 2], radius: 0.5, motion: "
                                         "linear, velocity: [0, 3, 4]}\n"
                                         "      - {center: [0, 5, 5], motion: orbit, speed: 2}\n"));
  const auto& placed = s.world.obstacles.placed;
  ASSERT_EQ(placed.size(), 3u);
  EXPECT_EQ(placed[0].center, Eigen::Vector3d(3, 0, 2));
  EXPECT_EQ(placed[0].radius, PlacedObstacle{}.radius);
  EXPECT_EQ(motion_kind(placed[0].motion), MotionKind::kStatic);
  ASSERT_EQ(motion_kind(placed[1].motion), MotionKind::kLinear);
  const auto& linear = std::get<LinearMotion>(placed[1].motion);
  ASSERT_TRUE(linear.velocity.has_value());
  EXPECT_EQ(*linear.velocity, Eigen::Vector3d(0, 3, 4));
  ASSERT_EQ(motion_kind(placed[2].motion), MotionKind::kOrbit);
  EXPECT_EQ(speed_of(placed[2].motion), 2.0);
  EXPECT_FALSE(std::get<OrbitMotion>(placed[2].motion).axis_u.has_value());
}

TEST_F(ScenarioTest, LargestSeedLoads) {
  const Scenario s = load_scenario(write("seed.yaml", "seed: 18446744073709551615\n"));
  EXPECT_EQ(s.seed, 18446744073709551615ull);
}

// ---- one row per bad input ------------------------------------------------------------------

struct BadCase {
  const char* name;
  const char* yaml;
  int line;
  const char* path;
  const char* reason;  // a fragment of the message after "FILE:LINE: path: "
};

std::ostream& operator<<(std::ostream& out, const BadCase& c) {
  return out << c.name;
}

class BadScenario : public ScenarioTest, public ::testing::WithParamInterface<BadCase> {};

TEST_P(BadScenario, NamesFileLineAndKey) {
  const BadCase& c = GetParam();
  const std::string file = write(std::string(c.name) + ".yaml", c.yaml);
  const std::string message = load_error(file);
  const std::string prefix = file + ":" + std::to_string(c.line) + ": " + c.path + ": ";
  EXPECT_EQ(message.substr(0, prefix.size()), prefix) << message;
  EXPECT_NE(message.find(c.reason, prefix.size()), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

const BadCase kBadCases[] = {
    // top level
    {"episodes_zero", "episodes: 0\n", 1, "episodes", "must be > 0, got 0"},
    {"episodes_fraction", "name: x\nepisodes: 2.5\n", 2, "episodes",
     "expected an integer, got '2.5'"},
    {"episodes_huge", "episodes: 99999999999\n", 1, "episodes",
     "must be in [1, 1e9], got 99999999999"},
    {"seed_negative", "seed: -1\n", 1, "seed", "must be >= 0, got -1"},
    {"seed_fraction", "seed: 1.5\n", 1, "seed", "expected a non-negative integer, got '1.5'"},
    {"seed_too_big", "seed: 18446744073709551616\n", 1, "seed", "must be at most"},
    {"seed_word", "seed: lucky\n", 1, "seed", "expected a non-negative integer, got 'lucky'"},
    {"name_list", "name: [a]\n", 1, "name", "expected a string, got a list of 1 item"},
    {"name_empty", "name: ''\n", 1, "name", "must not be empty"},
    {"unknown_top_level", "name: x\ncomapre: {}\n", 2, "comapre",
     "unknown key, did you mean 'compare'? (known: name, seed, episodes, first_episode, world, "
     "vehicle, task, sensor, planner, compare)"},
    {"misspelt_section", "vehicel:\n  start: [0, 0, 2]\n", 1, "vehicel",
     "unknown key, did you mean 'vehicle'?"},
    {"key_not_a_name", "world:\n  [a]: 1\n", 2, "world", "a key is a list of 1 item"},
    {"section_not_map", "world: [1, 2]\n", 1, "world", "expected a map, got a list of 2 items"},
    {"section_empty", "task:\n", 1, "task", "expected a map, got an empty value"},
    {"planner_not_map", "planner: uniform\n", 1, "planner", "expected a map"},
    {"compare_not_list", "name: x\ncompare: {}\n", 2, "compare",
     "expected a non-empty list of planner sections"},
    {"compare_empty", "compare: []\n", 1, "compare", "expected a non-empty list"},
    {"compare_item_not_map", "compare:\n  - {label: a}\n  - hover\n", 3, "compare.1",
     "expected a map such as {label: fast, kind: uniform}, got 'hover'"},
    {"compare_label_missing", "compare:\n  - {label: a, kind: hover}\n  - kind: greedy\n", 3,
     "compare.1.label", "required key is missing"},
    {"compare_label_empty", "compare:\n  - label: ''\n    kind: hover\n", 2, "compare.0.label",
     "must not be empty"},
    {"compare_label_not_string", "compare:\n  - label: [a]\n", 2, "compare.0.label",
     "expected a string, got a list of 1 item"},
    {"compare_label_slash", "compare:\n  - {label: a/b}\n", 2, "compare.0.label",
     "must not contain '/'"},
    {"compare_label_dots", "compare:\n  - {label: ..}\n", 2, "compare.0.label",
     "must not be '.' or '..'"},
    {"compare_label_duplicate",
     "compare:\n  - {label: fast, kind: greedy}\n  - {label: slow, kind: uniform}\n"
     "  - {label: fast, kind: uniform}\n",
     4, "compare.2.label", "duplicate label 'fast' (first given at compare.0.label)"},
    {"duplicate_key", "world:\n  physics_rate: 100\n  physics_rate: 50\n", 3, "world.physics_rate",
     "duplicate key (first given on line 2)"},
    // world
    {"physics_rate_negative", "world:\n  physics_rate: -5\n", 2, "world.physics_rate",
     "must be > 0, got -5"},
    {"physics_rate_word", "world:\n  physics_rate: fast\n", 2, "world.physics_rate",
     "expected a number, got 'fast'"},
    {"physics_rate_nan", "world:\n  physics_rate: .nan\n", 2, "world.physics_rate",
     "must be finite"},
    {"physics_rate_inf", "world: {physics_rate: .inf}\n", 1, "world.physics_rate",
     "must be finite"},
    {"physics_rate_overflow", "world:\n  physics_rate: 1e999\n", 2, "world.physics_rate",
     "must be finite"},
    {"physics_rate_quoted", "world:\n  physics_rate: '100'\n", 2, "world.physics_rate",
     "expected a number, got '100' (quoted"},
    {"physics_rate_empty", "world:\n  physics_rate:\n  map_resolution: 0.2\n", 2,
     "world.physics_rate", "expected a number, got an empty value"},
    {"physics_rate_list", "world:\n  physics_rate: [1, 2]\n", 2, "world.physics_rate",
     "expected a number, got a list of 2 items"},
    {"map_resolution_zero", "world:\n  map_resolution: 0\n", 2, "world.map_resolution",
     "must be > 0, got 0"},
    {"map_max_distance_negative", "world:\n\n  map_max_distance: -1.5\n", 3,
     "world.map_max_distance", "must be > 0, got -1.5"},
    {"map_max_distance_below_safety", "world:\n  map_max_distance: 1.0\n", 2,
     "world.map_max_distance", "must be at least task.safety_distance + vehicle.radius = 1.3 m"},
    {"world_unknown", "world:\n  physics: 100\n", 2, "world.physics",
     "unknown key (known: bounds, obstacles, physics_rate, map_resolution, map_max_distance, "
     "map_distances)"},
    {"bounds_not_increasing", "world:\n  bounds:\n    min: [0, 0, 5]\n    max: [10, 10, 5]\n", 2,
     "world.bounds", "min must be < max on every axis; z: 5 >= 5"},
    {"bounds_min_short", "world:\n  bounds:\n    min: [0, 0]\n", 3, "world.bounds.min",
     "expected [x, y, z], got a list of 2 items"},
    {"bounds_max_nan", "world:\n  bounds: {max: [10, .nan, 10]}\n", 2, "world.bounds.max.1",
     "must be finite"},
    {"bounds_unknown", "world:\n  bounds: {min: [0, 0, 0], mx: [1, 1, 1]}\n", 2, "world.bounds.mx",
     "unknown key, did you mean 'max'? (known: min, max)"},
    // world.obstacles
    {"count_negative", "world:\n  obstacles:\n    count: -1\n", 3, "world.obstacles.count",
     "must be >= 0, got -1"},
    {"count_fraction", "world:\n  obstacles:\n    count: 2.5\n", 3, "world.obstacles.count",
     "expected an integer, got '2.5'"},
    {"radius_zero", "world:\n  obstacles:\n    radius: 0\n", 3, "world.obstacles.radius",
     "must be > 0, got 0"},
    {"radius_range_zero", "world:\n  obstacles:\n    radius: [0, 1]\n", 3, "world.obstacles.radius",
     "must be > 0, got [0, 1]"},
    {"radius_reversed", "world:\n  obstacles:\n    radius: [1.2, 0.5]\n", 3,
     "world.obstacles.radius", "min must be <= max, got [1.2, 0.5]"},
    {"radius_three", "world:\n  obstacles:\n    radius: [1, 2, 3]\n", 3, "world.obstacles.radius",
     "expected a number or [min, max], got a list of 3 items"},
    {"radius_item_word", "world:\n  obstacles:\n    radius: [0.5, big]\n", 3,
     "world.obstacles.radius.1", "expected a number, got 'big'"},
    {"clearance_negative", "world:\n  obstacles:\n    clearance: -0.5\n", 3,
     "world.obstacles.clearance", "must be >= 0, got -0.5"},
    {"map_distances_unknown", "world:\n  map_distances: lazy\n", 2, "world.map_distances",
     "must be one of on_demand, field; got 'lazy'"},
    {"motion_unknown", "world:\n  obstacles:\n    motion: fly\n", 3, "world.obstacles.motion",
     "must be one of static, linear, orbit, random_walk; got 'fly'"},
    {"speed_negative", "world:\n  obstacles:\n    speed: -1\n", 3, "world.obstacles.speed",
     "must be >= 0, got -1"},
    {"speed_range_negative", "world:\n  obstacles:\n    speed: [-1, 1]\n", 3,
     "world.obstacles.speed", "must be >= 0, got [-1, 1]"},
    {"orbit_radius_zero", "world:\n  obstacles:\n    orbit_radius: 0\n", 3,
     "world.obstacles.orbit_radius", "must be > 0, got 0"},
    {"walk_time_constant_zero", "world:\n  obstacles:\n    walk_time_constant: 0\n", 3,
     "world.obstacles.walk_time_constant", "must be > 0, got 0"},
    {"placement_tries_zero", "world:\n  obstacles:\n    placement_tries: 0\n", 3,
     "world.obstacles.placement_tries", "must be > 0, got 0"},
    {"obstacles_unknown", "world:\n  obstacles:\n    cout: 3\n", 3, "world.obstacles.cout",
     "unknown key, did you mean 'count'?"},
    // world.obstacles.placed
    {"placed_not_list", "world:\n  obstacles:\n    placed: {center: [0, 0, 0]}\n", 3,
     "world.obstacles.placed", "expected a list"},
    {"placed_item_not_map", "world:\n  obstacles:\n    placed:\n      - 5\n", 4,
     "world.obstacles.placed.0", "expected a map"},
    {"placed_no_center", "world:\n  obstacles:\n    placed:\n      - {radius: 1}\n", 4,
     "world.obstacles.placed.0.center", "required key is missing"},
    {"placed_radius_negative",
     "world:\n  obstacles:\n    placed:\n      - {center: [5, 5, 5], radius: 1}\n"
     "      - {center: [3, 0, 2], radius: -1}\n",
     5, "world.obstacles.placed.1.radius", "must be > 0, got -1"},
    {"placed_motion_unknown",
     "world:\n  obstacles:\n    placed:\n"
     "      - {center: [5, 5, 5], motion: spin}\n",
     4, "world.obstacles.placed.0.motion", "must be one of"},
    {"placed_speed_negative",
     "world:\n  obstacles:\n    placed:\n"
     "      - {center: [5, 5, 5], motion: linear, speed: -2}\n",
     4, "world.obstacles.placed.0.speed", "must be >= 0, got -2"},
    {"placed_velocity_not_linear",
     "world:\n  obstacles:\n    placed:\n"
     "      - {center: [5, 5, 5], motion: orbit, velocity: [1, 0, 0]}\n",
     4, "world.obstacles.placed.0.velocity",
     "unknown key (known for motion: orbit: center, radius, motion, speed, orbit_radius, axis_u, "
     "axis_v, phase)"},
    {"placed_velocity_and_speed",
     "world:\n  obstacles:\n    placed:\n      - center: [5, 5, 5]\n        motion: linear\n"
     "        speed: 1\n        velocity: [1, 0, 0]\n",
     6, "world.obstacles.placed.0.speed", "give speed or velocity, not both"},
    {"placed_unknown_key",
     "world:\n  obstacles:\n    placed:\n"
     "      - {center: [5, 5, 5], raduis: 1}\n",
     4, "world.obstacles.placed.0.raduis", "unknown key, did you mean 'radius'?"},
    {"placed_center_outside", "world:\n  obstacles:\n    placed:\n      - {center: [50, 0, 2]}\n",
     4, "world.obstacles.placed.0.center", "must lie inside world.bounds"},
    {"placed_sphere_pokes_out",
     "world:\n  obstacles:\n    placed:\n      - {center: [9.5, 0, 2], radius: 1}\n", 4,
     "world.obstacles.placed.0.center", "the sphere (radius 1 m) must lie inside world.bounds"},
    // vehicle
    {"start_outside", "vehicle:\n  start: [0, 0, 11]\n", 2, "vehicle.start",
     "must lie inside world.bounds ([-10, -10, 0] to [10, 10, 10])"},
    {"start_too_close_to_wall", "vehicle:\n  start: [9.8, 0, 2]\n", 2, "vehicle.start",
     "with the vehicle radius 0.3 m to spare, got [9.8, 0, 2]"},
    {"start_outside_changed_bounds",
     "world:\n  bounds: {min: [0, 0, 0]}\nvehicle:\n  start: "
     "[-1, 1, 1]\n",
     4, "vehicle.start", "must lie inside world.bounds ([0, 0, 0] to [10, 10, 10])"},
    {"start_default_outside_bounds", "world:\n  bounds: {min: [1, 1, 1]}\nvehicle:\n  mass: 2\n", 3,
     "vehicle.start", "must lie inside world.bounds"},
    {"start_short", "vehicle:\n  start: [0, 0]\n", 2, "vehicle.start",
     "expected [x, y, z], got a list of 2 items"},
    {"start_item_word", "vehicle:\n  start:\n    - 0\n    - fast\n    - 2\n", 4, "vehicle.start.1",
     "expected a number, got 'fast'"},
    {"goal_word", "vehicle:\n  goal: somewhere\n", 2, "vehicle.goal",
     "expected [x, y, z] or random, got 'somewhere'"},
    {"goal_outside", "vehicle:\n  goal: [0, 0, 11]\n", 2, "vehicle.goal",
     "must lie inside world.bounds"},
    {"start_inside_placed",
     "world:\n  obstacles:\n    placed:\n      - {center: [5, 5, 5], radius: 1}\n"
     "      - {center: [0, 0, 3], radius: 1}\nvehicle:\n  start: [0, 0, 2]\n",
     7, "vehicle.start", "is inside world.obstacles.placed.1 (center [0, 0, 3], radius 1)"},
    {"start_near_placed_surface",
     "world:\n  obstacles:\n    placed:\n      - {center: [0, 0, 3.2], radius: 1}\n"
     "vehicle:\n  start: [0, 0, 2]\n",
     6, "vehicle.start", "inside world.obstacles.placed.0"},
    {"goal_inside_placed",
     "world:\n  obstacles:\n    placed:\n      - {center: [5, 5, 5], radius: 1}\n"
     "vehicle:\n  start: [0, 0, 2]\n  goal: [5, 5, 5.5]\n",
     7, "vehicle.goal", "inside world.obstacles.placed.0"},
    {"min_goal_distance_negative", "vehicle:\n  min_goal_distance: -1\n", 2,
     "vehicle.min_goal_distance", "must be >= 0, got -1"},
    {"vehicle_radius_zero", "vehicle:\n  radius: 0\n", 2, "vehicle.radius", "must be > 0, got 0"},
    {"mass_zero", "vehicle:\n  mass: 0\n", 2, "vehicle.mass", "must be > 0, got 0"},
    {"friction_negative", "vehicle:\n  friction: -1\n", 2, "vehicle.friction",
     "must be >= 0, got -1"},
    {"friction_axis_negative", "vehicle:\n  friction: [0.3, -1, 0.3]\n", 2, "vehicle.friction.1",
     "must be >= 0, got -1"},
    {"friction_word", "vehicle:\n  friction: sticky\n", 2, "vehicle.friction",
     "expected a number, got 'sticky'"},
    {"friction_range_min_above_max", "vehicle:\n  friction: {min: 0.5, max: 0.2}\n", 2,
     "vehicle.friction.max", "must be >= min on every axis; x: 0.2 < 0.5"},
    {"friction_range_axis_above_max",
     "vehicle:\n  friction:\n    min: [0.1, 0.4, 0.1]\n    max: 0.3\n", 4, "vehicle.friction.max",
     "must be >= min on every axis; y: 0.3 < 0.4"},
    {"friction_range_min_negative", "vehicle:\n  friction:\n    min: -0.1\n    max: 0.3\n", 3,
     "vehicle.friction.min", "must be >= 0, got -0.1"},
    {"friction_range_max_axis_negative",
     "vehicle:\n  friction:\n    min: 0\n    max: [0.3, 0.3, -2]\n", 4, "vehicle.friction.max.2",
     "must be >= 0, got -2"},
    {"friction_range_missing_max", "vehicle:\n  friction: {min: 0.1}\n", 2, "vehicle.friction.max",
     "required key is missing"},
    {"friction_range_missing_min", "vehicle:\n  friction:\n    max: 0.4\n", 2,
     "vehicle.friction.min", "required key is missing"},
    {"friction_range_unknown_key", "vehicle:\n  friction:\n    min: 0.1\n    mx: 0.4\n", 4,
     "vehicle.friction.mx", "unknown key, did you mean 'max'? (known: min, max)"},
    {"friction_range_word", "vehicle:\n  friction: {min: 0.1, max: lots}\n", 2,
     "vehicle.friction.max", "expected a number, got 'lots'"},
    {"friction_range_short", "vehicle:\n  friction: {min: [0.1, 0.2], max: 0.4}\n", 2,
     "vehicle.friction.min", "expected [x, y, z], got a list of 2 items"},
    {"beta_zero", "vehicle:\n  beta: 0\n", 2, "vehicle.beta", "must be > 0, got 0"},
    {"vehicle_unknown", "vehicle:\n  start: [0, 0, 2]\n  frction: 0.3\n", 3, "vehicle.frction",
     "unknown key, did you mean 'friction'? (known: start, goal, min_goal_distance, radius, mass, "
     "friction, true_friction, beta)"},
    // task
    {"decision_rate_zero", "task:\n  decision_rate: 0\n", 2, "task.decision_rate",
     "must be > 0, got 0"},
    {"decision_rate_not_divisor", "task:\n  decision_rate: 3\n", 2, "task.decision_rate",
     "world.physics_rate / task.decision_rate must be a whole number >= 1"},
    {"decision_rate_above_physics", "task:\n  decision_rate: 200\n", 2, "task.decision_rate",
     "= 0.5"},
    {"decision_rate_default_blamed", "world:\n  physics_rate: 7\ntask:\n  max_steps: 10\n", 3,
     "task.decision_rate", "got 7 / 5 = 1.4"},
    {"max_steps_zero", "task:\n  max_steps: 0\n", 2, "task.max_steps", "must be > 0, got 0"},
    {"max_steps_fraction", "task:\n  max_steps: 1.5\n", 2, "task.max_steps", "expected an integer"},
    {"goal_tolerance_zero", "task:\n  goal_tolerance: 0\n", 2, "task.goal_tolerance",
     "must be > 0, got 0"},
    {"safety_distance_negative", "task:\n  safety_distance: -1\n", 2, "task.safety_distance",
     "must be >= 0, got -1"},
    {"task_unknown", "task:\n  steps: 3\n", 2, "task.steps", "unknown key"},
    // sensor
    {"rays_zero", "sensor: {rays: 0}\n", 1, "sensor.rays", "must be > 0, got 0"},
    {"rays_fraction", "sensor:\n  rays: 2.5\n", 2, "sensor.rays", "expected an integer"},
    {"range_zero", "sensor:\n  range: 0\n", 2, "sensor.range", "must be > 0, got 0"},
    {"sensor_unknown", "sensor:\n  rays: 8\n  fov: 90\n", 3, "sensor.fov",
     "unknown key (known: rays, range, source)"},
    // ranges (agents/scenario_limits.hpp): values that used to validate, then crash or hang
    {"bounds_max_huge", "world:\n  bounds: {max: [1.797e308, 10, 10]}\n", 2, "world.bounds.max.0",
     "must be in [-10000, 10000] m, got 1.797e308"},
    {"bounds_min_huge_negative", "world:\n  bounds:\n    min: [-1.797e308, -10, 0]\n", 3,
     "world.bounds.min.0", "must be in [-10000, 10000] m, got -1.797e308"},
    {"bounds_1e6_with_map",
     "world:\n  bounds: {min: [-1e6, -1e6, 0], max: [1e6, 1e6, 10]}\n"
     "planner: {kind: uniform, clearance: map}\n",
     2, "world.bounds.min.0", "must be in [-10000, 10000] m, got -1e6"},
    {"bounds_1e5", "world:\n  bounds: {min: [-1e5, -10, 0]}\n", 2, "world.bounds.min.0",
     "must be in [-10000, 10000] m"},
    {"bounds_1e7", "world:\n  bounds: {max: [10, 1e7, 10]}\n", 2, "world.bounds.max.1",
     "must be in [-10000, 10000] m"},
    {"bounds_past_map_keys", "world:\n  bounds: {min: [-10000, -10, 0]}\n", 1,
     "world.map_resolution",
     "at 0.2 m the map's 16-bit keys reach 6553.4 m from the origin, but world.bounds reach "
     "10000 m, and sensor.range 10 m past that; raise world.map_resolution to 0.306 m or more"},
    {"map_resolution_tiny", "world:\n  map_resolution: 1e-4\n", 2, "world.map_resolution",
     "must be in [0.01, 10] m, got 1e-4"},
    {"distance_map_too_big",
     "world:\n  map_resolution: 0.02\n  map_distances: field\n"
     "planner: {kind: uniform, clearance: map}\n",
     2, "world.map_resolution",
     "the distance field (world.map_distances: field, and a planner has clearance: map) would "
     "need 5.02e8 voxels (limit 4e7"},
    {"distance_map_too_big_in_compare",
     "world:\n  map_resolution: 0.02\n  map_distances: field\n"
     "compare:\n  - {label: a}\n  - {label: b, clearance: map}\n",
     2, "world.map_resolution", "voxels (limit 4e7"},
    {"sphere_voxels_too_many",
     "world:\n  map_resolution: 0.01\n  obstacles: {count: 100, radius: 1}\n", 2,
     "world.map_resolution", "voxels of the occupancy map (limit 1e7)"},
    {"map_max_distance_huge", "world:\n  map_max_distance: 1e9\n", 2, "world.map_max_distance",
     "must be in [0.01, 100] m, got 1e9"},
    {"mass_denormal", "vehicle:\n  mass: 1e-310\n", 2, "vehicle.mass",
     "must be in [0.001, 1000] kg, got 1e-310"},
    {"mass_huge", "vehicle:\n  mass: 1.797e308\n", 2, "vehicle.mass",
     "must be in [0.001, 1000] kg, got 1.797e308"},
    {"count_million", "world:\n  obstacles:\n    count: 1000000\n", 3, "world.obstacles.count",
     "must be in [0, 10000] spheres, got 1000000"},
    {"count_and_placed_too_many",
     "world:\n  obstacles:\n    count: 10000\n    placed:\n      - {center: [5, 5, 5]}\n", 4,
     "world.obstacles.placed",
     "world.obstacles.count + the placed spheres must be at most 10000 in all, got 10000 + 1"},
    {"placement_tries_huge", "world:\n  obstacles:\n    placement_tries: 1000000\n", 3,
     "world.obstacles.placement_tries", "must be in [1, 100000] tries, got 1000000"},
    {"radius_huge", "world:\n  obstacles:\n    radius: [0.5, 1e6]\n", 3, "world.obstacles.radius",
     "must be in [0.001, 1000] m, got [0.5, 1e6]"},
    {"speed_huge", "world:\n  obstacles:\n    speed: [0, 1000]\n", 3, "world.obstacles.speed",
     "must be in [0, 100] m/s, got [0, 1000]"},
    {"orbit_radius_tiny", "world:\n  obstacles:\n    orbit_radius: 1e-300\n", 3,
     "world.obstacles.orbit_radius", "must be in [0.001, 10000] m, got 1e-300"},
    {"walk_time_constant_tiny", "world:\n  obstacles:\n    walk_time_constant: 1e-9\n", 3,
     "world.obstacles.walk_time_constant", "must be in [0.001, 10000] s, got 1e-9"},
    {"placed_velocity_fast",
     "world:\n  obstacles:\n    placed:\n"
     "      - {center: [5, 5, 5], motion: linear, velocity: [200, 0, 0]}\n",
     4, "world.obstacles.placed.0.velocity.0", "must be in [-100, 100] m/s, got 200"},
    {"placed_velocity_fast_diagonal",
     "world:\n  obstacles:\n    placed:\n"
     "      - {center: [5, 5, 5], motion: linear, velocity: [80, 80, 0]}\n",
     4, "world.obstacles.placed.0.velocity", "its speed must be in [0, 100] m/s, got 113.137"},
    {"placed_radius_huge",
     "world:\n  obstacles:\n    placed:\n      - {center: [5, 5, 5], "
     "radius: 1e5}\n",
     4, "world.obstacles.placed.0.radius", "must be in [0.001, 1000] m"},
    {"physics_rate_1e9", "world:\n  physics_rate: 1e9\n", 2, "world.physics_rate",
     "must be in [1, 10000] Hz, got 1e9"},
    {"physics_rate_2_31", "world:\n  physics_rate: 2147483648\n", 2, "world.physics_rate",
     "must be in [1, 10000] Hz, got 2147483648"},
    {"decision_rate_tiny", "task:\n  decision_rate: 1e-7\n", 2, "task.decision_rate",
     "must be in [0.01, 1000] Hz, got 1e-7"},
    {"steps_per_decision_too_many", "world:\n  physics_rate: 10000\ntask:\n  decision_rate: 0.5\n",
     4, "task.decision_rate",
     "(physics steps per decision) must be at most 10000, got 10000 / 0.5 = 20000"},
    {"rays_ten_million", "sensor:\n  rays: 10000000\n", 2, "sensor.rays",
     "must be in [1, 4096], got 10000000"},
    {"scan_too_long", "sensor: {rays: 4096, range: 1000, source: map}\n", 1, "sensor.rays",
     "one range scan would step through up to 2.05e7 voxels"},
    {"sensor_range_huge", "sensor:\n  range: 1e5\n", 2, "sensor.range",
     "must be in [0.01, 10000] m, got 1e5"},
    {"max_steps_two_billion", "task:\n  max_steps: 2000000000\n", 2, "task.max_steps",
     "must be in [1, 100000] decisions, got 2000000000"},
    {"max_steps_beyond_int", "task:\n  max_steps: 20000000000\n", 2, "task.max_steps",
     "must be in [1, 100000] decisions, got 20000000000"},
    {"episodes_ten_billion", "episodes: 10000000000\n", 1, "episodes",
     "must be in [1, 1e9], got 10000000000"},
    {"episode_physics_steps", "task:\n  max_steps: 100000\n  decision_rate: 0.5\n", 2,
     "task.max_steps", "an episode would take up to 2e7 physics steps"},
    {"episode_sphere_moves",
     "episodes: 1\nworld:\n  obstacles: {count: 10000, radius: 0.3}\ntask: {max_steps: 10000}\n", 3,
     "world.obstacles.count", "sphere moves (spheres * physics steps; limit 1e9)"},
    {"obstacle_rows",
     "world:\n  obstacles: {count: 5000, radius: 0.1}\ntask:\n  max_steps: 1000\n  "
     "decision_rate: 100\n",
     4, "task.max_steps", "5005000 obstacle rows"},
    {"friction_huge", "vehicle:\n  friction: 1e9\n", 2, "vehicle.friction",
     "must be in [0, 100] 1/s, got 1e9"},
    {"friction_unstable_step",
     "world:\n  physics_rate: 10\ntask:\n  decision_rate: 5\nvehicle:\n  friction: 50\n", 6,
     "vehicle.friction", "theta 50 1/s needs world.physics_rate >= 50 Hz"},
    {"beta_huge", "vehicle:\n  beta: 1e4\n", 2, "vehicle.beta",
     "must be in [0.001, 100] m/s^2, got 1e4"},
    {"vehicle_radius_huge", "vehicle:\n  radius: 500\n", 2, "vehicle.radius",
     "must be in [0.001, 100] m, got 500"},
    {"start_huge", "vehicle:\n  start: [1e300, 0, 0]\n", 2, "vehicle.start.0",
     "must be in [-10000, 10000] m, got 1e300"},
    {"goal_tolerance_huge", "task:\n  goal_tolerance: 1e6\n", 2, "task.goal_tolerance",
     "must be in [0.001, 10000] m"},
    {"safety_distance_huge", "task:\n  safety_distance: 1e6\n", 2, "task.safety_distance",
     "must be in [0, 100] m"},
    {"min_goal_distance_huge", "vehicle:\n  min_goal_distance: 1e9\n", 2,
     "vehicle.min_goal_distance", "must be in [0, 100000] m"},
    {"clearance_huge", "world:\n  obstacles:\n    clearance: 1e9\n", 3, "world.obstacles.clearance",
     "must be in [0, 10000] m"},
    // the name names the output folder out/<name>/
    {"name_slash", "name: a/b\n", 1, "name", "must not contain '/'"},
    {"name_backslash", "name: 'a\\b'\n", 1, "name", "must not contain '/', '\\'"},
    {"name_dots", "name: ..\n", 1, "name", "must not be '.' or '..'"},
    {"name_dot", "name: .\n", 1, "name", "must not be '.' or '..'"},
    {"name_control", "name: \"a\\tb\"\n", 1, "name", "control characters"},
};

INSTANTIATE_TEST_SUITE_P(Rows, BadScenario, ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& info) {
                           return std::string(info.param.name);
                         });

TEST_F(ScenarioTest, MessageMatchesTheContractExactly) {
  const std::string file = write("x.yaml", "name: x\nworld:\n  physics_rate: -5\n");
  EXPECT_EQ(load_error(file), file + ":3: world.physics_rate: must be > 0, got -5");
}

// ---- the file itself ------------------------------------------------------------------------

TEST_F(ScenarioTest, MissingFile) {
  const std::string file = (dir_ / "absent.yaml").string();
  EXPECT_EQ(load_error(file), file + ": cannot open file");
}

TEST_F(ScenarioTest, DirectoryIsNotAFile) {
  const std::string message = load_error(dir_.string());
  EXPECT_EQ(message.rfind(dir_.string() + ": cannot open file", 0), 0u) << message;
}

TEST_F(ScenarioTest, SyntaxErrorNamesTheLine) {
  const std::string file = write("syntax.yaml", "name: x\nworld: {physics_rate: 100\nseed: 1\n");
  const std::string message = load_error(file);
  const std::string prefix = file + ":3: syntax error: ";
  EXPECT_EQ(message.substr(0, prefix.size()), prefix) << message;
  EXPECT_GT(message.size(), prefix.size()) << message;  // yaml-cpp's reason follows
}

TEST_F(ScenarioTest, SyntaxErrorsSayWhatWasFoundWhere) {
  const std::string file = write("colon.yaml", "name: x\nseed: 1: 2\n");
  EXPECT_EQ(load_error(file), file +
                                  ":2: syntax error: illegal map value (a ':' where no value can "
                                  "start (a second ': ' on a line? quote text that holds ': ')) "
                                  "at column 8, in 'seed: 1: 2'");
  const std::string flow = write("flow.yaml", "name: x\nworld: {physics_rate: 100\nseed: 1\n");
  EXPECT_NE(load_error(flow).find("is not closed with '}'"), std::string::npos) << load_error(flow);
}

TEST_F(ScenarioTest, TextMustBeUtf8) {
  const std::string file = write("latin1.yaml", "seed: 1\nname: caf\xe9\n");
  EXPECT_EQ(load_error(file),
            file + ":2: byte 0xe9 is not UTF-8; scenarios must be UTF-8 text (column 10)");
  const std::string comment = write("comment.yaml", "# \xff\xfe\nseed: 1\n");
  EXPECT_EQ(load_error(comment).rfind(comment + ":1: byte 0xff is not UTF-8", 0), 0u);
  // Overlong encodings and surrogates are not UTF-8 either; real multi-byte text is.
  EXPECT_NE(load_error(write("overlong.yaml", "name: \xc0\xaf\n")).find("byte 0xc0"),
            std::string::npos);
  EXPECT_NE(load_error(write("surrogate.yaml", "name: \xed\xa0\x80\n")).find("byte 0xed"),
            std::string::npos);
  EXPECT_EQ(
      load_scenario(write("utf8.yaml", "name: caf\xc3\xa9-\xe2\x9c\x88-\xf0\x9f\x9a\x81\n")).name,
      "caf\xc3\xa9-\xe2\x9c\x88-\xf0\x9f\x9a\x81");
}

TEST_F(ScenarioTest, OverridesMustBeUtf8) {
  const std::string file = source_path("scenarios/default.yaml");
  EXPECT_EQ(load_error(file, {"name=caf\xe9"}),
            "--set name=caf\\xe9: byte 0xe9 is not UTF-8; scenarios must be UTF-8 text (at byte "
            "9)");
}

TEST_F(ScenarioTest, ControlCharactersAndLoneCarriageReturns) {
  const std::string nul = write("nul.yaml", std::string("seed: 1\nname: a\0b\n", 18));
  EXPECT_EQ(load_error(nul).rfind(nul + ":2: control character 0x00", 0), 0u) << load_error(nul);
  const std::string cr = write("cr.yaml", "name: x\rseed: 2\r");
  EXPECT_EQ(load_error(cr).rfind(cr + ":1: a carriage return (\\r) without a line feed", 0), 0u)
      << load_error(cr);
  const Scenario crlf = load_scenario(write("crlf.yaml", "name: x\r\nseed: 2\r\n"));
  EXPECT_EQ(crlf.seed, 2u);
}

TEST_F(ScenarioTest, NestingIsCapped) {
  // Past yaml-cpp's own guard (2000 levels) and below it: the same message, with the line.
  const std::string deep = write("deep.yaml", "name: x\nplanner: {a: " + std::string(100000, '[') +
                                                  std::string(100000, ']') + "}\n");
  EXPECT_EQ(load_error(deep).rfind(deep + ":2: nested more than 32 levels deep (limit 32", 0), 0u)
      << load_error(deep).substr(0, 300);
  const std::string forty = write("forty.yaml", "name: x\nplanner:\n  a: " + std::string(40, '[') +
                                                    std::string(40, ']') + "\n");
  EXPECT_EQ(load_error(forty).rfind(forty + ":3: nested more than 32 levels deep", 0), 0u)
      << load_error(forty);
  std::string block = "name: x\nplanner:\n";
  for (int level = 1; level <= 40; ++level) {
    block += std::string(2 * level, ' ') + "k" + std::to_string(level) + ":\n";
  }
  const std::string indented = write("indented.yaml", block);
  EXPECT_NE(load_error(indented).find("nested more than 32 levels deep"), std::string::npos)
      << load_error(indented);
  EXPECT_EQ(load_error(source_path("scenarios/default.yaml"),
                       {"planner.a=" + std::string(40, '[') + std::string(40, ']')})
                .rfind("--set planner.a=", 0),
            0u);
}

// 12 levels of 10 aliases each, about 600 bytes: 10^12 nodes written out. Walking every alias
// path (as the nesting check once did) never ends; it must be refused from the written nodes.
using quadplan::testing::alias_bomb;

TEST_F(ScenarioTest, AliasesCannotExpandTheDocument) {
  const std::string text = alias_bomb(12);
  ASSERT_LT(text.size(), 700u);
  const std::string bomb = write("bomb.yaml", text);
  // Refused where the expansion passes the limit: a7 holds 10^7 written-out nodes.
  EXPECT_EQ(load_error(bomb).rfind(bomb + ":8: with its aliases (*name) written out", 0), 0u)
      << load_error(bomb);
  // The same anchors as a --set value (a flow map), or set where the file aliases a section.
  std::string flow = alias_bomb(12, "{a0: &a0 [x], ", ", ");
  flow.resize(flow.size() - 2);
  flow += '}';
  const std::string set = load_error(source_path("scenarios/default.yaml"), {"planner.x=" + flow});
  EXPECT_EQ(set.rfind("--set planner.x={a0: &a0 [x], ", 0), 0u) << set.substr(0, 200);
  EXPECT_NE(set.find(": with its aliases (*name) written out"), std::string::npos) << set;
  // 10^6 aliases of an empty map fit; a --set into the anchored map lands under every alias.
  const std::string hollow = write("hollow.yaml", alias_bomb(6, "a0: &a0 {}\n"));
  EXPECT_NE(load_error(hollow).find("a0: unknown key"), std::string::npos) << load_error(hollow);
  const std::string filled = load_error(hollow, {"a0.k=0123456789"});
  EXPECT_EQ(filled.rfind(hollow + ":", 0), 0u) << filled;
  EXPECT_NE(filled.find("(with the --set values in place)"), std::string::npos) << filled;
  // An alias inside its own anchor is a cycle: infinitely deep, refused as too deep.
  const std::string cycle = write("cycle.yaml", "name: x\nplanner: &p {kind: hover, a: [*p]}\n");
  EXPECT_NE(load_error(cycle).find(":2: nested more than 32 levels deep"), std::string::npos)
      << load_error(cycle);
  // Aliases in moderation are still YAML.
  const Scenario shared =
      load_scenario(write("shared.yaml", "name: x\nseed: &s 7\nepisodes: *s\n"));
  EXPECT_EQ(shared.episodes, 7);
}

TEST_F(ScenarioTest, IntegerFieldsTakeDigitsOnly) {
  for (const std::string written : {"5.0", "5e0", "1e9", "5.", "0x10"}) {
    for (const std::string field : {"episodes", "world.obstacles.count", "task.max_steps"}) {
      const std::string message =
          load_error(source_path("tests/data/tiny.yaml"), {field + "=" + written});
      EXPECT_EQ(message,
                "--set " + field + "=" + written + ": " + field + ": expected an integer, got '" +
                    written + "'" +
                    (written == "0x10" ? "" : " (digits only: no decimal point or exponent)"))
          << message;
    }
  }
  const std::string file = write("float.yaml", "name: x\nepisodes: 5.0\n");
  EXPECT_EQ(load_error(file).rfind(file + ":2: episodes: expected an integer, got '5.0'", 0), 0u)
      << load_error(file);
  EXPECT_EQ(load_scenario(source_path("tests/data/tiny.yaml"), {"episodes=+5"}).episodes, 5);
  EXPECT_NE(load_error(source_path("tests/data/tiny.yaml"), {"episodes=99999999999999999999"})
                .find("episodes: must be in [1, 1e9], got 99999999999999999999"),
            std::string::npos);
}

TEST_F(ScenarioTest, TaggedScalarsAreNotNumbers) {
  const std::string tiny = source_path("tests/data/tiny.yaml");
  EXPECT_EQ(load_error(tiny, {"seed=!!str 5"}),
            "--set seed=!!str 5: seed: expected a non-negative integer, got '5' (tagged !!str, so "
            "not a plain value)");
  EXPECT_EQ(
      load_error(tiny, {"episodes=!!str 5"})
          .rfind("--set episodes=!!str 5: episodes: expected an integer, got '5' (tagged !!str", 0),
      0u)
      << load_error(tiny, {"episodes=!!str 5"});
  EXPECT_NE(load_error(tiny, {"world.physics_rate=!!str 100"})
                .find("world.physics_rate: expected a number, got '100' (tagged !!str"),
            std::string::npos);
  const std::string file = write("tag.yaml", "name: x\nsensor:\n  rays: !!float 8\n");
  EXPECT_EQ(load_error(file).rfind(file + ":3: sensor.rays: expected an integer, got '8' (tagged "
                                          "!!float",
                                   0),
            0u)
      << load_error(file);
}

TEST(Overrides, OneDocumentPerValue) {
  const std::string tiny = source_path("tests/data/tiny.yaml");
  for (const std::string text : {"seed=1\n---\n2", "seed=1\n...\n---\n2", "seed=---\n1\n---\n"}) {
    const std::string message = load_error(tiny, {text});
    EXPECT_NE(message.find("YAML documents"), std::string::npos) << message;
    EXPECT_EQ(message.rfind("--set seed=", 0), 0u) << message;
  }
  EXPECT_EQ(load_scenario(tiny, {"seed=---\n3"}).seed, 3u);
}

TEST_F(ScenarioTest, NamesFitAFileName) {
  const std::string longest(206, 'n');
  EXPECT_EQ(load_scenario(write("n.yaml", "name: " + longest + "\n")).name, longest);
  const std::string file = write("long.yaml", "seed: 1\nname: " + std::string(300, 'n') + "\n");
  EXPECT_EQ(load_error(file).rfind(file + ":2: name: must be at most 206 bytes, got 300", 0), 0u)
      << load_error(file);
  const std::string stem = write(std::string(220, 's') + ".yaml", "seed: 1\n");
  EXPECT_NE(load_error(stem).find("name: must be at most 206 bytes, got 220"), std::string::npos)
      << load_error(stem);
}

TEST_F(ScenarioTest, FilesAreCapped) {
  const std::string big = write("big.yaml", "name: x\n" + std::string(1 << 20, '#') + "\n");
  EXPECT_EQ(load_error(big),
            big +
                ": the file is larger than 1 MiB; scenarios are small YAML files (the shipped "
                "ones are a few KiB)");
  EXPECT_EQ(load_error("/dev/zero"),
            "/dev/zero: cannot read it as a scenario (it is a device or socket, not a file)");
}

TEST_F(ScenarioTest, NameFromTheFileFollowsTheNameRules) {
  const std::string dots = write("..yaml", "seed: 1\n");
  EXPECT_EQ(load_error(dots), dots + ":1: name: must not be '.' or '..' (it names a folder)");
  const std::string latin1 = write("caf\xe9.yaml", "seed: 1\n");
  EXPECT_EQ(load_error(latin1), latin1 +
                                    ":1: name: must be UTF-8 text (it names a folder), got "
                                    "'caf\\xe9' (from the file name; set name:)");
  EXPECT_EQ(load_scenario(write("caf\xe9-2.yaml", "name: cafe\n")).name, "cafe");
}

TEST_F(ScenarioTest, DistanceMapIsCountedOnlyWhereBuilt) {
  // 5e8 voxels: fine for the occupancy tree alone, too many for a distance field.
  const std::string fine = write("fine.yaml", "world:\n  map_resolution: 0.02\n");
  EXPECT_EQ(load_scenario(fine).world.map_resolution, 0.02);
  const std::string map = write("map.yaml",
                                "world:\n  map_resolution: 0.02\n  map_distances: field\n"
                                "planner: {kind: uniform, clearance: spheres}\n");
  EXPECT_EQ(load_scenario(map).world.map_resolution, 0.02);
  // On demand, the distance map holds nothing per voxel of the box.
  const std::string on_demand = write("on_demand.yaml",
                                      "world:\n  map_resolution: 0.02\n"
                                      "planner: {kind: uniform, clearance: map}\n");
  EXPECT_EQ(load_scenario(on_demand).world.map_distances, MapDistances::kOnDemand);
}

TEST_F(ScenarioTest, EveryShippedScenarioIsWithinTheLimits) {
  for (const char* dir : {"scenarios", "tests/data"}) {
    for (const auto& entry : fs::directory_iterator(source_path(dir))) {
      if (entry.path().extension() != ".yaml") continue;
      EXPECT_EQ(load_error(entry.path().string()), "<loaded without error>") << entry.path();
    }
  }
}

TEST_F(ScenarioTest, EmptyFile) {
  const std::string file = write("empty.yaml", "");
  EXPECT_EQ(load_error(file).rfind(file + ":1: the file is empty", 0), 0u) << load_error(file);
  const std::string comments = write("comments.yaml", "# nothing here\n");
  EXPECT_EQ(load_error(comments).rfind(comments + ":1: the file is empty", 0), 0u);
}

TEST_F(ScenarioTest, TopLevelMustBeAMap) {
  const std::string list = write("list.yaml", "\n- 1\n- 2\n");
  EXPECT_EQ(load_error(list).rfind(list + ":2: expected a map of sections", 0), 0u)
      << load_error(list);
  const std::string scalar = write("scalar.yaml", "hello\n");
  EXPECT_EQ(load_error(scalar).rfind(scalar + ":1: expected a map of sections", 0), 0u)
      << load_error(scalar);
}

TEST_F(ScenarioTest, OneDocumentOnly) {
  const std::string file = write("two.yaml", "name: a\n---\nname: b\n");
  EXPECT_EQ(load_error(file).rfind(file + ":2: expected one YAML document, found 2", 0), 0u)
      << load_error(file);
}

// ---- the planner section --------------------------------------------------------------------

TEST_F(ScenarioTest, PlannerSectionIsLeftForTheRegistry) {
  const std::string file = write("planner.yaml", "name: p\nplanner:\n  kind: uniform\n  dept: 4\n");
  const Scenario s = load_scenario(file);  // the top level does not judge planner fields
  ASSERT_TRUE(s.planner.has_value());
  EXPECT_EQ(s.planner->path(), "planner");
  EXPECT_EQ(s.planner->string("kind", ""), "uniform");
  EXPECT_EQ(s.planner->positive_int("depth", 3), 3);
  try {
    s.planner->finish();
    FAIL() << "finish() accepted a misspelt planner key";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              file + ":4: planner.dept: unknown key, did you mean 'depth'? (known: kind, depth)");
  }
}

TEST_F(ScenarioTest, FrictionRangeSetsBothEnds) {
  const Scenario numbers =
      load_scenario(write("range.yaml", "vehicle:\n  friction: {min: 0.2, max: 0.6}\n"));
  EXPECT_EQ(numbers.vehicle.friction, Eigen::Vector3d::Constant(0.2));
  ASSERT_TRUE(numbers.vehicle.friction_max.has_value());
  EXPECT_EQ(*numbers.vehicle.friction_max, Eigen::Vector3d::Constant(0.6));

  const Scenario mixed = load_scenario(
      write("mixed.yaml", "vehicle:\n  friction:\n    min: [0.1, 0.2, 0]\n    max: 0.2\n"));
  EXPECT_EQ(mixed.vehicle.friction, Eigen::Vector3d(0.1, 0.2, 0.0));
  EXPECT_EQ(mixed.vehicle.friction_max, Eigen::Vector3d::Constant(0.2));  // min == max allowed

  const Scenario fixed =
      load_scenario(write("fixed.yaml", "vehicle: {friction: [0.1, 0.2, 0.3]}\n"));
  EXPECT_FALSE(fixed.vehicle.friction_max.has_value());

  // The resolved form keeps the range, so `scenario.yaml` of a run reloads to the same draw.
  const YAML::Node resolved = YAML::Load(resolved_yaml(mixed));
  EXPECT_EQ(resolved["vehicle"]["friction"]["min"][1].as<double>(), 0.2);
  EXPECT_EQ(resolved["vehicle"]["friction"]["max"][2].as<double>(), 0.2);
  EXPECT_TRUE(YAML::Load(resolved_yaml(fixed))["vehicle"]["friction"].IsSequence());
}

TEST_F(ScenarioTest, FrictionRangeFromTheCommandLine) {
  const Scenario s = load_scenario(source_path("tests/data/tiny.yaml"),
                                   {"vehicle.friction={min: 0.1, max: [0.5, 0.5, 0.2]}"});
  EXPECT_EQ(s.vehicle.friction, Eigen::Vector3d::Constant(0.1));
  EXPECT_EQ(s.vehicle.friction_max, Eigen::Vector3d(0.5, 0.5, 0.2));
  // Setting the ends one by one creates the map; the check blames the end that is out of order.
  EXPECT_EQ(load_error(source_path("tests/data/tiny.yaml"),
                       {"vehicle.friction.max=0.05", "vehicle.friction.min=0.1"}),
            "--set vehicle.friction.max=0.05: vehicle.friction.max: must be >= min on every axis; "
            "x: 0.05 < 0.1");
}

// ---- the compare section --------------------------------------------------------------------

TEST_F(ScenarioTest, CompareSectionsAreLeftForTheRegistry) {
  const std::string file = write("compare.yaml",
                                 "name: c\n"                          // 1
                                 "compare:\n"                         // 2
                                 "  - {label: still, kind: hover}\n"  // 3
                                 "  - label: deep\n"                  // 4
                                 "    kind: uniform\n"                // 5
                                 "    dept: 4\n");                    // 6
  const Scenario s = load_scenario(file);  // the loader reads labels only
  EXPECT_FALSE(s.planner.has_value());
  ASSERT_EQ(s.compare.size(), 2u);
  EXPECT_EQ(s.compare[0].path(), "compare.0");
  EXPECT_EQ(s.compare[1].string("label", ""), "deep");  // read again: still fine
  EXPECT_EQ(s.compare[1].string("kind", ""), "uniform");
  EXPECT_EQ(s.compare[1].positive_int("depth", 3), 3);
  EXPECT_EQ(s.locations.at("compare"), file + ":2");
  EXPECT_EQ(s.locations.at("compare.1"), file + ":4");
  try {
    s.compare[1].finish();
    FAIL() << "finish() accepted a misspelt planner key";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              file +
                  ":6: compare.1.dept: unknown key, did you mean 'depth'? (known: label, kind, "
                  "depth)");
  }
  const YAML::Node resolved = YAML::Load(resolved_yaml(s));
  ASSERT_TRUE(resolved["compare"].IsSequence());
  EXPECT_EQ(resolved["compare"][1]["dept"].as<int>(), 4);  // as given, for the registry to judge
}

TEST(Overrides, CompareEntriesCanBeSet) {
  const std::string file = source_path("tests/data/tiny.yaml");
  const Scenario s = load_scenario(
      file, {"compare=[{label: a, kind: hover}, {label: b, kind: uniform}]", "compare.1.depth=2"});
  ASSERT_EQ(s.compare.size(), 2u);
  EXPECT_EQ(s.compare[1].positive_int("depth", 3), 2);
  EXPECT_EQ(load_error(file, {"compare=[{label: a}, {label: a}]"}),
            "--set compare=[{label: a}, {label: a}]: compare.1.label: duplicate label 'a' (first "
            "given at compare.0.label)");
}

// ---- --set overrides ------------------------------------------------------------------------

TEST(Overrides, ValuesReplaceTheFile) {
  const Scenario s = load_scenario(
      source_path("scenarios/default.yaml"),
      {"world.physics_rate=50", "task.decision_rate=10", "vehicle.goal=random",
       "vehicle.start=[1, 2, 3]", "planner={kind: hover}", "episodes=3", "episodes = 4",
       "world.obstacles.placed=[{center: [3, 3, 3]}]", "world.obstacles.placed.0.radius=0.5"});
  EXPECT_EQ(s.world.physics_rate, 50.0);
  EXPECT_EQ(s.task.decision_rate, 10.0);
  EXPECT_FALSE(s.vehicle.goal.has_value());
  EXPECT_EQ(s.vehicle.start, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(s.episodes, 4);  // the later one wins
  ASSERT_EQ(s.world.obstacles.placed.size(), 1u);
  EXPECT_EQ(s.world.obstacles.placed[0].radius, 0.5);
  ASSERT_TRUE(s.planner.has_value());
  EXPECT_EQ(s.planner->string("kind", ""), "hover");
  EXPECT_FALSE(s.planner->has("depth"));
  EXPECT_EQ(s.locations.at("world.obstacles.placed"),
            "--set world.obstacles.placed=[{center: [3, 3, 3]}]");
}

TEST(Overrides, CreateMissingSections) {
  const Scenario s = load_scenario(source_path("tests/data/tiny.yaml"),
                                   {"sensor.rays=8", "world.bounds.max=[10, 10, 20]"});
  EXPECT_EQ(s.sensor.rays, 8);
  EXPECT_EQ(s.world.bounds.max, Eigen::Vector3d(10, 10, 20));
}

TEST(Overrides, BadValueNamesTheOverride) {
  const std::string file = source_path("scenarios/default.yaml");
  EXPECT_EQ(load_error(file, {"world.physics_rate=-5"}),
            "--set world.physics_rate=-5: world.physics_rate: must be > 0, got -5");
  EXPECT_EQ(load_error(file, {"sensor.rays=many"}),
            "--set sensor.rays=many: sensor.rays: expected an integer, got 'many'");
  EXPECT_EQ(load_error(file, {"world={physics_rate: -1}"}),
            "--set world={physics_rate: -1}: world.physics_rate: must be > 0, got -1");
  EXPECT_EQ(load_error(file, {"vehicle.start.2=50"})
                .rfind("--set vehicle.start.2=50: vehicle.start: must lie inside world.bounds", 0),
            0u);
  EXPECT_EQ(load_error(file, {"task.decision_rate=3"})
                .rfind("--set task.decision_rate=3: task.decision_rate: world.physics_rate / "
                       "task.decision_rate must be a whole number",
                       0),
            0u);
  EXPECT_EQ(
      load_error(file, {"vehicle.frction=0.1"})
          .rfind(
              "--set vehicle.frction=0.1: vehicle.frction: unknown key, did you mean 'friction'?",
              0),
      0u);
  EXPECT_EQ(
      load_error(file, {"compare=true"})
          .rfind("--set compare=true: compare: expected a non-empty list of planner sections", 0),
      0u);
}

TEST(Overrides, PlannerFieldsKeepTheOverrideLocation) {
  const Scenario s = load_scenario(source_path("scenarios/default.yaml"), {"planner.depth=-1"});
  ASSERT_TRUE(s.planner.has_value());
  try {
    s.planner->positive_int("depth", 3);
    FAIL() << "depth -1 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--set planner.depth=-1: planner.depth: must be > 0, got -1");
  }
}

TEST(Overrides, BadSyntaxNamesTheOverride) {
  const std::string file = source_path("scenarios/default.yaml");
  const struct {
    const char* text;
    const char* reason;
  } cases[] = {
      {"episodes", "expected key.path=value"},
      {"=5", "empty key"},
      {"world..physics_rate=1", "empty segment in key 'world..physics_rate'"},
      {".seed=1", "empty segment"},
      {"seed.x=1", "seed is a single value ('1'), so it has no key 'x'"},
      {"vehicle.start.x=1", "vehicle.start is a list; index it with a number, not 'x'"},
      {"vehicle.start.5=1", "vehicle.start: no item 5 (the list has 3)"},
      {"episodes=[1,", "cannot parse the value"},
  };
  for (const auto& c : cases) {
    const std::string message = load_error(file, {c.text});
    const std::string prefix = std::string("--set ") + c.text + ": ";
    EXPECT_EQ(message.substr(0, prefix.size()), prefix) << message;
    EXPECT_NE(message.find(c.reason), std::string::npos) << message;
  }
}

// ---- locations and error_at -----------------------------------------------------------------

TEST_F(ScenarioTest, LocationsPointAtTheFields) {
  const std::string file = write("loc.yaml",
                                 "name: loc\n"                               // 1
                                 "world:\n"                                  // 2
                                 "  bounds:\n"                               // 3
                                 "    min: [-5, -5, 0]\n"                    // 4
                                 "  obstacles:\n"                            // 5
                                 "    count: 4\n"                            // 6
                                 "    placed:\n"                             // 7
                                 "      - {center: [3, 3, 3], radius: 1}\n"  // 8
                                 "vehicle:\n"                                // 9
                                 "  goal: [4, -4, 4]\n");                    // 10
  const Scenario s = load_scenario(file);
  EXPECT_EQ(s.locations.at("world.bounds"), file + ":3");
  EXPECT_EQ(s.locations.at("world.obstacles.count"), file + ":6");
  EXPECT_EQ(s.locations.at("world.obstacles.placed"), file + ":7");
  EXPECT_EQ(s.locations.at("vehicle.start"), file + ":9");  // not given: its section
  EXPECT_EQ(s.locations.at("vehicle.goal"), file + ":10");
  EXPECT_EQ(s.locations.at("task.decision_rate"), file + ":1");  // no task section at all
  EXPECT_EQ(s.error_at("world.obstacles.count", "too many to place"),
            file + ":6: world.obstacles.count: too many to place");
  // A list item has a line of its own.
  EXPECT_EQ(s.error_at("world.obstacles.placed.0", "overlaps"),
            file + ":8: world.obstacles.placed.0: overlaps");
  EXPECT_EQ(s.error_at("nowhere.at_all", "odd"), file + ": nowhere.at_all: odd");
}

TEST(Locations, OverridesReplaceFileLines) {
  const Scenario s =
      load_scenario(source_path("scenarios/default.yaml"), {"world.obstacles.count=9"});
  EXPECT_EQ(s.locations.at("world.obstacles.count"), "--set world.obstacles.count=9");
  EXPECT_EQ(s.error_at("world.obstacles.count", "cannot place 9 spheres"),
            "--set world.obstacles.count=9: world.obstacles.count: cannot place 9 spheres");
  EXPECT_EQ(s.locations.at("vehicle.start"), source_path("scenarios/default.yaml") + ":18");
}

// ---- resolved YAML --------------------------------------------------------------------------

TEST_F(ScenarioTest, ResolvedYamlFillsDefaults) {
  const Scenario s = load_scenario(write("d.yaml", "{}\n"));
  const YAML::Node resolved = YAML::Load(resolved_yaml(s));
  EXPECT_EQ(resolved["name"].as<std::string>(), "d");
  EXPECT_EQ(resolved["world"]["physics_rate"].as<double>(), 100.0);
  EXPECT_EQ(resolved["world"]["bounds"]["max"][2].as<double>(), 10.0);
  EXPECT_EQ(resolved["world"]["obstacles"]["placement_tries"].as<int>(), 1000);
  EXPECT_EQ(resolved["vehicle"]["goal"].as<std::string>(), "random");
  EXPECT_EQ(resolved["task"]["max_steps"].as<int>(), 150);
  EXPECT_EQ(resolved["sensor"]["rays"].as<int>(), 26);
  EXPECT_FALSE(resolved["planner"].IsDefined());
}

TEST_F(ScenarioTest, ResolvedYamlRoundTrips) {
  std::vector<std::string> files = {
      source_path("scenarios/default.yaml"),
      source_path("scenarios/paper.yaml"),
      source_path("scenarios/moving.yaml"),
      source_path("tests/data/tiny.yaml"),
      write("rich.yaml",
            "name: 'odd: name'\n"
            "seed: 18446744073709551615\n"
            "world:\n"
            "  bounds: {min: [-3.25, -1e-3, 0.1], max: [3, 4, 5.7]}\n"
            "  physics_rate: 240\n"
            "  map_resolution: 0.1\n"
            "  obstacles:\n"
            "    count: 2\n"
            "    radius: 0.3\n"
            "    speed: [0.1, 0.7]\n"
            "    motion: random_walk\n"
            "    placed:\n"
            "      - {center: [1, 1, 1], radius: 0.3, motion: linear, velocity: [0.1, 0.2, 0.3]}\n"
            "      - {center: [-1, 1, 1], radius: 0.3, motion: linear, speed: 0.4}\n"
            "vehicle:\n"
            "  start: [0, 1, 3]\n"
            "  goal: [2.5, 3.5, 4.5]\n"
            "  friction: {min: [0.1, 0.2, 0.3], max: 0.7}\n"
            "task: {decision_rate: 3, safety_distance: 0}\n"
            "planner:\n"
            "  kind: greedy\n"
            "  clearance: map\n"
            "  nested: {a: [1, 2]}\n"
            "compare:\n"
            "  - {label: 'a: b', kind: hover}\n"
            "  - label: deep\n"
            "    kind: uniform\n"
            "    depth: 4\n"),
      write("fixed_friction.yaml", "vehicle: {friction: 0.7}\n")};
  for (const auto& file : files) {
    SCOPED_TRACE(file);
    const Scenario original = load_scenario(file);
    const std::string text = resolved_yaml(original);
    const Scenario reloaded = load_scenario(write("resolved.yaml", text));
    expect_same(original, reloaded);
    EXPECT_EQ(resolved_yaml(reloaded), text);
  }
}

// ---- ConfigNode on its own ------------------------------------------------------------------

TEST(ConfigNode, ScalarsAndBooleans) {
  const ConfigNode root = ConfigNode::root(
      YAML::Load("a: yes\nb: 'true'\nc: maybe\nd: -3\ne: 1.5\nf: [1, 2]\n"), "c.yaml");
  EXPECT_TRUE(root.boolean("a", false));
  EXPECT_TRUE(root.boolean("missing", true));
  EXPECT_THROW(root.boolean("b", false), InputError);  // quoted: a string
  EXPECT_THROW(root.boolean("c", false), InputError);
  EXPECT_EQ(root.child("d").as_int(), -3);
  EXPECT_EQ(root.non_negative_int("missing_int", 7), 7);
  EXPECT_EQ(root.child("e").as_range().lo, 1.5);
  EXPECT_EQ(root.child("f").as_range().hi, 2.0);
  try {
    root.non_negative_int("d", 0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "c.yaml:4: d: must be >= 0, got -3");
  }
  try {
    root.child("f").element(2);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "c.yaml:6: f: has no item 2 (it has 2)");
  }
  try {
    root.child("absent");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "c.yaml:1: absent: required key is missing");
  }
  root.finish();  // every key was read
}

TEST(ConfigNode, OverrideLocations) {
  const ConfigNode root =
      ConfigNode::root(YAML::Load("a:\n  b: 1\n  c: 2\n"), "o.yaml", {{"a.b", "--set a.b=1"}});
  const ConfigNode a = root.child("a");
  EXPECT_EQ(a.child("b").location(), "--set a.b=1");
  EXPECT_EQ(a.child("c").location(), "o.yaml:3");
  EXPECT_EQ(root.location(), "o.yaml:1");
  EXPECT_EQ(a.child("b").describe(), "'1'");
  EXPECT_EQ(a.describe(), "a map");
}

}  // namespace
}  // namespace quadplan
