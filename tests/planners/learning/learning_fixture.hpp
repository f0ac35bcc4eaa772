// What the learning tests share: training on tests/data/straight.yaml, flying a model over a
// scenario's evaluation episodes, and what "it learnt" means.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "agents/scenario.hpp"
#include "planners/learning/learning.hpp"
#include "planners/learning/networks.hpp"
#include "planners/registry.hpp"
#include "world/random.hpp"

namespace quadplan::learning {
namespace fs = std::filesystem;

inline const std::string kStraight = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/straight.yaml";
// straight.yaml with the whole way inside the safety distance of a sphere behind the goal: the
// planning model's rewards are all 0 there, so a search alone hovers (see the file).
inline const std::string kTrap = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/trap.yaml";
inline constexpr std::uint64_t kUntrainedSeed = 1;  // torch's seed for the untrained networks

inline NetSpec spec_of(const std::string& algo, const std::string& net) {
  NetSpec spec;
  spec.algo = algo;
  spec.net = net;
  return spec;
}

class LearningTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("quadplan-learning-" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    set_learned_planner_factory(make_learned_planner);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Trains on the straight-ahead task and returns the output folder.
  fs::path train_on_straight(const std::string& algo, const std::string& net, long long steps,
                             std::vector<std::string> params, const std::string& name = "run",
                             int threads = 1) {
    TrainOptions options;
    options.scenario = kStraight;
    options.algo = algo;
    options.net = net;
    options.steps = steps;
    options.seed = 5;
    options.threads = threads;
    options.out = (dir_ / name).string();
    options.quiet = true;
    options.params = std::move(params);
    EXPECT_EQ(train(options), 0);
    return dir_ / name;
  }

 public:
  // How a planner flew a scenario's evaluation episodes: how many reached the goal, and how many
  // different paths they flew (a success fraction over one episode repeated is one pass/fail).
  struct Flown {
    int episodes = 0;
    int reached = 0;
    std::set<std::vector<double>> paths;  // every decision's position, per episode
    double fraction() const { return static_cast<double>(reached) / episodes; }
  };

 protected:
  static Flown fly(const std::string& scenario_file, const std::vector<std::string>& sets) {
    const Scenario scenario = load_scenario(scenario_file, sets);
    std::unique_ptr<Planner> planner = make_planner(scenario.planner, scenario);
    Environment env(scenario);
    Flown flown;
    for (int i = 0; i < scenario.episodes; ++i) {
      const std::uint64_t seed = episode_seed(scenario.seed, i);
      planner->reset(seed);
      const Observation* obs = &env.reset(seed);
      std::vector<double> path;
      for (;;) {
        const StepResult step = env.step(planner->decide(*obs));
        obs = &env.observation();
        path.insert(path.end(), obs->vehicle.position.data(), obs->vehicle.position.data() + 3);
        if (step.terminated || step.truncated) {
          flown.reached += step.outcome == Outcome::kReached;
          break;
        }
      }
      ++flown.episodes;
      flown.paths.insert(std::move(path));
    }
    return flown;
  }
  // A trained (or untrained) model of `kind` flying `scenario_file`.
  static Flown fly_model(const fs::path& model_file, const std::string& kind,
                         const std::string& scenario_file, std::vector<std::string> sets = {}) {
    sets.push_back("planner.kind=" + kind);
    sets.push_back("planner.model=" + model_file.string());
    return fly(scenario_file, sets);
  }
  // Success fraction of a trained model flying the straight task's evaluation episodes.
  static double success_of(const fs::path& model, const std::string& kind) {
    return fly_model(model / "model.pt", kind, kStraight).fraction();
  }
  // A network as training starts (fixed seed), saved as a model file: what "untrained" means.
  fs::path untrained(const std::string& algo, const std::string& net) {
    torch::manual_seed(kUntrainedSeed);
    const fs::path file = dir_ / ("untrained-" + algo + "-" + net + ".pt");
    save_model(file.string(), make_model(spec_of(algo, net)));
    return file;
  }

  static std::string read(const fs::path& file) {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  fs::path dir_;
};

inline std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// The trained network flies straight.yaml, and also trap.yaml, where the planning model's
// rewards are 0 all the way: a look-ahead search hovers there and so does a network that learnt
// nothing (it picks whatever its initial weights favour). A "learner" that does not learn, or a
// planner that ignores the network, fails the trap. Its 10 episodes differ (friction drawn per
// episode); straight.yaml's 10 are one episode repeated.
inline void expect_learnt(const LearningTest::Flown& trained,
                          const LearningTest::Flown& untrained) {
  EXPECT_EQ(trained.paths.size(), static_cast<std::size_t>(trained.episodes));
  EXPECT_GE(trained.fraction(), 0.9);
  EXPECT_LE(untrained.fraction(), 0.1);
}

}  // namespace quadplan::learning
