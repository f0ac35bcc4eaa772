// `process`: planners run as other programs, spoken to in JSON lines. The examples fly what the
// built-in and plugin planners fly, bit for bit; every way a process can fail ends the episode
// with a PlannerError that says how (its stderr's last lines included) and the next episode
// starts it again; every bad section is one InputError naming the field.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "planners/registry.hpp"
#include "tests/planners/moving_spheres.hpp"

namespace quadplan {
namespace {

const std::string kTestPlanner = QUADPLAN_SOURCE_DIR "/tests/planners/process_test_planner.py";
const std::string kGreedy = QUADPLAN_SOURCE_DIR "/examples/process_greedy.py";

using testing::section;

std::string process(const std::string& script, const std::string& params = "{}",
                    const std::string& extra = "") {
  return "{kind: process, command: [python3, '" + script + "'], params: " + params + extra + "}";
}

Scenario with_spheres() {
  return testing::moving_spheres(60);
}

struct Flight {
  Outcome outcome = Outcome::kRunning;
  std::vector<Eigen::Vector3d> path;
  std::string error;  // the PlannerError's text, when the planner failed
};

Flight fly(const Scenario& scenario, Planner& planner, std::uint64_t seed) {
  Environment env(scenario);
  Flight f;
  const Observation* obs = &env.reset(seed);
  f.path.push_back(obs->vehicle.position);
  try {
    planner.reset(seed);
    for (;;) {
      const StepResult r = env.step(planner.decide(*obs));
      obs = &env.observation();
      f.path.push_back(obs->vehicle.position);
      if (r.terminated || r.truncated) {
        f.outcome = r.outcome;
        return f;
      }
    }
  } catch (const PlannerError& e) {
    f.outcome = Outcome::kPlannerError;
    f.error = e.what();
  }
  return f;
}

std::string message_of(const std::string& yaml) {
  try {
    make_planner(section(yaml));
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(Process, HoverFliesWhatHoverFlies) {
  const Scenario s = with_spheres();
  auto mine = make_planner(section(process(kTestPlanner)));
  auto builtin = make_planner(section("{kind: hover}"));
  for (std::uint64_t seed : {1, 2}) {
    const Flight a = fly(s, *mine, seed), b = fly(s, *builtin, seed);
    EXPECT_EQ(a.outcome, b.outcome) << a.error;
    EXPECT_EQ(a.path, b.path);  // bit for bit
  }
}

TEST(Process, AProcessInCHoversLikeHover) {
  const Scenario s = with_spheres();
  auto mine = make_planner(section("{kind: process, command: [" QUADPLAN_PROCESS_HOVER "]}"));
  auto builtin = make_planner(section("{kind: hover}"));
  const Flight a = fly(s, *mine, 5), b = fly(s, *builtin, 5);
  EXPECT_EQ(a.outcome, b.outcome) << a.error;
  EXPECT_EQ(a.path, b.path);
}

TEST(Process, GreedyFliesWhatThePluginGreedyFlies) {
  const Scenario s = with_spheres();
  auto mine = make_planner(section(process(kGreedy, "{brake: 1.2}")));
  auto plugin = make_planner(section(std::string("{kind: plugin, library: ") +
                                     QUADPLAN_PLUGIN_GREEDY + ", params: {brake: 1.2}}"));
  for (std::uint64_t seed : {3, 4}) {
    const Flight a = fly(s, *mine, seed), b = fly(s, *plugin, seed);
    EXPECT_EQ(a.outcome, b.outcome) << a.error;
    EXPECT_EQ(a.path, b.path);  // the observation's numbers reach Python exactly
    EXPECT_GT(a.path.size(), 5u);
  }
}

// Each failure ends that episode with what happened; the next episode flies normally.
void expect_failure_then_recovery(const std::string& params, const std::string& expected,
                                  const std::string& extra = "") {
  SCOPED_TRACE(params);
  const Scenario s = with_spheres();
  auto planner = make_planner(section(process(kTestPlanner, params, extra)));
  const Flight failed = fly(s, *planner, 2);  // every: 2 makes seed 2 fail, seed 3 not
  EXPECT_EQ(failed.outcome, Outcome::kPlannerError);
  EXPECT_TRUE(has(failed.error, expected)) << failed.error;
  EXPECT_TRUE(has(failed.error, "(decision 3)")) << failed.error;
  EXPECT_EQ(failed.path.size(), 4u);  // decisions 0, 1 and 2 were flown
  const Flight next = fly(s, *planner, 3);
  EXPECT_EQ(next.outcome, Outcome::kTimeLimit) << next.error;
}

TEST(Process, ExitIsAPlannerErrorWithItsStatusAndStderr) {
  expect_failure_then_recovery("{fail: exit, every: 2}", "exited with status 3");
  expect_failure_then_recovery("{fail: exit, every: 2}",
                               "its stderr ended: failing on purpose: exit at step 3");
}

TEST(Process, KilledIsAPlannerError) {
  expect_failure_then_recovery("{fail: kill, every: 2}", "was killed by signal 9");
}

TEST(Process, HangIsAPlannerErrorAfterTheTimeout) {
  const auto begin = std::chrono::steady_clock::now();
  expect_failure_then_recovery("{fail: hang, every: 2}",
                               "did not answer within timeout_ms = 300 ms", ", timeout_ms: 300");
  // Bounded by the timeout, not by the planner's sleep of 60 s.
  EXPECT_LT(std::chrono::steady_clock::now() - begin, std::chrono::seconds(20));
}

TEST(Process, GarbageAndReportedErrorsArePlannerErrors) {
  expect_failure_then_recovery("{fail: garbage, every: 2}",
                               "answered '{\"action\": \"up\"}', not {\"action\": 0..6}");
  expect_failure_then_recovery("{fail: error, every: 2}", "reported an error: lost my map");
  expect_failure_then_recovery("{fail: long_line, every: 2}",
                               "wrote a line longer than 65536 bytes");
}

TEST(Process, ALoudStderrNeitherBlocksItNorFillsMemory) {
  auto planner = make_planner(section(process(kTestPlanner, "{fail: stderr_flood}")));
  const Flight f = fly(with_spheres(), *planner, 1);
  EXPECT_EQ(f.outcome, Outcome::kTimeLimit) << f.error;
}

TEST(Process, ResolvedSectionRunsTheSameCommandInTheSameFolder) {
  const YAML::Node resolved = resolved_planner_section(section(process("x.py", "{gain: 2}")));
  EXPECT_EQ(resolved["kind"].as<std::string>(), "process");
  EXPECT_EQ(resolved["command"][1].as<std::string>(), "x.py");
  EXPECT_TRUE(std::filesystem::path(resolved["cwd"].as<std::string>()).is_absolute());
  EXPECT_EQ(resolved["timeout_ms"].as<int>(), 1000);
  EXPECT_EQ(resolved["params"]["gain"].as<int>(), 2);
}

TEST(Process, BadSectionsAreClearErrors) {
  EXPECT_EQ(message_of("{kind: process}"),
            "test.yaml:1: missing field `command` (the planner program and its arguments, a "
            "list)");
  EXPECT_EQ(message_of("{kind: process, command: planner.py}"),
            "test.yaml:1: command: expected a non-empty list (the program, then its arguments), "
            "got 'planner.py'");
  EXPECT_TRUE(has(message_of("{kind: process, command: [/no/such/planner]}"),
                  "test.yaml:1: command: cannot start `/no/such/planner` in "))
      << message_of("{kind: process, command: [/no/such/planner]}");
  EXPECT_TRUE(has(message_of("{kind: process, command: [/no/such/planner]}"),
                  ": No such file or directory"));
  EXPECT_TRUE(has(message_of(process(kTestPlanner, "{hello: refuse}")),
                  "refused its params: no such mode"));
  EXPECT_TRUE(has(message_of(process(kTestPlanner, "{hello: garbage}")),
                  "answered hello with 'Welcome to my planner!', not {\"ready\": true}"));
  EXPECT_TRUE(has(message_of(process(kTestPlanner, "{hello: silent}", ", start_timeout_ms: 300")),
                  "did not answer hello within start_timeout_ms = 300 ms"));
  EXPECT_TRUE(has(message_of(process(kTestPlanner, "{}", ", timeout_ms: 0")),
                  "test.yaml:1: timeout_ms: must be > 0, got 0"))
      << message_of(process(kTestPlanner, "{}", ", timeout_ms: 0"));
  EXPECT_TRUE(has(message_of(process(kTestPlanner, "[1]")), "params: expected a map"));
  EXPECT_THROW(resolved_planner_section(section("{kind: process, command: [x], gain: 2}")),
               InputError);  // an unknown key
  EXPECT_TRUE(has(message_of(process(kGreedy, "{brake: -1}")),
                  "refused its params: brake: must be a number >= 0 (s)"));
}

}  // namespace
}  // namespace quadplan
