// `quadplan bench` end to end through the binary: the tables, bench.json, one run folder per
// planner on the same episodes, sweeps, and bad inputs that exit 2 and write nothing.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "agents/config_node.hpp"
#include "tools/bench/bench_command.hpp"

#include "tests/tools/run_quadplan.hpp"
#include "tools/runs/run_folder.hpp"

namespace {
namespace fs = std::filesystem;

using quadplan::testing::quadplan;
using Result = quadplan::testing::CommandResult;

std::string data(const std::string& name) {
  return std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/" + name;
}

std::string read(const fs::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// The `key` field of every line of an episodes.jsonl.
std::vector<nlohmann::json> episode_field(const fs::path& file, const std::string& key) {
  std::vector<nlohmann::json> values;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);)
    values.push_back(nlohmann::json::parse(line)[key]);
  return values;
}

const std::vector<std::string> kLabels = {"hover", "greedy", "uniform2"};

class Bench : public quadplan::testing::TempDirTest {
 protected:
  // Nothing but the files a test wrote: no output folder, no temporary sibling left behind.
  void expect_only(const std::set<std::string>& names, const std::string& context) {
    for (const auto& entry : fs::directory_iterator(dir_)) {
      EXPECT_TRUE(names.count(entry.path().filename().string()))
          << entry.path() << " after " << context;
    }
  }
};

TEST_F(Bench, ComparesEveryPlannerOnTheSameEpisodes) {
  const fs::path out = dir_ / "bench";
  const Result r = quadplan("bench " + data("tiny-bench.yaml") + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;

  const std::string table = read(out / "table.md");
  EXPECT_NE(r.out.find(table), std::string::npos) << "stdout shows the table\n" << r.out;
  EXPECT_NE(table.find("| label | kind | success | 95% CI | collisions | out of bounds | time "
                       "limits | mean decision (ms) | p99 decision (ms) | mean path length (m) | "
                       "mean steps |"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("| hover | hover | "), std::string::npos) << table;
  EXPECT_NE(table.find("| greedy | greedy | "), std::string::npos) << table;
  EXPECT_NE(table.find("| uniform2 | uniform | "), std::string::npos) << table;
  EXPECT_NE(table.find("Machine: "), std::string::npos) << table;
  EXPECT_NE(table.find("bench " + data("tiny-bench.yaml") + " --out"), std::string::npos) << table;

  const nlohmann::json bench = read_json(out / "bench.json");
  EXPECT_EQ(bench["scenario"], "tiny-bench");
  EXPECT_EQ(bench["scenario_file"], data("tiny-bench.yaml"));
  EXPECT_EQ(bench["seed"], 7);
  EXPECT_EQ(bench["episodes"], 3);
  EXPECT_EQ(bench["threads"], 1);
  // The run record: what ran, on what, built how.
  const nlohmann::json& record = bench["record"];
  EXPECT_EQ(record["format_version"], 2);
  EXPECT_TRUE(record["cpu"].is_string());
  // The cores this process may use, as the child inherits them (a constant, or 0 for "unknown",
  // would differ on any machine where the count is known and not that constant).
  EXPECT_GE(record["cores"].get<int>(), 1);
  EXPECT_EQ(record["cores"].get<unsigned>(), std::thread::hardware_concurrency());
  EXPECT_GT(record["peak_rss_bytes"].get<long long>(), 1 << 20);
  for (const char* key : {"quadplan_version", "git_revision", "build_type", "compiler"}) {
    EXPECT_FALSE(record[key].get<std::string>().empty()) << key;
  }
  EXPECT_NE(record["command"].get<std::string>().find("bench "), std::string::npos);
  EXPECT_FALSE(bench.contains("sweep"));
  ASSERT_EQ(bench["planners"].size(), kLabels.size());

  const auto seeds = episode_field(out / "hover" / "episodes.jsonl", "seed");
  const auto goals = episode_field(out / "hover" / "episodes.jsonl", "goal");
  ASSERT_EQ(seeds.size(), 3u);
  for (std::size_t i = 0; i < kLabels.size(); ++i) {
    SCOPED_TRACE(kLabels[i]);
    const nlohmann::json& entry = bench["planners"][i];
    EXPECT_EQ(entry["label"], kLabels[i]);
    EXPECT_EQ(entry["parameters"]["label"], kLabels[i]);
    const fs::path folder = out / kLabels[i];
    for (const fs::path& file :
         {fs::path("summary.json"), fs::path("episodes.jsonl"), fs::path("scenario.yaml"),
          quadplan::run_folder::trajectory_file(2), quadplan::run_folder::obstacles_file(2)}) {
      EXPECT_TRUE(fs::exists(folder / file)) << file;
    }
    // Each entry is the run's summary.json plus label, kind and parameters (the run record is
    // the bench's, once, at the top).
    const nlohmann::json summary = read_json(folder / "summary.json");
    for (const char* key :
         {"success_fraction", "success_ci95", "mean_decision_time_s", "p50_decision_time_s",
          "p99_decision_time_s", "collisions", "timeouts", "out_of_bounds", "mean_steps",
          "mean_return", "mean_path_length_m", "wall_time_s"}) {
      EXPECT_TRUE(summary.contains(key)) << key;
    }
    for (const auto& [key, value] : summary.items()) {
      if (key != "record") {
        EXPECT_EQ(entry[key], value) << key;
      }
    }
    EXPECT_FALSE(entry.contains("record"));
    EXPECT_EQ(entry["kind"], summary["planner"]);
    EXPECT_EQ(episode_field(folder / "episodes.jsonl", "seed"), seeds);
    EXPECT_EQ(episode_field(folder / "episodes.jsonl", "goal"), goals);
    // The same obstacle layout at the start of every episode.
    const std::string obstacles = read(folder / quadplan::run_folder::obstacles_file(1).string());
    const std::string hover = read(out / "hover" / quadplan::run_folder::obstacles_file(1));
    EXPECT_EQ(obstacles.substr(0, obstacles.find("\n1,")), hover.substr(0, hover.find("\n1,")));
    // The run's scenario.yaml is that planner alone, ready for `quadplan run`.
    const Result validate = quadplan("validate " + (folder / "scenario.yaml").string());
    EXPECT_EQ(validate.status, 0) << validate.out;
    EXPECT_EQ(validate.out.find("compare"), std::string::npos) << validate.out;
  }
  EXPECT_EQ(bench["planners"][0]["kind"], "hover");
  EXPECT_EQ(bench["planners"][2]["kind"], "uniform");
  EXPECT_EQ(bench["planners"][2]["parameters"]["depth"], 2);
  expect_only({"bench"}, "a bench");
}

TEST_F(Bench, SweepRepeatsTheComparisonPerValue) {
  const fs::path out = dir_ / "sweep";
  const Result r =
      quadplan("bench " + data("tiny-bench.yaml") + " --out " + out.string() +
               " --threads 2 --set task.max_steps=10 --sweep world.obstacles.count=0,3");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::vector<std::string> folders = {"world.obstacles.count=0", "world.obstacles.count=3"};
  for (const std::string& folder : folders) {
    EXPECT_TRUE(fs::exists(out / folder / "table.md")) << folder;
    EXPECT_NE(read(out / folder / "table.md").find("| uniform2 | uniform | "), std::string::npos);
    for (const std::string& label : kLabels) {
      EXPECT_TRUE(fs::exists(out / folder / label / "summary.json")) << folder << "/" << label;
      const auto steps = episode_field(out / folder / label / "episodes.jsonl", "steps");
      EXPECT_EQ(steps.size(), 3u);
      for (const auto& s : steps) EXPECT_LE(s.get<int>(), 10);  // the --set applies under it
    }
  }
  // The swept value reached the runs: no obstacles at 0, three at 3.
  EXPECT_EQ(read(out / folders[0] / "greedy" / quadplan::run_folder::obstacles_file(0)),
            "step,time,obstacle,x,y,z,radius\n");
  EXPECT_NE(
      read(out / folders[1] / "greedy" / quadplan::run_folder::obstacles_file(0)).find("\n0,0,2,"),
      std::string::npos);

  const std::string table = read(out / "table.md");
  EXPECT_NE(table.find("## world.obstacles.count=0"), std::string::npos) << table;
  EXPECT_NE(table.find("## world.obstacles.count=3"), std::string::npos) << table;
  EXPECT_NE(table.find("| label | world.obstacles.count=0 | world.obstacles.count=3 |"),
            std::string::npos)
      << table;
  for (const std::string& label : kLabels) {
    EXPECT_NE(table.find("| " + label + " | 0.000 | 0.000 |"), std::string::npos) << table;
  }

  const nlohmann::json bench = read_json(out / "bench.json");
  EXPECT_FALSE(bench.contains("planners"));
  const nlohmann::json& sweep = bench["sweep"];
  EXPECT_EQ(sweep["key"], "world.obstacles.count");
  EXPECT_EQ(sweep["values"], nlohmann::json::parse("[0, 3]"));
  ASSERT_EQ(sweep["results"].size(), 2u);
  for (std::size_t v = 0; v < 2; ++v) {
    const nlohmann::json& result = sweep["results"][v];
    EXPECT_EQ(result["value"], sweep["values"][v]);
    EXPECT_EQ(result["folder"], folders[v]);
    ASSERT_EQ(result["planners"].size(), kLabels.size());
    for (std::size_t i = 0; i < kLabels.size(); ++i) {
      EXPECT_EQ(result["planners"][i]["label"], kLabels[i]);
      EXPECT_EQ(result["planners"][i]["threads"], 2);
    }
  }
}

TEST_F(Bench, RefusesANonEmptyOutputFolderUnlessForced) {
  const fs::path out = dir_ / "bench";
  fs::create_directories(out);
  write("bench/keep.txt", "x");
  Result r = quadplan("bench " + data("tiny-bench.yaml") + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("not empty"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "keep.txt"));
  // --force replaces only a folder quadplan wrote: not this one.
  r = quadplan("bench " + data("tiny-bench.yaml") + " --out " + out.string() + " --force");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_TRUE(fs::exists(out / "keep.txt"));
  fs::remove(out / "keep.txt");
  ASSERT_EQ(quadplan("bench " + data("tiny-bench.yaml") + " --out " + out.string()).status, 0);
  r = quadplan("bench " + data("tiny-bench.yaml") + " --out " + out.string() + " --force");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(out / "bench.json"));
}

TEST_F(Bench, BadInputsExitTwoWithOneMessageAndWriteNothing) {
  const std::string tiny_bench = data("tiny-bench.yaml");
  const std::string duplicate = write("duplicate.yaml",
                                      "name: d\n"
                                      "compare:\n"
                                      "  - {label: a, kind: hover}\n"
                                      "  - {label: a, kind: greedy}\n");
  const std::string typo = write("typo.yaml",
                                 "name: t\n"
                                 "compare:\n"
                                 "  - {label: a, kind: hover}\n"
                                 "  - label: b\n"
                                 "    kind: uniform\n"
                                 "    depht: 2\n");
  const std::set<std::string> written = {"duplicate.yaml", "typo.yaml"};
  struct Case {
    std::string args;
    std::string expected;  // a fragment of the message
  };
  const std::vector<Case> cases = {
      {data("tiny.yaml"), "tiny.yaml: compare: missing"},
      {duplicate, "duplicate.yaml:4: compare.1.label: duplicate label 'a'"},
      {typo, "typo.yaml:6: compare.1.depht: unknown key, did you mean 'depth'?"},
      {tiny_bench + " --set compare.2.depth=0", "--set compare.2.depth=0: compare.2.depth:"},
      {tiny_bench + " --sweep world.obstacles.count", "--sweep world.obstacles.count: expected"},
      {tiny_bench + " --sweep 'world.obstacles.speed=[0.1,0.2'", "missing ']'"},
      {tiny_bench + " --sweep world.obstacles.count=1,,2", "empty value"},
      {tiny_bench + " --sweep world.obstacles.count=1,1", "value '1' given twice"},
      {tiny_bench + " --sweep task.max_steps=5,-1",
       "--sweep task.max_steps=-1: task.max_steps: must be > 0, got -1"},
      {tiny_bench + " --sweep task.steps=5,6", "--sweep task.steps=5: task.steps: unknown key"},
      {tiny_bench + " --sweep world.obstacles.count=3,4000 --set world.obstacles.placement_tries=5",
       "--sweep world.obstacles.count=4000: world.obstacles.count: could place only"},
      {tiny_bench + " --threads 0", "--threads"},
      {tiny_bench + " --sweep a=1 --sweep b=2", "--sweep"},
  };
  for (const Case& c : cases) {
    const fs::path out = dir_ / "out";
    const Result r = quadplan("bench " + c.args + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expected), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.args << "\n" << r.out;
    expect_only(written, c.args);
  }
}

TEST_F(Bench, ValidateChecksTheCompareSections) {
  Result r = quadplan("validate " + data("tiny-bench.yaml"));
  EXPECT_EQ(r.status, 0) << r.out;
  // Each section resolved: every parameter at its value.
  EXPECT_NE(r.out.find("  - label: uniform2\n    kind: uniform\n    depth: 2\n    gamma: 0.9\n"),
            std::string::npos)
      << r.out;
  r = quadplan("validate " + data("tiny-bench.yaml") + " --set compare.1.depht=2");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--set compare.1.depht=2: compare.1.depht: unknown key"), std::string::npos)
      << r.out;
}

TEST(BenchHelp, ExitsZero) {
  const Result r = quadplan("bench --help");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("--sweep"), std::string::npos) << r.out;
}

TEST(ParseSweep, SplitsAtTopLevelCommasOnly) {
  const quadplan::Sweep sweep =
      quadplan::parse_sweep("world.obstacles.speed = [0.1, 0.2], 0.5,{a: 1, b: 2}, 'x,y'");
  EXPECT_EQ(sweep.key, "world.obstacles.speed");
  EXPECT_EQ(sweep.values, (std::vector<std::string>{"[0.1, 0.2]", "0.5", "{a: 1, b: 2}", "'x,y'"}));
  EXPECT_THROW(quadplan::parse_sweep("a=[1,2]]"), quadplan::InputError);
  EXPECT_THROW(quadplan::parse_sweep("a={1,2]"), quadplan::InputError);
  EXPECT_THROW(quadplan::parse_sweep("a='1,2"), quadplan::InputError);
  EXPECT_THROW(quadplan::parse_sweep("a=x/y"), quadplan::InputError);  // names a folder
}

}  // namespace
