// The quadplan binary end to end: exit statuses, messages and the files a run writes.
// std::regex at -O1 with ASan: GCC 12 warns inside libstdc++, a known false positive (PR105616).
#if defined(__SANITIZE_ADDRESS__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <utility>
#include <vector>

#include "tests/tools/run_quadplan.hpp"
#include "tools/cli/usage.hpp"
#include "tools/runs/run_folder.hpp"

namespace {
namespace fs = std::filesystem;

using quadplan::testing::quadplan;
using Result = quadplan::testing::CommandResult;

std::string tiny() {
  return std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/tiny.yaml";
}

using Cli = quadplan::testing::TempDirTest;

TEST_F(Cli, RunWritesEveryOutput) {
  const fs::path out = dir_ / "run";
  const Result r = quadplan("run " + tiny() + " --out " + out.string() + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("| tiny |"), std::string::npos) << r.out;
  // The columns bench's table shares (tools/runs/result_table.cpp), named as there.
  EXPECT_NE(r.out.find("| scenario | planner | episodes | success | 95% CI | collisions | out of "
                       "bounds | time limits | mean decision (ms) | p99 decision (ms) | mean "
                       "steps | wall (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n"
                       "| tiny | hover | 2 | "),
            std::string::npos)
      << r.out;
  std::ifstream summary_file(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  for (const char* key :
       {"scenario", "planner", "episodes", "successes", "collisions", "timeouts", "out_of_bounds",
        "success_fraction", "success_ci95", "mean_decision_time_s", "p50_decision_time_s",
        "p99_decision_time_s", "mean_steps", "wall_time_s"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  EXPECT_EQ(summary["episodes"], 2);
  EXPECT_EQ(summary["record"]["format_version"], 2);
  EXPECT_NE(summary["record"]["command"].get<std::string>().find(" run "), std::string::npos);
  EXPECT_NE(summary["record"]["git_revision"], "");
  std::ifstream lines(out / "episodes.jsonl");
  std::string line;
  int index = 0;
  while (std::getline(lines, line)) {
    const nlohmann::json e = nlohmann::json::parse(line);
    EXPECT_EQ(e["index"], index++);
    for (const char* key : {"seed", "outcome", "steps", "return", "path_length", "min_clearance",
                            "mean_decision_time_s", "max_decision_time_s"}) {
      EXPECT_TRUE(e.contains(key)) << key;
    }
  }
  EXPECT_EQ(index, 2);
  EXPECT_TRUE(fs::exists(out / quadplan::run_folder::trajectory_file(0)));
  EXPECT_TRUE(fs::exists(out / quadplan::run_folder::obstacles_file(1)));
  std::ifstream csv(out / quadplan::run_folder::trajectory_file(0));
  std::getline(csv, line);
  EXPECT_EQ(line, "step,time,x,y,z,vx,vy,vz,action,reward,clearance");
}

TEST_F(Cli, RefusesANonEmptyOutputFolderUnlessForced) {
  const fs::path out = dir_ / "run";
  fs::create_directories(out);
  write("run/keep.txt", "x");
  Result r = quadplan("run " + tiny() + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("not empty"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "keep.txt"));
  // --force replaces only a folder quadplan wrote: not this one.
  r = quadplan("run " + tiny() + " --out " + out.string() + " --force");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_TRUE(fs::exists(out / "keep.txt"));
  fs::remove(out / "keep.txt");
  ASSERT_EQ(quadplan("run " + tiny() + " --out " + out.string()).status, 0);
  r = quadplan("run " + tiny() + " --out " + out.string() + " --force --episodes 1");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / quadplan::run_folder::trajectory_file(1)));
}

TEST_F(Cli, BadInputsExitTwoWithOneMessageAndWriteNothing) {
  const std::string bad_rate = write("bad.yaml", "name: bad\nworld:\n  physics_rate: -5\n");
  const std::string typo = write("typo.yaml", "name: typo\nvehicle:\n  frcition: 0.3\n");
  const std::string crowded =
      write("crowded.yaml",
            "name: crowded\nworld:\n  obstacles:\n    count: 4000\n    radius: 1.0\n"
            "    placement_tries: 50\n");
  const std::string planner = write("planner.yaml", "name: p\nplanner: {kind: astar}\n");
  struct Case {
    std::string args;
    std::string expected;  // a fragment of the message
  };
  const std::vector<Case> cases = {
      {"run " + bad_rate, "bad.yaml:3: world.physics_rate:"},
      {"run " + typo, "typo.yaml:3: vehicle.frcition:"},
      {"run " + crowded, "crowded.yaml:4: world.obstacles.count:"},
      {"run " + planner, "planner.yaml:2: planner.kind:"},
      {"run " + (dir_ / "missing.yaml").string(), "missing.yaml"},
      {"run " + tiny() + " --set planner.depth=-1", "--set planner.depth=-1"},
      {"run " + tiny() + " --set nonsense", "--set nonsense"},
      {"run " + tiny() + " --episodes 0", "--episodes"},
      {"run " + tiny() + " --threads zero", "--threads"},
      {"run " + tiny() + " --bogus", "bogus"},
      {"launch " + tiny(), "unknown command 'launch'"},
  };
  for (const Case& c : cases) {
    const fs::path out = dir_ / "out";
    const Result r = quadplan(c.args + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expected), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

// Inputs that used to validate and then crash, hang, run out of memory or write NaN: each is
// now refused up front, exit 2, one line, nothing written, and fast.
TEST_F(Cli, HardenedInputsExitTwoQuickly) {
  const std::string latin1 = write("latin1.yaml", "name: caf\xe9\nepisodes: 1\n");
  const std::string crowded = write("million.yaml", "world:\n  obstacles:\n    count: 1000000\n");
  struct Case {
    std::string args;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"run /dev/zero", "/dev/zero: cannot read it as a scenario"},
      {"validate /dev/zero", "/dev/zero: cannot read it as a scenario"},
      {"run " + latin1, "latin1.yaml:1: byte 0xe9 is not UTF-8"},
      {"run " + tiny() + " --set name=caf\xe9", "--set name=caf\\xe9: byte 0xe9 is not UTF-8"},
      {"validate " + crowded, "million.yaml:3: world.obstacles.count: must be in [0, 10000]"},
      {"run " + tiny() + " --set vehicle.mass=1e-310", "vehicle.mass: must be in [0.001, 1000] kg"},
      {"run " + tiny() + " --set world.physics_rate=1e9", "must be in [1, 10000] Hz, got 1e9"},
      {"run " + tiny() + " --set task.decision_rate=1e-7", "task.decision_rate: must be in"},
      {"run " + tiny() + " --set sensor.rays=10000000", "sensor.rays: must be in [1, 4096]"},
      {"run " + tiny() + " --set task.max_steps=2000000000", "task.max_steps: must be in"},
      {"run " + tiny() + " --set episodes=10000000000", "episodes: must be in [1, 1e9]"},
      {"run " + tiny() + " --set 'world.bounds={max: [1.797e308, 10, 10]}'",
       "world.bounds.max.0: must be in"},
      {"run " + tiny() + " --set world.map_resolution=1e-4", "world.map_resolution: must be in"},
      {"run " + tiny() + " --set name=../up", "name: must not contain '/'"},
  };
  for (const Case& c : cases) {
    const fs::path out = dir_ / "out";
    const bool run = c.args.rfind("run ", 0) == 0;
    // A command that went on with the input (a million obstacles, 10^10 episodes) instead of
    // refusing it would run for hours: `timeout` ends it (status 124, not 2). Generous, so
    // that a loaded machine or the sanitizers never reach it; how fast refusing is, is no test.
    const Result r =
        quadplan::testing::run_command("timeout 300 " + std::string(QUADPLAN_BINARY) + " " +
                                       c.args + (run ? " --out " + out.string() : "") + " 2>&1");
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expected), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

// At the ends of the ranges a run still writes only finite numbers.
TEST_F(Cli, RunsAtTheLimitsWriteFiniteNumbers) {
  for (const char* set : {"vehicle.mass=0.001", "vehicle.mass=1000"}) {
    const fs::path out = dir_ / "run";
    const Result r =
        quadplan("run " + tiny() + " --quiet --force --set " + set +
                 " --set vehicle.beta=100 --set vehicle.friction=0 --out " + out.string());
    ASSERT_EQ(r.status, 0) << set << "\n" << r.out;
    std::ifstream summary_file(out / "summary.json");
    const std::string summary((std::istreambuf_iterator<char>(summary_file)),
                              std::istreambuf_iterator<char>());
    EXPECT_NE(summary.find("\"episodes\""), std::string::npos) << summary;  // not empty
    EXPECT_EQ(summary.find("null"), std::string::npos) << summary;
    // Both files must be there, with rows and fields: a run that wrote none (or an empty one)
    // fails here instead of passing with nothing checked.
    for (const fs::path& name :
         {quadplan::run_folder::trajectory_file(0), quadplan::run_folder::obstacles_file(0)}) {
      ASSERT_TRUE(fs::is_regular_file(out / name)) << set << ": " << name;
      std::ifstream csv(out / name);
      std::string line;
      std::getline(csv, line);  // the header
      const auto columns = std::count(line.begin(), line.end(), ',') + 1;
      int rows = 0;
      while (std::getline(csv, line)) {
        ++rows;
        std::stringstream fields(line);
        std::string field;
        while (std::getline(fields, field, ',')) {
          EXPECT_EQ(field.find("nan"), std::string::npos) << set << ": " << line;
          EXPECT_EQ(field.find("inf"), std::string::npos) << set << ": " << line;
        }
        // Every row has the header's columns (the last row's action and reward are empty).
        EXPECT_EQ(std::count(line.begin(), line.end(), ',') + 1, columns)
            << set << ": " << name << ": " << line;
      }
      EXPECT_GT(rows, 0) << set << ": " << name << " has no rows";
    }
  }
}

TEST_F(Cli, ValidatePrintsTheResolvedScenario) {
  const Result r = quadplan("validate " + tiny() + " --set task.max_steps=7");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("max_steps: 7"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("physics_rate"), std::string::npos) << r.out;
}

// tools/build refuses a QUADPLAN_UNITY that is neither ON nor OFF before it installs, configures
// or builds anything: CMake would read such a value as OFF without a word.
TEST_F(Cli, BuildRefusesAnUnknownUnitySetting) {
  const auto r = quadplan::testing::run_command(
      "QUADPLAN_UNITY=maybe " + std::string(QUADPLAN_SOURCE_DIR) + "/tools/build 2>&1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(r.out, "tools/build: QUADPLAN_UNITY: expected ON or OFF, got 'maybe'\n");
}

// tools/build and tools/fuzz refuse a QUADPLAN_WERROR that is neither ON nor OFF, the same way,
// before anything runs: CMake would read a typo such as "yes please" as OFF, and CI would then
// build without -Werror and say nothing.
TEST_F(Cli, BuildAndFuzzRefuseAnUnknownWerrorSetting) {
  for (const char* script : {"build", "fuzz"}) {
    const auto r = quadplan::testing::run_command(
        "QUADPLAN_WERROR=maybe " + std::string(QUADPLAN_SOURCE_DIR) + "/tools/" + script + " 2>&1");
    EXPECT_EQ(r.status, 2) << script << ": " << r.out;
    EXPECT_EQ(r.out, "tools/" + std::string(script) +
                         ": QUADPLAN_WERROR: expected ON or OFF, got 'maybe'\n");
  }
}

TEST_F(Cli, HelpExitsZero) {
  EXPECT_EQ(quadplan("--help").status, 0);
  EXPECT_EQ(quadplan("run --help").status, 0);
}

// stdout alone, stderr alone (the other thrown away): quadplan() gives both together.
Result stdout_of(const std::string& args) {
  return quadplan::testing::run_command(std::string(QUADPLAN_BINARY) + " " + args + " 2>/dev/null");
}
Result stderr_of(const std::string& args) {
  return quadplan::testing::run_command(std::string(QUADPLAN_BINARY) + " " + args +
                                        " 2>&1 >/dev/null");
}

// The version is CMake's project() version, read here from CMakeLists.txt, so a version typed
// into the code (or a stale one) fails; the revision is the one a run records in summary.json,
// so --version cannot print a revision of its own (or none: the old "A subcommand is required").
TEST_F(Cli, VersionPrintsTheProjectVersionAndTheRevisionRunsRecord) {
  const std::string cmake =
      quadplan::testing::text_of(fs::path(QUADPLAN_SOURCE_DIR) / "CMakeLists.txt");
  std::smatch project;
  ASSERT_TRUE(
      std::regex_search(cmake, project, std::regex(R"(project\(quadplan VERSION ([0-9.]+))")))
      << cmake.substr(0, 200);
  const Result r = stdout_of("--version");
  EXPECT_EQ(r.status, 0) << r.out;
  std::smatch line;
  ASSERT_TRUE(
      std::regex_match(r.out, line, std::regex(R"(quadplan ([0-9.]+) \(revision (\S+)\)\n)")))
      << r.out;
  EXPECT_EQ(line[1].str(), project[1].str()) << r.out;

  const fs::path out = dir_ / "run";
  ASSERT_EQ(quadplan("run " + tiny() + " --episodes 1 --quiet --out " + out.string()).status, 0);
  std::ifstream summary_file(out / "summary.json");
  const nlohmann::json record = nlohmann::json::parse(summary_file)["record"];
  EXPECT_EQ(line[2].str(), record["git_revision"].get<std::string>()) << r.out;
  EXPECT_EQ(line[1].str(), record["quadplan_version"].get<std::string>()) << r.out;
}

// A mistyped command is named with the nearest one, on stderr, one line, exit 2, whatever
// follows it. An implementation that suggested nothing, or the first command, or one command
// for every typo, fails one of the three; one that named any command however far (no cut-off)
// fails on the unrelated words, which must get the pointer to --help instead.
TEST_F(Cli, MistypedCommandNamesTheNearestOne) {
  const std::vector<std::pair<std::string, std::string>> typos = {
      {"rnu x", "rnu', did you mean 'run'?"},
      {"bnech " + tiny(), "bnech', did you mean 'bench'?"},
      {"strss --episodes 3", "strss', did you mean 'stress'?"},
      {"xyz", "xyz'; 'quadplan --help' lists the commands"},
      {"planify " + tiny(), "planify'; 'quadplan --help' lists the commands"},
      // A newline in the word is shown as \x0a: one line still (echoed raw, it made two).
      {"\"$(printf 'xy\\nzw')\"", "xy\\x0azw'; 'quadplan --help' lists the commands"},
  };
  for (const auto& [args, message] : typos) {
    const Result err = stderr_of(args);
    EXPECT_EQ(err.status, 2) << args;
    EXPECT_EQ(err.out, "quadplan: unknown command '" + message + "\n") << args;
    EXPECT_EQ(stdout_of(args).out, "") << args;
  }
  // A first word with a dash is still CLI11's to judge (there are no options before a command
  // but --help and --version), and a real command's own errors keep their messages.
  EXPECT_EQ(stderr_of("--threads 2 run").out,
            "quadplan: scenario is required (see quadplan --help)\n");
  EXPECT_EQ(quadplan("rnu --help").status, 0);
}

// Optimal string alignment: a swap of neighbours is one edit ("rnu"), but an edit is never
// undone by a later one, so "ca" is 3 from "abc" (true Damerau-Levenshtein says 2). Plain
// Levenshtein (no swaps) says 2 for "rnu" and fails here.
TEST(CliUsage, EditDistanceIsOptimalStringAlignment) {
  EXPECT_EQ(quadplan::edit_distance("rnu", "run"), 1);
  EXPECT_EQ(quadplan::edit_distance("bnech", "bench"), 1);
  EXPECT_EQ(quadplan::edit_distance("strss", "stress"), 1);
  EXPECT_EQ(quadplan::edit_distance("ca", "abc"), 3);
  EXPECT_EQ(quadplan::edit_distance("", "db"), 2);
  EXPECT_EQ(quadplan::edit_distance("run", "run"), 0);
}

// `quadplan` alone: a usage line, then every command --help lists, in its order, each with the
// description --help gives it, on stdout; exit 2 as nothing ran. A hand-kept list that missed a
// command, a listing without descriptions, or exit 0 fails; so does printing nothing, since the
// names are compared with --help's (which must hold run and stress for the test to count).
TEST_F(Cli, BareQuadplanListsEveryCommand) {
  const auto commands_of = [](const std::string& text, const std::string& after) {
    std::vector<std::pair<std::string, std::string>> commands;
    std::istringstream lines(text.substr(text.find(after) + after.size()));
    const std::regex row(R"(  (\S+) +(\S.*))");
    std::smatch m;
    for (std::string line; std::getline(lines, line) && !line.empty();) {
      if (std::regex_match(line, m, row)) commands.emplace_back(m[1], m[2]);
    }
    return commands;
  };
  const Result help = stdout_of("--help");
  ASSERT_EQ(help.status, 0);
  ASSERT_NE(help.out.find("Subcommands:\n"), std::string::npos) << help.out;
  const auto listed_by_help = commands_of(help.out, "Subcommands:\n");
  ASSERT_GE(listed_by_help.size(), 2u) << help.out;
  EXPECT_EQ(listed_by_help.front().first, "run") << help.out;
  EXPECT_NE(help.out.find("  stress "), std::string::npos) << help.out;

  const Result bare = stdout_of("");
  EXPECT_EQ(bare.status, 2) << bare.out;
  ASSERT_EQ(bare.out.rfind("usage: quadplan ", 0), 0u) << bare.out;
  const std::string first_line = bare.out.substr(0, bare.out.find('\n') + 1);
  EXPECT_EQ(commands_of(bare.out, first_line), listed_by_help) << bare.out;
  // One line per command, nothing else.
  EXPECT_EQ(static_cast<std::size_t>(std::count(bare.out.begin(), bare.out.end(), '\n')),
            listed_by_help.size() + 1)
      << bare.out;
  EXPECT_EQ(stderr_of("").out, "");
}

}  // namespace
