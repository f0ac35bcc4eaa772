// The learned planners through the quadplan binary, which loads the learning module on demand.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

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
        "--algo ppo --net vae --param nonsense", "--algo dqn --net mlp --steps 0"}) {
    const Result r = quadplan("train " + kTiny + " " + args + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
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
