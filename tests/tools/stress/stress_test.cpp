#include "tools/stress/stress.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "agents/environment.hpp"
#include "agents/episode_scenario.hpp"
#include "planners/registry.hpp"
#include "tests/tools/run_quadplan.hpp"
#include "tests/tools/stress/estimator_check.hpp"
#include "tools/stress/stress_shrink.hpp"
#include "tools/stress/subset.hpp"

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
  Scenario s =
      load_scenario(kSource + "/scenarios/moving.yaml",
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

// Whether a layout has a random sphere centred within 4 m of the start: an event of the draws
// alone, so its probability under the prior can be estimated both ways without flying.
bool sphere_near_start(const EpisodeLayout& layout, std::size_t placed) {
  for (std::size_t i = placed; i < layout.obstacles.size(); ++i) {
    if ((layout.obstacles[i].center - layout.start).norm() < 4.0) return true;
  }
  return false;
}

TEST(Stress, WeightedProposalLayoutsEstimateThePriorsProbabilities) {
  // A proposal that tilts the goal per site and one random sphere per episode (the culprit
  // mixture), with the defensive share: weighted by their likelihood ratios, its layouts must
  // give the prior's probabilities (and weights of mean 1), or the importance-sampling estimates
  // are wrong. (Without the defensive share these narrow Gaussians give weights of infinite
  // variance, and 10000 samples can be off by any amount.)
  const Scenario s = load_scenario(kSource + "/scenarios/paper-table1-moving.yaml");
  Proposal q;
  q.sites[DrawSite{kGoalStream, 0, DrawQuantity::kGoalX}.key()] = {0.8, 0.7};
  q.culprit.slots = s.world.obstacles.count;
  q.culprit.by_quantity[static_cast<std::size_t>(DrawQuantity::kCentreX)] = {0.0, 0.3};
  q.culprit.by_quantity[static_cast<std::size_t>(DrawQuantity::kCentreY)] = {0.0, 0.3};
  q.culprit.by_quantity[static_cast<std::size_t>(DrawQuantity::kCentreZ)] = {0.0, 0.3};
  q.culprit.by_quantity[static_cast<std::size_t>(DrawQuantity::kRadius)] = {1.0, 0.5};
  q.defensive = 0.1;
  const std::size_t placed = s.world.obstacles.placed.size();
  const int n = 10000;
  // Means with their standard errors from the samples' own spread (weights are at most 10, so
  // the variances exist). A wrong likelihood ratio (a sd or mixture share left out, the culprit
  // mixture's mean taken as a sum) moves the mean weight off 1 by far more than 10%, over 4 of
  // its standard errors (asserted: the check has that power; measured se 0.033 at 4000), and the
  // weighted frequencies off the prior's (these see a ~14% error: the tilted sphere's weights).
  struct Mean {
    double sum = 0.0, sq = 0.0;
    int n = 0;
    void add(double x) {
      sum += x;
      sq += x * x;
      ++n;
    }
    double mean() const { return sum / n; }
    double se() const { return std::sqrt(std::max(0.0, sq / n - mean() * mean()) / (n - 1)); }
  };
  Mean weights, weighted_near, weighted_far_goal, prior_near, prior_far_goal;
  int proposal_near = 0;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t seed = s.seed_of_episode(i);
    ProposalVariates variates(seed, q);
    const EpisodeLayout tilted = make_layout(s.world, s.vehicle, seed, variates);
    const EpisodeLayout prior = make_layout(s.world, s.vehicle, s.seed_of_episode(n + i));
    const double w = std::exp(variates.log_weight());
    weights.add(w);
    weighted_near.add(w * sphere_near_start(tilted, placed));
    weighted_far_goal.add(w * (tilted.goal.x() > 5.0));
    proposal_near += sphere_near_start(tilted, placed);
    prior_near.add(sphere_near_start(prior, placed));
    prior_far_goal.add(prior.goal.x() > 5.0);
  }
  EXPECT_GT(proposal_near, 1.25 * prior_near.sum);  // the tilt does bring a sphere near the start
  const auto expect_same = [](const char* what, const Mean& a, double b, double b_se) {
    const double se = std::hypot(a.se(), b_se);
    std::cout << what << ": " << a.mean() << " against " << b << ", standard error " << se
              << ", detects a relative error of " << 4 * se / b << "\n";
    EXPECT_LE(std::abs(a.mean() - b), 3 * se) << what;
  };
  expect_same("mean weight", weights, 1.0, 0.0);
  EXPECT_LE(4 * weights.se(), 0.1) << "a 10% error in the weights would not show";
  expect_same("P(a sphere near the start)", weighted_near, prior_near.mean(), prior_near.se());
  expect_same("P(goal x > 5)", weighted_far_goal, prior_far_goal.mean(), prior_far_goal.se());
}

// Counts the draws make_layout asks for, placement tries refused included.
class CountingVariates final : public Variates {
 public:
  explicit CountingVariates(Variates& inner) : inner_(inner) {}
  double uniform(const DrawSite& site) override {
    ++count;
    return inner_.uniform(site);
  }
  double normal(const DrawSite& site) override {
    ++count;
    return inner_.normal(site);
  }
  int count = 0;

 private:
  Variates& inner_;
};

// An episode keeps one draw per site, the accepted one, however many placement tries were
// refused: memory per episode is bounded by its spheres, not by the tries (which can be
// millions). Before, every try's draws were kept.
TEST(Stress, AnEpisodeKeepsOneDrawPerSite) {
  const Scenario s =
      load_scenario(kSource + "/tests/data/tiny.yaml",
                    {"world.obstacles.count=40", "world.obstacles.radius=[0.8, 1.2]"});
  const std::uint64_t seed = s.seed_of_episode(0);
  Proposal prior;
  ProposalVariates variates(seed, prior);
  CountingVariates counting(variates);
  const EpisodeLayout layout = make_layout(s.world, s.vehicle, seed, counting);
  std::set<std::uint64_t> sites;
  for (const SiteDraw& d : variates.draws()) sites.insert(d.site.key());
  EXPECT_EQ(sites.size(), variates.draws().size()) << "a site kept twice";
  EXPECT_GT(counting.count, static_cast<int>(sites.size()) + 50) << "few tries refused: no test";
  // The kept draws are the layout's: the last sphere's radius is the accepted one.
  const DrawSite last{kLayoutStream, 39, DrawQuantity::kRadius};
  const auto found = std::find_if(variates.draws().begin(), variates.draws().end(),
                                  [&](const SiteDraw& d) { return d.site.key() == last.key(); });
  ASSERT_NE(found, variates.draws().end());
  const double u = 0.5 * std::erfc(-found->x / std::sqrt(2.0));  // x = Phi^-1(u) under the prior
  EXPECT_NEAR(layout.obstacles.back().radius, 0.8 + 0.4 * u, 1e-6);
}

// End to end with physics on the cone: over 12 seeded runs of 500 episodes cem's interval
// covers the exact value (at least 9 of 12), is narrower than Monte Carlo's at the same budget
// (at most 0.45 of it: an estimator no better than random, or an interval [0, 1], fails) and its
// mean is within 3 of its standard errors of the truth; and cem finds 10x random's failures.
// Twelve flown runs see only a large bias (detectable_bias 0.38 measured; mean +12.7%, z 1.33,
// 11 of 12 covered, width 0.39 of Monte Carlo's): the power against a 10% one
// is in tools_stress_estimator_test, 200 runs on the cone's geometry, which its
// TheGeometryIsTheFlight checks against these flights episode by episode.
TEST(Stress, ImportanceSamplingCoversAKnownProbability) {
  std::vector<testing::EstimatorRun> runs;
  int cem_failures = 0;
  for (int rep = 0; rep < 12; ++rep) {
    const StressResult r = stress(cone(100 + rep), "cem", 500, 2);
    EXPECT_EQ(r.estimate.estimator, "importance_sampling");
    runs.push_back({r.estimate.estimate, r.estimate.ci_low, r.estimate.ci_high});
    cem_failures += r.failures_found;
  }
  testing::EstimatorCheck check;
  check.reference_width = testing::wilson_width(kConeProbability, 500);
  check.max_width_ratio = 0.45;
  const testing::EstimatorVerdict v = testing::check_estimator(runs, kConeProbability, check);
  std::cout << v.text() << "\n";
  EXPECT_TRUE(v.ok()) << v.text();
  EXPECT_LE(v.detectable_bias, 0.4) << v.text();
  // Random sampling at the same budget finds about 0.0047 * 500 = 2.4 per repetition.
  int random_failures = 0;
  for (int rep = 0; rep < 4; ++rep)
    random_failures += stress(cone(200 + rep), "random", 500, 2).failures_found;
  EXPECT_GT(cem_failures / 12.0, 10.0 * std::max(1, random_failures) / 4.0)
      << "cem " << cem_failures << " in 12 runs, random " << random_failures << " in 4";
}

TEST(Stress, TheSameSearchForOneAndTwoThreads) {
  for (const std::string method : {"cem", "subset"}) {
    SCOPED_TRACE(method);
    const StressResult a = stress(cone(), method, 300, 1);
    const StressResult b = stress(cone(), method, 300, 2);
    EXPECT_EQ(a.distinct_failures, b.distinct_failures);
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
      EXPECT_EQ(a.kept[i].log_likelihood, b.kept[i].log_likelihood);
    }
  }
}

// ---- subset simulation's pieces -------------------------------------------------------------

// The move leaves N(0, 1) invariant with lag-one correlation sqrt(1 - s^2). A move without the
// shrink (x + s z) has variance 1 + s^2 = 1.09, 9 standard errors off here.
TEST(Subset, ThePcnMoveKeepsTheStandardNormal) {
  Rng rng(3, 4);
  const int n = 20000;
  const double step = 0.3;
  double sum = 0, sum_sq = 0, cross = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    const double moved = pcn_move(x, rng.normal(), step);
    sum += moved;
    sum_sq += moved * moved;
    cross += x * moved;
  }
  EXPECT_NEAR(sum / n, 0.0, 4 / std::sqrt(n));
  EXPECT_NEAR(sum_sq / n, 1.0, 4 * std::sqrt(2.0 / n));
  EXPECT_NEAR(cross / n, std::sqrt(1 - step * step), 4 * std::sqrt(2.0 / n));
}

// Au & Beck's coefficient of variation worked by hand: chains (1, 1, 0, 0) and (0, 0, 0, 0):
// p = 1/4, R(0) = 3/16; lag 1: 1 of 6 pairs both set, rho = (1/6 - 1/16) / (3/16) = 5/9; lags 2
// and 3: none, rho = -1/3 each; gamma = 2 (3/4 5/9 - 1/2 1/3 - 1/4 1/3) = 1/3, so
// cov^2 = (3/4) / (8 / 4) (4/3) = 1/2. Chains of one sample are independent: gamma 0.
TEST(Subset, LevelStatisticsAreAuAndBecks) {
  const LevelStatistics s =
      level_statistics({{true, true, false, false}, {false, false, false, false}});
  EXPECT_EQ(s.samples, 8);
  EXPECT_DOUBLE_EQ(s.probability, 0.25);
  EXPECT_NEAR(s.correlation_factor, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.cov_squared, 0.5, 1e-12);
  const LevelStatistics iid = level_statistics({{true}, {false}, {false}, {false}});
  EXPECT_EQ(iid.correlation_factor, 0.0);
  EXPECT_NEAR(iid.cov_squared, 0.75 / (4 * 0.25), 1e-12);
  // Negative correlation is floored: it would claim more than independent samples know.
  const LevelStatistics alternating = level_statistics({{true, false, true, false, true, false}});
  EXPECT_EQ(alternating.correlation_factor, 0.0);
}

TEST(Subset, LevelsCombineIntoAProductWithALognormalInterval) {
  std::vector<LevelStatistics> levels(3);
  const double p[] = {0.1, 0.1, 0.5}, cov_squared[] = {0.09, 0.16, 0.04};
  for (int i = 0; i < 3; ++i) {
    levels[i].probability = p[i];
    levels[i].cov_squared = cov_squared[i];
  }
  const SubsetEstimate e = combine_levels(levels, 1000);
  EXPECT_NEAR(e.estimate, 0.005, 1e-15);
  EXPECT_NEAR(e.cov, 0.3 + 0.4 + 0.2, 1e-12);  // the levels fully correlated
  EXPECT_NEAR(e.cov_uncorrelated, std::sqrt(0.29), 1e-12);
  const double sigma = std::sqrt(std::log(1 + 0.81));
  EXPECT_NEAR(e.ci_low, 0.005 * std::exp(-1.959963984540054 * sigma), 1e-12);
  EXPECT_NEAR(e.ci_high, 0.005 * std::exp(1.959963984540054 * sigma), 1e-12);
  // No failure at the last level: 0, bounded as Monte Carlo's no failure in the 1000 episodes.
  levels[2].probability = 0.0;
  const SubsetEstimate none = combine_levels(levels, 1000);
  EXPECT_EQ(none.estimate, 0.0);
  EXPECT_NEAR(none.ci_high, wilson_interval(0, 1000).second, 1e-15);
}

// A point's sites take its values at their first draw; the rest come from the episode's stream.
// The point of an episode's own first tries, flown with its own seed, is that episode (placement
// refusals included: tiny.yaml with 40 spheres refuses many tries); a site moved elsewhere
// draws the moved value.
TEST(Subset, APointDrawsItsValuesAtTheFirstTry) {
  const Scenario s =
      load_scenario(kSource + "/tests/data/tiny.yaml",
                    {"world.obstacles.count=40", "world.obstacles.radius=[0.8, 1.2]"});
  const std::uint64_t seed = s.seed_of_episode(3);
  const Proposal prior;
  ProposalVariates original(seed, prior);
  const EpisodeLayout layout = make_layout(s.world, s.vehicle, seed, original);
  Proposal same;
  int refused = 0;
  for (const SiteDraw& d : original.draws()) {
    same.point[d.site.key()] = d.first;
    refused += d.first != d.x;
  }
  EXPECT_GT(refused, 3) << "no refused try: the test shows nothing";
  ProposalVariates again(seed, same);
  const EpisodeLayout replayed = make_layout(s.world, s.vehicle, seed, again);
  ASSERT_EQ(replayed.obstacles.size(), layout.obstacles.size());
  for (std::size_t i = 0; i < layout.obstacles.size(); ++i) {
    EXPECT_EQ(replayed.obstacles[i].center, layout.obstacles[i].center) << i;
  }
  EXPECT_EQ(again.log_weight(), 0.0);
  const DrawSite goal = original.draws().front().site;
  Proposal moved = same;
  moved.point[goal.key()] = 1.5;
  ProposalVariates variates(seed, moved);
  make_layout(s.world, s.vehicle, seed, variates);
  const auto found = std::find_if(variates.draws().begin(), variates.draws().end(),
                                  [&](const SiteDraw& d) { return d.site.key() == goal.key(); });
  ASSERT_NE(found, variates.draws().end());
  EXPECT_EQ(found->first, 1.5);
}

// The target, with physics: on the cone (P = 0.0047) subset finds at least 10x the
// distinct failures random finds in 1000 episodes, and its first failure sooner than random's
// mean 1 / P = 211. Measured: 321 distinct against 4, the first at 125.
TEST(Subset, FindsTenTimesRandomsDistinctFailuresOnTheCone) {
  const StressResult subset = stress(cone(), "subset", 1000, 2);
  const StressResult random = stress(cone(), "random", 1000, 2);
  EXPECT_EQ(subset.estimate.estimator, "subset_simulation");
  EXPECT_GE(subset.distinct_failures, 10 * std::max(1, random.distinct_failures))
      << subset.distinct_failures << " against " << random.distinct_failures;
  EXPECT_LE(subset.distinct_failures, subset.failures_found);
  EXPECT_GT(subset.episodes_to_first_failure, 0);
  EXPECT_LT(subset.episodes_to_first_failure, 1.0 / kConeProbability);
  for (const StressEpisode& e : subset.kept) EXPECT_LT(e.log_likelihood, 0.0);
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
  const ShrinkResult shrunk = shrink_failure(failing, failure.outcome, 100, env, *planner,
                                             [](const Scenario&) { return true; });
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
                          "--threads 2 --quiet --out " +
                          out.string());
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

// ---- adaptive stress testing --------------------------------------------------------------

Scenario walkers(std::vector<std::string> sets = {}) {
  return load_scenario(kSource + "/scenarios/walkers.yaml", sets);
}

// The walks' noise is the search's: chosen seeds make the episode (the same seeds, the same
// trajectory; others, another), its noise log-likelihood is counted, and a layout drawn for one
// episode flies under another's index.
TEST(Ast, ChosenNoiseSeedsDecideTheWalks) {
  const Scenario s = walkers({"episodes=1", "task.max_steps=20"});
  const auto planner = make_planner(s.planner, s);
  Environment env(s);
  Proposal a;
  a.layout_episode = 7;
  for (int k = 0; k < 20; ++k) a.noise_seeds.push_back(1000 + k);
  Proposal b = a;
  b.noise_seeds[0] = 5;
  const StressEpisode first = fly_stress_episode(s, FailureKinds{}, 1, a, env, *planner);
  const StressEpisode again = fly_stress_episode(s, FailureKinds{}, 2, a, env, *planner);
  const StressEpisode other = fly_stress_episode(s, FailureKinds{}, 1, b, env, *planner);
  const StressEpisode prior = fly_stress_episode(s, FailureKinds{}, 7, Proposal{}, env, *planner);
  EXPECT_NE(first.trajectory_hash, other.trajectory_hash);
  EXPECT_NE(first.trajectory_hash, prior.trajectory_hash);
  EXPECT_LT(first.noise_log_likelihood, 0.0);
  EXPECT_LT(first.log_likelihood, first.noise_log_likelihood);  // the layout's draws besides
  // Index 2 flies the same layout and noise; only the planner's numbers may differ (opd draws
  // none), so the trajectory is the same.
  EXPECT_EQ(first.trajectory_hash, again.trajectory_hash);
  const EpisodeLayout layout = stress_layout(s, 1, a);
  int walks = 0;
  for (const Obstacle& o : layout.obstacles) {
    if (const auto* m = std::get_if<RandomWalkMotion>(&o.motion)) {
      ++walks;
      ASSERT_EQ(m->noise_seeds.size(), 20u);
      EXPECT_EQ(m->noise_seeds[3], Rng::key(1003, walks - 1));
    }
  }
  EXPECT_EQ(walks, 3);
}

TEST(Ast, TheSameSearchForOneAndTwoThreads) {
  const Scenario s = walkers({"task.max_steps=40"});
  const std::vector<std::string> params = {"probe_episodes=20"};
  const StressResult a = stress(s, "ast", 100, 1, params);
  const StressResult b = stress(s, "ast", 100, 2, params);
  EXPECT_EQ(a.failures_found, b.failures_found);
  EXPECT_EQ(a.most_likely, b.most_likely);
  ASSERT_EQ(a.kept.size(), b.kept.size());
  for (std::size_t i = 0; i < a.kept.size(); ++i) {
    EXPECT_EQ(a.kept[i].trajectory_hash, b.kept[i].trajectory_hash);
  }
}

// ast's failures replay from their files: each random walk's noise_seeds written out and read
// back by `quadplan run`, hash for hash (the command's own replay: `replays`), the most likely
// failure among them.
class AstCli : public TempDirTest {};

TEST_F(AstCli, FailuresReplayWithTheirNoiseSeeds) {
  const fs::path out = dir_ / "stress";
  const auto r = quadplan("stress " + kSource +
                          "/scenarios/walkers.yaml --method ast --episodes 200 --param "
                          "probe_episodes=50 --keep 3 --threads 2 --quiet --out " +
                          out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  ASSERT_GE(summary["failures"].size(), 3u) << summary;
  for (const auto& f : summary["failures"]) EXPECT_TRUE(f["replays"]) << f;
  const std::string file = summary["most_likely_failure"].get<std::string>();
  const std::string text = testing::text_of(out / file);
  EXPECT_NE(text.find("noise_seeds"), std::string::npos) << text.substr(0, 2000);
  const Scenario saved = load_scenario((out / file).string());
  int chosen = 0;
  for (const PlacedObstacle& o : saved.world.obstacles.placed) {
    if (const auto* m = std::get_if<RandomWalkMotion>(&o.motion)) chosen += !m->noise_seeds.empty();
  }
  EXPECT_EQ(chosen, 3);
  const nlohmann::json& most = summary["failure_probability"]["details"]["most_likely_failure"];
  double best = -INFINITY;
  for (const auto& f : summary["failures"])
    best = std::max(best, f["log_likelihood"].get<double>());
  EXPECT_EQ(most["log_likelihood"].get<double>(), best);
}

// subset's failures are files like any method's: each replays under `quadplan run` with its
// hash (the stress command checks it: `replays`), carries its log-likelihood, and summary.json
// counts distinct trajectories beside the failures flown (a chain revisits its state).
TEST_F(StressCli, SubsetHandsBackDistinctFailuresThatReplay) {
  const fs::path out = dir_ / "stress";
  const auto r = quadplan("stress " + kSource +
                          "/tests/data/cone.yaml --method subset --episodes 400 --keep 5 "
                          "--threads 2 --quiet --out " +
                          out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("| subset | 400 |"), std::string::npos) << r.out;
  std::ifstream in(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["failure_probability"]["estimator"], "subset_simulation");
  EXPECT_LE(summary["distinct_failures"].get<int>(), summary["failures_found"].get<int>());
  EXPECT_GE(summary["distinct_failures"].get<int>(), 5);
  EXPECT_TRUE(summary["failure_probability"]["details"]["reached_failure"]);
  ASSERT_EQ(summary["failures"].size(), 5u);
  for (const auto& f : summary["failures"]) {
    EXPECT_TRUE(f["replays"]) << f;
    EXPECT_LT(f["log_likelihood"].get<double>(), 0.0) << f;
  }
}

// A shrink step whose rounded numbers leave the limits is a step not taken, never an error: here
// the goal (unused by a hovering vehicle) rounds from z 29.66 to 29.7, past the 29.68 that the
// bounds and the vehicle radius allow. Before, the search flew and then exited 2, its folder gone.
TEST_F(StressCli, ShrinkingNeverLeavesTheLimits) {
  const fs::path out = dir_ / "stress";
  const auto r = quadplan("stress " + kSource +
                          "/tests/data/cone.yaml --method cem --episodes 300 --keep 1 --shrink "
                          "--set 'world.bounds={min: [-30, -30, -30], max: [30, 30, 29.98]}' "
                          "--set 'vehicle.goal=[0.04, 0, 29.66]' --quiet --out " +
                          out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string shrunk = testing::text_of(out / "failures/0000-min.yaml");
  EXPECT_NE(shrunk.find("goal: [0.04, 0, 29.66]"), std::string::npos) << shrunk;
  // The spheres' numbers were rounded, and written as the shortest text that reads back.
  EXPECT_NE(shrunk.find("center: [8, 0, 0]"), std::string::npos) << shrunk;
  EXPECT_EQ(shrunk.find("00000000"), std::string::npos) << shrunk;
  for (const auto& entry : fs::directory_iterator(out / "failures")) {
    EXPECT_NE(entry.path().filename().string().front(), '.') << "scratch file left";
  }
}

// With no failure the importance-sampling interval is not [0, 0] (certainty): its upper bound is
// the one Monte Carlo gives for no failure in the whole budget, and summary.json says none.
TEST_F(StressCli, NoFailureGivesAnHonestUpperBound) {
  const fs::path out = dir_ / "stress";
  // The sphere is too far to reach the vehicle within the episode: no failure is possible.
  const auto r = quadplan("stress " + kSource +
                          "/tests/data/cone.yaml --method cem --episodes 300 --set "
                          "'world.obstacles.placed=[{center: [25, 0, 0], radius: 0.8, motion: "
                          "linear, speed: 2.0}]' --quiet --out " +
                          out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("none found (< 0.0126)"), std::string::npos) << r.out;
  std::ifstream in(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_TRUE(summary["episodes_to_first_failure"].is_null()) << summary;
  const nlohmann::json& p = summary["failure_probability"];
  EXPECT_EQ(p["failures"], 0);
  EXPECT_EQ(p["estimate"], 0.0);
  const double z2 = 1.959963984540054 * 1.959963984540054;
  EXPECT_NEAR(p["ci95"][1].get<double>(), z2 / (300 + z2), 1e-12) << p;  // Wilson at 0 of 300
}

TEST_F(StressCli, BadInputExitsTwoAndWritesNothing) {
  const std::string cone_file = kSource + "/tests/data/cone.yaml";
  const std::string moving = kSource + "/scenarios/paper-table1-moving.yaml";
  const fs::path out = dir_ / "out";
  const struct {
    std::string args, message;
  } cases[] = {
      {cone_file + " --method annealing",
       "--method annealing: unknown method (known: random, cem, subset, ast)"},
      {cone_file + " --episodes 0", "--episodes"},
      {moving, "pick one with --planner LABEL"},
      {moving + " --planner opd-9", "compares no planner of that label"},
      {cone_file + " --failure collision,crash", "unknown failure kind 'crash'"},
      {cone_file + " --method cem --param batch=0", "--param batch=0: batch: must be"},
      {cone_file + " --method cem --param elite=0.2", "elite"},
      {cone_file + " --method cem --episodes 150", "cem needs at least two batches"},
      {cone_file + " --render 5 --keep 2", "--render 5"},
      {cone_file + " --method subset --episodes 50", "subset needs at least one level"},
      {cone_file + " --method subset --param level_episodes=5", "a level needs at least 10"},
      {cone_file + " --method subset --param p0=0.7", "--param p0=0.7"},
      {cone_file + " --method ast --episodes 50", "ast needs more than its probe episodes"},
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
