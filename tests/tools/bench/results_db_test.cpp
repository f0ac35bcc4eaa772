// `quadplan db` and `quadplan export --ompl-log` end to end: the database read back with the
// sqlite3 CLI, the log checked line by line against the EBNF of OMPL's doc/markdown/benchmark.md.
// std::regex at -O1 with ASan: GCC 12 warns inside libstdc++, a known false positive (PR105616).
#if defined(__SANITIZE_ADDRESS__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/tools/run_quadplan.hpp"

namespace {
namespace fs = std::filesystem;
using quadplan::testing::quadplan;
using quadplan::testing::run_command;
using quadplan::testing::text_of;

std::string data(const std::string& name) {
  return std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/" + name;
}

class ResultsDb : public quadplan::testing::TempDirTest {
 protected:
  // One value from the sqlite3 CLI.
  std::string sql(const fs::path& db, const std::string& query) {
    const auto r = run_command("sqlite3 -batch " + db.string() + " \"" + query + "\" 2>&1");
    EXPECT_EQ(r.status, 0) << query << "\n" << r.out;
    std::string out = r.out;
    while (!out.empty() && out.back() == '\n') out.pop_back();
    return out;
  }
  void SetUp() override {
    TempDirTest::SetUp();
    if (run_command("sqlite3 -version >/dev/null 2>&1").status != 0) {
      GTEST_SKIP() << "the sqlite3 CLI is missing (tools/install-deps installs it)";
    }
  }
};

TEST_F(ResultsDb, TwoBenchesAndARunInOmplsSchemaReadBySqlite3) {
  const fs::path a = dir_ / "a", b = dir_ / "b", run = dir_ / "run", db = dir_ / "results.db";
  ASSERT_EQ(quadplan("bench " + data("tiny-bench.yaml") + " --quiet --out " + a.string()).status,
            0);
  ASSERT_EQ(quadplan("bench " + data("tiny-bench.yaml") +
                     " --quiet --sweep task.max_steps=10,20 --out " + b.string())
                .status,
            0);
  auto r = quadplan("db --out " + db.string() + " " + a.string() + " " + b.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("added 3 experiments"), std::string::npos) << r.out;
  EXPECT_EQ(sql(db, "SELECT COUNT(*) FROM experiments"), "3");
  EXPECT_EQ(sql(db, "SELECT COUNT(*) FROM runs"), "27");  // (1 + 2 values) x 3 planners x 3
  // The same label and settings are one configuration; uniform2 differs at no value.
  EXPECT_EQ(sql(db, "SELECT COUNT(*) FROM plannerConfigs"), "3");
  // A sweep is one problem (one name) with a parameter column, as OMPL's reader stores it.
  EXPECT_EQ(sql(db, "SELECT name, task_max_steps FROM experiments ORDER BY id"),
            "tiny-bench|\ntiny-bench|10.0\ntiny-bench|20.0");
  EXPECT_EQ(sql(db, "SELECT runcount, seed, timelimit FROM experiments WHERE id = 1"), "3|7|4.0");
  EXPECT_EQ(sql(db, "SELECT description FROM enums WHERE name = 'outcome' ORDER BY value"),
            "reached\ncollision\nout_of_bounds\ntime_limit\nplanner_error");
  // One planner's success, as bench.json has it.
  std::ifstream in(a / "bench.json");
  const nlohmann::json bench = nlohmann::json::parse(in);
  const int successes = bench["planners"][1]["successes"].get<int>();
  EXPECT_EQ(sql(db,
                "SELECT SUM(solved) FROM runs JOIN plannerConfigs p ON p.id = runs.plannerid "
                "WHERE experimentid = 1 AND p.name = 'greedy'"),
            std::to_string(successes));
  EXPECT_EQ(sql(db,
                "SELECT COUNT(*) FROM runs WHERE (solved = 1) != (outcome = 0) OR time < 0 OR "
                "steps IS NULL OR path_length IS NULL OR min_clearance IS NULL OR return IS NULL"),
            "0");
  EXPECT_NE(
      sql(db, "SELECT settings FROM plannerConfigs WHERE name = 'uniform2'").find("depth = 2\n;"),
      std::string::npos);

  // Appending: the same folders again add nothing; a run folder adds one experiment.
  r = quadplan("db --out " + db.string() + " " + a.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("1 already there, skipped"), std::string::npos) << r.out;
  ASSERT_EQ(
      quadplan("run " + data("tiny.yaml") + " --quiet --episodes 2 --out " + run.string()).status,
      0);
  ASSERT_EQ(quadplan("db --out " + db.string() + " " + run.string()).status, 0);
  EXPECT_EQ(sql(db, "SELECT COUNT(*) FROM experiments"), "4");
  EXPECT_EQ(sql(db, "SELECT COUNT(*) FROM runs"), "29");
}

// Every row's outcome, solved flag and steps against the run's own episodes.jsonl, on a bench
// whose episodes end all four ways (tiny-bench's all hit the time limit, so a database that
// wrote every outcome as 3, or swapped collision and out_of_bounds, or misnumbered the episodes,
// passed). The codes are README's (0 reached, 1 collision, 2 out of bounds, 3 time limit), not
// read from the enums table the same code writes, so a consistently wrong numbering fails too.
TEST_F(ResultsDb, EveryOutcomeRowMatchesItsEpisode) {
  const fs::path a = dir_ / "a", db = dir_ / "results.db";
  ASSERT_EQ(
      quadplan("bench " + data("outcomes-bench.yaml") + " --quiet --out " + a.string()).status, 0);
  const auto r = quadplan("db --out " + db.string() + " " + a.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::map<std::string, int> code = {
      {"reached", 0}, {"collision", 1}, {"out_of_bounds", 2}, {"time_limit", 3}};
  std::ifstream bench_file(a / "bench.json");
  const nlohmann::json bench = nlohmann::json::parse(bench_file);
  ASSERT_EQ(bench["planners"].size(), 3u);
  std::set<std::string> outcomes, hashes;
  std::string want;  // "label|episode|outcome|solved|steps" per row, in the query's order
  int rows = 0;
  for (const std::string label : {"greedy", "hover", "uniform2"}) {
    std::ifstream in(a / label / "episodes.jsonl");
    std::string line;
    while (std::getline(in, line)) {
      const nlohmann::json e = nlohmann::json::parse(line);
      const std::string outcome = e.at("outcome");
      ASSERT_EQ(code.count(outcome), 1u) << outcome;
      outcomes.insert(outcome);
      hashes.insert(e.at("trajectory_hash").get<std::string>());
      want += label + "|" + std::to_string(e.at("index").get<int>()) + "|" +
              std::to_string(code.at(outcome)) + "|" + (outcome == "reached" ? "1" : "0") + "|" +
              std::to_string(e.at("steps").get<int>()) + "\n";
      ++rows;
    }
  }
  ASSERT_EQ(rows, 3 * 8);
  // The data file does what it is for: each outcome occurs, over episodes that really differ.
  EXPECT_EQ(outcomes.size(), 4u);
  EXPECT_GE(hashes.size(), 20u);
  if (!want.empty()) want.pop_back();
  EXPECT_EQ(sql(db,
                "SELECT p.name, episode, outcome, solved, steps FROM runs JOIN plannerConfigs p "
                "ON p.id = runs.plannerid ORDER BY p.name, episode"),
            want);
}

TEST_F(ResultsDb, RefusesWhatIsNotOmplsDatabaseAndBadFolders) {
  const fs::path a = dir_ / "a";
  ASSERT_EQ(quadplan("bench " + data("tiny-bench.yaml") + " --quiet --out " + a.string()).status,
            0);
  write("notes.db", "not a database\n");
  auto r = quadplan("db --out " + (dir_ / "notes.db").string() + " " + a.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("notes.db: not an SQLite database"), std::string::npos) << r.out;
  EXPECT_EQ(text_of(dir_ / "notes.db"), "not a database\n");

  sql(dir_ / "other.db", "CREATE TABLE people (name TEXT)");
  r = quadplan("db --out " + (dir_ / "other.db").string() + " " + a.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("other.db: not OMPL's benchmark database"), std::string::npos) << r.out;
  EXPECT_EQ(sql(dir_ / "other.db", "SELECT COUNT(*) FROM sqlite_master"), "1");

  fs::create_directories(dir_ / "empty");
  r = quadplan("db --out " + (dir_ / "new.db").string() + " " + (dir_ / "empty").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("empty/summary.json: missing"), std::string::npos) << r.out;
  std::ofstream(a / "hover/episodes.jsonl") << "{\"index\": 0, \"outcome\": \"lost\"}\n";
  r = quadplan("db --out " + (dir_ / "new.db").string() + " " + a.string());
  EXPECT_EQ(r.status, 2) << r.out;
  // The run folder's reader: the first field it misses, on its line.
  EXPECT_NE(r.out.find("hover/episodes.jsonl:1: seed: missing"), std::string::npos) << r.out;
  r = quadplan("export --ompl-log " + a.string() + " --out " + (dir_ / "log").string());
  EXPECT_EQ(r.status, 2) << r.out;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == "a" || name == "empty" || name == "notes.db" || name == "other.db")
        << name << " was written";
  }
}

// Two commands creating the same new database at once: both added, neither lost (SQLite's lock
// for the one that finds the file made). A .partial beside it that is not quadplan's survives.
TEST_F(ResultsDb, TwoCommandsCreatingOneDatabaseBothAddTheirExperiment) {
  const std::string run = "run " + data("tiny.yaml") + " --quiet --out ";
  ASSERT_EQ(quadplan(run + (dir_ / "r1").string()).status, 0);
  ASSERT_EQ(quadplan(run + (dir_ / "r2").string() + " --seed 8").status, 0);
  write(".new.db.partial", "the user's\n");
  for (int round = 0; round < 6; ++round) {
    SCOPED_TRACE(round);
    const fs::path db = dir_ / ("new-" + std::to_string(round) + ".db");
    // Started together (one shell, both in the background), each one's status on its own line.
    const std::string q = std::string(QUADPLAN_BINARY) + " db --out " + db.string() + " ";
    const auto r =
        run_command("cd '" + dir_.string() + "' && { " + q + "r1 > one.log 2>&1 & a=$!; " + q +
                    "r2 > two.log 2>&1 & b=$!; wait $a; echo $?; wait $b; echo $?; }");
    EXPECT_EQ(r.out, "0\n0\n") << text_of(dir_ / "one.log") << text_of(dir_ / "two.log");
    EXPECT_NE(text_of(dir_ / "one.log").find("added 1 experiment"), std::string::npos);
    EXPECT_NE(text_of(dir_ / "two.log").find("added 1 experiment"), std::string::npos);
    EXPECT_EQ(sql(db, "SELECT COUNT(*) FROM experiments"), "2");
    EXPECT_EQ(sql(db, "SELECT COUNT(DISTINCT seed) FROM experiments"), "2");
  }
  EXPECT_EQ(text_of(dir_ / ".new.db.partial"), "the user's\n");
  const auto r = quadplan("db --out " + (dir_ / "new.db").string() + " " + (dir_ / "r1").string());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(text_of(dir_ / ".new.db.partial"), "the user's\n");
  for (const auto& entry : fs::directory_iterator(dir_)) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == ".new.db.partial" || name.find(".partial") == std::string::npos) << name;
  }
}

// The log, line by line, against benchmark.md's EBNF as OMPL's reader parses it (quadplan writes
// the version, the swept field as an experiment property, the cpuinfo, num_runs and one enum).
void check_ompl_log(const std::string& log, int planners, int runs, bool property) {
  std::istringstream in(log);
  std::string line;
  int number = 0;
  const auto next = [&](const std::string& pattern, const std::string& what) {
    ASSERT_TRUE(static_cast<bool>(std::getline(in, line))) << "ends before " << what;
    ++number;
    EXPECT_TRUE(std::regex_match(line, std::regex(pattern)))
        << "line " << number << " (" << what << "): '" << line << "' !~ " << pattern;
  };
  const std::string word = "[^\\s]+", integer = "-?[0-9]+",
                    real = "(-?[0-9.]+(e[-+]?[0-9]+)?|inf|nan)";
  next("quadplan version " + word, "version");
  next("Experiment " + word, "experiment");
  if (property) {
    next("1 experiment properties", "exp_property_count");
    next("[A-Za-z_][A-Za-z0-9_]* (REAL|TEXT) = .+", "exp_property");
  }
  next("Running on " + word, "hostname");
  next("Starting at " + word, "date");
  for (const char* what : {"setup", "cpuinfo"}) {
    next("<<<\\|", what);
    int lines = 0;
    while (std::getline(in, line) && line != "|>>>") {
      ++number;
      ++lines;
    }
    ++number;
    EXPECT_EQ(line, "|>>>") << what;
    EXPECT_GT(lines, 0) << what;
  }
  next(integer + " is the random seed", "random_seed");
  next(real + " seconds per run", "time_limit");
  next(real + " MB per run", "memory_limit");
  next(integer + " runs per planner", "num_runs");
  next(real + " seconds spent to collect the data", "total_time");
  next("1 enum type", "num_enums");
  next("outcome\\|reached\\|collision\\|out_of_bounds\\|time_limit\\|planner_error", "enum");
  next(std::to_string(planners) + " planners", "num_planners");
  for (int p = 0; p < planners; ++p) {
    next(word, "planner_name");
    next(integer + " common properties", "planner_properties count");
    const int common = std::stoi(line);
    for (int i = 0; i < common; ++i) next("[^=]+ = " + word, "planner_property");
    next(integer + " properties for each run", "run_properties count");
    const int properties = std::stoi(line);
    for (int i = 0; i < properties; ++i) next(".+ (BOOLEAN|ENUM|INTEGER|REAL)", "property");
    next(std::to_string(runs) + " runs", "run count");
    std::string measurement = "";
    for (int i = 0; i < properties; ++i) measurement += "(" + real + "|)?; ";
    for (int r = 0; r < runs; ++r) next(measurement, "run_measurement");
    next("\\.", "end of planner_data");
  }
  EXPECT_FALSE(static_cast<bool>(std::getline(in, line))) << "after the last planner: " << line;
}

TEST_F(ResultsDb, OmplLogFollowsTheEbnfFieldByField) {
  const fs::path a = dir_ / "a", b = dir_ / "b";
  ASSERT_EQ(quadplan("bench " + data("tiny-bench.yaml") + " --quiet --out " + a.string()).status,
            0);
  auto r = quadplan("export --ompl-log " + a.string() + " --out " + (dir_ / "log-a").string());
  ASSERT_EQ(r.status, 0) << r.out;
  check_ompl_log(text_of(dir_ / "log-a/tiny-bench.log"), 3, 3, false);

  ASSERT_EQ(quadplan("bench " + data("tiny-bench.yaml") +
                     " --quiet --episodes 2 --sweep task.max_steps=10,20 --out " + b.string())
                .status,
            0);
  r = quadplan("export --ompl-log " + b.string() + " --out " + (dir_ / "log-b").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string log = text_of(dir_ / "log-b/task.max_steps=20.log");
  check_ompl_log(log, 3, 2, true);
  EXPECT_NE(
      log.find("\nExperiment tiny-bench\n1 experiment properties\ntask_max_steps REAL = 20\n"),
      std::string::npos)
      << log;
  EXPECT_NE(log.find("solved BOOLEAN\ntime REAL\noutcome ENUM\n"), std::string::npos) << log;
}

}  // namespace
