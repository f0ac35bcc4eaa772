// mpirun -np 3 (oversubscribed on 2 cores) gives the folder one process writes (run, bench and
// stress); a bad input or a rank that dies ends the command with a message, never a hang.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/tools/run_folder_compare.hpp"
#include "tests/tools/run_quadplan.hpp"
#include "tools/run_folder.hpp"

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

// Shell: once `[ READY ]` holds (at most 4 s), kills rank 1 of the mpirun of `quadplan COMMAND
// ... --out k`, says "killed", and waits for mpirun to end.
std::string kill_rank_one(const std::string& command, const std::string& ready) {
  return "for i in $(seq 400); do [ " + ready +
         " ] && break; sleep 0.01; done; "
         "for i in $(seq 200); do for p in $(pgrep -f 'quadplan " +
         command +
         " .* --out k$'); do "
         "if tr '\\0' '\\n' < /proc/$p/environ 2>/dev/null | grep -qx OMPI_COMM_WORLD_RANK=1; "
         "then kill -9 $p; echo killed; break 2; fi; done; sleep 0.05; done; "
         "while pgrep -f 'mpirun.* --out k$' >/dev/null; do sleep 0.1; done";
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
  for (const char* clock : {"wall_time_s", "threads", "record"}) summary.erase(clock);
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

TEST_F(MpiTest, BadInputExitsTwoOnEveryRank) {
  auto r = in_dir(kMpirun + quadplan_ + " run " + kDefault + " --quiet --set planner.depth=0");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("planner.depth"), std::string::npos) << r.out;
  r = in_dir(kMpirun + quadplan_ + " stress " + kDefault + " --quiet --method annealing --out s");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--method annealing"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "s"));
}

// A helper rank killed mid-run: mpirun ends the run with a message naming it, and rank 0's
// folder can be resumed (here by one process) into the whole run.
TEST_F(MpiTest, ARankThatDiesEndsTheRunAndItResumes) {
  const std::string run = " run " + kTiny + " --quiet --episodes 2000 --out ";
  const auto r = in_dir("( " + kMpirun + quadplan_ + run + "k > mpirun.log 2>&1 & ) ; " +
                        kill_rank_one("run", "-s k.partial/episodes.jsonl"));
  ASSERT_NE(r.out.find("killed"), std::string::npos) << r.out;
  const std::string log = text_of(dir_ / "mpirun.log");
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
  const std::string stress = std::string(QUADPLAN_SOURCE_DIR) +
                             "/scenarios/moving.yaml --method random --episodes 100000 --quiet "
                             "--out k";
  const auto r = in_dir("( ( " + kMpirun + quadplan_ + " stress " + stress +
                        " > mpirun.log 2>&1; echo \"status $?\" >> mpirun.log ) & ) ; " +
                        kill_rank_one("stress", "-d k.partial"));
  ASSERT_NE(r.out.find("killed"), std::string::npos) << r.out;
  const std::string log = text_of(dir_ / "mpirun.log");
  EXPECT_NE(log.find("rank 1"), std::string::npos) << log;
  EXPECT_EQ(log.find("status 0"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir_ / "k"));
  EXPECT_FALSE(fs::exists(dir_ / "k.partial"));
}

}  // namespace
}  // namespace quadplan
