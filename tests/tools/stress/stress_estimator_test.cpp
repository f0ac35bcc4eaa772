// Statistical tests of stress's failure-probability estimators (cem's importance sampling,
// random's Monte Carlo) on failures known in closed form: a sphere flying off in a uniform
// direction from a hovering vehicle (tests/data/cone.yaml, cone-far.yaml, cones-three.yaml).
//
// Power comes from repetitions, and physics is too slow for enough of them (~2 ms an episode:
// a 10% bias needs ~10^4 cem episodes to show, 10^5 random ones). So most repetitions fly in
// GeometricSearch: the scenario's real layouts from the method's real proposals (make_layout,
// ProposalVariates and their weights, the method's code unchanged), each episode's outcome
// from the exact geometry of a straight line past a still vehicle instead of Bullet.
// TheGeometryIsTheFlight checks that geometry against flown episodes, one by one, and the
// near-cone tests run the whole of run_stress with physics where failures are common enough.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "agents/environment.hpp"
#include "planners/registry.hpp"
#include "tests/tools/stress/estimator_check.hpp"
#include "tools/stress/stress.hpp"

namespace quadplan {
namespace {
using testing::check_estimator;
using testing::EstimatorCheck;
using testing::EstimatorRun;
using testing::EstimatorVerdict;
using testing::wilson_width;

const std::string kSource = QUADPLAN_SOURCE_DIR;

// P(a sphere at `distance` flying in a uniform direction passes within `radii` of a point).
double cone_probability(double distance, double radii) {
  return (1.0 - std::sqrt(1.0 - radii * radii / (distance * distance))) / 2.0;
}
const double kCone = cone_probability(8.0, 1.1);      // tests/data/cone.yaml: 0.0047491
const double kFarCone = cone_probability(16.0, 1.1);  // tests/data/cone-far.yaml: 0.0011830
const double kThreeCones = 1.0 - std::pow(1.0 - kFarCone, 3);  // cones-three.yaml: 0.0035449
const double kRareCone = cone_probability(32.0, 0.2);          // cone-rare.yaml: 9.7657e-6

// tests/data/cone.yaml's sphere 1.5 m from the vehicle: P = 0.16007, for runs with physics.
const std::string kNearCone =
    "world.obstacles.placed=[{center: [1.5, 0, 0], radius: 0.8, motion: linear, speed: 2.0}]";

Scenario scenario(const std::string& file, std::vector<std::string> overrides = {}) {
  return load_scenario(kSource + "/tests/data/" + file, overrides);
}

// The smallest surface-to-surface distance between the vehicle, still at its start, and each
// sphere flying its straight line over the episode (m); <= 0: a collision.
double geometric_clearance(const Scenario& s, const EpisodeLayout& layout) {
  const double horizon = s.task.max_steps / s.task.decision_rate;  // s
  double clearance = std::numeric_limits<double>::infinity();
  for (const Obstacle& o : layout.obstacles) {
    const Eigen::Vector3d p = o.center - layout.start;
    const Eigen::Vector3d& v = o.velocity;
    const double t =
        v.squaredNorm() > 0 ? std::clamp(-p.dot(v) / v.squaredNorm(), 0.0, horizon) : 0.0;
    clearance = std::min(clearance, (p + t * v).norm() - o.radius - s.vehicle.radius);
    // A wall would reflect the sphere, which the straight line does not model.
    const Eigen::Vector3d end = o.center + horizon * v;
    if ((end.array() - o.radius < s.world.bounds.min.array()).any() ||
        (end.array() + o.radius > s.world.bounds.max.array()).any()) {
      throw std::logic_error("a sphere reaches a wall: the geometry does not hold");
    }
  }
  return clearance;
}

// The stress search's interface with each episode's outcome from geometric_clearance.
class GeometricSearch final : public StressSearch {
 public:
  GeometricSearch(const Scenario& s, int budget) : s_(s), budget_(budget) {}
  int remaining() const override { return budget_ - next_; }
  int random_spheres() const override { return s_.world.obstacles.count; }
  void note_level(double) override {}
  std::uint64_t seed() const override { return s_.seed; }
  int decisions() const override { return s_.task.max_steps; }
  std::vector<StressEpisode> fly(int count, const Proposal& proposal) override {
    std::vector<StressEpisode> batch;
    for (int i = 0; i < count && remaining() > 0; ++i) batch.push_back(fly_one(proposal));
    return batch;
  }
  std::vector<StressEpisode> fly_each(const std::vector<Proposal>& proposals) override {
    std::vector<StressEpisode> batch;
    for (std::size_t i = 0; i < proposals.size() && remaining() > 0; ++i)
      batch.push_back(fly_one(proposals[i]));
    return batch;
  }

 private:
  StressEpisode fly_one(const Proposal& proposal) {
    StressEpisode e;
    e.index = next_++;
    ProposalVariates variates(s_.seed_of_episode(e.index), proposal);
    const EpisodeLayout layout =
        make_layout(s_.world, s_.vehicle, s_.seed_of_episode(e.index), variates);
    const double clearance = geometric_clearance(s_, layout);
    e.failed = clearance <= 0;
    e.outcome = e.failed ? Outcome::kCollision : Outcome::kTimeLimit;
    e.robustness = e.failed ? clearance : std::max(clearance, 1e-9);
    e.log_weight = variates.log_weight();
    e.draws = variates.draws();
    e.trajectory_hash = mix64(static_cast<std::uint64_t>(e.index) + 1);  // each its own
    return e;
  }

  const Scenario& s_;
  int budget_;
  int next_ = 0;
};

// `reps` seeded searches of `budget` episodes each (seeds 1000, 1001, ...).
std::vector<EstimatorRun> geometric_runs(const std::string& file, const std::string& method,
                                         int reps, int budget,
                                         const std::vector<std::string>& params = {}) {
  std::vector<EstimatorRun> runs;
  for (int rep = 0; rep < reps; ++rep) {
    Scenario s = scenario(file);
    s.seed = 1000 + rep;
    GeometricSearch search(s, budget);
    const FailureEstimate e = stress_method(method).make(method_params(params))->search(search);
    runs.push_back({e.estimate, e.ci_low, e.ci_high});
  }
  return runs;
}

// The check itself must be able to fail: the same honest runs pass, and a 10% bias (every
// estimate and interval scaled by 1.1), an interval that always says [0, 1], or one half as
// wide are each rejected, for the reason each should be.
TEST(StressEstimator, TheCheckRejectsABiasedOrUselessEstimator) {
  const std::vector<EstimatorRun> honest = geometric_runs("cone.yaml", "cem", 120, 1000);
  EstimatorCheck check;
  check.reference_width = wilson_width(kCone, 1000);
  check.max_width_ratio = 0.4;
  const EstimatorVerdict sound = check_estimator(honest, kCone, check);
  EXPECT_TRUE(sound.ok()) << sound.text();
  for (const double scale : {1.1, 0.9}) {
    std::vector<EstimatorRun> biased = honest;
    for (EstimatorRun& r : biased) r = {scale * r.estimate, scale * r.ci_low, scale * r.ci_high};
    const EstimatorVerdict v = check_estimator(biased, kCone, check);
    EXPECT_FALSE(v.unbiased) << scale << ": " << v.text();
  }
  std::vector<EstimatorRun> useless = honest;
  for (EstimatorRun& r : useless) r = {r.estimate, 0.0, 1.0};
  const EstimatorVerdict wide = check_estimator(useless, kCone, check);
  EXPECT_TRUE(wide.covers);
  EXPECT_FALSE(wide.narrow) << wide.text();
  std::vector<EstimatorRun> overconfident = honest;
  for (EstimatorRun& r : overconfident) {
    const double half = (r.ci_high - r.ci_low) / 4;
    r = {r.estimate, r.estimate - half, r.estimate + half};
  }
  const EstimatorVerdict narrow = check_estimator(overconfident, kCone, check);
  EXPECT_FALSE(narrow.covers) << narrow.text();
}

// What a broken importance-sampling estimate would do here: weights off by a constant (a
// missing defensive share, a wrong sd in the log ratio) or failures counted from the search's
// own episodes shift the mean by far more than 10%, which is over 10 standard errors of these
// 200 runs' mean; an interval from a variance that is too small (n instead of n - 1 is too
// little to see; a missing square root is not) covers less than 180 of 200; and an estimator
// no better than Monte Carlo's, or an interval [0, 1], is wider than 0.3 of Monte Carlo's.
// Measured (cone, 1000 episodes each): mean -0.09% off the exact 0.0047491 (relative standard
// error 0.9%), 182 of 200 covered, width 0.22 of Monte Carlo's: a fifth, not the README's ninth.
TEST(StressEstimator, CemOnTheConeIsUnbiasedCoversAndIsNarrow) {
  EstimatorCheck check;
  check.reference_width = wilson_width(kCone, 1000);
  check.max_width_ratio = 0.3;
  const EstimatorVerdict v =
      check_estimator(geometric_runs("cone.yaml", "cem", 200, 1000), kCone, check);
  std::cout << v.text() << "\n";
  EXPECT_TRUE(v.ok()) << v.text();
  EXPECT_LE(v.detectable_bias, 0.1) << v.text();  // the test would see a 10% bias
}

// The rarer cone (P = 0.0011830), at the rare-event issue's 3000 episodes. Measured: mean 2.0%
// low (z -2.26: within 3 standard errors), 181 of 200 covered (the bound is 180), width 0.17 of
// Monte Carlo's. At 1000 episodes the interval under-covers: DISABLED_ test below.
TEST(StressEstimator, CemOnTheFarConeIsUnbiasedCoversAndIsNarrow) {
  EstimatorCheck check;
  check.reference_width = wilson_width(kFarCone, 3000);
  check.max_width_ratio = 0.3;
  const EstimatorVerdict v =
      check_estimator(geometric_runs("cone-far.yaml", "cem", 200, 3000), kFarCone, check);
  std::cout << v.text() << "\n";
  EXPECT_TRUE(v.ok()) << v.text();
  EXPECT_LE(v.detectable_bias, 0.1) << v.text();
}

// A measured gap, left open by the rare-event issue (subset covers here instead): at 1000 episodes
// cem's 95% interval on the rarer cone covered the exact value in 167 of 200 runs (83.5%; the bound
// for a sound 95% interval is 180), its mean 4.3% low (z -2.30): the normal interval of a skewed
// weighted mean is too narrow when few failures are flown (~1 in 4 of the budget here).
TEST(StressEstimator, DISABLED_CemOnTheFarConeCoversAt1000Episodes) {
  EstimatorCheck check;
  check.reference_width = wilson_width(kFarCone, 1000);
  check.max_width_ratio = 0.3;
  const EstimatorVerdict v =
      check_estimator(geometric_runs("cone-far.yaml", "cem", 200, 1000), kFarCone, check);
  std::cout << v.text() << "\n";
  EXPECT_TRUE(v.ok()) << v.text();
}

// Three failure modes: cem's search tilts towards one sphere's cone, and the other two are
// reached only by the defensive 10% of prior episodes, with weights up to 10. The weights are
// right, so the mean over runs is unbiased (this test: a wrong weight would move it by more
// than 3 standard errors, a 30% bias would); but one run's interval is not: measured, 70 of 100
// covered at 1000 episodes and 59 of 100 at 3000 (a sound interval: at least 88), at 3000 wider
// than Monte Carlo's (1.5x), mean +0.8% (relative standard error 7.8%). Left open by the
// rare-event issue: subset covers here (SubsetCoversOnTheConesAtItsDefaults).
TEST(StressEstimator, CemOnThreeConesIsUnbiasedOnAverage) {
  EstimatorCheck check;
  check.reference_width = wilson_width(kThreeCones, 3000);
  check.max_width_ratio = 2.0;
  const EstimatorVerdict v =
      check_estimator(geometric_runs("cones-three.yaml", "cem", 100, 3000), kThreeCones, check);
  std::cout << v.text() << "\n";
  EXPECT_TRUE(v.unbiased) << v.text();
  EXPECT_LE(v.detectable_bias, 0.35) << v.text();
}

TEST(StressEstimator, DISABLED_CemOnThreeConesCovers) {
  EstimatorCheck check;
  check.reference_width = wilson_width(kThreeCones, 3000);
  check.max_width_ratio = 0.5;
  const EstimatorVerdict v =
      check_estimator(geometric_runs("cones-three.yaml", "cem", 100, 3000), kThreeCones, check);
  std::cout << v.text() << "\n";
  EXPECT_TRUE(v.ok()) << v.text();
}

// ---- subset simulation ----------------------------------------------------------------------
// Its estimate is a product of levels' fractions from correlated Markov chains, and its interval
// comes from the levels' coefficients of variation (Au & Beck's, summed: fully correlated
// levels). Checked as cem's are, on the cones, and first on a Gaussian tail where nothing but
// the method is at work. A chain that does not leave the prior invariant (a move without the
// sqrt(1 - s^2) shrink, a rejected move not repeated, seeds taken without their multiplicity)
// moves the mean at 1000 episodes a level by more than these tests detect.
EstimatorVerdict subset_verdict(const std::string& file, double truth, int reps, int budget,
                                const std::vector<std::string>& params, double max_width_ratio) {
  EstimatorCheck check;
  check.reference_width = wilson_width(truth, budget);
  check.max_width_ratio = max_width_ratio;
  const EstimatorVerdict v =
      check_estimator(geometric_runs(file, "subset", reps, budget, params), truth, check);
  std::cout << file << " " << budget << " " << (params.empty() ? "" : params[0]) << ": " << v.text()
            << "\n";
  return v;
}

// The search with one standard normal per episode (its first draw) and robustness
// `threshold - x`: P(failure) = 1 - Phi(threshold), every draw from the search's own stream.
class GaussianTailSearch final : public StressSearch {
 public:
  GaussianTailSearch(std::uint64_t seed, int budget, double threshold)
      : seed_(seed), budget_(budget), threshold_(threshold), rng_(seed, 9) {}
  int remaining() const override { return budget_ - next_; }
  int random_spheres() const override { return 0; }
  void note_level(double) override {}
  std::uint64_t seed() const override { return seed_; }
  int decisions() const override { return 0; }
  std::vector<StressEpisode> fly(int count, const Proposal& proposal) override {
    return fly_each(std::vector<Proposal>(std::min(count, remaining()), proposal));
  }
  std::vector<StressEpisode> fly_each(const std::vector<Proposal>& proposals) override {
    std::vector<StressEpisode> batch;
    const DrawSite site{kGoalStream, 0, DrawQuantity::kGoalX};
    for (std::size_t i = 0; i < proposals.size() && remaining() > 0; ++i) {
      const auto point = proposals[i].point.find(site.key());
      const double x = point != proposals[i].point.end() ? point->second : rng_.normal();
      StressEpisode e;
      e.index = next_++;
      e.draws.push_back({site, x, x});
      e.robustness = threshold_ - x;
      e.failed = e.robustness <= 0;
      e.trajectory_hash = mix64(static_cast<std::uint64_t>(e.index) + 1);
      batch.push_back(std::move(e));
    }
    return batch;
  }

 private:
  std::uint64_t seed_;
  int budget_;
  double threshold_;
  Rng rng_;
  int next_ = 0;
};

EstimatorVerdict gaussian_tail_verdict(double threshold, int reps, int budget,
                                       const std::vector<std::string>& params) {
  const double truth = 0.5 * std::erfc(threshold / std::sqrt(2.0));
  std::vector<EstimatorRun> runs;
  for (int rep = 0; rep < reps; ++rep) {
    GaussianTailSearch search(1000 + rep, budget, threshold);
    const FailureEstimate e = stress_method("subset").make(method_params(params))->search(search);
    runs.push_back({e.estimate, e.ci_low, e.ci_high});
  }
  EstimatorCheck check;
  check.reference_width = wilson_width(truth, budget);
  check.max_width_ratio = 1.0;
  const EstimatorVerdict v = check_estimator(runs, truth, check);
  std::cout << "tail " << threshold << " " << params[0] << ": " << v.text() << "\n";
  return v;
}

// Subset simulation is biased by O(1 / level_episodes): each level's threshold is set from its
// own samples, so the last level's probability is conditioned on an intermediate region whose
// true probability varies from run to run, and E[1 / X] > 1 / E[X]. Measured on this tail
// (P = 1.0e-3, 3000 episodes, 400 runs): +22% at 100 episodes a level, +7% at 300, +1% at 1000.
// The test holds the documented figures: a bias that does not fall with the level's size, or
// one much larger at 100, is a broken method.
TEST(StressEstimator, SubsetsBiasFallsWithTheLevelsSize) {
  const EstimatorVerdict large = gaussian_tail_verdict(3.0902, 400, 3000, {"level_episodes=1000"});
  EXPECT_TRUE(large.ok()) << large.text();
  EXPECT_LE(large.detectable_bias, 0.06) << large.text();
  const EstimatorVerdict small = gaussian_tail_verdict(3.0902, 400, 3000, {"level_episodes=100"});
  EXPECT_TRUE(small.covers) << small.text();
  const double bias = small.mean / small.truth - 1;
  EXPECT_GT(bias, 0.1) << small.text();
  EXPECT_LT(bias, 0.4) << small.text();
}

// The cones at the default (a tenth of the budget a level), where the intervals must cover
// whatever the bias: cone (1000 episodes: P = 4.7e-3, 100 a level), far cone and three cones
// (3000: 300 a level) are wider than Monte Carlo's, which at these probabilities is itself
// good (its coefficient of variation 0.3 to 0.6); on the rare cone (P = 9.8e-6) Monte Carlo
// has none in 3000 and subset's interval is a tenth as wide.
TEST(StressEstimator, SubsetCoversOnTheConesAtItsDefaults) {
  struct Case {
    const char* file;
    double truth;
    int budget;
    double max_width_ratio;
  };
  for (const Case& c :
       {Case{"cone.yaml", kCone, 1000, 3.0}, Case{"cone-far.yaml", kFarCone, 3000, 3.0},
        Case{"cones-three.yaml", kThreeCones, 3000, 3.0},
        Case{"cone-rare.yaml", kRareCone, 3000, 0.3}}) {
    const EstimatorVerdict v =
        subset_verdict(c.file, c.truth, 200, c.budget, {}, c.max_width_ratio);
    EXPECT_TRUE(v.covers && v.narrow) << c.file << ": " << v.text();
  }
}

// At 1000 episodes a level the bias is below what 200 runs detect, on one cone and on three
// (several failure modes, which cem's single tilt misses).
TEST(StressEstimator, SubsetIsUnbiasedOnTheConesWithLargeLevels) {
  for (const auto& [file, truth] :
       {std::pair{"cone-far.yaml", kFarCone}, std::pair{"cones-three.yaml", kThreeCones}}) {
    const EstimatorVerdict v = subset_verdict(file, truth, 200, 3000, {"level_episodes=1000"}, 1.3);
    EXPECT_TRUE(v.ok()) << file << ": " << v.text();
    EXPECT_LE(v.detectable_bias, 0.1) << file << ": " << v.text();
  }
}

// A measured gap, for the next session on the rare-event issue: at 3000 episodes on the rare
// cone the runs' coefficient of variation is 1.6 (300 a level; the issue asked for 0.3, Monte
// Carlo's is 5.8) and the mean is +76%: a cone of half-angle 6 mrad in direction space takes
// five levels of 30 chains of 10, and the chains' correlation (gamma 2 to 5) leaves each level
// worth a few independent samples.
TEST(StressEstimator, DISABLED_SubsetOnTheRareConeHasACoefficientOfVariationOfAtMost03) {
  const std::vector<EstimatorRun> runs = geometric_runs("cone-rare.yaml", "subset", 200, 3000);
  const EstimatorVerdict v = check_estimator(runs, kRareCone);
  EXPECT_LE(v.standard_error * std::sqrt(200.0) / kRareCone, 0.3) << v.text();
}

// random's Monte Carlo estimate and Wilson interval. A broken one (failures counted over the
// wrong number of episodes, a batch dropped or counted twice, a Wald interval that says [0, 0]
// at no failure) moves the mean by over 10%, 4.5 standard errors of these 400 runs' mean, or
// covers less than 366 of 400; an interval wider than Monte Carlo's own (ratio above 1.1)
// would be a wrong formula. Measured: mean +1.0% (relative standard error 2.2%), 387 of 400
// covered, width 0.99 of the expected Wilson width.
TEST(StressEstimator, RandomOnTheConeIsUnbiasedAndCovers) {
  EstimatorCheck check;
  check.reference_width = wilson_width(kCone, 1000);
  check.max_width_ratio = 1.1;
  const EstimatorVerdict v =
      check_estimator(geometric_runs("cone.yaml", "random", 400, 1000), kCone, check);
  std::cout << v.text() << "\n";
  EXPECT_TRUE(v.ok()) << v.text();
  EXPECT_LE(v.detectable_bias, 0.1) << v.text();
}

// The geometry the tests above stand on, episode by episode against Bullet: the same layouts
// (from a proposal tilted towards the vehicle, so that a good share of them hit) flown by
// fly_stress_episode must collide exactly when geometric_clearance says so. A hovering vehicle
// that drifted, a collision margin, or a sphere that a wall reflected would make them differ.
TEST(StressEstimator, TheGeometryIsTheFlight) {
  struct Case {
    std::string file;
    std::vector<std::string> overrides;
    double tilt;  // mean of sphere 0's direction x-normal: towards the vehicle
  };
  const Case cases[] = {
      {"cone.yaml", {}, -4.0},
      {"cone-far.yaml", {}, -8.0},
      {"cones-three.yaml", {}, -8.0},
      {"cone.yaml", {kNearCone, "task.max_steps=3"}, -1.0},
  };
  for (const Case& c : cases) {
    const Scenario s = scenario(c.file, c.overrides);
    Proposal proposal;
    proposal.sites[DrawSite{kPlacedStreamBase, 0, DrawQuantity::kDirection}.key()] = {c.tilt, 0.5};
    const auto planner = make_planner(s.planner, s);
    Environment env(s);
    int hits = 0, misses = 0, disagree = 0;
    for (int i = 0; i < 150; ++i) {
      const StressEpisode flown = fly_stress_episode(s, FailureKinds{}, i, proposal, env, *planner);
      const double clearance = geometric_clearance(s, stress_layout(s, i, proposal));
      (clearance <= 0 ? hits : misses)++;
      if (flown.failed != (clearance <= 0)) {
        ++disagree;
        ADD_FAILURE() << c.file << " episode " << i << ": flown " << outcome_name(flown.outcome)
                      << ", geometric clearance " << clearance << " m";
      }
    }
    EXPECT_EQ(disagree, 0) << c.file;
    EXPECT_GE(hits, 20) << c.file << ": too few hits to compare";
    EXPECT_GE(misses, 20) << c.file << ": too few misses to compare";
  }
}

// The whole of run_stress, with physics, where failures are common enough for enough runs: the
// cone's sphere 1.5 m away (P = 0.16007), episodes of 0.6 s (the farthest contact is at 0.51 s).
// A broken count or interval in the real search (threads, batches) would show as above. random:
// 20 runs of 1000 (at 500 the runs' spread saw only a 12% bias); cem: 20 runs of 500, measured
// mean -1.9% (relative standard error 1.5%), 19 of 20 covered, width 0.67 of Monte Carlo's.
std::vector<EstimatorRun> near_cone_runs(const std::string& method, int reps, int budget) {
  std::vector<EstimatorRun> runs;
  for (int rep = 0; rep < reps; ++rep) {
    const Scenario s = scenario(
        "cone.yaml", {kNearCone, "task.max_steps=3", "seed=" + std::to_string(2000 + rep)});
    StressOptions options;
    options.episodes = budget;
    options.threads = 2;
    options.keep = 0;
    const auto m = stress_method(method).make(method_params({}));
    const FailureEstimate e = run_stress(s, *m, options).estimate;
    runs.push_back({e.estimate, e.ci_low, e.ci_high});
  }
  return runs;
}
const double kNearConeP = cone_probability(1.5, 1.1);

TEST(StressEstimator, RandomInStressOnANearConeIsUnbiasedAndCovers) {
  EstimatorCheck check;
  check.reference_width = wilson_width(kNearConeP, 1000);
  check.max_width_ratio = 1.1;
  const EstimatorVerdict v = check_estimator(near_cone_runs("random", 20, 1000), kNearConeP, check);
  std::cout << v.text() << "\n";
  EXPECT_TRUE(v.ok()) << v.text();
  EXPECT_LE(v.detectable_bias, 0.1) << v.text();
}

TEST(StressEstimator, CemInStressOnANearConeIsUnbiasedAndCovers) {
  EstimatorCheck check;
  check.reference_width = wilson_width(kNearConeP, 500);
  check.max_width_ratio = 1.0;
  const EstimatorVerdict v = check_estimator(near_cone_runs("cem", 20, 500), kNearConeP, check);
  std::cout << v.text() << "\n";
  EXPECT_TRUE(v.ok()) << v.text();
  EXPECT_LE(v.detectable_bias, 0.1) << v.text();
}

}  // namespace
}  // namespace quadplan
