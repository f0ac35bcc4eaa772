// mpirun -np 3 (oversubscribed on 2 cores) gives the folder one process writes (run, bench and
// stress); a bad input or a rank that dies ends the command with a message, never a hang.
#include <gtest/gtest.h>

#include <signal.h>

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/tools/background_run.hpp"
#include "tests/tools/run_folder_compare.hpp"
#include "tests/tools/run_quadplan.hpp"
#include "tools/runs/run_folder.hpp"

namespace quadplan {
namespace {
namespace fs = std::filesystem;
using testing::run_command;
using testing::text_of;

const std::string kDefault = std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/default.yaml";
const std::string kTiny = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/tiny.yaml";
const std::string kBench = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/tiny-bench.yaml";
// Under AddressSanitizer the ranks skip only the leak check: OpenMPI's components, unloaded at
// MPI_Finalize, leave allocations that LeakSanitizer cannot trace (one frame, "<unknown
// module>"), so no suppression can name them. Memory errors and undefined behaviour still stop a
// rank.
#if defined(__SANITIZE_ADDRESS__)
constexpr const char* kRankSanitizers = "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 ";
#else
constexpr const char* kRankSanitizers = "";
#endif
// As root mpirun needs --allow-run-as-root; 3 ranks on 2 cores need --oversubscribe. A timeout
// turns a hang into a failure.
const std::string kMpirun = std::string(kRankSanitizers) +
                            "OMPI_MCA_btl_vader_single_copy_mechanism=none timeout 120 mpirun "
                            "--allow-run-as-root --oversubscribe -np 3 ";

std::vector<nlohmann::json> episodes_of(const fs::path& dir) {
  return testing::episodes_without_times(dir);
}

// Every trajectory file's bytes, by name.
std::map<std::string, std::string> trajectories_of(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry :
       fs::recursive_directory_iterator(dir / run_folder::kTrajectoriesFolder)) {
    if (entry.is_regular_file())
      files[entry.path().lexically_relative(dir).string()] = text_of(entry.path());
  }
  return files;
}

// The PID of rank `rank` of the mpirun of `quadplan COMMAND ... --out k`, once it has started
// (0 if none did by the deadline).
int rank_pid(const std::string& command, int rank) {
  int pid = 0;
  testing::wait_until([&] {
    const std::string pids = run_command("pgrep -f 'quadplan " + command + " .* --out k$'").out;
    std::istringstream list(pids);
    for (int p = 0; list >> p;) {
      const std::string env = text_of("/proc/" + std::to_string(p) + "/environ");
      if (env.find("OMPI_COMM_WORLD_RANK=" + std::to_string(rank) + '\0') != std::string::npos) {
        pid = p;
        return true;
      }
    }
    return false;
  });
  return pid;
}

// Whether `pid` (not the test's child) is stopped or gone: after SIGSTOP, it is once this holds.
bool stopped_or_gone(int pid) {
  const std::string stat = text_of("/proc/" + std::to_string(pid) + "/stat");
  const std::size_t paren = stat.rfind(')');
  if (paren == std::string::npos) return true;
  const char state = stat[paren + 2];
  return state == 'T' || state == 'Z';
}

// Holds rank 0 still (SIGSTOP) until `ready` holds while it is held: then kills rank 1, lets rank
// 0 go on and returns true. Rank 0 writes the folder, so the command cannot finish, nor pass
// `ready` unseen, before rank 1 dies: no race with how fast the ranks fly (2000 tiny episodes
// take under a second). False if no ranks were found or rank 0 ended first.
bool kill_rank_one(const std::string& command, const std::function<bool()>& ready) {
  const int rank0 = rank_pid(command, 0), rank1 = rank_pid(command, 1);
  if (rank0 == 0 || rank1 == 0) return false;
  bool killed = false;
  testing::wait_until([&] {
    if (!fs::exists("/proc/" + std::to_string(rank0))) return true;  // ended first
    ::kill(rank0, SIGSTOP);
    testing::wait_until([&] { return stopped_or_gone(rank0); });
    if (ready()) {
      ::kill(rank1, SIGKILL);
      killed = true;
    }
    ::kill(rank0, SIGCONT);
    return killed;
  });
  return killed;
}

class MpiTest : public testing::TempDirTest {
 protected:
  testing::CommandResult in_dir(const std::string& command) {
    return run_command("cd '" + dir_.string() + "' && " + command + " 2>&1");
  }
  const std::string quadplan_ = QUADPLAN_BINARY;
};

TEST_F(MpiTest, ThreeRanksWriteWhatOneProcessWrites) {
  const std::string run = " run " + kDefault + " --quiet --episodes 30 --out ";
  ASSERT_EQ(in_dir(quadplan_ + run + "one").status, 0);
  const auto r = in_dir(kMpirun + quadplan_ + run + "three --threads 2");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(episodes_of(dir_ / "one"), episodes_of(dir_ / "three"));
  EXPECT_TRUE(trajectories_of(dir_ / "one") == trajectories_of(dir_ / "three"));
  EXPECT_EQ(text_of(dir_ / "one" / "scenario.yaml"), text_of(dir_ / "three" / "scenario.yaml"));
  const auto success = [&](const char* out) {
    return nlohmann::json::parse(text_of(dir_ / out / "summary.json"))["success_fraction"];
  };
  EXPECT_EQ(success("one"), success("three"));
}

// A plugin loaded on every rank (the resolved section names its library absolutely), with
// discrete actions and with continuous ones (the ranks send the directions flown).
TEST_F(MpiTest, APluginPlannerOverThreeRanksWritesWhatOneProcessWrites) {
  for (const std::string actions : {"discrete", "continuous"}) {
    SCOPED_TRACE(actions);
    const std::string planner =
        " --set task.actions=" + actions +
        " --set 'planner={kind: plugin, library: " + QUADPLAN_PLUGIN_GREEDY + "}'";
    const std::string run = " run " + kDefault + " --quiet --episodes 12" + planner + " --out ";
    ASSERT_EQ(in_dir(quadplan_ + run + actions + "-one").status, 0);
    const auto r = in_dir(kMpirun + quadplan_ + run + actions + "-three --threads 2");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(episodes_of(dir_ / (actions + "-one")), episodes_of(dir_ / (actions + "-three")));
    EXPECT_TRUE(trajectories_of(dir_ / (actions + "-one")) ==
                trajectories_of(dir_ / (actions + "-three")));
  }
}

TEST_F(MpiTest, ABenchOverThreeRanksEqualsOneProcess) {
  const std::string bench = " bench " + kBench + " --quiet --episodes 6 --out ";
  ASSERT_EQ(in_dir(quadplan_ + bench + "one").status, 0);
  const auto r = in_dir(kMpirun + quadplan_ + bench + "three");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* label : {"hover", "greedy", "uniform2"}) {
    SCOPED_TRACE(label);
    EXPECT_EQ(episodes_of(dir_ / "one" / label), episodes_of(dir_ / "three" / label));
    EXPECT_TRUE(trajectories_of(dir_ / "one" / label) == trajectories_of(dir_ / "three" / label));
  }
}

// A stress search's files without what the clock and the command line put in them.
std::map<std::string, std::string> stress_files_of(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file() || entry.path().extension() == ".png") continue;
    files[entry.path().lexically_relative(dir).string()] = text_of(entry.path());
  }
  nlohmann::json summary = nlohmann::json::parse(files.at("summary.json"));
  for (const char* clock : {"wall_time_s", "decisions_per_s", "threads", "record"}) {
    summary.erase(clock);
  }
  files["summary.json"] = summary.dump(2);
  return files;
}

// Each batch is flown by all ranks and the method sees it whole: the same search, iteration by
// iteration, with the same failures kept, shrunk and replayed.
TEST_F(MpiTest, AStressSearchOverThreeRanksIsTheOneProcessSearch) {
  const std::string cone = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/cone.yaml";
  struct Case {
    std::string args;
    int failures_at_least;
  };
  for (const Case& c : {Case{cone + " --method cem --episodes 300 --keep 3 --shrink", 3},
                        Case{cone + " --method subset --episodes 300 --keep 3", 3},
                        Case{std::string(QUADPLAN_SOURCE_DIR) +
                                 "/scenarios/walkers.yaml --method ast --episodes 150 --param "
                                 "probe_episodes=30 --keep 3",
                             3},
                        Case{std::string(QUADPLAN_SOURCE_DIR) +
                                 "/scenarios/moving.yaml --method cem --episodes 300 --keep 3",
                             20}}) {
    SCOPED_TRACE(c.args);
    fs::remove_all(dir_ / "one");
    fs::remove_all(dir_ / "three");
    ASSERT_EQ(in_dir(quadplan_ + " stress " + c.args + " --quiet --out one").status, 0);
    const auto r =
        in_dir(kMpirun + quadplan_ + " stress " + c.args + " --quiet --threads 2 " + "--out three");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto one = stress_files_of(dir_ / "one");
    EXPECT_TRUE(one == stress_files_of(dir_ / "three"));
    const nlohmann::json summary = nlohmann::json::parse(one.at("summary.json"));
    EXPECT_GE(summary["failures_found"].get<int>(), c.failures_at_least) << summary;
  }
}

// A planner of the user's own as a process, one per worker on every rank, some of them killed
// mid-episode: those episodes end with planner_error (failures the search finds like any other)
// and the search over three ranks is still the one-process search.
TEST_F(MpiTest, AProcessPlannerUnderThreeRanksIsTheOneProcessSearch) {
  const std::string planner =
      " --set 'planner={kind: process, command: [python3, " + std::string(QUADPLAN_SOURCE_DIR) +
      "/tests/planners/process_test_planner.py], params: {fail: kill, at_step: 10, every: 7}}'";
  const std::string args = std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/moving.yaml" + planner +
                           " --method subset --episodes 200 --keep 3 --quiet";
  ASSERT_EQ(in_dir(quadplan_ + " stress " + args + " --out one").status, 0);
  const auto r = in_dir(kMpirun + quadplan_ + " stress " + args + " --threads 2 --out three");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto one = stress_files_of(dir_ / "one");
  EXPECT_TRUE(one == stress_files_of(dir_ / "three"));
  const nlohmann::json summary = nlohmann::json::parse(one.at("summary.json"));
  EXPECT_GE(summary["failures_found"].get<int>(), 3) << summary;
  EXPECT_NE(one.at("summary.json").find("planner_error"), std::string::npos);
}

// A stress search of a plugin commanding continuous directions: the ranks send each failure's
// directions for the replay's check, and the search is the one-process search.
TEST_F(MpiTest, AContinuousPluginStressOverThreeRanksIsTheOneProcessSearch) {
  const std::string stress = " stress " + std::string(QUADPLAN_SOURCE_DIR) +
                             "/scenarios/moving.yaml --set task.actions=continuous --set "
                             "'planner={kind: plugin, library: " +
                             QUADPLAN_PLUGIN_GREEDY +
                             "}' --method subset --episodes 120 "
                             "--keep 2 --quiet --out ";
  ASSERT_EQ(in_dir(quadplan_ + stress + "stress-one").status, 0);
  const auto r = in_dir(kMpirun + quadplan_ + stress + "stress-three --threads 2");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto one = stress_files_of(dir_ / "stress-one");
  EXPECT_TRUE(one == stress_files_of(dir_ / "stress-three"));
  const nlohmann::json summary = nlohmann::json::parse(one.at("summary.json"));
  ASSERT_GE(summary["failures"].size(), 1u) << summary;
  for (const auto& f : summary["failures"]) EXPECT_TRUE(f["diverged_at_decision"].is_null()) << f;
}

TEST_F(MpiTest, BadInputExitsTwoOnEveryRank) {
  auto r = in_dir(kMpirun + quadplan_ + " run " + kDefault + " --quiet --set planner.depth=0");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("planner.depth"), std::string::npos) << r.out;
  r = in_dir(kMpirun + quadplan_ + " stress " + kDefault + " --quiet --method annealing --out s");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--method annealing"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "s"));
}

// mpirun in the background, as the test's child: how it ended is seen exactly.
std::unique_ptr<testing::BackgroundRun> start_mpirun(const fs::path& dir, const std::string& args) {
  return std::make_unique<testing::BackgroundRun>(
      testing::BackgroundRun::Options{.dir = dir,
                                      .args = kMpirun + QUADPLAN_BINARY + args,
                                      .log = dir / "mpirun.log",
                                      .program = "env"});
}

// A helper rank killed mid-run: mpirun ends the run with a message naming it, and rank 0's
// folder can be resumed (here by one process) into the whole run.
TEST_F(MpiTest, ARankThatDiesEndsTheRunAndItResumes) {
  const std::string run = " run " + kTiny + " --quiet --episodes 2000 --out ";
  const auto mpirun = start_mpirun(dir_, run + "k");
  ASSERT_TRUE(kill_rank_one("run", [&] {
    std::error_code ec;
    return fs::file_size(dir_ / "k.partial" / "episodes.jsonl", ec) > 0 && !ec;
  })) << mpirun->log();
  const testing::Ending ending = mpirun->wait();
  EXPECT_TRUE(ending.ended && !ending.exited_with(0)) << ending;
  const std::string log = mpirun->log();
  EXPECT_NE(log.find("rank 1"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir_ / "k"));
  ASSERT_TRUE(fs::exists(dir_ / "k.partial"));
  const auto resumed = in_dir(quadplan_ + run + "k --threads 2 --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  ASSERT_EQ(in_dir(quadplan_ + run + "whole --threads 2").status, 0);
  EXPECT_EQ(episodes_of(dir_ / "whole"), episodes_of(dir_ / "k"));
}

// A search has nothing to resume: a dead rank ends it at once, naming the rank, and what it was
// writing is removed.
TEST_F(MpiTest, ARankThatDiesEndsTheStressSearch) {
  const std::string stress = " stress " + std::string(QUADPLAN_SOURCE_DIR) +
                             "/scenarios/moving.yaml --method random --episodes 100000 --quiet "
                             "--out k";
  const auto mpirun = start_mpirun(dir_, stress);
  ASSERT_TRUE(kill_rank_one("stress", [&] { return fs::is_directory(dir_ / "k.partial"); }))
      << mpirun->log();
  const testing::Ending ending = mpirun->wait();
  EXPECT_TRUE(ending.ended && !ending.exited_with(0)) << ending;
  const std::string log = mpirun->log();
  EXPECT_NE(log.find("rank 1"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir_ / "k"));
  EXPECT_FALSE(fs::exists(dir_ / "k.partial"));
}

}  // namespace
}  // namespace quadplan
