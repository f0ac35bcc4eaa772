#include "tools/runs/runner.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "agents/scenario_limits.hpp"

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

// Planners on the distance map fly the same episodes whichever way it answers, and the episodes
// are pinned like the golden hash above (the distances are DynamicEDT3D's either way).
constexpr const char* kGoldenMapHash = "1f3c856988ca87e5";

TEST(Runner, MapPlannersFlyTheSameOnDemandAndFromTheField) {
  for (const char* planner : {"planner={kind: uniform, depth: 2, clearance: map}",
                              "planner={kind: robust, budget: 700, clearance: map}"}) {
    SCOPED_TRACE(planner);
    std::vector<std::vector<EpisodeResult>> runs;
    for (const char* way : {"world.map_distances=on_demand", "world.map_distances=field"}) {
      const Scenario s = load_scenario(std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/moving.yaml",
                                       {"episodes=3", "task.max_steps=40", planner, way});
      runs.push_back(run_episodes(s, RunOptions{}));
    }
    ASSERT_EQ(runs[0].size(), 3u);
    for (std::size_t i = 0; i < runs[0].size(); ++i) {
      EXPECT_EQ(runs[0][i].trajectory_hash, runs[1][i].trajectory_hash) << "episode " << i;
      EXPECT_GT(runs[0][i].steps, 5) << "episode " << i;  // flown, not ended at once
    }
    if (std::string(planner).find("uniform") != std::string::npos) {
      EXPECT_EQ(hex(combined_hash(runs[0])), kGoldenMapHash);
    }
  }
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

TEST(Runner, NonFiniteResultsAreInternalErrors) {
  EpisodeResult e = run_episode(moving(1), 0);
  EXPECT_NO_THROW(check_finite(e));
  e.index = 3;
  e.trajectory[12].velocity.y() = std::nan("");
  try {
    check_finite(e);
    FAIL() << "a NaN velocity passed";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()),
              "internal error: episode 3: trajectory row 12: velocity is not finite");
  }
  e.trajectory[12].velocity.y() = 0.0;
  e.obstacle_centers.back().x() = INFINITY;
  EXPECT_THROW(check_finite(e), std::runtime_error);
  e.obstacle_centers.back().x() = 0.0;
  e.path_length = -INFINITY;
  EXPECT_THROW(check_finite(e), std::runtime_error);
}

// Random valid scenarios drawn over the declared ranges (agents/scenario_limits.hpp), kept small
// (few spheres, a few decisions, two episodes): each loads, runs in-process, and gives valid
// outcomes and finite values everywhere the run's files would show them.
class RandomScenarios : public ::testing::Test {
 protected:
  // QUADPLAN_PROPERTY_SEED and QUADPLAN_PROPERTY_SCENARIOS widen the search by hand.
  std::mt19937_64 gen_{from_environment("QUADPLAN_PROPERTY_SEED", 20261215)};

  static std::uint64_t from_environment(const char* name, std::uint64_t fallback) {
    const char* text = std::getenv(name);
    return text != nullptr ? std::strtoull(text, nullptr, 10) : fallback;
  }

  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(gen_);
  }
  // Log-uniform in [lo, hi] (both > 0): spans the orders of magnitude a range allows.
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(gen_); }
  // A positive field: its ends a tenth of the time each, else log-uniform over [lo, hi].
  double positive(const Limits& l, double hi) {
    const double lo = std::max(l.lo, 1e-12);
    hi = std::min(hi, l.hi);
    const int pick = integer(0, 9);
    if (pick == 0) return lo;
    if (pick == 1) return hi;
    return log_uniform(lo, hi);
  }
  static std::string num(double x) {
    std::ostringstream out;
    out.precision(17);
    out << x;
    return out.str();
  }
  static std::string vec(const Eigen::Vector3d& v) {
    return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]";
  }

  std::string scenario_yaml(int index) {
    namespace L = limits;
    // The box: extents 1 m to 1 km, anywhere the coordinate range and the map keys allow.
    const double resolution = positive(L::kMapResolution, 5.0);
    const double range = positive(L::kSensorRange, 50.0);
    const Eigen::Vector3d extent(log_uniform(1, 1000), log_uniform(1, 100), log_uniform(1, 30));
    const double reach = std::min(L::kCoordinate.hi, L::kMapKeyReach * resolution - range) - 1.0;
    if (reach < extent.maxCoeff()) return "";  // this map cannot hold the box: draw again
    Eigen::Vector3d min;
    for (int a = 0; a < 3; ++a) min[a] = uniform(-reach, reach - extent[a]);
    const Eigen::Vector3d max = min + extent;
    const double small = extent.minCoeff();

    const double vehicle_radius = positive(L::kVehicleRadius, small / 20);
    const Eigen::Vector3d inner_lo = min.array() + vehicle_radius;
    const Eigen::Vector3d inner_hi = max.array() - vehicle_radius;
    const auto inside = [&] {
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a) p[a] = uniform(inner_lo[a], inner_hi[a]);
      return p;
    };
    const Eigen::Vector3d start = inside();

    const double decision_rate = positive(L::kDecisionRate, L::kDecisionRate.hi);
    const int per_decision = integer(1, 100);
    double physics_rate = decision_rate * per_decision;
    if (physics_rate < L::kPhysicsRate.lo || physics_rate > L::kPhysicsRate.hi) return "";
    const double friction_hi = std::min(L::kFriction.hi, physics_rate * L::kFrictionStep);
    const double safety = uniform(0, std::min(40.0, small / 4));

    std::ostringstream y;
    y << "name: random-" << index << "\n";
    y << "seed: " << gen_() << "\n";
    y << "episodes: 2\n";
    y << "world:\n";
    y << "  bounds: {min: " << vec(min) << ", max: " << vec(max) << "}\n";
    y << "  physics_rate: " << num(physics_rate) << "\n";
    y << "  map_resolution: " << num(resolution) << "\n";
    y << "  map_max_distance: "
      << num(std::min(L::kMapMaxDistance.hi, safety + vehicle_radius + uniform(0.01, 2))) << "\n";
    y << "  obstacles:\n";
    y << "    count: " << integer(0, 6) << "\n";
    // At most 30 voxels across, so that the spheres' voxels stay few.
    const double r_hi = std::min(small / 10, 30 * resolution);
    const double r_lo = positive(L::kRadius, r_hi / 2);
    y << "    radius: [" << num(r_lo) << ", " << num(std::min(r_hi, r_lo * uniform(1, 3))) << "]\n";
    y << "    clearance: " << num(uniform(0, small / 10)) << "\n";
    static const char* kMotions[] = {"static", "linear", "orbit", "random_walk"};
    y << "    motion: " << kMotions[integer(0, 3)] << "\n";
    const double speed_lo = uniform(0, L::kSpeed.hi);
    y << "    speed: [" << num(speed_lo) << ", " << num(uniform(speed_lo, L::kSpeed.hi)) << "]\n";
    y << "    orbit_radius: " << num(positive(L::kOrbitRadius, small / 10)) << "\n";
    y << "    walk_time_constant: " << num(positive(L::kWalkTimeConstant, 1e4)) << "\n";
    y << "    placement_tries: " << integer(100, 2000) << "\n";
    y << "vehicle:\n";
    y << "  start: " << vec(start) << "\n";
    if (integer(0, 1) == 0) {
      y << "  goal: " << vec(inside()) << "\n";
    } else {
      y << "  goal: random\n  min_goal_distance: " << num(uniform(0, small / 3)) << "\n";
    }
    y << "  radius: " << num(vehicle_radius) << "\n";
    y << "  mass: " << num(positive(L::kMass, L::kMass.hi)) << "\n";
    const double theta = uniform(0, friction_hi);
    y << "  friction: {min: " << num(uniform(0, theta)) << ", max: " << num(theta) << "}\n";
    y << "  beta: " << num(positive(L::kBeta, L::kBeta.hi)) << "\n";
    y << "task:\n";
    y << "  decision_rate: " << num(decision_rate) << "\n";
    y << "  max_steps: " << integer(1, 30) << "\n";
    y << "  goal_tolerance: " << num(positive(L::kGoalTolerance, small / 4)) << "\n";
    y << "  safety_distance: " << num(safety) << "\n";
    y << "sensor:\n";
    y << "  rays: " << integer(1, 32) << "\n";
    y << "  range: " << num(range) << "\n";
    static const char* kPlanners[] = {"{kind: hover}", "{kind: greedy}",
                                      "{kind: uniform, depth: 1}",
                                      "{kind: uniform, depth: 1, clearance: map}"};
    // The distance map only where it is small, so the test stays fast.
    double voxels = 1;
    for (int a = 0; a < 3; ++a) voxels *= extent[a] / resolution + 2;
    y << "planner: " << kPlanners[integer(0, voxels < 2e5 ? 3 : 2)] << "\n";
    return y.str();
  }
};

TEST_F(RandomScenarios, LoadRunAndStayFinite) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("quadplan_random_" + std::to_string(getpid()) + ".yaml");
  int ran = 0, refused = 0;
  std::map<std::string, int> outcomes;
  const int wanted = static_cast<int>(from_environment("QUADPLAN_PROPERTY_SCENARIOS", 40));
  for (int i = 0; ran + refused < wanted; ++i) {
    ASSERT_LT(i, 100 * wanted) << "the generator rarely draws a usable scenario";
    const std::string yaml = scenario_yaml(i);
    if (yaml.empty()) continue;
    std::ofstream(file) << yaml;
    Scenario s;
    try {
      s = load_scenario(file.string());
      check_layouts(s);
    } catch (const InputError& e) {
      // Layouts can be impossible (a random goal too far, spheres that do not fit); never a
      // range the generator kept to.
      const std::string message = e.what();
      EXPECT_TRUE(message.find("world.obstacles.count") != std::string::npos ||
                  message.find("vehicle.min_goal_distance") != std::string::npos)
          << message << "\n"
          << yaml;
      ++refused;
      continue;
    }
    std::vector<EpisodeResult> episodes;
    ASSERT_NO_THROW(episodes = run_episodes(s, RunOptions{})) << yaml;
    ASSERT_EQ(episodes.size(), 2u);
    for (const EpisodeResult& e : episodes) {
      EXPECT_NO_THROW(check_finite(e)) << yaml;
      EXPECT_TRUE(e.outcome == Outcome::kReached || e.outcome == Outcome::kCollision ||
                  e.outcome == Outcome::kOutOfBounds || e.outcome == Outcome::kTimeLimit)
          << yaml;
      EXPECT_GE(e.steps, 1);
      EXPECT_LE(e.steps, s.task.max_steps);
      EXPECT_EQ(e.trajectory.size(), static_cast<std::size_t>(e.steps) + 1);
      ++outcomes[outcome_name(e.outcome)];
    }
    const Summary summary = summarize(episodes, 1.0);
    for (double v : {summary.success_fraction, summary.success_ci95_low, summary.success_ci95_high,
                     summary.mean_decision_time_s, summary.p99_decision_time_s, summary.mean_steps,
                     summary.mean_return, summary.mean_path_length}) {
      EXPECT_TRUE(std::isfinite(v)) << yaml;
    }
    ++ran;
  }
  std::filesystem::remove(file);
  std::printf("%d scenarios ran, %d refused for their layouts; outcomes:", ran, refused);
  for (const auto& [name, count] : outcomes) std::printf(" %s %d", name.c_str(), count);
  std::printf("\n");
  EXPECT_GE(ran, wanted * 3 / 4) << refused << " refused";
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
  EXPECT_NEAR(s.p99_decision_time_s, 0.003, 0.003 * 0.005);  // the sketch's accuracy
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

// The sketch's quantiles are within 0.5% of the sorted list's, and merging two sketches is the
// same as one sketch of everything.
TEST(DecisionTimeSketch, QuantilesWithinHalfAPercentAndMergeable) {
  std::vector<double> times;
  quadplan::DecisionTimeSketch all, a, b;
  std::uint64_t state = 12345;
  for (int i = 0; i < 20000; ++i) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    // Log-uniform over 1 us to 1 s, as decision times of different planners spread.
    const double t = 1e-6 * std::pow(1e6, static_cast<double>(state >> 11) / 9007199254740992.0);
    times.push_back(t);
    all.add(t);
    (i % 3 == 0 ? a : b).add(t);
  }
  a.merge(b);
  std::sort(times.begin(), times.end());
  for (const double q : {0.01, 0.5, 0.9, 0.99, 1.0}) {
    const double exact = times[static_cast<std::size_t>(std::ceil(q * times.size())) - 1];
    EXPECT_NEAR(all.quantile(q), exact, exact * 0.005) << q;
    EXPECT_EQ(a.quantile(q), all.quantile(q)) << q;
  }
  EXPECT_EQ(a.count(), all.count());
  EXPECT_NEAR(a.sum(), all.sum(), 1e-9 * all.sum());
}
