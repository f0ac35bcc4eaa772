#include "tools/runner.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace quadplan {
namespace {

// A small moving-obstacle scenario: every motion kind, a random goal per episode.
Scenario moving(int episodes) {
  Scenario s = load_scenario(std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/moving.yaml",
                             {"episodes=" + std::to_string(episodes), "task.max_steps=40",
                              "planner={kind: uniform, depth: 2}"});
  return s;
}

std::string hex(std::uint64_t v) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(v));
  return buffer;
}

// The golden value pins the whole pipeline: placement, motions, Bullet, FCL, the map, the model
// and the planner. It changes only when behaviour changes; update it deliberately then.
constexpr const char* kGoldenMovingHash = "ea0ac7a1d2b318a8";

TEST(Runner, GoldenHashForOneAndTwoThreads) {
  const Scenario s = moving(4);
  RunOptions one;
  one.threads = 1;
  RunOptions two;
  two.threads = 2;
  const auto a = run_episodes(s, one);
  const auto b = run_episodes(s, two);
  ASSERT_EQ(a.size(), 4u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].trajectory_hash, b[i].trajectory_hash) << "episode " << i;
    EXPECT_EQ(a[i].steps, b[i].steps);
  }
  EXPECT_EQ(hex(combined_hash(a)), kGoldenMovingHash);
  EXPECT_EQ(hex(combined_hash(b)), kGoldenMovingHash);
}

TEST(Runner, EpisodesDoNotDependOnTheirNeighbours) {
  const auto four = run_episodes(moving(4), RunOptions{});
  const auto two = run_episodes(moving(2), RunOptions{});
  EXPECT_EQ(four[0].trajectory_hash, two[0].trajectory_hash);
  EXPECT_EQ(four[1].trajectory_hash, two[1].trajectory_hash);
  EXPECT_NE(four[0].trajectory_hash, four[1].trajectory_hash);
}

TEST(Runner, OneEpisodeAloneMatchesTheSameEpisodeInARun) {
  const Scenario s = moving(3);
  const auto all = run_episodes(s, RunOptions{});
  const EpisodeResult alone = run_episode(s, 2);
  EXPECT_EQ(alone.index, 2);
  EXPECT_EQ(alone.trajectory_hash, all[2].trajectory_hash);
  EXPECT_EQ(alone.steps, all[2].steps);
}

TEST(Runner, RecordsConsistentTrajectories) {
  const auto episodes = run_episodes(moving(2), RunOptions{});
  for (const EpisodeResult& e : episodes) {
    ASSERT_EQ(e.trajectory.size(), static_cast<std::size_t>(e.steps) + 1);
    ASSERT_EQ(e.decision_times_s.size(), static_cast<std::size_t>(e.steps));
    ASSERT_EQ(e.obstacle_centers.size(), e.trajectory.size() * e.obstacle_radii.size());
    EXPECT_EQ(e.trajectory.back().action, -1);
    EXPECT_NE(e.outcome, Outcome::kRunning);
    EXPECT_GE(e.episode_return, 0.0);
    EXPECT_LE(e.episode_return, e.steps);
  }
}

TEST(Summary, CountsOutcomesAndWilsonInterval) {
  std::vector<EpisodeResult> e(4);
  e[0].outcome = Outcome::kReached;
  e[1].outcome = Outcome::kReached;
  e[2].outcome = Outcome::kCollision;
  e[3].outcome = Outcome::kTimeLimit;
  for (auto& x : e) x.decision_times_s = {0.001, 0.003};
  const Summary s = summarize(e, 1.0);
  EXPECT_EQ(s.successes, 2);
  EXPECT_EQ(s.collisions, 1);
  EXPECT_EQ(s.timeouts, 1);
  EXPECT_DOUBLE_EQ(s.success_fraction, 0.5);
  EXPECT_NEAR(s.mean_decision_time_s, 0.002, 1e-12);
  EXPECT_DOUBLE_EQ(s.p99_decision_time_s, 0.003);
  // Wilson 95% for 2 / 4: [0.150, 0.850].
  EXPECT_NEAR(s.success_ci95_low, 0.1500, 1e-3);
  EXPECT_NEAR(s.success_ci95_high, 0.8500, 1e-3);
}

TEST(Wilson, Extremes) {
  const auto [lo, hi] = wilson_interval(100, 100);
  EXPECT_NEAR(lo, 0.963, 1e-3);
  EXPECT_DOUBLE_EQ(hi, 1.0);
  const auto [lo0, hi0] = wilson_interval(0, 10);
  EXPECT_DOUBLE_EQ(lo0, 0.0);
  EXPECT_NEAR(hi0, 0.278, 1e-3);
}

}  // namespace
}  // namespace quadplan
