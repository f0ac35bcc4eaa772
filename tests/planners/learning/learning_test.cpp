// The learned planners: network shapes, model files, and DQN/PPO each learning a trivial task.
// This binary links libtorch, so it is the only one that pays its start-up.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "agents/scenario.hpp"
#include "planners/learning/learning.hpp"
#include "planners/learning/networks.hpp"
#include "planners/learning/training.hpp"
#include "planners/registry.hpp"
#include "tests/planners/learning/learning_fixture.hpp"
#include "world/random.hpp"

namespace quadplan::learning {
namespace {
namespace fs = std::filesystem;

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
  NetSpec with_geometry = spec_of("ppo", "ego_attention");
  with_geometry.geometry = true;
  for (const NetSpec& spec : {spec_of("dqn", "ego_attention"), with_geometry}) {
    const Model model = make_model(spec);
    const torch::NoGradGuard no_grad;
    EncodedObservation few, many;
    encode(observation_with(3, 1), few);
    encode(observation_with(12, 2), many);
    const torch::Tensor alone = model.evaluate({&few}).head;
    const torch::Tensor padded = model.evaluate({&few, &many}).head.slice(0, 0, 1);
    EXPECT_TRUE(torch::allclose(alone, padded, 1e-5, 1e-6)) << describe(spec);
  }
}

// The closest approach of each token as the relative motion goes on: a sphere closing head-on
// meets the vehicle (miss below 0) one time unit from now; one passing across is at its closest
// now.
TEST(Networks, TokenGeometryIsTheClosestApproach) {
  const torch::Tensor tokens = torch::tensor({1.0f, 0.0f, 0.0f, -1.0f, 0.0f, 0.0f, 0.1f,  //
                                              1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.1f})
                                   .view({1, 2, kTokenFeatures});
  const torch::Tensor g = token_geometry(tokens);  // clearance, closing, miss, when
  const torch::Tensor expected =
      torch::tensor({0.9f, 1.0f, -0.1f, 1.0f, 0.9f, 0.0f, 0.9f, 0.0f}).view({1, 2, 4});
  EXPECT_TRUE(torch::allclose(g, expected, 1e-5, 1e-6)) << g;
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

// A model file as save_model writes it, but with `meta` as its metadata.
void write_with_meta(const std::string& file, const Model& model, const nlohmann::json& meta) {
  torch::serialize::OutputArchive archive;
  model.net->save(archive);
  archive.write("quadplan.meta", c10::IValue(meta.dump()));
  archive.write("quadplan.feature_mean", model.normalizer.mean, true);
  archive.write("quadplan.feature_var", model.normalizer.var, true);
  archive.save_to(file);
}

nlohmann::json meta_of(const NetSpec& s) {
  return {{"format", "quadplan-model-1"},
          {"algo", s.algo},
          {"net", s.net},
          {"rays", s.rays},
          {"hidden", s.hidden},
          {"embed", s.embed},
          {"heads", s.heads},
          {"latent", s.latent},
          {"azimuth_cells", s.azimuth_cells},
          {"elevation_cells", s.elevation_cells},
          {"gamma", s.gamma},
          {"normalizer_count", 0.0}};
}

TEST_F(LearningTest, HostileModelMetadataIsAnInputErrorNamingTheField) {
  const Model model = make_model(spec_of("dqn", "mlp"));
  const std::string file = (dir_ / "hostile.pt").string();
  auto error_with = [&](const std::string& key, const nlohmann::json& value) {
    nlohmann::json meta = meta_of(model.spec);
    meta[key] = value;
    write_with_meta(file, model, meta);
    return error_of([&] { load_model(file); });
  };
  // hidden: 1e9 once allocated 1e9-unit layers.
  EXPECT_EQ(error_with("hidden", 1000000000),
            file + ": quadplan.meta.hidden: must be between 1 and 1024, got 1000000000");
  EXPECT_EQ(error_with("hidden", 1e9),
            file + ": quadplan.meta.hidden: expected a whole number, got 1000000000.0");
  EXPECT_EQ(error_with("rays", -1),
            file + ": quadplan.meta.rays: must be between 1 and 4096, got -1");
  EXPECT_EQ(error_with("hidden", "64"),
            file + ": quadplan.meta.hidden: expected a whole number, got \"64\"");
  EXPECT_EQ(error_with("heads", 3), file + ": quadplan.meta.heads: must divide embed (32), got 3");
  EXPECT_EQ(error_with("gamma", 1.5), file + ": quadplan.meta.gamma: must be > 0 and < 1, got 1.5");
  EXPECT_EQ(error_with("algo", 7), file + ": quadplan.meta.algo: expected a string, got 7");
  EXPECT_EQ(error_with("normalizer_count", -1),
            file + ": quadplan.meta.normalizer_count: must be >= 0, got -1");
  EXPECT_EQ(error_with("walls", 1), file + ": quadplan.meta.walls: expected true or false, got 1");
  EXPECT_EQ(error_with("geometry", "yes"),
            file + ": quadplan.meta.geometry: expected true or false, got \"yes\"");
  nlohmann::json no_net = meta_of(model.spec);
  no_net.erase("net");
  write_with_meta(file, model, no_net);
  EXPECT_EQ(error_of([&] { load_model(file); }), file + ": quadplan.meta.net: missing");

  // Parameters of another size than the metadata says: refused, not loaded into the wrong shape.
  NetSpec small = model.spec;
  small.hidden = 16;
  write_with_meta(file, make_model(small), meta_of(model.spec));
  EXPECT_NE(error_of([&] { load_model(file); }).find("does not fit dqn/mlp"), std::string::npos)
      << error_of([&] { load_model(file); });
  // NaN weights.
  Model nan = make_model(model.spec);
  {
    const torch::NoGradGuard no_grad;
    nan.net->parameters().front().fill_(std::numeric_limits<float>::quiet_NaN());
  }
  save_model(file, nan);
  EXPECT_NE(error_of([&] { load_model(file); }).find("holds NaN or infinite values"),
            std::string::npos)
      << error_of([&] { load_model(file); });
  Model bad_var = make_model(model.spec);
  bad_var.normalizer.var = torch::ones({3});
  save_model(file, bad_var);
  EXPECT_NE(
      error_of([&] { load_model(file); }).find("quadplan.feature_var: its shape does not fit"),
      std::string::npos)
      << error_of([&] { load_model(file); });
}

TEST_F(LearningTest, TrainingRefusesSizesAModelFileCannotHold) {
  TrainOptions options;
  options.scenario = kStraight;
  options.out = (dir_ / "big").string();
  options.params = {"hidden=5000"};
  EXPECT_EQ(error_of([&] { train(options); }), "--param hidden=5000: hidden: must be at most 1024");
  options.params = {};
  options.sets = {"sensor.rays=5000"};
  // The scenario's own limit on rays is the model file's: refused as the scenario loads.
  EXPECT_NE(error_of([&] { train(options); }).find("sensor.rays: must be in [1, 4096]"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "big"));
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
  expect_learnt(fly_model(out / "model.pt", "dqn", kTrap),
                fly_model(untrained("dqn", "mlp"), "dqn", kTrap));
}

TEST_F(LearningTest, PpoLearnsTheStraightTask) {
  const fs::path out =
      train_on_straight("ppo", "dueling", 16384, {"rollout=64", "lr=1e-3"}, "run", 2);
  EXPECT_GE(success_of(out, "ppo"), 0.9);
  expect_learnt(fly_model(out / "model.pt", "ppo", kTrap),
                fly_model(untrained("ppo", "dueling"), "ppo", kTrap));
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

TrainOptions straight_options(const fs::path& out, long long steps) {
  TrainOptions options;
  options.scenario = kStraight;
  options.algo = "dqn";
  options.net = "mlp";
  options.steps = steps;
  options.seed = 5;
  options.out = out.string();
  options.quiet = true;
  options.params = {"learning_starts=200", "report_every=100", "checkpoint_every=300"};
  return options;
}

std::vector<long long> curve_steps(const std::string& curve) {
  std::vector<long long> steps;
  std::istringstream in(curve);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) steps.push_back(std::stoll(line));
  return steps;
}

TEST_F(LearningTest, ResumeKeepsTheCurveRowsUpToTheCheckpoint) {
  // Killed after evaluating at 700 and 800 with the last checkpoint at 600: the rows past it are
  // evaluated again after resuming, and appear once.
  const fs::path out = dir_ / "r";
  ASSERT_EQ(train(straight_options(out, 600)), 0);
  {
    std::ofstream curve(out / "learning_curve.csv", std::ios::app);
    curve << "700,9,1,1,1,1,1\n800,9,1,1,1,1,1\n";
  }
  TrainOptions more = straight_options(out, 1000);
  more.resume = true;
  ASSERT_EQ(train(more), 0);
  const std::string curve = read(out / "learning_curve.csv");
  EXPECT_EQ(curve_steps(curve),
            (std::vector<long long>{100, 200, 300, 400, 500, 600, 700, 800, 900, 1000}))
      << curve;
  EXPECT_EQ(curve.find("700,9,1,1,1,1,1"), std::string::npos) << curve;
  // The same curve as training to 1000 in one go.
  ASSERT_EQ(train(straight_options(dir_ / "once", 1000)), 0);
  EXPECT_EQ(curve_steps(read(dir_ / "once" / "learning_curve.csv")), curve_steps(curve));
}

TEST_F(LearningTest, PpoResumeKeepsTheCurveRowsUpToTheCheckpoint) {
  // 128 steps per rollout, a checkpoint every 2 rollouts.
  TrainOptions options = straight_options(dir_ / "p", 512);
  options.algo = "ppo";
  options.net = "cnn";
  options.params = {"rollout=32", "envs=4", "checkpoint_every=2"};
  ASSERT_EQ(train(options), 0);
  {
    std::ofstream curve(dir_ / "p" / "learning_curve.csv", std::ios::app);
    curve << "640,9,1,1,1,1,1\n768,9,1,1,1,1,1\n";
  }
  options.steps = 1024;
  options.resume = true;
  ASSERT_EQ(train(options), 0);
  EXPECT_EQ(curve_steps(read(dir_ / "p" / "learning_curve.csv")),
            (std::vector<long long>{128, 256, 384, 512, 640, 768, 896, 1024}));
}

TEST_F(LearningTest, TrainingLeavesNoTemporaryFiles) {
  const fs::path out = dir_ / "clean";
  ASSERT_EQ(train(straight_options(out, 300)), 0);
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(out)) names.insert(entry.path().filename());
  EXPECT_EQ(names, (std::set<std::string>{"checkpoint.json", "checkpoint.pt", "learning_curve.csv",
                                          "model.pt", "optimizer.pt", "scenario.yaml"}));
}

TEST_F(LearningTest, HostileCheckpointCountersAreInputErrorsAndWriteNothing) {
  const fs::path out = dir_ / "c";
  ASSERT_EQ(train(straight_options(out, 300)), 0);
  const std::string json = (out / "checkpoint.json").string();
  const std::string curve = read(out / "learning_curve.csv");
  const auto written = fs::last_write_time(out / "scenario.yaml");
  TrainOptions more = straight_options(out, 600);
  more.resume = true;
  auto error_with = [&](const std::string& text) {
    std::ofstream(json) << text;
    return error_of([&] { train(more); });
  };
  // -2e9 and 1e300 once ran (effectively) for ever.
  EXPECT_EQ(error_with("{\"steps\": -2e9, \"episodes\": 3}"),
            json + ":1: steps: expected a whole number, got -2000000000.0");
  EXPECT_EQ(error_with("{\"steps\": 1e300, \"episodes\": 3}"),
            json + ":1: steps: expected a whole number, got 1e+300");
  EXPECT_EQ(error_with("{\"steps\": -2000000000, \"episodes\": 3}"),
            json + ":1: steps: must be >= 0, got -2000000000");
  EXPECT_EQ(
      error_with("{\"steps\": 601, \"episodes\": 3}"),
      json + ":1: steps: must be at most 600 (the run's total steps; more with --steps), got 601");
  EXPECT_EQ(error_with("{\n\"steps\": 300,\n\"episodes\": -1}"),
            json + ":3: episodes: must be >= 0, got -1");
  EXPECT_EQ(error_with("{\"steps\": 300}"), json + ": episodes: missing");
  EXPECT_EQ(error_with("[300, 3]"), json + ": not a JSON object");
  EXPECT_EQ(error_with(std::string(100000, ' ')),
            json + ": too large: 100000 bytes (a checkpoint.json takes at most 65536)");
  // An optimizer state saved with another network (hidden 32): its moments do not fit.
  std::ofstream(json) << "{\"steps\": 300, \"episodes\": 3}\n";
  TrainOptions other = straight_options(dir_ / "other", 300);
  other.params.push_back("hidden=32");
  ASSERT_EQ(train(other), 0);
  fs::copy_file(dir_ / "other" / "optimizer.pt", out / "optimizer.pt",
                fs::copy_options::overwrite_existing);
  EXPECT_NE(error_of([&] { train(more); }).find("optimizer.pt: its state does not fit"),
            std::string::npos)
      << error_of([&] { train(more); });
  // Nothing was written.
  EXPECT_EQ(read(out / "learning_curve.csv"), curve);
  EXPECT_EQ(fs::last_write_time(out / "scenario.yaml"), written);
  EXPECT_FALSE(fs::exists(out / ".partial"));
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

// On trap.yaml the planning model's rewards are all 0, so hybrid's choice is the network's: its
// own search without the network (uniform, the same depth and gamma) hovers to the time limit,
// hybrid with the trained network flies to the goal, and with an untrained one it does not. A
// hybrid that dropped the leaf values, took the minimum, or valued the root instead of the leaves
// fails one of these. (Straight ahead, greedy and uniform also pick +x and reach the goal, so
// there success says nothing about the network.) The trap only asks for +x, which about half of
// all random networks happen to value (seen with 6 seeds), so the network must also fly it on
// its own as a dqn: an untrained one that happens to steer hybrid well does not pass.
TEST_F(LearningTest, HybridSearchesWithTheNetworkAtTheLeaves) {
  const fs::path out = train_on_straight("dqn", "mlp", 4000,
                                         {"lr=1e-3", "target_update=250", "learning_starts=500"});
  const std::string model = (out / "model.pt").string();
  const Scenario scenario =
      load_scenario(kTrap, {"planner.kind=hybrid", "planner.depth=2", "planner.model=" + model});
  std::unique_ptr<Planner> planner = make_planner(scenario.planner, scenario);
  Environment env(scenario);
  planner->decide(env.reset(episode_seed(scenario.seed, 0)));
  EXPECT_EQ(planner->model_steps(), 7 + 49);

  const Flown search = fly(kTrap, {"planner={kind: uniform, depth: 2, gamma: 0.95}"});
  EXPECT_EQ(search.reached, 0);  // the trap is one: without the network, no episode ends well
  const std::vector<std::string> depth = {"planner.depth=2"};
  expect_learnt(fly_model(model, "hybrid", kTrap, depth),
                fly_model(untrained("dqn", "mlp"), "hybrid", kTrap, depth));
  EXPECT_GE(fly_model(model, "dqn", kTrap).fraction(), 0.9);
}

}  // namespace
}  // namespace quadplan::learning
