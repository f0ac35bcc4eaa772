// The learned planners: network shapes, model files, and DQN/PPO each learning a trivial task.
// This binary links libtorch, so it is the only one that pays its start-up.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "agents/scenario.hpp"
#include "planners/learning/learning.hpp"
#include "planners/learning/networks.hpp"
#include "planners/learning/training.hpp"
#include "planners/registry.hpp"
#include "world/random.hpp"

namespace quadplan::learning {
namespace {
namespace fs = std::filesystem;

const std::string kStraight = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/straight.yaml";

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

  // Success fraction of a trained model flying the straight task's evaluation episodes.
  double success_of(const fs::path& model, const std::string& kind) {
    const Scenario scenario = load_scenario(
        kStraight, {"planner.kind=" + kind, "planner.model=" + (model / "model.pt").string()});
    std::unique_ptr<Planner> planner = make_planner(scenario.planner, scenario);
    Environment env(scenario);
    int successes = 0;
    for (int i = 0; i < scenario.episodes; ++i) {
      const std::uint64_t seed = episode_seed(scenario.seed, i);
      planner->reset(seed);
      const Observation* obs = &env.reset(seed);
      for (;;) {
        const StepResult step = env.step(planner->decide(*obs));
        obs = &env.observation();
        if (step.terminated || step.truncated) {
          successes += step.outcome == Outcome::kReached;
          break;
        }
      }
    }
    return static_cast<double>(successes) / scenario.episodes;
  }

  static std::string read(const fs::path& file) {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  fs::path dir_;
};

Observation observation_with(int obstacles, std::uint64_t seed) {
  Rng rng(seed);
  Observation o;
  o.features.resize(kEgoFeatures + 26);
  for (float& f : o.features) f = static_cast<float>(rng.uniform(-1, 1));
  for (int i = 0; i < obstacles; ++i) {
    o.obstacles.push_back(
        {Eigen::Vector3d(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5)),
         Eigen::Vector3d(rng.uniform(-1, 1), 0, 0), rng.uniform(0.5, 1.2)});
  }
  return o;
}

NetSpec spec_of(const std::string& algo, const std::string& net) {
  NetSpec spec;
  spec.algo = algo;
  spec.net = net;
  return spec;
}

TEST(Networks, EgoAttentionTakesAnyNumberOfObstacles) {
  const Model model = make_model(spec_of("dqn", "ego_attention"));
  const torch::NoGradGuard no_grad;
  for (int count : {0, 1, 7, 40}) {
    EncodedObservation a, b;
    encode(observation_with(count, 1), a);
    encode(observation_with(count / 2, 2), b);  // a batch mixing two obstacle counts
    const NetOutput out = model.evaluate({&a, &b});
    EXPECT_EQ(out.head.sizes(), (std::vector<std::int64_t>{2, kActionCount})) << count;
    EXPECT_TRUE(torch::isfinite(out.head).all().item<bool>()) << count;
  }
}

TEST(Networks, PaddingDoesNotChangeTheOutput) {
  const Model model = make_model(spec_of("dqn", "ego_attention"));
  const torch::NoGradGuard no_grad;
  EncodedObservation few, many;
  encode(observation_with(3, 1), few);
  encode(observation_with(12, 2), many);
  const torch::Tensor alone = model.evaluate({&few}).head;
  const torch::Tensor padded = model.evaluate({&few, &many}).head.slice(0, 0, 1);
  EXPECT_TRUE(torch::allclose(alone, padded, 1e-5, 1e-6));
}

TEST(Networks, EverySeedNetworkHasTheRightShapes) {
  const torch::NoGradGuard no_grad;
  EncodedObservation row;
  encode(observation_with(5, 3), row);
  for (const std::string algo : {"dqn", "ppo"}) {
    for (const std::string& net : network_names(algo)) {
      const Model model = make_model(spec_of(algo, net));
      const NetOutput out = model.evaluate({&row, &row, &row});
      EXPECT_EQ(out.head.sizes(), (std::vector<std::int64_t>{3, kActionCount})) << net;
      if (algo == "ppo") {
        EXPECT_EQ(out.value.sizes(), (std::vector<std::int64_t>{3})) << net;
      }
    }
  }
  EXPECT_THROW(make_network(spec_of("dqn", "cnn")), InputError);
}

TEST_F(LearningTest, SavedModelsGiveTheSameOutputsWhenLoaded) {
  EncodedObservation row;
  encode(observation_with(6, 4), row);
  for (const std::string algo : {"dqn", "ppo"}) {
    for (const std::string& net : network_names(algo)) {
      Model model = make_model(spec_of(algo, net));
      model.normalizer.update(torch::randn({10, model.spec.feature_size()}));
      model.net->eval();
      const std::string file = (dir_ / (algo + "-" + net + ".pt")).string();
      save_model(file, model);
      const Model loaded = load_model(file);
      const torch::NoGradGuard no_grad;
      EXPECT_TRUE(torch::equal(model.evaluate({&row}).head, loaded.evaluate({&row}).head)) << net;
      EXPECT_EQ(describe(loaded.spec), describe(model.spec));
    }
  }
}

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_F(LearningTest, BadModelFilesAreClearErrors) {
  const std::string garbage = (dir_ / "garbage.pt").string();
  std::ofstream(garbage) << "not a model";
  EXPECT_NE(error_of([&] { load_model(garbage); }).find("garbage.pt: not a model file"),
            std::string::npos);
  EXPECT_NE(
      error_of([&] { load_model((dir_ / "missing.pt").string()); }).find("no such model file"),
      std::string::npos);

  Model ppo = make_model(spec_of("ppo", "cnn"));
  const std::string ppo_file = (dir_ / "ppo.pt").string();
  save_model(ppo_file, ppo);
  const Scenario dqn_with_ppo_model =
      load_scenario(kStraight, {"planner.kind=dqn", "planner.model=" + ppo_file});
  const std::string wrong_kind = error_of([&] { make_planner(dqn_with_ppo_model.planner); });
  EXPECT_NE(wrong_kind.find("planner.model: "), std::string::npos) << wrong_kind;
  EXPECT_NE(wrong_kind.find("holds a ppo/cnn"), std::string::npos) << wrong_kind;

  NetSpec twelve = spec_of("dqn", "mlp");
  twelve.rays = 12;
  const std::string twelve_file = (dir_ / "twelve.pt").string();
  save_model(twelve_file, make_model(twelve));
  const Scenario other_sensor =
      load_scenario(kStraight, {"planner.kind=dqn", "planner.model=" + twelve_file});
  const std::string wrong_size =
      error_of([&] { make_planner(other_sensor.planner, other_sensor); });
  EXPECT_NE(wrong_size.find("12 range rays; the scenario's sensor.rays is 26"), std::string::npos)
      << wrong_size;
}

TEST_F(LearningTest, ModelPathsFromTheCommandLineAreRelativeToTheWorkingFolder) {
  save_model((dir_ / "here.pt").string(), make_model(spec_of("dqn", "mlp")));
  const fs::path before = fs::current_path();
  fs::current_path(dir_);
  const Scenario scenario = load_scenario(kStraight, {"planner={kind: dqn, model: here.pt}"});
  EXPECT_NO_THROW(make_planner(scenario.planner, scenario));
  fs::current_path(before);
}

TEST_F(LearningTest, DqnLearnsTheStraightTask) {
  const fs::path out = train_on_straight("dqn", "mlp", 4000,
                                         {"lr=1e-3", "target_update=250", "learning_starts=500"});
  EXPECT_TRUE(fs::is_regular_file(out / "checkpoint.pt"));
  EXPECT_TRUE(fs::is_regular_file(out / "scenario.yaml"));
  EXPECT_GE(success_of(out, "dqn"), 0.9);
}

TEST_F(LearningTest, PpoLearnsTheStraightTask) {
  const fs::path out =
      train_on_straight("ppo", "dueling", 16384, {"rollout=64", "lr=1e-3"}, "run", 2);
  EXPECT_GE(success_of(out, "ppo"), 0.9);
}

TEST_F(LearningTest, VaeReconstructionLossFalls) {
  const fs::path out = train_on_straight("ppo", "vae", 8192, {"rollout=64"});
  std::ifstream curve(out / "learning_curve.csv");
  std::string line;
  std::getline(curve, line);  // header
  std::vector<double> reconstruction;
  while (std::getline(curve, line))
    reconstruction.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  ASSERT_GE(reconstruction.size(), 10u);
  EXPECT_LT(reconstruction.back(), 0.5 * reconstruction.front());
}

TEST_F(LearningTest, SameSeedGivesTheSameLearningCurve) {
  const std::vector<std::string> dqn = {"learning_starts=200", "report_every=100"};
  EXPECT_EQ(read(train_on_straight("dqn", "dueling", 1200, dqn, "a") / "learning_curve.csv"),
            read(train_on_straight("dqn", "dueling", 1200, dqn, "b") / "learning_curve.csv"));
  // PPO steps its environments on threads; the curve does not depend on how many.
  const std::vector<std::string> ppo = {"rollout=32", "envs=4"};
  EXPECT_EQ(read(train_on_straight("ppo", "cnn", 1024, ppo, "c", 1) / "learning_curve.csv"),
            read(train_on_straight("ppo", "cnn", 1024, ppo, "d", 2) / "learning_curve.csv"));
}

TEST_F(LearningTest, ResumeContinuesFromTheCheckpoint) {
  const std::vector<std::string> params = {"learning_starts=200", "report_every=100",
                                           "checkpoint_every=300"};
  train_on_straight("dqn", "mlp", 600, params, "r");
  TrainOptions more;
  more.scenario = kStraight;
  more.algo = "dqn";
  more.net = "mlp";
  more.steps = 900;
  more.seed = 5;
  more.out = (dir_ / "r").string();
  more.resume = true;
  more.quiet = true;
  more.params = params;
  EXPECT_EQ(train(more), 0);
  const std::string curve = read(dir_ / "r" / "learning_curve.csv");
  EXPECT_NE(curve.find("\n600,"), std::string::npos);
  EXPECT_NE(curve.find("\n900,"), std::string::npos);
  more.net = "dueling";
  EXPECT_NE(error_of([&] { train(more); }).find("not the dqn/dueling"), std::string::npos);
}

TEST_F(LearningTest, BadTrainingInputsAreRejectedBeforeTraining) {
  TrainOptions options;
  options.scenario = kStraight;
  options.out = (dir_ / "bad").string();
  options.algo = "sarsa";
  EXPECT_NE(error_of([&] { train(options); }).find("--algo sarsa"), std::string::npos);
  options.algo = "ppo";
  options.net = "mlp";
  EXPECT_NE(error_of([&] { train(options); }).find("--net mlp: ppo trains cnn, vae, dueling"),
            std::string::npos);
  options.net = "cnn";
  options.params = {"clip=wide"};
  EXPECT_NE(error_of([&] { train(options); }).find("--param clip=wide"), std::string::npos);
  options.params = {"clipp=0.1"};
  EXPECT_NE(error_of([&] { train(options); }).find("clipp"), std::string::npos);
  options.params = {};
  options.resume = true;
  EXPECT_NE(error_of([&] { train(options); }).find("--resume"), std::string::npos);
}

TEST_F(LearningTest, HybridSearchesWithTheNetworkAtTheLeaves) {
  const fs::path out = train_on_straight("dqn", "mlp", 4000,
                                         {"lr=1e-3", "target_update=250", "learning_starts=500"});
  const Scenario scenario = load_scenario(
      kStraight,
      {"planner.kind=hybrid", "planner.depth=2", "planner.model=" + (out / "model.pt").string()});
  std::unique_ptr<Planner> planner = make_planner(scenario.planner, scenario);
  Environment env(scenario);
  const int action = planner->decide(env.reset(episode_seed(scenario.seed, 0)));
  EXPECT_EQ(planner->model_steps(), 7 + 49);
  EXPECT_EQ(action, kPlusX);  // the goal is straight ahead along +x
  EXPECT_GE(success_of(out, "hybrid"), 0.9);
}

}  // namespace
}  // namespace quadplan::learning
