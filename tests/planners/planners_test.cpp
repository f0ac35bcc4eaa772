#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <functional>

#include "planners/registry.hpp"

namespace quadplan {
namespace {

ConfigNode section(const std::string& yaml) {
  return ConfigNode::root(YAML::Load(yaml), "test.yaml");
}

// At 2 Hz a depth-3 search sees 1.5 s ahead, longer than the vehicle needs to stop from its
// cruising speed (about 1.3 s from 2 m/s at beta = 1 m/s^2); at 5 Hz it sees only 0.6 s.
Scenario straight_line() {
  Scenario s;
  s.vehicle.start = {-6, 0, 5};
  s.vehicle.goal = Eigen::Vector3d(6, 0, 5);
  s.task.decision_rate = 2;
  s.task.max_steps = 60;
  return s;
}

// Flies one episode with `planner`; returns the outcome and the actions taken.
std::pair<Outcome, std::vector<int>> fly(const Scenario& scenario, Planner& planner) {
  Environment env(scenario);
  env.set_clearance_source(planner.clearance_source());
  planner.reset(1);
  const Observation* obs = &env.reset(1);
  std::vector<int> actions;
  for (;;) {
    const int a = planner.decide(*obs);
    EXPECT_GE(a, 0);
    EXPECT_LT(a, kActionCount);
    actions.push_back(a);
    const StepResult r = env.step(a);
    obs = &env.observation();
    if (r.terminated || r.truncated) return {r.outcome, actions};
  }
}

// The conformance suite: one line per registered planner in the lists at the bottom.
std::string name_of(const ::testing::TestParamInfo<std::string>& info) {
  std::string name;
  for (char c : info.param) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return name;
}

class EveryPlanner : public ::testing::TestWithParam<std::string> {};
class GoalSeekingPlanner : public ::testing::TestWithParam<std::string> {};
class AvoidingPlanner : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryPlanner, SameSeedSameActions) {
  Scenario s = straight_line();
  s.world.obstacles.count = 10;
  s.world.obstacles.motion = MotionKind::kRandomWalk;
  s.world.obstacles.speed = {0.2, 0.8};
  auto a = make_planner(section(GetParam()));
  auto b = make_planner(section(GetParam()));
  EXPECT_EQ(fly(s, *a).second, fly(s, *b).second);
}

TEST_P(GoalSeekingPlanner, ReachesTheGoalInFreeSpace) {
  auto planner = make_planner(section(GetParam()));
  EXPECT_EQ(fly(straight_line(), *planner).first, Outcome::kReached);
}

TEST_P(AvoidingPlanner, AvoidsAnObstacleOnTheStraightLine) {
  Scenario s = straight_line();
  s.world.obstacles.placed.push_back({Eigen::Vector3d(0, 0, 5), 1.5, StaticMotion{}});
  auto planner = make_planner(section(GetParam()));
  EXPECT_EQ(fly(s, *planner).first, Outcome::kReached);
}

TEST_P(AvoidingPlanner, AvoidsAMovingObstacleCrossingThePath) {
  Scenario s = straight_line();
  // Crosses the line x = 0 at about the time the vehicle would be there.
  LinearMotion crossing;
  crossing.velocity = Eigen::Vector3d(0, 1.0, 0);
  s.world.obstacles.placed.push_back({Eigen::Vector3d(0, -5, 5), 1.0, crossing});
  auto planner = make_planner(section(GetParam()));
  EXPECT_EQ(fly(s, *planner).first, Outcome::kReached);
}

// The tree searches, one line each; the conformance tests below run over all of them.
#define QUADPLAN_TREE_PLANNERS                                                        \
  "{kind: uniform, depth: 3}", "{kind: uniform, depth: 3, clearance: map}",           \
      "{kind: opd, budget: 2100}", "{kind: opd, budget: 2100, clearance: map}",       \
      "{kind: opd, budget: 2100, reuse_subtree: true}", "{kind: mcts, budget: 2100}", \
      "{kind: robust, budget: 2100}", "{kind: robust, budget: 2100, mode: nominal}"

// Every kind of the registry with its defaults (the learned ones need the module: tested in
// tests/planners/learning; python's objects fly only from Python: tests/python), and the tree
// searches' variants.
std::vector<std::string> every_registered_planner() {
  std::vector<std::string> sections;
  for (const PlannerKind& row : planner_registry()) {
    if (row.kind == "plugin") {
      sections.push_back("{kind: plugin, library: " QUADPLAN_PLUGIN_HOVER "}");
    } else if (row.kind == "process") {
      sections.push_back("{kind: process, command: [" QUADPLAN_PROCESS_HOVER "]}");
    } else if (!row.needs_learning_module && row.kind != "python") {
      sections.push_back("{kind: " + row.kind + "}");
    }
  }
  for (const char* variant : {QUADPLAN_TREE_PLANNERS}) sections.push_back(variant);
  return sections;
}

INSTANTIATE_TEST_SUITE_P(Registered, EveryPlanner, ::testing::ValuesIn(every_registered_planner()),
                         name_of);
INSTANTIATE_TEST_SUITE_P(Registered, GoalSeekingPlanner,
                         ::testing::Values("{kind: greedy}", QUADPLAN_TREE_PLANNERS), name_of);
// Greedy looks one step ahead, too short to steer round anything at speed: not listed.
INSTANTIATE_TEST_SUITE_P(Registered, AvoidingPlanner, ::testing::Values(QUADPLAN_TREE_PLANNERS),
                         name_of);

class BudgetedPlanner : public ::testing::TestWithParam<std::string> {};

// Budgets count planning-model steps; every decision stays within its budget of 700.
TEST_P(BudgetedPlanner, RespectsTheBudget) {
  Scenario s = straight_line();
  s.world.obstacles.count = 8;
  auto planner = make_planner(section(GetParam()));
  Environment env(s);
  env.set_clearance_source(planner->clearance_source());
  planner->reset(1);
  const Observation* obs = &env.reset(1);
  for (int k = 0; k < 10; ++k) {
    const int a = planner->decide(*obs);
    EXPECT_LE(planner->model_steps(), 700);
    // Far from the goal it uses most of it (near it, OPD may stop early: a path that reaches
    // the goal, known exactly, beats every bound left).
    if (k == 0) {
      EXPECT_GE(planner->model_steps(), 600);
    }
    if (env.step(a).terminated) break;
    obs = &env.observation();
  }
}

INSTANTIATE_TEST_SUITE_P(Registered, BudgetedPlanner,
                         ::testing::Values("{kind: opd, budget: 700}", "{kind: mcts, budget: 700}",
                                           "{kind: robust, budget: 700}"),
                         name_of);

// The wall-clock deadline cuts a budget that would take seconds (70 M steps) to a few ms.
TEST(Opd, DeadlineStopsTheSearchEarly) {
  auto planner = make_planner(section("{kind: opd, budget: 70000000, deadline_ms: 2}"));
  Environment env(straight_line());
  const int action = planner->decide(env.reset(1));
  EXPECT_GE(action, 0);
  EXPECT_GT(planner->model_steps(), 0);
  EXPECT_LT(planner->model_steps(), 70000000);
}

TEST(Mcts, DeadlineStopsTheSearchEarly) {
  auto planner = make_planner(section("{kind: mcts, budget: 70000000, deadline_ms: 2}"));
  Environment env(straight_line());
  planner->decide(env.reset(1));
  EXPECT_GT(planner->model_steps(), 0);
  EXPECT_LT(planner->model_steps(), 70000000);
}

TEST(Hover, NeverMoves) {
  auto planner = make_planner(section("{kind: hover}"));
  EXPECT_EQ(fly(straight_line(), *planner).first, Outcome::kTimeLimit);
}

TEST(Uniform, CountsEveryModelStep) {
  auto planner = make_planner(section("{kind: uniform, depth: 3}"));
  Environment env(straight_line());
  planner->decide(env.reset(1));
  EXPECT_EQ(planner->model_steps(), 7 + 49 + 343);
}

TEST(Registry, ListsTheKinds) {
  const auto kinds = planner_kinds();
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "uniform"), kinds.end());
}

// Each kind writes every parameter it declares, and what it writes reads back as the same
// section: the run folder's scenario.yaml repeats the run. The learned kinds too: resolving
// their sections needs neither the learning module nor the model file.
TEST(Registry, EveryDeclaredParameterIsResolvedAndReadsBack) {
  for (const PlannerKind& row : planner_registry()) {
    SCOPED_TRACE(row.kind);
    EXPECT_FALSE(row.doc.empty());
    const std::string model = row.needs_learning_module ? ", model: m.pt"
                              : row.kind == "plugin"    ? ", library: p.so"
                              : row.kind == "process"   ? ", command: [p]"
                                                        : "";
    const YAML::Node resolved =
        resolved_planner_section(section("{kind: " + row.kind + model + "}"));
    EXPECT_EQ(resolved["kind"].as<std::string>(), row.kind);
    const std::vector<FieldDoc> parameters = row.parameters();
    EXPECT_EQ(resolved.size(), parameters.size() + 1);
    for (const FieldDoc& p : parameters) {
      EXPECT_TRUE(resolved[p.name]) << p.name;
      EXPECT_FALSE(p.doc.empty()) << p.name;
    }
    const YAML::Node again = resolved_planner_section(
        ConfigNode::root(YAML::Load(YAML::Dump(resolved)), "resolved.yaml"));
    EXPECT_EQ(YAML::Dump(again), YAML::Dump(resolved));
  }
}

// Each (section, part of the message): `read` throws an InputError with that message.
void expect_messages(const std::vector<std::pair<std::string, std::string>>& cases,
                     const std::function<void(const ConfigNode&)>& read) {
  for (const auto& [text, expected] : cases) {
    try {
      read(section(text));
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
          << text << ": " << e.what();
    }
  }
}

TEST(Registry, ParametersOutsideTheirRangeNameTheFieldAndTheRange) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{kind: opd, budget: 3}", "test.yaml:1: budget: must be in [7, 1e8] model steps, got 3"},
      {"{kind: opd, gamma: 1}", "gamma: must be in (0, 1), got 1"},
      {"{kind: uniform, depth: 9}", "depth: must be in [1, 8] decisions, got 9"},
      {"{kind: uniform, depth: 2.5}", "depth: expected an integer, got '2.5'"},
      {"{kind: mcts, rollout: sideways}", "rollout: must be one of random, hover; got 'sideways'"},
      {"{kind: robust, theta_min: [0.1, -1, 0.1]}", "theta_min.1: must be >= 0, got -1"},
      {"{kind: robust, theta_max: 101}", "theta_max: must be in [0, 100] 1/s, got 101"},
      {"{kind: robust, theta_min: 0.6}", "theta_min: must be <= theta_max on every axis"},
      {"{kind: robust, theta_min: 0.6, theta_max: 0.5}", "theta_max: must be >= theta_min"},
      {"{kind: robust, friction: true}", "friction: unknown key"},
  };
  expect_messages(cases, [](const ConfigNode& s) { make_planner(s); });
}

// The learned kinds' parameters are checked without the learning module (which this binary has
// not): resolved_planner_section reads them as make_planner does before it loads the module.
TEST(Registry, LearnedParametersAreCheckedWithoutTheModule) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{kind: hybrid, model: m.pt, depth: 5}", "depth: must be in [1, 4] decisions, got 5"},
      {"{kind: hybrid, model: m.pt, gamma: 1}", "gamma: must be in [0, 1), got 1"},
      {"{kind: hybrid, model: m.pt, clearance: octree}", "clearance: must be one of spheres, map"},
      {"{kind: hybrid, depth: 2}", "test.yaml:1: missing field `model`"},
      {"{kind: dqn, model: m.pt, depth: 2}", "test.yaml:1: depth: unknown key"},
      {"{kind: ppo, model: [1]}", "model: expected a string"},
  };
  expect_messages(cases, [](const ConfigNode& s) { resolved_planner_section(s); });
  const YAML::Node hybrid = resolved_planner_section(section("{kind: hybrid, model: m.pt}"));
  EXPECT_EQ(hybrid["depth"].as<std::string>(), "2");
  EXPECT_EQ(hybrid["gamma"].as<std::string>(), "0");
  EXPECT_EQ(hybrid["model"].as<std::string>(), std::filesystem::absolute("m.pt").string());
}

TEST(Registry, LearnedKindWithoutModuleNamesTheSection) {
  try {
    make_planner(section("kind: dqn\nmodel: m.pt\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("learning module"), std::string::npos) << e.what();
  }
}

TEST(Registry, RejectsUnknownKind) {
  try {
    make_planner(section("kind: astar\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml:1: kind:"), std::string::npos) << e.what();
  }
}

TEST(Registry, RejectsUnknownField) {
  try {
    make_planner(section("kind: uniform\ndepht: 4\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml:2: depht:"), std::string::npos) << e.what();
  }
}

TEST(Registry, RejectsBadTreeValues) {
  EXPECT_THROW(make_planner(section("{kind: opd, budget: 3}")), InputError);
  EXPECT_THROW(make_planner(section("{kind: opd, gamma: 1.0}")), InputError);
  EXPECT_THROW(make_planner(section("{kind: opd, reuse_subtree: maybe}")), InputError);
  EXPECT_THROW(make_planner(section("{kind: mcts, rollout: greedy}")), InputError);
  EXPECT_THROW(make_planner(section("{kind: mcts, exploration: -1}")), InputError);
  EXPECT_THROW(make_planner(section("{kind: robust, theta_min: 0.5, theta_max: 0.1}")), InputError);
  EXPECT_THROW(make_planner(section("{kind: robust, mode: optimistic}")), InputError);
  EXPECT_THROW(make_planner(section("{kind: robust, delta: 1.5}")), InputError);
  EXPECT_THROW(make_planner(section("{kind: uniform, friction: known}")), InputError);
}

TEST(Registry, RejectsBadValues) {
  EXPECT_THROW(make_planner(section("{kind: uniform, depth: 0}")), InputError);
  EXPECT_THROW(make_planner(section("{kind: uniform, depth: 12}")), InputError);
  EXPECT_THROW(make_planner(section("{kind: uniform, gamma: 1.5}")), InputError);
  EXPECT_THROW(make_planner(section("{kind: uniform, clearance: octree}")), InputError);
  EXPECT_THROW(make_planner(section("[1, 2]")), InputError);
}

}  // namespace
}  // namespace quadplan
