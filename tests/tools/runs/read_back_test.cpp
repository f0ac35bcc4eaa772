// What quadplan reads back (shards, summary.json, episodes.jsonl, trajectory CSVs, a stopped
// run's folder) is input, trusted no further than the run's own files: merge and --resume read
// only regular files inside the folder, check each trajectory file against its episode, and
// answer a tampered field with exit 2 and "FILE: field: what is wrong".
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "agents/config_node.hpp"
#include "tests/tools/run_quadplan.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/run_folder.hpp"
#include "tools/runs/run_folder_input.hpp"

namespace quadplan {
namespace {
namespace fs = std::filesystem;
using testing::run_command;
using testing::text_of;

const std::string kTiny = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/tiny.yaml";

// A file without its last line.
void drop_last_line(const fs::path& file) {
  std::string text = text_of(file);
  text.pop_back();  // the last newline
  text.erase(text.rfind('\n') + 1);
  std::ofstream(file, std::ios::trunc) << text;
}

class ReadBack : public testing::TempDirTest {
 protected:
  // quadplan in the test's folder; `timeout` ends a command that would hang (a FIFO read).
  testing::CommandResult in_dir(const std::string& args) {
    return run_command("cd '" + dir_.string() + "' && timeout 120 " + QUADPLAN_BINARY + " " + args +
                       " 2>&1");
  }
  // Two shards of a six-episode run: s0 holds episodes 0-2, s1 3-5.
  void make_shards() {
    for (int k = 0; k < 2; ++k) {
      const auto r = in_dir("run " + kTiny + " --quiet --episodes 6 --shard " + std::to_string(k) +
                            "/2 --out s" + std::to_string(k));
      ASSERT_EQ(r.status, 0) << r.out;
    }
  }
  // s1 copied to `name`, for one case to change.
  fs::path copy_of_s1(const std::string& name) {
    fs::remove_all(dir_ / name);
    fs::copy(dir_ / "s1", dir_ / name, fs::copy_options::recursive);
    return dir_ / name;
  }
  void expect_merge_refused(const std::string& shard, const std::string& message) {
    SCOPED_TRACE(shard);
    const auto r = in_dir("merge --out merged s0 " + shard);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "merged"));
    EXPECT_FALSE(fs::exists(dir_ / "merged.partial"));
  }
};

TEST_F(ReadBack, MergeReadsOnlyRegularFilesInsideTheShardAndChecksEachTrajectory) {
  make_shards();
  const fs::path csv = run_folder::trajectory_file(3);  // s1's first episode
  const std::string secret = text_of(dir_ / "s1" / csv);
  std::ofstream(dir_ / "outside.csv") << secret;  // a valid CSV: refused for where it is

  fs::path s = copy_of_s1("linked-file");
  fs::remove(s / csv);
  fs::create_symlink(dir_ / "outside.csv", s / csv);
  expect_merge_refused("linked-file", "episode-0000003.csv: is a symbolic link");

  s = copy_of_s1("linked-folder");
  fs::copy(s / "trajectories" / "0000", dir_ / "outside-folder", fs::copy_options::recursive);
  fs::remove_all(s / "trajectories" / "0000");
  fs::create_directory_symlink(dir_ / "outside-folder", s / "trajectories" / "0000");
  expect_merge_refused("linked-folder", "trajectories/0000: is a symbolic link");

  s = copy_of_s1("fifo");
  fs::remove(s / run_folder::kEpisodesFile);
  ASSERT_EQ(::mkfifo((s / run_folder::kEpisodesFile).c_str(), 0644), 0);
  expect_merge_refused("fifo", "episodes.jsonl: is a FIFO, not a regular file");

  s = copy_of_s1("cut");
  drop_last_line(s / csv);
  expect_merge_refused("cut", "episode-0000003.csv: expected 21 rows (steps + 1 in");

  s = copy_of_s1("no-obstacles");
  fs::remove(s / run_folder::obstacles_file(4));
  expect_merge_refused("no-obstacles", "episode-0000004-obstacles.csv: missing");

  s = copy_of_s1("linked-summary");
  fs::rename(s / "summary.json", dir_ / "summary-outside.json");
  fs::create_symlink(dir_ / "summary-outside.json", s / "summary.json");
  expect_merge_refused("linked-summary", "summary.json: is a symbolic link");

  const auto r = in_dir("merge --out merged s0 s1");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(text_of(dir_ / "merged" / csv), secret);
}

TEST_F(ReadBack, MergeAnswersATamperedSummaryWithExitTwoNamingTheField) {
  make_shards();
  const nlohmann::json summary = nlohmann::json::parse(text_of(dir_ / "s1" / "summary.json"));
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>> cases = {
      {[](nlohmann::json& j) { j["shard"]["count"] = 0; },
       "summary.json: shard.count: must be >= 1"},
      {[](nlohmann::json& j) { j["shard"]["count"] = 9223372036854775808ULL; },
       "summary.json: shard.count: must be at most"},
      {[](nlohmann::json& j) { j["shard"]["index"] = 2; },
       "summary.json: shard.index: must be at most 1 (shard.count is 2)"},
      {[](nlohmann::json& j) { j["shard"] = "1/2"; }, "summary.json: shard: expected an object"},
      {[](nlohmann::json& j) { j["trajectories"] = 5; },
       "summary.json: trajectories: expected a string, got 5"},
      {[](nlohmann::json& j) { j["trajectories"] = "some"; },
       "summary.json: trajectories: expected all, failures or none"},
      {[](nlohmann::json& j) { j["threads"] = "x"; },
       "summary.json: threads: expected a whole number, got \"x\""},
      {[](nlohmann::json& j) { j["record"] = nullptr; },
       "summary.json: record: expected an object, got null"},
      {[](nlohmann::json& j) { j["record"]["git_revision"] = 1; },
       "summary.json: record.git_revision: expected a string"},
      {[](nlohmann::json& j) { j["scenario_file"] = 7; },
       "summary.json: scenario_file: expected a string, got 7"},
      // Text read back reaches OMPL's logs and SQL as data: a line break cannot be in it.
      {[](nlohmann::json& j) { j["planner"] = "hover\nsystem"; },
       "summary.json: planner: holds a control character: 'hover\\x0asystem'"},
      {[](nlohmann::json& j) { j["record"]["git_revision"] = "abc\x7f"; },
       "summary.json: record.git_revision: holds a control character"},
      {[](nlohmann::json& j) { j["wall_time_s"] = -1; }, "summary.json: wall_time_s: expected"},
      {[](nlohmann::json& j) { j.erase("episodes"); }, "summary.json: episodes: missing"},
  };
  for (const auto& [change, message] : cases) {
    const fs::path s = copy_of_s1("tampered");
    nlohmann::json j = summary;
    change(j);
    std::ofstream(s / "summary.json", std::ios::trunc) << j.dump(2);
    expect_merge_refused("tampered", message);
  }
  std::ofstream(dir_ / "tampered" / "summary.json", std::ios::trunc) << "[1, 2]";
  expect_merge_refused("tampered", "summary.json: not a JSON object");
}

// The harness's entry point: text and a file name in, SummaryFile or InputError out.
TEST(ReadSummaryJson, ChecksEveryFieldItReadsWithoutANlohmannException) {
  const std::string good = R"({"scenario": "a", "scenario_file": "a.yaml", "planner": "hover",
    "planner_config": {}, "seed": 18446744073709551615, "threads": 2, "episodes": 3,
    "success_ci95": [0.1, 0.9], "wall_time_s": 1.5,
    "shard": {"index": 1, "count": 2, "first_episode": 3, "end_episode": 6}})";
  const SummaryFile s = read_summary_json(good, "s/summary.json");
  EXPECT_EQ(s.seed, 18446744073709551615ULL);
  EXPECT_EQ(s.shard.index, 1);
  EXPECT_EQ(s.end_episode, 6);
  for (const std::string& bad : std::vector<std::string>{
           "{", "null",
           R"({"scenario": "a", "scenario_file": "a.yaml", "planner": "hover", "planner_config": {},
        "seed": -1})",
           R"({"scenario": "a", "scenario_file": "a.yaml", "planner": "hover", "planner_config": {},
        "seed": 1, "threads": 1e400})"}) {
    SCOPED_TRACE(bad);
    try {
      read_summary_json(bad, "s/summary.json");
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("s/summary.json: ", 0), 0u) << e.what();
    }
  }
}

// Waits (polling the file system: an event, not a fixed time) until `done` holds.
bool wait_for(const std::function<bool()>& done) {
  for (int i = 0; i < 6000; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

int lines_in(const fs::path& file) {
  const std::string text = text_of(file);
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

TEST_F(ReadBack, ResumeRefusesATruncatedOrMissingTrajectoryFileInTheKeptPart) {
  const std::string run = "run " + kTiny + " --quiet --episodes 200000 --out r";
  const fs::path partial = dir_ / "r.partial";
  const auto pid = std::stoi(run_command("cd '" + dir_.string() + "' && { " + QUADPLAN_BINARY +
                                         " " + run + " >/dev/null 2>&1 & echo $!; }")
                                 .out);
  ASSERT_TRUE(wait_for([&] { return lines_in(partial / run_folder::kEpisodesFile) >= 3; }));
  run_command("kill -KILL " + std::to_string(pid));
  ASSERT_TRUE(wait_for([&] { return !fs::exists("/proc/" + std::to_string(pid)); }));
  ASSERT_TRUE(fs::exists(partial / kResumeFile));

  const std::string kept = text_of(partial / run_folder::trajectory_file(1));
  drop_last_line(partial / run_folder::trajectory_file(1));
  auto r = in_dir(run + " --resume");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("episode-0000001.csv: expected 21 rows"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cannot be resumed"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(partial / kResumeFile));
  EXPECT_FALSE(fs::exists(dir_ / "r"));

  std::ofstream(partial / run_folder::trajectory_file(1), std::ios::trunc) << kept;
  fs::remove(partial / run_folder::obstacles_file(2));
  r = in_dir(run + " --resume");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("episode-0000002-obstacles.csv: missing"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(partial / kResumeFile));
  EXPECT_FALSE(fs::exists(dir_ / "r"));
}

}  // namespace
}  // namespace quadplan
