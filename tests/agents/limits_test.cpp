// The limits on what a planner may cost (agents/scenario_limits.hpp): its search trees' memory and
// an episode's planning-model steps, refused at the parameter's line before anything runs; the
// declared costs bound what the planners do; every shipped scenario stays inside them.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>

#include "agents/scenario.hpp"
#include "agents/scenario_limits.hpp"
#include "planners/mcts_tree.hpp"
#include "planners/opd_tree.hpp"
#include "planners/registry.hpp"
#include "tests/tools/run_quadplan.hpp"

namespace quadplan {
namespace {

namespace fs = std::filesystem;
using testing::quadplan;
using testing::TempDirTest;

// tests/data/tiny.yaml with `max_steps` decisions and the planner lines given (from line 6).
std::string scenario_text(const std::string& planner_lines, int max_steps = 20) {
  return "name: limits\n"
         "episodes: 2\n"
         "vehicle: {start: [-5, -5, 2], goal: [5, 5, 5]}\n"
         "task: {max_steps: " +
         std::to_string(max_steps) +
         "}\n"
         "world: {obstacles: {count: 3, radius: [0.5, 1.0]}}\n" +
         planner_lines;
}

class PlannerLimits : public TempDirTest {
 protected:
  // The message of the first planner section that does not fit, or "" when all do.
  std::string refusal(const std::string& text, int threads = 1) {
    try {
      const Scenario s = load_scenario(write("s.yaml", text));
      check_planner_cost(s.planner, s, threads);
      for (const ConfigNode& section : s.compare) check_planner_cost(section, s, threads);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  std::string file() const { return (dir_ / "s.yaml").string(); }
};

TEST_F(PlannerLimits, OpdBudgetBeyondTheTreeMemoryIsRefusedAtItsLine) {
  // 1e8 + 1 nodes of 112 bytes: 10.4 GiB, which one decision used to allocate (std::bad_alloc).
  const std::string message = refusal(scenario_text("planner: {kind: opd, budget: 100000000}\n"));
  EXPECT_EQ(message.rfind(file() + ":6: planner.budget: its search tree may hold 1e8 nodes of " +
                              std::to_string(sizeof(OpdTree<PlanningModel>::Node)) + " bytes",
                          0),
            0u)
      << message;
  EXPECT_NE(message.find("more than the limit of 1 GiB; lower planner.budget"), std::string::npos)
      << message;
  EXPECT_EQ(refusal(scenario_text("planner: {kind: opd, budget: 5000000}\n")), "");
}

TEST_F(PlannerLimits, EveryTreePlannerIsBoundedInACompareList) {
  const std::string message =
      refusal(scenario_text("compare:\n"
                            "  - {label: small, kind: opd, budget: 7000}\n"
                            "  - {label: big, kind: mcts, budget: 40000000}\n"));
  EXPECT_EQ(message.rfind(file() + ":8: compare.1.budget: its search tree may hold", 0), 0u)
      << message;
  EXPECT_NE(refusal(scenario_text("planner: {kind: robust, budget: 9000000}\n")), "");
  // Robust's box tree holds interval states, larger than nominal's point states.
  EXPECT_GT(
      planner_cost(ConfigNode::root(YAML::Load("{kind: robust}"), "r")).node_bytes,
      planner_cost(ConfigNode::root(YAML::Load("{kind: robust, mode: nominal}"), "r")).node_bytes);
}

// Reuse keeps up to a fresh tree's nodes besides the search's, and a spare vector for the copy.
TEST_F(PlannerLimits, SubtreeReuseCountsItsKeptTree) {
  EXPECT_EQ(refusal(scenario_text("planner: {kind: opd, budget: 3000000}\n")), "");
  const std::string message =
      refusal(scenario_text("planner: {kind: opd, budget: 3000000, reuse_subtree: true}\n"));
  EXPECT_NE(message.find("planner.budget: its search tree may hold 1.2e7 nodes"), std::string::npos)
      << message;
}

// Episodes fly in parallel, each worker with its own planner: the limit is for all their trees.
TEST_F(PlannerLimits, WorkerThreadsShareTheTreeMemory) {
  const std::string text = scenario_text("planner: {kind: opd, budget: 1000000}\n");
  EXPECT_EQ(refusal(text, 1), "");
  const std::string message = refusal(text, 16);
  EXPECT_NE(message.find(":6: planner.budget: 16 worker threads (--threads), a search tree each, "
                         "may hold 1.6e7 nodes"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("lower planner.budget or --threads"), std::string::npos) << message;
  // The shipped budgets fit even the most threads `run` takes.
  EXPECT_EQ(refusal(scenario_text("planner: {kind: opd, budget: 21000}\n"), 256), "");
}

TEST_F(PlannerLimits, EpisodeModelStepsAreBounded) {
  // Depth 8: 6725600 model steps a decision (~0.7 s), so 1e5 decisions would take ~20 hours.
  const std::string message =
      refusal(scenario_text("planner: {kind: uniform, depth: 8}\n", 100000));
  EXPECT_EQ(message, file() +
                         ":6: planner.depth: an episode would take up to 6.73e11 planning-model "
                         "steps (task.max_steps 100000 decisions * 6725600 steps a decision, from "
                         "its depth; limit 1e9); lower task.max_steps or planner.depth");
  EXPECT_EQ(refusal(scenario_text("planner: {kind: uniform, depth: 8}\n", 100)), "");
  EXPECT_NE(refusal(scenario_text("planner: {kind: opd, budget: 100000}\n", 100000)), "");
  // The default planner (uniform, depth 3) fits the longest episodes.
  EXPECT_EQ(refusal(scenario_text("", 100000)), "");
}

// validate refuses it too, with the one line and exit status 2.
TEST_F(PlannerLimits, ValidateRefusesATreeBeyondTheLimit) {
  const std::string path =
      write("big.yaml", scenario_text("planner: {kind: opd, budget: 100000000}\n"));
  const auto r = quadplan("validate " + path);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(r.out.rfind(path + ":6: planner.budget: its search tree may hold 1e8 nodes", 0), 0u)
      << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

// Every shipped scenario fits, learned kinds included (their costs need no learning module).
TEST(PlannerLimitsShipped, EveryShippedScenarioFits) {
  int checked = 0;
  for (const char* folder : {"scenarios", "tests/data"}) {
    for (const auto& entry : fs::directory_iterator(fs::path(QUADPLAN_SOURCE_DIR) / folder)) {
      if (entry.path().extension() != ".yaml") continue;
      const Scenario s = load_scenario(entry.path().string());
      EXPECT_NO_THROW(check_planner_cost(s.planner, s)) << entry.path();
      for (const ConfigNode& section : s.compare) {
        EXPECT_NO_THROW(check_planner_cost(section, s)) << entry.path() << " " << section.path();
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 10);
}

// ---- the declared costs bound what the planners do ------------------------------------------

Scenario cluttered_line() {
  Scenario s;
  s.vehicle.start = {-6, 0, 5};
  s.vehicle.goal = Eigen::Vector3d(6, 0, 5);
  s.task.decision_rate = 2;
  s.task.max_steps = 25;
  s.world.obstacles.count = 8;
  s.world.obstacles.motion = MotionKind::kLinear;
  s.world.obstacles.speed = {0.2, 0.8};
  return s;
}

class DeclaredCost : public ::testing::TestWithParam<std::string> {};

TEST_P(DeclaredCost, BoundsEveryDecisionsModelSteps) {
  const ConfigNode section = ConfigNode::root(YAML::Load(GetParam()), "test.yaml");
  const PlannerCost cost = planner_cost(section);
  const Scenario s = cluttered_line();
  std::unique_ptr<Planner> planner = make_planner(section, s);
  Environment env(s);
  env.set_clearance_source(planner->clearance_source());
  planner->reset(3);
  const Observation* obs = &env.reset(3);
  std::int64_t most = 0;
  for (;;) {
    const int action = planner->decide(*obs);
    most = std::max(most, planner->model_steps());
    const StepResult r = env.step(action);
    obs = &env.observation();
    if (r.terminated || r.truncated) break;
  }
  EXPECT_LE(most, cost.model_steps);
  EXPECT_GT(most, 0.5 * cost.model_steps);  // a bound, not a guess far above
}

INSTANTIATE_TEST_SUITE_P(Kinds, DeclaredCost,
                         ::testing::Values("{kind: greedy}", "{kind: uniform, depth: 1}",
                                           "{kind: uniform, depth: 3}", "{kind: opd, budget: 700}",
                                           "{kind: opd, budget: 2100, reuse_subtree: true}",
                                           "{kind: mcts, budget: 1500}",
                                           "{kind: robust, budget: 700}",
                                           "{kind: robust, budget: 700, mode: nominal}"),
                         [](const auto& info) { return std::to_string(info.index); });

TEST(DeclaredCost, TreeNodesAreTheNodeStructs) {
  const auto cost = [](const std::string& yaml) {
    return planner_cost(ConfigNode::root(YAML::Load(yaml), "test.yaml"));
  };
  EXPECT_EQ(cost("{kind: opd, budget: 700}").tree_nodes, 701);
  EXPECT_EQ(cost("{kind: opd, budget: 700}").node_bytes, sizeof(OpdTree<PlanningModel>::Node));
  EXPECT_EQ(cost("{kind: mcts, budget: 700}").node_bytes, sizeof(MctsTree<PlanningModel>::Node));
  EXPECT_EQ(cost("{kind: mcts, budget: 700}").tree_nodes, 701);
  EXPECT_EQ(cost("{kind: uniform, depth: 4}").model_steps, 7 + 49 + 343 + 2401);
  EXPECT_EQ(cost("{kind: uniform, depth: 4}").tree_bytes(), 0);
  EXPECT_EQ(cost("{kind: hover}").model_steps, 0);
  EXPECT_EQ(cost("{kind: hybrid, depth: 2, model: m.pt}").model_steps, 7 + 49);
  EXPECT_EQ(cost("{kind: dqn, model: m.pt}").model_steps, 0);
}

}  // namespace
}  // namespace quadplan
