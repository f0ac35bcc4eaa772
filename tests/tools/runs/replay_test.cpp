// A run folder's scenario.yaml holds every planner parameter at its value, and running it
// repeats the run trajectory for trajectory, for every planner kind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/tools/run_quadplan.hpp"

namespace {
namespace fs = std::filesystem;
using quadplan::testing::quadplan;
using quadplan::testing::text_of;

const std::string kSource = QUADPLAN_SOURCE_DIR;

std::vector<std::string> hashes(const fs::path& run) {
  std::ifstream lines(run / "episodes.jsonl");
  std::vector<std::string> found;
  for (std::string line; std::getline(lines, line);) {
    found.push_back(nlohmann::json::parse(line)["trajectory_hash"]);
  }
  return found;
}

using Replay = quadplan::testing::TempDirTest;

TEST_F(Replay, TheRunFoldersScenarioRepeatsTheRunForEveryPlannerKind) {
  struct Case {
    std::string section;                // as typed
    std::vector<std::string> resolved;  // lines the written planner section must hold
  };
  const std::string models = kSource + "/scenarios/models/";
  const std::vector<Case> cases = {
      {"{kind: hover}", {"kind: hover"}},
      {"{kind: greedy}", {"kind: greedy", "clearance: spheres", "friction: nominal"}},
      {"{kind: uniform, depth: 2}", {"depth: 2", "gamma: 0.9", "clearance: spheres"}},
      {"{kind: opd, budget: 200}",
       {"budget: 200", "gamma: 0.9", "deadline_ms: 0", "reuse_subtree: false",
        "friction: nominal"}},
      {"{kind: mcts, budget: 200}",
       {"budget: 200", "exploration: 0.3", "rollout: random", "rollout_horizon: 10"}},
      {"{kind: robust, budget: 200}",
       {"theta_min: [0.1, 0.1, 0.1]", "lambda: 1e-06", "delta: 0.9", "mode: robust"}},
      {"{kind: dqn, model: " + models + "dqn-mlp.pt}", {"model: " + models + "dqn-mlp.pt"}},
      {"{kind: ppo, model: " + models + "ppo-cnn.pt}", {"model: " + models + "ppo-cnn.pt"}},
      {"{kind: hybrid, depth: 1, model: " + models + "dqn-mlp.pt}",
       {"model: " + models + "dqn-mlp.pt", "depth: 1", "gamma: 0", "clearance: spheres",
        "friction: nominal"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.section);
    const fs::path first = dir_ / "first";
    const fs::path again = dir_ / "again";
    auto r = quadplan("run " + kSource + "/scenarios/default.yaml --quiet --episodes 2 --out " +
                      first.string() + " --force --set 'planner=" + c.section + "'");
    ASSERT_EQ(r.status, 0) << r.out;
    const std::string written = text_of(first / "scenario.yaml");
    for (const std::string& line : c.resolved) {
      EXPECT_NE(written.find("  " + line + "\n"), std::string::npos) << line << "\n" << written;
    }
    r = quadplan("run " + (first / "scenario.yaml").string() + " --quiet --out " + again.string() +
                 " --force");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(hashes(again), hashes(first));
    EXPECT_EQ(hashes(first).size(), 2u);
    // Written again from what it read: the same file.
    EXPECT_EQ(text_of(again / "scenario.yaml"), written);
  }
}

TEST_F(Replay, AParameterAPlannerDoesNotDeclareIsAnError) {
  const auto r = quadplan("validate " + kSource +
                          "/tests/data/tiny.yaml --set 'planner={kind: robust, friction: true}'");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("planner.friction: unknown key"), std::string::npos) << r.out;
  const auto learned = quadplan(
      "validate " + kSource + "/tests/data/tiny.yaml --set 'planner={kind: dqn, model: " + kSource +
      "/scenarios/models/dqn-mlp.pt, depth: 2}'");
  EXPECT_EQ(learned.status, 2) << learned.out;
  EXPECT_NE(learned.out.find("planner.depth: unknown key"), std::string::npos) << learned.out;
}

// scenarios/README.md's field and planner tables are `quadplan schema --markdown`, as committed.
TEST(Schema, TheReferenceTablesAreTheDeclarations) {
  const std::string readme = text_of(kSource + "/scenarios/README.md");
  for (const std::string part : {"fields", "planners", "stress"}) {
    SCOPED_TRACE(part);
    const std::string command = "quadplan schema --markdown --part " + part;
    const std::string begin = "<!-- BEGIN " + command + " -->\n";
    const std::string end = "<!-- END " + command + " -->";
    const auto from = readme.find(begin);
    const auto to = readme.find(end);
    ASSERT_NE(from, std::string::npos);
    ASSERT_NE(to, std::string::npos);
    const std::string committed = readme.substr(from + begin.size(), to - from - begin.size());
    const auto r = quadplan::testing::run_command(std::string(QUADPLAN_BINARY) +
                                                  " schema --markdown --part " + part);
    ASSERT_EQ(r.status, 0);
    EXPECT_EQ(r.out, committed) << "regenerate the block in scenarios/README.md with `" << command
                                << "`";
  }
}

}  // namespace
