// The learned planners through the quadplan binary, which loads the learning module on demand.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/tools/background_run.hpp"
#include "tests/tools/run_quadplan.hpp"

namespace {
namespace fs = std::filesystem;

using quadplan::testing::quadplan;
using Result = quadplan::testing::CommandResult;
using LearningCli = quadplan::testing::TempDirTest;

const std::string kSource = QUADPLAN_SOURCE_DIR;
const std::string kTiny = kSource + "/tests/data/tiny.yaml";
const std::string kShippedModel = kSource + "/scenarios/models/dqn-mlp.pt";

std::string planner(const std::string& section) {
  return " --set 'planner=" + section + "'";
}

TEST_F(LearningCli, RunsAShippedModel) {
  for (const std::string kind : {"dqn", "hybrid"}) {
    const Result r = quadplan("run " + kTiny + " --quiet --out " + (dir_ / kind).string() +
                              planner("{kind: " + kind + ", model: " + kShippedModel + "}"));
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("| tiny | " + kind + " |"), std::string::npos) << r.out;
  }
}

std::string episodes_of(const fs::path& run) {
  std::ifstream in(run / "episodes.jsonl");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST_F(LearningCli, LearnedTrajectoriesDoNotDependOnTheThreadCount) {
  // Two planners call torch (and its BLAS) at once: a BLAS that is not thread-safe (Debian's
  // libopenblas0-serial) changed some of these 40 trajectories in most runs.
  const std::string paper = kSource + "/scenarios/paper.yaml --episodes 40 --quiet";
  const std::string section =
      planner("{kind: dqn, model: " + kSource + "/scenarios/models/dqn-dueling.pt}");
  for (const int threads : {1, 2}) {
    const Result r = quadplan("run " + paper + section + " --threads " + std::to_string(threads) +
                              " --out " + (dir_ / std::to_string(threads)).string());
    ASSERT_EQ(r.status, 0) << r.out;
  }
  const std::string one = episodes_of(dir_ / "1"), two = episodes_of(dir_ / "2");
  // Decision times differ run to run; the trajectory hashes may not.
  auto hashes = [](const std::string& lines) {
    std::string out;
    for (std::size_t at = lines.find("trajectory_hash"); at != std::string::npos;
         at = lines.find("trajectory_hash", at + 1)) {
      out += lines.substr(at, 36) + "\n";
    }
    return out;
  };
  EXPECT_EQ(hashes(one), hashes(two));
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 40);
}

TEST_F(LearningCli, ModelPathsAreRelativeToTheScenarioFile) {
  const std::string scenario = write("s.yaml",
                                     "name: s\nepisodes: 1\ntask: {max_steps: 3}\n"
                                     "planner: {kind: ppo, model: m.pt}\n");
  const Result missing = quadplan("validate " + scenario);
  EXPECT_EQ(missing.status, 2) << missing.out;
  EXPECT_NE(missing.out.find("s.yaml:4: planner.model: " + (dir_ / "m.pt").string() +
                             ": no such model file"),
            std::string::npos)
      << missing.out;
}

TEST_F(LearningCli, BadModelFilesExitWithStatus2) {
  const std::string garbage = write("garbage.pt", "PK not really");
  const Result r = quadplan("run " + kTiny + " --out " + (dir_ / "out").string() +
                            planner("{kind: dqn, model: " + garbage + "}"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("garbage.pt: not a model file"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "out"));

  const Result wrong_kind =
      quadplan("validate " + kTiny + planner("{kind: ppo, model: " + kShippedModel + "}"));
  EXPECT_EQ(wrong_kind.status, 2) << wrong_kind.out;
  EXPECT_NE(wrong_kind.out.find("holds a dqn/mlp with 26 range rays, not a ppo model"),
            std::string::npos)
      << wrong_kind.out;

  const Result other_sensor = quadplan("validate " + kTiny + " --set sensor.rays=12" +
                                       planner("{kind: dqn, model: " + kShippedModel + "}"));
  EXPECT_EQ(other_sensor.status, 2) << other_sensor.out;
  EXPECT_NE(other_sensor.out.find("sensor.rays is 12"), std::string::npos) << other_sensor.out;
}

TEST_F(LearningCli, TrainWritesTheModelAndItsCurve) {
  const fs::path out = dir_ / "train";
  const Result r = quadplan("train " + kTiny + " --algo dqn --net mlp --steps 300 --quiet --out " +
                            out.string() + " --param learning_starts=100 --param report_every=100");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* file : {"model.pt", "checkpoint.pt", "learning_curve.csv", "scenario.yaml"}) {
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;
  }
  std::ifstream curve(out / "learning_curve.csv");
  std::string header;
  std::getline(curve, header);
  EXPECT_EQ(header, "env_steps,episodes,mean_return,success_rate,loss,exploration,extra");
  const Result again =
      quadplan("train " + kTiny + " --algo dqn --net mlp --steps 300 --out " + out.string());
  EXPECT_EQ(again.status, 2) << again.out;
  EXPECT_NE(again.out.find("--resume"), std::string::npos) << again.out;
}

TEST_F(LearningCli, BadTrainArgumentsExitWithStatus2AndWriteNothing) {
  const fs::path out = dir_ / "train";
  for (const std::string args :
       {"--algo a2c --net mlp", "--algo dqn --net cnn", "--algo ppo --net vae --param lr=-1",
        "--algo ppo --net vae --param nonsense", "--algo dqn --net mlp --steps 0",
        "--algo dqn --net mlp --set task.actions=continuous", "--algo distil --net mlp",
        "--algo distil --net dueling --param temperature=2",
        "--algo distil --net dueling --param targets=visits",
        "--algo distil --net dueling --param expert=nobody"}) {
    const Result r = quadplan("train " + kTiny + " " + args + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

std::string train_tiny(const fs::path& out, const std::string& more = "", int steps = 300) {
  return "train " + kTiny + " --algo dqn --net mlp --steps " + std::to_string(steps) +
         " --quiet --out " + out.string() +
         " --param learning_starts=100 --param report_every=100" + more;
}

// Mounts a tmpfs of `kib` KiB at `at` for the test's lifetime; false where it cannot (not root).
struct TmpfsMount {
  fs::path at;
  bool mounted = false;
  TmpfsMount(const fs::path& where, int kib) : at(where) {
    fs::create_directories(at);
    mounted = ::geteuid() == 0 &&
              quadplan::testing::run_command("mount -t tmpfs -o size=" + std::to_string(kib) +
                                             "k tmpfs " + at.string() + " 2>&1")
                      .status == 0;
  }
  ~TmpfsMount() {
    if (mounted) quadplan::testing::run_command("umount " + at.string());
  }
};

// Every file under `dir` whose name says it is temporary.
std::vector<std::string> temporary_files(const fs::path& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return found;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string name = entry.path().filename();
    if (name.find(".tmp") != std::string::npos || name.find(".partial") != std::string::npos) {
      found.push_back(entry.path());
    }
  }
  return found;
}

TEST_F(LearningCli, TrainPastTheFileSizeLimitExitsOneAndLeavesNoTemporaryFile) {
  // RLIMIT_FSIZE (ulimit -f, KiB in bash) makes a write past 40 KiB fail with EFBIG, as a full
  // disk fails with ENOSPC; no privileges needed. optimizer.pt (about 55 KB) is past it: that
  // write once threw from inside torch's file writer and aborted.
  const fs::path out = dir_ / "train";
  const Result r = quadplan::testing::run_command("bash -c \"trap '' XFSZ; ulimit -f 40; exec " +
                                                  std::string(QUADPLAN_BINARY) + " " +
                                                  train_tiny(out) + "\" 2>&1");
  EXPECT_EQ(r.status, 1) << r.out;  // -1 for a signal (SIGABRT)
  EXPECT_NE(r.out.find("cannot write: File too large"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  // A fresh run with no checkpoint yet keeps nothing: the folder was this process's.
  EXPECT_FALSE(fs::exists(out)) << r.out;
  EXPECT_TRUE(temporary_files(dir_).empty());
}

TEST_F(LearningCli, TrainOnAFullFileSystemExitsOneAndLeavesNoTemporaryFile) {
  // A real full disk: a 64 KiB tmpfs. Mounting needs root, as CI has: skipped only for a user
  // who is not root (tools/test accepts no other skip); as root a failed mount fails.
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  const TmpfsMount disk(dir_ / "disk", 64);
  ASSERT_TRUE(disk.mounted) << "cannot mount a tmpfs as root";
  const Result r = quadplan(train_tiny(disk.at / "train"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("cannot write: No space left on device"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_FALSE(fs::exists(disk.at / "train")) << r.out;
  EXPECT_TRUE(fs::is_empty(disk.at));
}

TEST_F(LearningCli, ResumingOnAFullFileSystemKeepsTheCheckpoint) {
  // As above: skipped only for a user who is not root.
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  const fs::path done = dir_ / "done";
  ASSERT_EQ(quadplan(train_tiny(done)).status, 0);
  std::uintmax_t bytes = 0;
  for (const auto& entry : fs::directory_iterator(done)) bytes += fs::file_size(entry.path());
  // Room for the checkpoint and a few KiB more, not for a second checkpoint beside it.
  const TmpfsMount disk(dir_ / "disk", static_cast<int>(bytes / 1024) + 24);
  ASSERT_TRUE(disk.mounted) << "cannot mount a tmpfs as root";
  const fs::path out = disk.at / "train";
  fs::create_directories(out);
  for (const char* file : {"checkpoint.pt", "checkpoint.json", "learning_curve.csv"}) {
    fs::copy_file(done / file, out / file);
  }
  const Result missing = quadplan(train_tiny(out, " --resume", 600));
  EXPECT_EQ(missing.status, 2) << missing.out;  // bad input: nothing written
  EXPECT_NE(missing.out.find("optimizer.pt: missing"), std::string::npos) << missing.out;
  fs::copy_file(done / "optimizer.pt", out / "optimizer.pt");
  const Result full = quadplan(train_tiny(out, " --resume", 600));
  EXPECT_EQ(full.status, 1) << full.out;
  EXPECT_NE(full.out.find("cannot write: No space left on device"), std::string::npos) << full.out;
  std::ifstream json(out / "checkpoint.json");
  std::string counters;
  std::getline(json, counters);
  EXPECT_NE(counters.find("\"steps\":300"), std::string::npos) << counters;
  EXPECT_TRUE(temporary_files(disk.at).empty());
}

TEST_F(LearningCli, HostileCheckpointCountersExitTwoWithOneLine) {
  const fs::path out = dir_ / "train";
  ASSERT_EQ(quadplan(train_tiny(out)).status, 0);
  for (const char* steps : {"-2e9", "1e300", "99999999999"}) {
    std::ofstream(out / "checkpoint.json") << "{\"steps\": " << steps << ", \"episodes\": 3}\n";
    const Result r = quadplan(train_tiny(out, " --resume"));
    EXPECT_EQ(r.status, 2) << steps << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_NE(r.out.find((out / "checkpoint.json").string() + ":1: steps: "), std::string::npos)
        << r.out;
  }
}

// The env_steps of each complete row of a learning curve (a row still being written is left out).
std::vector<long long> curve_steps(const fs::path& curve) {
  std::istringstream in(quadplan::testing::text_of(curve));
  std::string line;
  std::getline(in, line);  // header
  std::vector<long long> steps;
  while (std::getline(in, line) && !in.eof()) steps.push_back(std::stoll(line));
  return steps;
}

TEST_F(LearningCli, ResumingAKilledTrainingKeepsTheCurveIncreasing) {
  // Killed (SIGKILL) while held still (SIGSTOP) once its curve has a row past its last
  // checkpoint (at 1000 steps or later): the resumed run evaluates those steps again. Held
  // still, it cannot write the next checkpoint between the look and the kill, however loaded
  // the machine. A resume that kept the rows past the checkpoint would repeat steps in the curve.
  const fs::path out = dir_ / "train";
  const std::string params = " --param checkpoint_every=1000 --param report_every=100";
  const fs::path curve = out / "learning_curve.csv";
  quadplan::testing::BackgroundRun killed(
      {.dir = dir_, .args = train_tiny(out, params, 100000), .log = dir_ / "train.log"});
  long long at = 0;  // the checkpoint's steps when it was killed
  ASSERT_TRUE(killed.stop_when([&] {
    const nlohmann::json counters =
        nlohmann::json::parse(quadplan::testing::text_of(out / "checkpoint.json"), nullptr, false);
    if (counters.is_discarded() || !counters.contains("steps")) return false;
    at = counters["steps"];
    const std::vector<long long> steps = curve_steps(curve);
    return at >= 1000 && !steps.empty() && steps.back() > at;
  })) << killed.ending()
      << "\n"
      << killed.log();
  killed.send(SIGKILL);
  ASSERT_TRUE(killed.wait().ended_by(SIGKILL));
  ASSERT_GT(curve_steps(curve).back(), at);

  const Result resumed = quadplan(train_tiny(out, params + " --resume", at + 1500));
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  std::vector<long long> want;
  for (long long step = 100; step <= at + 1500; step += 100) want.push_back(step);
  EXPECT_EQ(curve_steps(curve), want);
  EXPECT_TRUE(temporary_files(out).empty());
}

TEST_F(LearningCli, EveryShippedScenarioValidates) {
  // The learned rows of the tables name model files; this keeps them present and compatible.
  int scenarios = 0;
  for (const auto& entry : fs::directory_iterator(kSource + "/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    const Result r = quadplan("validate " + entry.path().string());
    EXPECT_EQ(r.status, 0) << entry.path() << "\n" << r.out;
    ++scenarios;
  }
  EXPECT_GE(scenarios, 5);
}

}  // namespace
