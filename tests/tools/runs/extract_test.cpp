// `quadplan extract`: an episode of a run, written as a scenario of its own, flies the same
// trajectory (hash for hash), for every motion of the random spheres and a run on two threads.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/tools/run_quadplan.hpp"

namespace {
namespace fs = std::filesystem;
using quadplan::testing::quadplan;
using quadplan::testing::text_of;

const std::string kSource = QUADPLAN_SOURCE_DIR;
const std::string kMotions = kSource + "/tests/data/motions.yaml";

std::vector<nlohmann::json> episodes_of(const fs::path& run) {
  std::ifstream lines(run / "episodes.jsonl");
  std::vector<nlohmann::json> found;
  for (std::string line; std::getline(lines, line);) found.push_back(nlohmann::json::parse(line));
  return found;
}

using Extract = quadplan::testing::TempDirTest;

TEST_F(Extract, AnExtractedEpisodeFliesTheSameTrajectoryForEveryMotion) {
  for (const std::string motion : {"static", "linear", "orbit", "random_walk"}) {
    SCOPED_TRACE(motion);
    const fs::path run = dir_ / ("run-" + motion);
    auto r = quadplan("run " + kMotions + " --quiet --threads 2 --out " + run.string() +
                      " --set world.obstacles.motion=" + motion);
    ASSERT_EQ(r.status, 0) << r.out;
    const std::vector<nlohmann::json> flown = episodes_of(run);
    ASSERT_EQ(flown.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      SCOPED_TRACE(i);
      const fs::path file = dir_ / (motion + "-" + std::to_string(i) + ".yaml");
      r = quadplan("extract " + run.string() + " --episode " + std::to_string(i) + " --out " +
                   file.string());
      ASSERT_EQ(r.status, 0) << r.out;
      const std::string text = text_of(file);
      EXPECT_NE(text.find("  count: 0\n"), std::string::npos) << text;
      EXPECT_NE(text.find("episodes: 1\n"), std::string::npos) << text;
      EXPECT_NE(text.find("first_episode: " + std::to_string(i) + "\n"), std::string::npos);
      const fs::path again = dir_ / (motion + "-" + std::to_string(i));
      r = quadplan("run " + file.string() + " --quiet --out " + again.string());
      ASSERT_EQ(r.status, 0) << r.out;
      const std::vector<nlohmann::json> alone = episodes_of(again);
      ASSERT_EQ(alone.size(), 1u);
      EXPECT_EQ(alone[0]["trajectory_hash"], flown[i]["trajectory_hash"]);
      EXPECT_EQ(alone[0]["outcome"], flown[i]["outcome"]);
      EXPECT_EQ(alone[0]["seed"], flown[i]["seed"]);
      EXPECT_EQ(alone[0]["steps"], flown[i]["steps"]);
    }
  }
}

TEST_F(Extract, AnExtractedScenarioExtractsToItself) {
  const fs::path run = dir_ / "run";
  ASSERT_EQ(quadplan("run " + kMotions + " --quiet --out " + run.string()).status, 0);
  auto r = quadplan("extract " + run.string() + " --episode 2");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string first = r.out.substr(r.out.find('\n') + 1);  // past the comment line
  const std::string file = write("two.yaml", r.out);
  const fs::path again = dir_ / "again";
  ASSERT_EQ(quadplan("run " + file + " --quiet --out " + again.string()).status, 0);
  r = quadplan("extract " + again.string() + " --episode 0");
  ASSERT_EQ(r.status, 0) << r.out;
  // The same episode, so the same file (only the name gains a suffix).
  std::string second = r.out.substr(r.out.find('\n') + 1);
  const std::string renamed = "motions-episode-2-episode-2";
  second.replace(second.find(renamed), renamed.size(), "motions-episode-2");
  EXPECT_EQ(second, first);
}

TEST_F(Extract, BadRequestsAreRefusedAndTouchNothing) {
  const fs::path run = dir_ / "run";
  ASSERT_EQ(
      quadplan("run " + kSource + "/tests/data/tiny.yaml --quiet --out " + run.string()).status, 0);
  auto r = quadplan("extract " + run.string() + " --episode 2");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--episode 2: the run has episodes 0 to 1"), std::string::npos) << r.out;

  const std::string mine = write("mine.yaml", "keep me\n");
  r = quadplan("extract " + run.string() + " --episode 0 --out " + mine);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("exists"), std::string::npos) << r.out;
  EXPECT_EQ(text_of(mine), "keep me\n");

  r = quadplan("extract " + run.string() + " --episode 0 --out " +
               (dir_ / "nowhere/x.yaml").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "nowhere"));

  r = quadplan("extract " + (dir_ / "missing").string() + " --episode 0");
  EXPECT_EQ(r.status, 2) << r.out;

  // A scenario.yaml edited after the run would describe another episode than the one flown.
  std::string scenario = text_of(run / "scenario.yaml");
  scenario.replace(scenario.find("seed: 7"), 7, "seed: 8");
  fs::remove(run / "scenario.yaml");
  std::ofstream(run / "scenario.yaml") << scenario;
  r = quadplan("extract " + run.string() + " --episode 0");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("was scenario.yaml changed after the run?"), std::string::npos) << r.out;
}

}  // namespace
