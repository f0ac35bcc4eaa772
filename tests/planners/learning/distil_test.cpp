// quadplan train --algo distil: DAgger of a planner into a ppo network.
#include <gtest/gtest.h>

#include "planners/learning/training.hpp"
#include "tests/planners/learning/learning_fixture.hpp"

namespace quadplan::learning {
namespace {

// straight.yaml with two experts to imitate: the search that flies to the goal, and one that
// only ever hovers.
const std::vector<std::string> kExperts = {
    "compare=[{label: search, kind: opd, budget: 700, gamma: 0.9}, {label: still, kind: hover}]"};

class DistilTest : public LearningTest {
 protected:
  TrainOptions options(const std::string& name, const std::string& expert, long long steps,
                       int threads = 1) const {
    TrainOptions o;
    o.scenario = kStraight;
    o.sets = kExperts;
    o.algo = "distil";
    o.net = "dueling";
    o.steps = steps;
    o.seed = 5;
    o.threads = threads;
    o.out = (dir_ / name).string();
    o.quiet = true;
    // A small student (distil's default is 256 units): these tests are about DAgger, not capacity.
    o.params = {"expert=" + expert, "episodes=4", "updates=150",
                "validation=4",     "lr=3e-3",    "hidden=64"};
    return o;
  }
  fs::path distil(const std::string& name, const std::string& expert, long long steps,
                  int threads = 1) {
    EXPECT_EQ(train(options(name, expert, steps, threads)), 0);
    return dir_ / name;
  }
};

// The student does what its expert does, which rewards alone would not teach: distilled from a
// search it flies to the goal (the trap too, where the planning model's rewards are all 0 and the
// search itself would hover: the straight task's habit carries), distilled from `hover` it stays
// put. A "student" that ignored its labels could not do both.
TEST_F(DistilTest, TheStudentDoesWhatItsExpertDoes) {
  const fs::path search = distil("search", "search", 400);
  const fs::path still = distil("still", "still", 400);
  EXPECT_GE(success_of(search, "ppo"), 0.9);
  EXPECT_EQ(success_of(still, "ppo"), 0.0);
  expect_learnt(fly_model(search / "model.pt", "ppo", kTrap),
                fly_model(untrained("ppo", "dueling"), "ppo", kTrap));
  // Its curve: one label per step flown, the expert's share decaying from 1, agreement high.
  const std::string curve = read(search / "learning_curve.csv");
  EXPECT_EQ(curve.substr(0, curve.find('\n')),
            "expert_labels,episodes,validation_return,validation_success,loss,expert_share,"
            "agreement");
  std::istringstream rows(curve);
  std::string row;
  std::getline(rows, row);
  std::vector<double> share, agreement;
  while (std::getline(rows, row)) {
    std::vector<double> cells;
    std::stringstream in(row);
    for (std::string cell; std::getline(in, cell, ',');) cells.push_back(std::stod(cell));
    share.push_back(cells[5]);
    agreement.push_back(cells[6]);
  }
  ASSERT_GE(share.size(), 2u);
  EXPECT_EQ(share[0], 1.0);
  EXPECT_DOUBLE_EQ(share[1], 0.7);
  EXPECT_GE(agreement.back(), 0.9);
}

TEST_F(DistilTest, TheSameSeedGivesTheSameStudentForAnyThreadCount) {
  const fs::path one = distil("one", "search", 300, 1);
  const fs::path two = distil("two", "search", 300, 2);
  EXPECT_EQ(read(one / "learning_curve.csv"), read(two / "learning_curve.csv"));
  EXPECT_EQ(read(one / "model.pt"), read(two / "model.pt"));
}

// Stopped after its first iterations and resumed, it ends with the student of an uninterrupted
// run, byte for byte: the labels, the optimizer and each iteration's seeds are kept.
TEST_F(DistilTest, ResumeContinuesExactly) {
  const fs::path once = distil("once", "search", 400);
  distil("twice", "search", 150);
  TrainOptions more = options("twice", "search", 400);
  more.resume = true;
  ASSERT_EQ(train(more), 0);
  EXPECT_EQ(read(once / "learning_curve.csv"), read(dir_ / "twice" / "learning_curve.csv"));
  EXPECT_EQ(read(once / "model.pt"), read(dir_ / "twice" / "model.pt"));
}

TEST_F(DistilTest, BadLabelsAndExpertsAreInputErrors) {
  const fs::path out = distil("bad", "search", 150);
  TrainOptions more = options("bad", "search", 400);
  more.resume = true;
  const std::string labels = (out / "labels.pt").string();
  std::ofstream(labels) << "not a tensor";
  EXPECT_EQ(error_of([&] { train(more); }), labels + ": cannot resume (torch cannot read it)");
  // Fewer labels than checkpoint.json counts (those of a run stopped one iteration earlier).
  distil("short", "search", 60);
  fs::copy_file(dir_ / "short" / "labels.pt", labels, fs::copy_options::overwrite_existing);
  EXPECT_NE(error_of([&] { train(more); }).find(labels + ": not the "), std::string::npos);
  // More: a kill after labels.pt was written and before checkpoint.json. The checkpoint's are
  // the first ones, and the run ends as an uninterrupted one does.
  distil("long", "search", 400);
  fs::copy_file(dir_ / "long" / "labels.pt", labels, fs::copy_options::overwrite_existing);
  EXPECT_EQ(train(more), 0);
  EXPECT_EQ(read(out / "model.pt"), read(dir_ / "long" / "model.pt"));

  TrainOptions unknown = options("unknown", "nobody", 100);
  EXPECT_NE(error_of([&] { train(unknown); })
                .find("--param expert=nobody: " + kStraight +
                      " has no compare: row labelled so (search, still)"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "unknown"));
  unknown.params = {"beta_decay=2"};
  EXPECT_NE(error_of([&] { train(unknown); }).find("beta_decay"), std::string::npos);
  unknown.params = {};
  unknown.net = "mlp";
  EXPECT_NE(error_of([&] { train(unknown); }).find("--net mlp: distil trains cnn, vae, dueling"),
            std::string::npos);
}

// With targets=search the student imitates how the search shared itself among the actions
// (MCTS's visits, OPD's nodes) and still flies to the goal; an expert that does not search is
// refused with the parameter named.
TEST_F(DistilTest, SearchTargetsAreTheSearchsShares) {
  TrainOptions soft = options("soft", "search", 400);
  soft.params.push_back("targets=search");
  ASSERT_EQ(train(soft), 0);
  EXPECT_GE(success_of(dir_ / "soft", "ppo"), 0.9);
  // Its labels hold distributions, not one-hot rows: some row puts weight on several actions.
  std::vector<torch::Tensor> labels;
  torch::load(labels, (dir_ / "soft" / "labels.pt").string());
  ASSERT_EQ(labels.size(), 6u);
  EXPECT_TRUE(((labels[5].sum(1) - 1).abs() < 1e-5).all().item<bool>());
  EXPECT_LT(labels[5].max().item<float>(), 1.0f + 1e-6f);
  EXPECT_TRUE((std::get<0>(labels[5].max(1)) < 0.99).any().item<bool>());

  TrainOptions still = options("still-soft", "still", 100);
  still.params.push_back("targets=search");
  EXPECT_NE(error_of([&] { train(still); }).find("--param targets=search: the expert does not"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "still-soft"));  // refused before anything was written
  still.params.back() = "targets=visits";
  EXPECT_NE(error_of([&] { train(still); }).find("targets"), std::string::npos);
  still.params.back() = "temperature=2";
  EXPECT_NE(error_of([&] { train(still); }).find("temperature"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "still-soft"));
}

// PPO improves a distilled student from where distillation left it: its first rollouts already
// fly to the goal (an untrained network's do not: PpoLearnsTheStraightTask needs 16k steps). A
// model of another network is refused, naming the file.
TEST_F(DistilTest, PpoStartsFromADistilledStudent) {
  const fs::path student = distil("student", "search", 400);
  TrainOptions ppo = options("ppo", "search", 256);
  ppo.algo = "ppo";
  ppo.params = {"init=" + (student / "model.pt").string(), "rollout=32", "envs=8", "lr=1e-4"};
  ASSERT_EQ(train(ppo), 0);
  std::istringstream curve(read(dir_ / "ppo" / "learning_curve.csv"));
  std::string header, first;
  std::getline(curve, header);
  std::getline(curve, first);
  std::vector<double> cells;
  std::stringstream in(first);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(std::stod(cell));
  EXPECT_GE(cells[3], 0.9) << first;  // success over its first training episodes
  EXPECT_GE(success_of(dir_ / "ppo", "ppo"), 0.9);
  TrainOptions other = options("other", "search", 256);
  other.algo = "ppo";
  other.net = "cnn";
  other.params = {"init=" + (student / "model.pt").string()};
  EXPECT_NE(error_of([&] { train(other); })
                .find("--param init=" + (student / "model.pt").string() +
                      ": holds a ppo/dueling with 26 range rays (hidden 64), not the ppo/cnn"),
            std::string::npos)
      << error_of([&] { train(other); });
}

// A wall is a point obstacle at the face's nearest point: 2 m from the +x face of a box whose
// centre-bounds are [-5, 5], moving at +1 m/s, the +x token is (2 / range, 0, 0), (-1 / speed, 0,
// 0), 0.
TEST(WallTokens, AreTheBoxFacesAsPointObstaclesAfterTheSpheres) {
  PlanningContext context;
  context.inner_bounds.min = Eigen::Vector3d::Constant(-5);
  context.inner_bounds.max = Eigen::Vector3d::Constant(5);
  Observation o;
  o.features.assign(kEgoFeatures + 26, 0.0f);
  o.vehicle.position = Eigen::Vector3d(3, 0, -1);
  o.vehicle.velocity = Eigen::Vector3d(1, 0, 0);
  o.scales.range = 10;
  o.scales.speed = 4;
  o.obstacles.push_back({Eigen::Vector3d(3, 2, -1), Eigen::Vector3d::Zero(), 0.5});
  o.planning = &context;
  EncodedObservation plain, walls;
  encode(o, plain);
  encode(o, walls, true);
  ASSERT_EQ(plain.token_count(), 1);
  ASSERT_EQ(walls.token_count(), 7);
  EXPECT_TRUE(std::equal(plain.tokens.begin(), plain.tokens.end(), walls.tokens.begin()));
  const auto token = [&](int k) {
    return std::vector<float>(walls.tokens.begin() + k * kTokenFeatures,
                              walls.tokens.begin() + (k + 1) * kTokenFeatures);
  };
  // Faces in order -x, +x, -y, +y, -z, +z.
  EXPECT_EQ(token(1), (std::vector<float>{-0.8f, 0, 0, -0.25f, 0, 0, 0}));
  EXPECT_EQ(token(2), (std::vector<float>{0.2f, 0, 0, -0.25f, 0, 0, 0}));
  EXPECT_EQ(token(5), (std::vector<float>{0, 0, -0.4f, -0.25f, 0, 0, 0}));
  EXPECT_EQ(token(6), (std::vector<float>{0, 0, 0.6f, -0.25f, 0, 0, 0}));
}

TEST_F(DistilTest, AModelFileKeepsItsWallTokensAndGeometryAndAnOlderOneLoadsWithout) {
  NetSpec spec = spec_of("ppo", "ego_attention");
  spec.walls = true;
  save_model((dir_ / "walls.pt").string(), make_model(spec));
  EXPECT_TRUE(load_model((dir_ / "walls.pt").string()).spec.walls);
  EXPECT_FALSE(load_model((dir_ / "walls.pt").string()).spec.geometry);
  EXPECT_EQ(describe(spec), "ppo/ego_attention with 26 range rays and wall tokens");
  spec.geometry = true;
  save_model((dir_ / "geometry.pt").string(), make_model(spec));
  const Model loaded = load_model((dir_ / "geometry.pt").string());
  EXPECT_TRUE(loaded.spec.geometry);
  EXPECT_EQ(describe(loaded.spec),
            "ppo/ego_attention with 26 range rays and wall tokens, closest approaches");
  // A shipped model written before the fields existed.
  const NetSpec old =
      load_model(std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/models/dqn-ego_attention.pt").spec;
  EXPECT_FALSE(old.walls);
  EXPECT_FALSE(old.geometry);
}

}  // namespace
}  // namespace quadplan::learning
