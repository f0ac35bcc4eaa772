// Past one process: shards joined by `quadplan merge`, and runs resumed after SIGKILL or SIGINT,
// each compared with one uninterrupted run (every field but the wall-clock ones).
#include <gtest/gtest.h>

#include <signal.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/tools/background_run.hpp"
#include "tests/tools/run_folder_compare.hpp"
#include "tests/tools/run_quadplan.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/run_folder.hpp"

namespace quadplan {
namespace {
namespace fs = std::filesystem;
using testing::quadplan;
using testing::run_command;
using testing::text_of;

const std::string kDefault = std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/default.yaml";
const std::string kBench = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/tiny-bench.yaml";

// The episodes file without what the clock decides.
std::vector<nlohmann::json> episodes_of(const fs::path& dir) {
  return testing::episodes_without_times(dir);
}

// PREFIX then N ("k12"), appended: GCC 12 at -O2 takes the insert inside "k" + std::to_string(12)
// for an overlapping memcpy (-Wrestrict; a known false positive, GCC PR105651).
std::string numbered(const char* prefix, int n) {
  std::string name = prefix;
  name += std::to_string(n);
  return name;
}

nlohmann::json summary_of(const fs::path& dir) {
  nlohmann::json j = nlohmann::json::parse(text_of(dir / run_folder::kSummaryFile));
  for (const char* key : {"mean_decision_time_s", "p50_decision_time_s", "p99_decision_time_s",
                          "wall_time_s", "record", "threads"}) {
    j.erase(key);
  }
  return j;
}

// Every file under `dir` but the summary and episodes, with its bytes.
std::map<std::string, std::string> files_of(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string name = entry.path().lexically_relative(dir).string();
    if (!entry.is_regular_file() || name == kOutputMarker) continue;
    if (entry.path().filename() == run_folder::kSummaryFile) continue;
    if (entry.path().filename() == run_folder::kEpisodesFile) continue;
    if (entry.path().filename() == "bench.json" || entry.path().filename() == "table.md") continue;
    files[name] = text_of(entry.path());
  }
  return files;
}

void expect_same_run(const fs::path& want, const fs::path& got) {
  SCOPED_TRACE(got.string());
  EXPECT_EQ(episodes_of(want), episodes_of(got));
  EXPECT_EQ(summary_of(want), summary_of(got));
  EXPECT_TRUE(files_of(want) == files_of(got)) << "the trajectory files differ";
}

class ScaleTest : public testing::TempDirTest {
 protected:
  testing::CommandResult in_dir(const std::string& args) {
    return run_command("cd '" + dir_.string() + "' && " + QUADPLAN_BINARY + " " + args + " 2>&1");
  }
  // quadplan in the background, in the test's folder. `nice`: it runs only when the test is not
  // runnable, so that it cannot run far past what the test last saw of it.
  std::unique_ptr<testing::BackgroundRun> start(const std::string& args, bool nice = false) {
    return std::make_unique<testing::BackgroundRun>(testing::BackgroundRun::Options{
        .dir = dir_, .args = args, .log = dir_ / "background.log", .nice = nice});
  }
  // Lines written so far into DIR.partial's episodes file.
  int written(const std::string& out) {
    const std::string text = text_of(dir_ / (out + ".partial") / run_folder::kEpisodesFile);
    return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  }
};

TEST_F(ScaleTest, ThreeShardsMergedEqualTheWholeRun) {
  const std::string run = "run " + kDefault + " --quiet --episodes 10 ";
  ASSERT_EQ(in_dir(run + "--out whole").status, 0);
  for (int k = 0; k < 3; ++k) {
    const auto r =
        in_dir(run + "--threads 2 --shard " + std::to_string(k) + "/3 --out s" + std::to_string(k));
    ASSERT_EQ(r.status, 0) << r.out;
  }
  const nlohmann::json shard = nlohmann::json::parse(text_of(dir_ / "s1" / "summary.json"));
  EXPECT_EQ(shard["shard"]["first_episode"], 3);
  EXPECT_EQ(shard["shard"]["end_episode"], 6);
  EXPECT_EQ(shard["episodes"], 3);
  const auto merged = in_dir("merge --out merged s2 s0 s1");
  ASSERT_EQ(merged.status, 0) << merged.out;
  expect_same_run(dir_ / "whole", dir_ / "merged");
}

// A process planner killed in some episodes: those end with planner_error (its stderr kept in
// the record), the run goes on, and shards of it merge into the whole run, errors and all.
TEST_F(ScaleTest, APlannerProcessKilledMidRunEndsOnlyItsEpisodes) {
  const std::string run = "run " + kDefault +
                          " --quiet --episodes 9 --set 'planner={kind: process, command: "
                          "[python3, " +
                          std::string(QUADPLAN_SOURCE_DIR) +
                          "/tests/planners/process_test_planner.py], params: {fail: kill, "
                          "at_step: 4, every: 2}}' ";
  const auto whole = in_dir(run + "--threads 2 --out whole");
  ASSERT_EQ(whole.status, 0) << whole.out;
  EXPECT_NE(whole.out.find("| planner errors |"), std::string::npos) << whole.out;
  int errors = 0;
  std::istringstream lines(text_of(dir_ / "whole" / run_folder::kEpisodesFile));
  for (std::string line; std::getline(lines, line);) {
    const nlohmann::json e = nlohmann::json::parse(line);
    EXPECT_EQ(e["outcome"] == "planner_error", e["seed"].get<std::uint64_t>() % 2 == 0) << line;
    if (e["outcome"] != "planner_error") continue;
    ++errors;
    EXPECT_EQ(e["steps"], 4);
    EXPECT_NE(e["planner_error"].get<std::string>().find(
                  "was killed by signal 9 (decision 4); its stderr ended: failing on purpose"),
              std::string::npos)
        << line;
  }
  EXPECT_GT(errors, 0);
  EXPECT_LT(errors, 9);
  const nlohmann::json summary = nlohmann::json::parse(text_of(dir_ / "whole" / "summary.json"));
  EXPECT_EQ(summary["planner_errors"], errors);
  for (int k = 0; k < 2; ++k) {
    ASSERT_EQ(
        in_dir(run + "--shard " + std::to_string(k) + "/2 --out s" + std::to_string(k)).status, 0);
  }
  const auto merged = in_dir("merge --out merged s0 s1");
  ASSERT_EQ(merged.status, 0) << merged.out;
  expect_same_run(dir_ / "whole", dir_ / "merged");
}

TEST_F(ScaleTest, BadMergesExitTwoNamingTheShardAndWriteNothing) {
  const std::string run = "run " + kDefault + " --quiet --episodes 6 ";
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(
        in_dir(run + "--shard " + std::to_string(k) + "/3 --out s" + std::to_string(k)).status, 0);
  }
  ASSERT_EQ(in_dir(run + "--seed 9 --shard 2/3 --out other-seed").status, 0);
  ASSERT_EQ(in_dir(run + "--shard 1/2 --out halves").status, 0);
  ASSERT_EQ(in_dir(run + "--shard 2/3 --trajectories none --out no-files").status, 0);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"s0 s1", "shard 2 of 3 is missing"},
      {"s0 s1 s1", "given twice"},
      {"s0 s1 other-seed", "other-seed: scenario.yaml differs"},
      {"s0 s1 halves", "halves: is shard 1 of 2"},
      {"s0 s1 no-files", "--trajectories differs"},
      {"s0 s1 nowhere", "nowhere: no such folder"},
  };
  for (const auto& [shards, message] : cases) {
    SCOPED_TRACE(shards);
    const auto r = in_dir("merge --out merged " + shards);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "merged"));
    EXPECT_FALSE(fs::exists(dir_ / "merged.partial"));
  }
  // A shard folder with an episode missing from its episodes file.
  fs::copy(dir_ / "s2", dir_ / "cut", fs::copy_options::recursive);
  const std::string lines = text_of(dir_ / "cut" / "episodes.jsonl");
  std::ofstream(dir_ / "cut" / "episodes.jsonl") << lines.substr(0, lines.find('\n') + 1);
  const auto r = in_dir("merge --out merged s0 s1 cut");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("cut: "), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "merged"));
}

TEST_F(ScaleTest, BenchShardsMergedEqualTheWholeBench) {
  const std::string bench = "bench " + kBench + " --quiet --episodes 5 --sweep seed=1,2 ";
  ASSERT_EQ(in_dir(bench + "--out whole").status, 0);
  for (int k = 0; k < 2; ++k) {
    const auto r =
        in_dir(bench + "--shard " + std::to_string(k) + "/2 --out s" + std::to_string(k));
    ASSERT_EQ(r.status, 0) << r.out;
  }
  const auto merged = in_dir("merge --out merged s1 s0");
  ASSERT_EQ(merged.status, 0) << merged.out;
  for (const auto& entry : fs::recursive_directory_iterator(dir_ / "whole")) {
    if (entry.path().filename() != run_folder::kSummaryFile) continue;
    const fs::path run = entry.path().parent_path().lexically_relative(dir_ / "whole");
    expect_same_run(dir_ / "whole" / run, dir_ / "merged" / run);
  }
  nlohmann::json want = nlohmann::json::parse(text_of(dir_ / "whole" / "bench.json"));
  nlohmann::json got = nlohmann::json::parse(text_of(dir_ / "merged" / "bench.json"));
  const auto success = [](const nlohmann::json& bench) {
    std::vector<double> fractions;
    for (const auto& r : bench["sweep"]["results"]) {
      for (const auto& p : r["planners"]) fractions.push_back(p["success_fraction"]);
    }
    return fractions;
  };
  EXPECT_EQ(success(want), success(got));
  EXPECT_FALSE(got.contains("shard"));

  // A label that leaves the bench folder is refused, naming the file and the field.
  const fs::path bad = dir_ / "s1" / "bench.json";
  nlohmann::json edited = nlohmann::json::parse(text_of(bad));
  edited["sweep"]["results"][0]["planners"][0]["label"] = "../elsewhere";
  std::ofstream(bad) << edited.dump(2);
  const auto refused = in_dir("merge --out refused s0 s1");
  EXPECT_EQ(refused.status, 2) << refused.out;
  EXPECT_NE(refused.out.find("bench.json: sweep.results[0].planners[0].label: '../elsewhere'"),
            std::string::npos)
      << refused.out;
  EXPECT_FALSE(fs::exists(dir_ / "refused"));
}

// Killed at several moments (SIGKILL: nothing runs at the end), then resumed: the same folder.
// Each kill is sent while the run is held still (SIGSTOP) with at least `after` episodes
// written, so even the late kill (30 of 40) cannot miss a run that has finished meanwhile.
TEST_F(ScaleTest, ARunKilledAtAnyMomentAndResumedEqualsAnUninterruptedRun) {
  const std::string run = "run " + kDefault + " --quiet --episodes 40 --threads 2 --out ";
  ASSERT_EQ(in_dir(run + "whole").status, 0);
  for (const int after : {1, 12, 30}) {
    SCOPED_TRACE("killed after " + std::to_string(after) + " episodes");
    const std::string out = numbered("k", after);
    const auto killed = start(run + out, /*nice=*/true);
    ASSERT_TRUE(killed->stop_when([&] { return written(out) >= after; }))
        << "not held before it ended: " << killed->ending() << "\n"
        << killed->log();
    killed->send(SIGKILL);
    EXPECT_TRUE(killed->wait().ended_by(SIGKILL));
    ASSERT_TRUE(fs::exists(dir_ / (out + ".partial")));
    EXPECT_LT(written(out), 40);
    const auto resumed = in_dir(run + out + " --resume");
    ASSERT_EQ(resumed.status, 0) << resumed.out;
    expect_same_run(dir_ / "whole", dir_ / out);
  }
}

// A run killed before it wrote its start (.quadplan-owner and trajectories/ but no .quadplan-run)
// is claimed afresh by --resume: claim file and lock included, so a second kill leaves a folder
// that still resumes, and a second writer meanwhile is told who writes it.
TEST_F(ScaleTest, AResumeClaimsAndLocksTheFolderLikeAFreshRun) {
  const std::string run = "run " + kDefault + " --quiet --episodes 40 --out ";
  ASSERT_EQ(in_dir(run + "whole").status, 0);
  const fs::path partial = dir_ / "e.partial";
  auto killed = start(run + "e");
  ASSERT_TRUE(killed->stop_when([&] { return fs::exists(partial / ".quadplan-owner"); }))
      << killed->ending();
  killed->send(SIGKILL);
  EXPECT_TRUE(killed->wait().ended_by(SIGKILL));
  // What a kill just after the claim leaves, whatever the kill above met.
  for (const auto& entry : fs::directory_iterator(partial)) {
    const std::string name = entry.path().filename().string();
    if (name != ".quadplan-owner" && name != "trajectories") fs::remove_all(entry.path());
  }
  fs::create_directories(partial / "trajectories");

  killed = start(run + "e --resume");
  // Held still while the second writer tries: it cannot finish meanwhile.
  ASSERT_TRUE(killed->stop_when([&] { return written("e") >= 3; })) << killed->ending();
  EXPECT_TRUE(fs::exists(partial / ".quadplan-owner"));
  const auto second = in_dir(run + "e --resume");
  EXPECT_EQ(second.status, 1) << second.out;
  EXPECT_NE(second.out.find("e is being written by PID " + std::to_string(killed->pid())),
            std::string::npos)
      << second.out;
  killed->send(SIGKILL);
  EXPECT_TRUE(killed->wait().ended_by(SIGKILL));
  ASSERT_TRUE(fs::exists(partial / kResumeFile));
  const int kept = written("e");

  const auto resumed = in_dir(run + "e --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  EXPECT_GE(kept, 3);
  expect_same_run(dir_ / "whole", dir_ / "e");
}

// SIGINT is sent while the run is held still with 5 episodes written: it cannot have finished.
// A run that died by the signal, or exited 0 or 1, fails the status check.
TEST_F(ScaleTest, SigintExits130KeepsThePartialFolderAndResumes) {
  const std::string run = "run " + kDefault + " --quiet --episodes 40 --out ";
  ASSERT_EQ(in_dir(run + "whole").status, 0);
  const auto stopped = start(run + "i");
  ASSERT_TRUE(stopped->stop_when([&] { return written("i") >= 5; })) << stopped->ending();
  stopped->send(SIGINT);
  stopped->resume();
  const testing::Ending ending = stopped->wait();
  EXPECT_TRUE(ending.exited_with(130)) << ending << "\n" << stopped->log();
  const std::string log = stopped->log();
  EXPECT_NE(log.find("continue with:"), std::string::npos) << log;
  EXPECT_NE(log.find("--resume"), std::string::npos) << log;
  ASSERT_TRUE(fs::exists(dir_ / "i.partial" / kResumeFile));

  // Another planner, or another count of episodes: refused, and the folder is kept.
  auto r = in_dir(run + "i --resume --set planner.depth=2");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("the planner differs"), std::string::npos) << r.out;
  r = in_dir("run " + kDefault + " --quiet --episodes 41 --out i --resume");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("the scenario differs"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "i.partial" / kResumeFile));

  r = in_dir(run + "i --resume");
  ASSERT_EQ(r.status, 0) << r.out;
  expect_same_run(dir_ / "whole", dir_ / "i");
}

// Ctrl-C at a terminal signals the whole foreground job: the planner processes, in groups of
// their own, do not die of it mid-episode (which would record planner errors that the resumed
// run keeps); quadplan lets the episodes in flight finish, stops them, and the run resumes.
TEST_F(ScaleTest, CtrlCLeavesAProcessPlannersEpisodesWholeAndResumes) {
  const std::string run = "run " + kDefault +
                          " --quiet --episodes 30 --threads 2 --set 'planner={kind: process, "
                          "command: [python3, " +
                          std::string(QUADPLAN_SOURCE_DIR) +
                          "/tests/planners/process_test_planner.py]}' --out ";
  ASSERT_EQ(in_dir(run + "whole").status, 0);
  auto stopped = std::make_unique<testing::BackgroundRun>(testing::BackgroundRun::Options{
      .dir = dir_, .args = run + "c", .log = dir_ / "background.log", .own_group = true});
  ASSERT_TRUE(stopped->stop_when([&] { return written("c") >= 5; })) << stopped->ending();
  stopped->send_group(SIGINT);
  stopped->resume();
  const testing::Ending ending = stopped->wait();
  EXPECT_TRUE(ending.exited_with(130)) << ending << "\n" << stopped->log();
  const std::string partial = text_of(dir_ / "c.partial" / run_folder::kEpisodesFile);
  EXPECT_EQ(partial.find("planner_error"), std::string::npos) << partial;
  const auto r = in_dir(run + "c --resume");
  ASSERT_EQ(r.status, 0) << r.out;
  expect_same_run(dir_ / "whole", dir_ / "c");
}

// The exit status of a stopped run: 128 + the signal. The signal is sent while the run is held
// still once its temporary folder exists, so after quadplan has taken the signals over (one sent
// before that would end it by the default action: no status at all) and before it could finish.
TEST_F(ScaleTest, SigintAndSigtermExitWith130And143) {
  for (const auto& [signal, expected] :
       std::vector<std::pair<int, int>>{{SIGINT, 130}, {SIGTERM, 143}}) {
    SCOPED_TRACE(::strsignal(signal));
    const std::string out = numbered("s", signal);
    const auto stopped = start("run " + kDefault + " --quiet --episodes 3000 --out " + out);
    ASSERT_TRUE(stopped->stop_when([&] { return fs::exists(dir_ / (out + ".partial")); }))
        << stopped->ending();
    stopped->send(signal);
    stopped->resume();
    const testing::Ending ending = stopped->wait();
    EXPECT_TRUE(ending.exited_with(expected)) << ending << "\n" << stopped->log();
    EXPECT_FALSE(fs::exists(dir_ / out));  // stopped, not finished
  }
}

TEST_F(ScaleTest, TrajectoriesFailuresKeepsOnlyTheFailuresFiles) {
  const auto r =
      in_dir("run " + kDefault + " --quiet --episodes 10 --trajectories failures --out f");
  ASSERT_EQ(r.status, 0) << r.out;
  int failures = 0;
  for (const nlohmann::json& e : episodes_of(dir_ / "f")) {
    const bool failed = e["outcome"] != "reached";
    failures += failed;
    EXPECT_EQ(fs::exists(dir_ / "f" / run_folder::trajectory_file(e["index"])), failed);
  }
  EXPECT_GT(failures, 0);
  EXPECT_EQ(nlohmann::json::parse(text_of(dir_ / "f" / "summary.json"))["trajectories"],
            "failures");
  const auto bad = in_dir("run " + kDefault + " --quiet --trajectories some --out g");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("--trajectories some: expected all, failures or none"), std::string::npos);
  const auto shard = in_dir("run " + kDefault + " --quiet --shard 3/3 --out g");
  EXPECT_EQ(shard.status, 2);
  EXPECT_NE(shard.out.find("--shard 3/3: K must be from 0 to 2"), std::string::npos) << shard.out;
  EXPECT_FALSE(fs::exists(dir_ / "g"));
}

}  // namespace
}  // namespace quadplan
