// task.actions: continuous end to end: planners of the user's own command acceleration
// directions through run, render's replay and the run folder; the built-in planners, which
// command the 7 discrete actions, are refused naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/tools/run_quadplan.hpp"

namespace {
namespace fs = std::filesystem;

using quadplan::testing::quadplan;
using quadplan::testing::text_of;

const std::string kMoving = std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/moving.yaml";
const std::string kTestPlanner =
    std::string(QUADPLAN_SOURCE_DIR) + "/tests/planners/process_test_planner.py";
const std::string kProcessGreedy = std::string(QUADPLAN_SOURCE_DIR) + "/examples/process_greedy.py";

class Continuous : public quadplan::testing::TempDirTest {
 protected:
  // `quadplan run` of moving.yaml, short, with these actions and planner, into dir_/out.
  quadplan::testing::CommandResult run(const std::string& actions, const std::string& planner,
                                       const std::string& out, int episodes = 3) {
    return quadplan("run " + kMoving + " --quiet --episodes " + std::to_string(episodes) +
                    " --set task.max_steps=40 --set task.actions=" + actions +
                    " --set 'planner=" + planner + "' --out " + (dir_ / out).string());
  }
  // One episode's trajectory CSV: its header and rows of fields.
  std::vector<std::vector<std::string>> rows(const std::string& out, int episode = 0) {
    char name[64];
    std::snprintf(name, sizeof name, "trajectories/0000/episode-%07d.csv", episode);
    std::istringstream in(text_of(dir_ / out / name));
    std::vector<std::vector<std::string>> table;
    for (std::string line; std::getline(in, line);) {
      std::vector<std::string> fields;
      std::stringstream fs_(line);
      for (std::string f; std::getline(fs_, f, ',');) fields.push_back(f);
      if (!line.empty() && line.back() == ',') fields.emplace_back();
      table.push_back(fields);
    }
    return table;
  }
  std::vector<nlohmann::json> episodes(const std::string& out) {
    std::istringstream in(text_of(dir_ / out / "episodes.jsonl"));
    std::vector<nlohmann::json> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
    return lines;
  }
};

std::string test_planner(const std::string& params) {
  return "{kind: process, command: [python3, " + kTestPlanner + "], params: " + params + "}";
}

// A planner that commands each discrete action's own direction flies what the discrete run
// flies, state for state: the continuous path adds nothing of its own to the physics.
TEST_F(Continuous, TheActionsOwnDirectionsFlyTheDiscreteTrajectories) {
  ASSERT_EQ(run("discrete", test_planner("{cycle: true}"), "discrete").status, 0);
  const auto r = run("continuous", test_planner("{cycle: true}"), "continuous");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto d = rows("discrete"), c = rows("continuous");
  ASSERT_EQ(d.size(), c.size());
  ASSERT_GT(d.size(), 3u);
  EXPECT_EQ(d[0].back(), "clearance");
  EXPECT_EQ(c[0], (std::vector<std::string>{"step", "time", "x", "y", "z", "vx", "vy", "vz", "ax",
                                            "ay", "az", "reward", "clearance"}));
  const char* axes[] = {"hover", "+x", "-x", "+y", "-y", "+z", "-z"};
  for (std::size_t k = 1; k < d.size(); ++k) {
    SCOPED_TRACE("row " + std::to_string(k));
    EXPECT_EQ(std::vector<std::string>(d[k].begin(), d[k].begin() + 8),
              std::vector<std::string>(c[k].begin(), c[k].begin() + 8));  // the same states
    if (k + 1 == d.size()) continue;                                      // the final state
    EXPECT_EQ(d[k][8], axes[(k - 1) % 7]);
    EXPECT_EQ(d[k][9], c[k][11]);  // reward
  }
  EXPECT_EQ(c[2][8] + "," + c[2][9] + "," + c[2][10], "1,0,0");  // decision 1: +x
  // The hashes differ: a continuous trajectory's hash covers its directions.
  EXPECT_NE(episodes("discrete")[0]["trajectory_hash"],
            episodes("continuous")[0]["trajectory_hash"]);
}

// The greedy examples in both forms (plugin and process) fly the same continuous trajectories,
// and render's replay of the run folder's directions meets every recorded state (they are
// written exactly).
TEST_F(Continuous, PluginAndProcessGreedyAgreeAndTheRunFolderReplays) {
  const auto plugin =
      run("continuous", std::string("{kind: plugin, library: ") + QUADPLAN_PLUGIN_GREEDY + "}",
          "plugin", 4);
  ASSERT_EQ(plugin.status, 0) << plugin.out;
  const auto process = run(
      "continuous", "{kind: process, command: [python3, " + kProcessGreedy + "]}", "process", 4);
  ASSERT_EQ(process.status, 0) << process.out;
  const auto a = episodes("plugin"), b = episodes("process");
  ASSERT_EQ(a.size(), 4u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i]["trajectory_hash"], b[i]["trajectory_hash"]) << "episode " << i;
  }
  // Directions off the axes, of length at most 1: continuous commands, not the 7 actions.
  bool off_axis = false;
  const auto table = rows("plugin");
  for (std::size_t k = 1; k + 1 < table.size(); ++k) {
    const double ax = std::stod(table[k][8]), ay = std::stod(table[k][9]),
                 az = std::stod(table[k][10]);
    EXPECT_LE(std::sqrt(ax * ax + ay * ay + az * az), 1 + 1e-9);
    off_axis = off_axis || (ax != 0) + (ay != 0) + (az != 0) > 1;
  }
  EXPECT_TRUE(off_axis);
  const auto replay =
      quadplan("render --from " + (dir_ / "plugin").string() +
               " --episode 1 --frames physics --supersample 1 --width 48 --height 32 --out " +
               (dir_ / "frames.png").string());
  EXPECT_EQ(replay.status, 0) << replay.out;
}

TEST_F(Continuous, LongDirectionsAreShortenedAndANonFiniteOneIsAPlannerError) {
  ASSERT_EQ(run("continuous", test_planner("{direction: [3, 0, 4]}"), "long", 1).status, 0);
  const auto table = rows("long");
  EXPECT_EQ(table[1][8] + "," + table[1][9] + "," + table[1][10], "0.6,0,0.8");
  const auto r =
      run("continuous", std::string("{kind: plugin, library: ") + QUADPLAN_PLUGIN_FAILING + "}",
          "nan", 2);
  ASSERT_EQ(r.status, 0) << r.out;
  for (const nlohmann::json& e : episodes("nan")) {
    EXPECT_EQ(e["outcome"], "planner_error");
    EXPECT_EQ(e["steps"], 3);
    EXPECT_NE(e["planner_error"].get<std::string>().find("not finite (decision 3)"),
              std::string::npos)
        << e;
  }
  // A process that answers an action index where a direction is due: planner_error, saying so.
  ASSERT_EQ(run("continuous", test_planner("{direction: 2}"), "index", 1).status, 0);
  EXPECT_NE(episodes("index")[0]["planner_error"].get<std::string>().find(
                "not {\"action\": [ax, ay, az]}"),
            std::string::npos);
}

TEST_F(Continuous, DiscretePlannersAreRefusedNamingTheField) {
  auto r = run("continuous", "{kind: opd, budget: 70}", "opd");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("planner.kind: planner kind opd commands the 7 discrete actions only; "
                       "task.actions: continuous takes a plugin, process or Python planner"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "opd"));
  r = quadplan("run " + kMoving + " --quiet --set task.actions=continuous --set planner={} --out " +
               (dir_ / "default").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("planner kind uniform commands the 7 discrete actions only"),
            std::string::npos)
      << r.out;
  r = run("continuous", std::string("{kind: plugin, library: ") + QUADPLAN_PLUGIN_V1 + "}", "v1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("planner.library: task.actions is continuous, but the plugin speaks ABI "
                       "version 1, which has no decide_direction"),
            std::string::npos)
      << r.out;
  // An ABI version 1 plugin still flies discrete actions (+x: out of the box or into a sphere).
  r = run("discrete", std::string("{kind: plugin, library: ") + QUADPLAN_PLUGIN_V1 + "}", "v1");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(rows("v1")[1][8], "+x");
  r = run("sideways", test_planner("{}"), "bad");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("task.actions"), std::string::npos) << r.out;
}

}  // namespace
