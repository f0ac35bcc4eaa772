#include "tools/stress.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "agents/episode_scenario.hpp"
#include "planners/registry.hpp"
#include "tests/tools/run_quadplan.hpp"
#include "tools/stress_shrink.hpp"

namespace quadplan {
namespace {
namespace fs = std::filesystem;
using testing::quadplan;
using testing::TempDirTest;

const std::string kSource = QUADPLAN_SOURCE_DIR;
// tests/data/cone.yaml: P(collision) in closed form.
const double kConeProbability = (1.0 - std::cos(std::asin(1.1 / 8.0))) / 2.0;

Scenario cone(std::uint64_t seed = 5) {
  return load_scenario(kSource + "/tests/data/cone.yaml", {"seed=" + std::to_string(seed)});
}

StressResult stress(const Scenario& s, const std::string& method, int episodes, int threads = 1,
                    std::vector<std::string> params = {}) {
  StressOptions options;
  options.episodes = episodes;
  options.threads = threads;
  const auto m = stress_method(method).make(method_params(params));
  return run_stress(s, *m, options);
}

TEST(Stress, RandomFliesTheEpisodesOfRun) {
  Scenario s = load_scenario(kSource + "/scenarios/moving.yaml",
                             {"episodes=6", "task.max_steps=40", "planner={kind: uniform, depth: 2}"});
  StressOptions options;
  options.episodes = 6;
  options.keep = 6;
  options.failure.time_limit = true;  // so that episodes are kept and their layouts compared
  const auto random = stress_method("random").make(method_params({}));
  const StressResult r = run_stress(s, *random, options);
  const std::vector<EpisodeResult> run = run_episodes(s, RunOptions{});
  ASSERT_EQ(r.episodes_simulated, 6);
  int failures = 0;
  for (const EpisodeResult& e : run) failures += e.outcome != Outcome::kReached;
  EXPECT_EQ(r.failures_found, failures);
  for (const StressEpisode& kept : r.kept) {
    EXPECT_EQ(kept.trajectory_hash, run[kept.index].trajectory_hash) << "episode " << kept.index;
    EXPECT_EQ(kept.outcome, run[kept.index].outcome);
  }
}

TEST(Stress, AnUntiltedProposalDrawsTheSeededLayout) {
  const Scenario s = load_scenario(kSource + "/scenarios/moving.yaml");
  const Proposal prior;
  for (int i = 0; i < 5; ++i) {
    ProposalVariates variates(s.seed_of_episode(i), prior);
    const EpisodeLayout a = make_layout(s.world, s.vehicle, s.seed_of_episode(i), variates);
    const EpisodeLayout b = make_layout(s.world, s.vehicle, s.seed_of_episode(i));
    EXPECT_EQ(variates.log_weight(), 0.0);
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
    EXPECT_EQ(a.goal, b.goal);
    for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
      EXPECT_EQ(a.obstacles[k].center, b.obstacles[k].center);
      EXPECT_EQ(a.obstacles[k].velocity, b.obstacles[k].velocity);
    }
  }
}

TEST(Stress, TheLikelihoodRatioOfATiltIsTheGaussians) {
  // One tilted site: log(prior / proposal) of its x, and nothing from the others.
  const Scenario s = cone();
  Proposal p;
  const DrawSite site{kPlacedStreamBase, 0, DrawQuantity::kDirection};
  p.sites[site.key()] = {-1.5, 0.5};
  ProposalVariates variates(s.seed_of_episode(0), p);
  make_layout(s.world, s.vehicle, s.seed_of_episode(0), variates);
  double x = 0;
  for (const SiteDraw& d : variates.draws()) {
    if (d.site.key() == site.key()) x = d.x;
  }
  const double z = (x + 1.5) / 0.5;
  EXPECT_NEAR(variates.log_weight(), -0.5 * x * x + 0.5 * z * z + std::log(0.5), 1e-12);
}

TEST(Stress, ImportanceSamplingCoversAKnownProbability) {
  // 20 seeded repetitions of 500 episodes each; a 95% interval should miss about once.
  int covered = 0, cem_failures = 0;
  for (int rep = 0; rep < 20; ++rep) {
    const StressResult r = stress(cone(100 + rep), "cem", 500, 2);
    EXPECT_EQ(r.estimate.estimator, "importance_sampling");
    covered += r.estimate.ci_low <= kConeProbability && kConeProbability <= r.estimate.ci_high;
    cem_failures += r.failures_found;
  }
  EXPECT_GE(covered, 15) << "of 20";
  // Random sampling at the same budget finds about 0.0047 * 500 = 2.4 per repetition.
  int random_failures = 0;
  for (int rep = 0; rep < 4; ++rep) random_failures += stress(cone(200 + rep), "random", 500, 2).failures_found;
  EXPECT_GT(cem_failures / 20.0, 10.0 * std::max(1, random_failures) / 4.0)
      << "cem " << cem_failures << " in 20 runs, random " << random_failures << " in 4";
}

TEST(Stress, TheSameSearchForOneAndTwoThreads) {
  const StressResult a = stress(cone(), "cem", 300, 1);
  const StressResult b = stress(cone(), "cem", 300, 2);
  EXPECT_EQ(a.failures_found, b.failures_found);
  EXPECT_EQ(a.estimate.estimate, b.estimate.estimate);
  ASSERT_EQ(a.progress.size(), b.progress.size());
  for (std::size_t i = 0; i < a.progress.size(); ++i) {
    EXPECT_EQ(a.progress[i].best_robustness, b.progress[i].best_robustness);
    EXPECT_EQ(std::isnan(a.progress[i].level), std::isnan(b.progress[i].level));
    if (!std::isnan(a.progress[i].level)) {
      EXPECT_EQ(a.progress[i].level, b.progress[i].level);
    }
  }
  ASSERT_EQ(a.kept.size(), b.kept.size());
  for (std::size_t i = 0; i < a.kept.size(); ++i) {
    EXPECT_EQ(a.kept[i].trajectory_hash, b.kept[i].trajectory_hash);
  }
}

TEST(Stress, ShrinkingKeepsTheFailureAndDropsWhatDoesNotMatter) {
  // The cone with a still sphere far off the line of the moving one.
  const Scenario s = load_scenario(
      kSource + "/tests/data/cone.yaml",
      {"world.obstacles.placed=[{center: [8, 0, 0], radius: 0.8, motion: linear, speed: 2.0}, "
       "{center: [-15, 12, 9], radius: 1.0}]"});
  const StressResult r = stress(s, "cem", 300);
  ASSERT_FALSE(r.kept.empty());
  const StressEpisode& failure = r.kept.front();
  ASSERT_EQ(failure.obstacles, 2);
  const Scenario failing = layout_scenario(s, failure.index, *failure.layout, "failing");
  const auto planner = make_planner(s.planner, s);
  Environment env(s);
  const ShrinkResult shrunk = shrink_failure(failing, failure.outcome, 100, env, *planner);
  EXPECT_EQ(shrunk.obstacles, 1);
  ASSERT_EQ(shrunk.scenario.world.obstacles.placed.size(), 1u);
  EXPECT_NEAR(shrunk.scenario.world.obstacles.placed[0].radius, 0.8, 0.05);
  EXPECT_GT(shrunk.episodes, 0);
  EXPECT_LE(shrunk.episodes, 100);
  const EpisodeResult replayed = run_episode(shrunk.scenario, 0);
  EXPECT_EQ(replayed.outcome, Outcome::kCollision);
  EXPECT_EQ(replayed.trajectory_hash, shrunk.trajectory_hash);
}

// Distinct colours in a PNG, read with libpng.
int colours_in(const fs::path& file) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, file.c_str())) return 0;
  image.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> pixels(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) return 0;
  std::set<int> colours;
  for (std::size_t i = 0; i + 2 < pixels.size(); i += 3) {
    colours.insert(pixels[i] << 16 | pixels[i + 1] << 8 | pixels[i + 2]);
  }
  return static_cast<int>(colours.size());
}

class StressCli : public TempDirTest {};

TEST_F(StressCli, HandsBackFailuresThatReplayAndAPlot) {
  const fs::path out = dir_ / "stress";
  const auto r = quadplan("stress " + kSource +
                          "/tests/data/cone.yaml --method cem --episodes 300 --keep 3 --shrink "
                          "--threads 2 --quiet --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("| cem | 300 |"), std::string::npos) << r.out;
  std::ifstream in(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["episodes_simulated"], 300);
  EXPECT_EQ(summary["failure_probability"]["estimator"], "importance_sampling");
  EXPECT_EQ(summary["planner"]["kind"], "hover");
  ASSERT_EQ(summary["failures"].size(), 3u);
  for (const auto& f : summary["failures"]) {
    EXPECT_TRUE(f["replays"]) << f;
    EXPECT_TRUE(f["shrunk_replays"]) << f;
    EXPECT_EQ(f["shrunk_obstacles"], 1);
    // Replayed by `quadplan run` from the file: the same outcome and trajectory hash.
    const fs::path run = dir_ / ("run-" + f["file"].get<std::string>().substr(9, 4));
    const auto replay = quadplan("run " + (out / f["file"].get<std::string>()).string() +
                                 " --quiet --out " + run.string());
    ASSERT_EQ(replay.status, 0) << replay.out;
    std::ifstream episodes(run / "episodes.jsonl");
    std::string line;
    std::getline(episodes, line);
    const nlohmann::json episode = nlohmann::json::parse(line);
    EXPECT_EQ(episode["outcome"], f["outcome"]);
    EXPECT_EQ(episode["trajectory_hash"], f["trajectory_hash"]) << episode;
  }
  std::string csv_header;
  std::getline(std::ifstream(out / "progress.csv") >> std::ws, csv_header);
  EXPECT_EQ(csv_header, "episodes,failures,best_robustness_m,elite_level_m");
  EXPECT_GT(colours_in(out / "failures.png"), 8);
  EXPECT_TRUE(fs::exists(out / ".quadplan-output"));
}

TEST_F(StressCli, BadInputExitsTwoAndWritesNothing) {
  const std::string cone_file = kSource + "/tests/data/cone.yaml";
  const std::string moving = kSource + "/scenarios/paper-table1-moving.yaml";
  const fs::path out = dir_ / "out";
  const struct {
    std::string args, message;
  } cases[] = {
      {cone_file + " --method annealing", "--method annealing: unknown method (known: random, cem)"},
      {cone_file + " --episodes 0", "--episodes"},
      {moving, "pick one with --planner LABEL"},
      {moving + " --planner opd-9", "compares no planner of that label"},
      {cone_file + " --failure collision,crash", "unknown failure kind 'crash'"},
      {cone_file + " --method cem --param batch=0", "--param batch=0: batch: must be"},
      {cone_file + " --method cem --param elite=0.2", "elite"},
      {cone_file + " --method cem --episodes 150", "cem needs at least two batches"},
      {cone_file + " --render 5 --keep 2", "--render 5"},
  };
  for (const auto& c : cases) {
    const auto r = quadplan("stress " + c.args + " --quiet --out " + out.string());
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(out)) << c.args;
    EXPECT_FALSE(fs::exists(dir_ / "out.partial")) << c.args;
  }
}

}  // namespace
}  // namespace quadplan
