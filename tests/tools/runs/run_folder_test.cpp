// The run folder (tools/runs/run_folder.hpp): what the writer puts in, the reader gives back, field
// for field; the reader refuses a malformed field with the file, line and field name.
#include "tools/runs/run_folder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "agents/config_node.hpp"
#include "tests/tools/run_quadplan.hpp"
#include "tools/runs/outputs.hpp"

namespace quadplan {
namespace {
namespace fs = std::filesystem;

const std::string kDefault = std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/default.yaml";

std::string bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> lines_of(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

void write_lines(const fs::path& file, const std::vector<std::string>& lines) {
  std::ofstream out(file, std::ios::trunc);
  for (const std::string& line : lines) out << line << '\n';
}

// The CSV files keep 9 significant digits.
void expect_csv_number(double got, double want, const std::string& what) {
  EXPECT_LE(std::abs(got - want), 5e-9 * std::abs(want)) << what << ": " << got << " vs " << want;
}

void expect_csv_vector(const Eigen::Vector3d& got, const Eigen::Vector3d& want,
                       const std::string& what) {
  for (int a = 0; a < 3; ++a)
    expect_csv_number(got[a], want[a], what + "[" + std::to_string(a) + "]");
}

class RunFolderTest : public testing::TempDirTest {
 protected:
  // scenarios/default.yaml, 4 episodes: a planner that flies among moving spheres; some episodes
  // reach the goal, some collide.
  void SetUp() override {
    TempDirTest::SetUp();
    run_ = dir_ / "run";
    scenario_ = load_scenario(kDefault, {"episodes=4"});
    episodes_ = run_episodes(scenario_, RunOptions{});
    summary_ = summarize(episodes_, 1.0);
    write_run_contents(run_, scenario_, episodes_, summary_.wall_time_s, 1);
  }
  // Expects the reader to refuse the folder with a message containing `part`.
  void expect_refused(const std::string& part) {
    try {
      load_run_episodes(run_);
      ADD_FAILURE() << "accepted; expected " << part;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  }

  Scenario scenario_;
  std::vector<EpisodeResult> episodes_;
  Summary summary_;
  fs::path run_;
};

TEST(RunFolderNames, TrajectoryFilesAreNamedByTheZeroPaddedIndex) {
  EXPECT_EQ(run_folder::trajectory_file(7), fs::path("trajectories/0000/episode-0000007.csv"));
  EXPECT_EQ(run_folder::obstacles_file(7),
            fs::path("trajectories/0000/episode-0000007-obstacles.csv"));
  EXPECT_EQ(run_folder::trajectory_file(12345), fs::path("trajectories/0012/episode-0012345.csv"));
  EXPECT_EQ(run_folder::trajectory_file(123456789),
            fs::path("trajectories/123456/episode-123456789.csv"));
}

TEST_F(RunFolderTest, WritesTheDeclaredFiles) {
  for (const char* file :
       {run_folder::kScenarioFile, run_folder::kSummaryFile, run_folder::kEpisodesFile}) {
    EXPECT_TRUE(fs::is_regular_file(run_ / file)) << file;
  }
  for (const EpisodeResult& e : episodes_) {
    const std::vector<std::string> t = lines_of(run_ / run_folder::trajectory_file(e.index));
    ASSERT_EQ(t.size(), e.trajectory.size() + 1);
    EXPECT_EQ(t[0], run_folder::kTrajectoryHeader);
    const std::vector<std::string> o = lines_of(run_ / run_folder::obstacles_file(e.index));
    ASSERT_EQ(o.size(), e.obstacle_centers.size() + 1);
    EXPECT_EQ(o[0], run_folder::kObstaclesHeader);
  }
  const std::vector<std::string> lines = lines_of(run_ / run_folder::kEpisodesFile);
  ASSERT_EQ(lines.size(), episodes_.size());
  const nlohmann::json first = nlohmann::json::parse(lines[0]);
  EXPECT_EQ(first.size(), 13u) << first.dump();
  EXPECT_EQ(first[run_folder::episode_key::kTrajectoryHash].get<std::string>().size(), 16u);
  const nlohmann::json summary = nlohmann::json::parse(bytes_of(run_ / run_folder::kSummaryFile));
  EXPECT_EQ(summary["episodes"], 4);
  EXPECT_TRUE(summary.contains("record"));
}

TEST_F(RunFolderTest, ReadingBackGivesEveryFieldWritten) {
  const Scenario scenario = load_run_scenario(run_);
  EXPECT_EQ(resolved_yaml(with_resolved_planners(scenario)),
            resolved_yaml(with_resolved_planners(scenario_)));
  const std::vector<EpisodeResult> read = load_run_episodes(run_);
  ASSERT_EQ(read.size(), episodes_.size());
  bool collided = false, reached = false;
  for (std::size_t i = 0; i < read.size(); ++i) {
    const EpisodeResult& got = read[i];
    const EpisodeResult& want = episodes_[i];
    SCOPED_TRACE("episode " + std::to_string(i));
    // episodes.jsonl: JSON numbers keep every bit.
    EXPECT_EQ(got.index, want.index);
    EXPECT_EQ(got.seed, want.seed);
    EXPECT_EQ(got.outcome, want.outcome);
    EXPECT_EQ(got.steps, want.steps);
    EXPECT_EQ(got.episode_return, want.episode_return);
    EXPECT_EQ(got.path_length, want.path_length);
    EXPECT_EQ(got.min_clearance, want.min_clearance);
    EXPECT_EQ(got.start, want.start);
    EXPECT_EQ(got.goal, want.goal);
    EXPECT_EQ(got.trajectory_hash, want.trajectory_hash);
    EXPECT_EQ(got.decision_times_s, want.decision_times_s);
    collided |= want.outcome == Outcome::kCollision;
    reached |= want.outcome == Outcome::kReached;
    // The CSV files: 9 significant digits.
    ASSERT_EQ(got.trajectory.size(), want.trajectory.size());
    for (std::size_t k = 0; k < got.trajectory.size(); ++k) {
      const TrajectoryRow& g = got.trajectory[k];
      const TrajectoryRow& w = want.trajectory[k];
      const std::string row = "row " + std::to_string(k);
      expect_csv_number(g.time, w.time, row + " time");
      expect_csv_vector(g.position, w.position, row + " position");
      expect_csv_vector(g.velocity, w.velocity, row + " velocity");
      EXPECT_EQ(g.action, w.action) << row;
      expect_csv_number(g.reward, w.reward, row + " reward");
      expect_csv_number(g.clearance, w.clearance, row + " clearance");
    }
    ASSERT_EQ(got.obstacle_radii.size(), want.obstacle_radii.size());
    for (std::size_t j = 0; j < got.obstacle_radii.size(); ++j) {
      expect_csv_number(got.obstacle_radii[j], want.obstacle_radii[j], "radius");
    }
    ASSERT_EQ(got.obstacle_centers.size(), want.obstacle_centers.size());
    for (std::size_t j = 0; j < got.obstacle_centers.size(); ++j) {
      expect_csv_vector(got.obstacle_centers[j], want.obstacle_centers[j], "centre");
    }
  }
  EXPECT_TRUE(collided && reached) << "the episodes should cover both outcomes";
}

TEST_F(RunFolderTest, WritingWhatWasReadGivesTheSameFiles) {
  const std::vector<EpisodeResult> read = load_run_episodes(run_);
  const fs::path again = dir_ / "again";
  write_run_contents(again, load_run_scenario(run_), read, summary_.wall_time_s, 1);
  EXPECT_EQ(bytes_of(again / run_folder::kScenarioFile),
            bytes_of(run_ / run_folder::kScenarioFile));
  for (const EpisodeResult& e : read) {
    for (const fs::path& file :
         {run_folder::trajectory_file(e.index), run_folder::obstacles_file(e.index)}) {
      EXPECT_EQ(bytes_of(again / file), bytes_of(run_ / file)) << file;
    }
  }
  // Every key but the decision times, which the reader cannot give back.
  const std::vector<std::string> first = lines_of(run_ / run_folder::kEpisodesFile);
  const std::vector<std::string> second = lines_of(again / run_folder::kEpisodesFile);
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    nlohmann::json a = nlohmann::json::parse(first[i]), b = nlohmann::json::parse(second[i]);
    for (nlohmann::json* j : {&a, &b}) {
      j->erase(run_folder::episode_key::kMeanDecisionTime);
      j->erase(run_folder::episode_key::kMaxDecisionTime);
    }
    EXPECT_EQ(a, b);
  }
}

TEST_F(RunFolderTest, ReadsTheListedEpisodesInTheirOrder) {
  const std::vector<EpisodeResult> all = load_run_episodes(run_);
  const std::vector<EpisodeResult> some = load_run_episodes(run_, {2, 0});
  ASSERT_EQ(some.size(), 2u);
  EXPECT_EQ(some[0].index, 2);
  EXPECT_EQ(some[0].trajectory_hash, all[2].trajectory_hash);
  EXPECT_EQ(some[0].trajectory.back().position, all[2].trajectory.back().position);
  EXPECT_EQ(some[1].index, 0);
  EXPECT_THROW(load_run_episodes(run_, {4}), InputError);
}

TEST_F(RunFolderTest, RefusesAMalformedEpisodeField) {
  const fs::path jsonl = run_ / run_folder::kEpisodesFile;
  const std::vector<std::string> lines = lines_of(jsonl);
  // Line 2 changed by `change`, the others as written.
  const auto edit = [&](const std::function<void(nlohmann::json&)>& change) {
    std::vector<std::string> edited = lines;
    nlohmann::json j = nlohmann::json::parse(edited[1]);
    change(j);
    edited[1] = j.dump();
    write_lines(jsonl, edited);
  };
  namespace key = run_folder::episode_key;
  edit([](nlohmann::json& j) { j.erase(key::kReturn); });
  expect_refused("episodes.jsonl:2: return: missing");
  edit([](nlohmann::json& j) { j[key::kPathLength] = "far"; });
  expect_refused("episodes.jsonl:2: path_length: expected a number, got \"far\"");
  edit([](nlohmann::json& j) { j[key::kTrajectoryHash] = "12345"; });
  expect_refused("episodes.jsonl:2: trajectory_hash: expected 16 hexadecimal digits");
  edit([](nlohmann::json& j) { j[key::kTrajectoryHash] = "0123456789abcdeg"; });
  expect_refused("trajectory_hash: expected 16 hexadecimal digits");
  write_lines(jsonl, lines);
  EXPECT_EQ(load_run_episodes(run_).size(), 4u);
}

TEST_F(RunFolderTest, RefusesAMalformedReward) {
  const fs::path csv = run_ / run_folder::trajectory_file(0);
  std::vector<std::string> lines = lines_of(csv);
  ASSERT_GT(lines.size(), 3u);
  // The third column from the end: reward.
  std::string& row = lines[2];
  const auto clearance = row.rfind(',');
  const auto reward = row.rfind(',', clearance - 1);
  row.replace(reward + 1, clearance - reward - 1, "lots");
  write_lines(csv, lines);
  expect_refused("episode-0000000.csv:3: reward: expected a number, got 'lots'");
}

// Regular files anywhere under `dir` (0 when it does not exist).
int files_under(const fs::path& dir) {
  int n = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    n += it->is_regular_file();
  }
  return n;
}

class KeptTrajectoriesTest : public testing::TempDirTest {};

// --trajectories none writes every episode's line and no trajectory file, for run and for every
// planner of a bench, and says so in summary.json. A broken writer that kept them all (or the
// failures') would leave CSV files under trajectories/; the same commands with the default
// (all) are counted by the same function, so it sees the files when there are any.
TEST_F(KeptTrajectoriesTest, NoneWritesNoTrajectoryFiles) {
  const std::string tiny = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/tiny.yaml";
  const std::string bench = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/tiny-bench.yaml";
  for (const std::string kept : {"none", "all"}) {
    SCOPED_TRACE(kept);
    const fs::path run = dir_ / ("run-" + kept), b = dir_ / ("bench-" + kept);
    auto r = testing::quadplan("run " + tiny + " --set planner.kind=greedy --episodes 3 --quiet " +
                               "--trajectories " + kept + " --out " + run.string());
    ASSERT_EQ(r.status, 0) << r.out;
    r = testing::quadplan("bench " + bench + " --episodes 2 --quiet --trajectories " + kept +
                          " --out " + b.string());
    ASSERT_EQ(r.status, 0) << r.out;
    const bool none = kept == "none";
    EXPECT_EQ(files_under(run / run_folder::kTrajectoriesFolder), none ? 0 : 2 * 3);
    EXPECT_EQ(lines_of(run / run_folder::kEpisodesFile).size(), 3u);
    const nlohmann::json summary = nlohmann::json::parse(bytes_of(run / run_folder::kSummaryFile));
    EXPECT_EQ(summary.contains("trajectories"), none);  // written when not all
    if (none) {
      EXPECT_EQ(summary["trajectories"], "none");
    }
    for (const char* label : {"hover", "greedy", "uniform2"}) {
      EXPECT_EQ(files_under(b / label / run_folder::kTrajectoriesFolder), none ? 0 : 2 * 2)
          << label;
      EXPECT_EQ(lines_of(b / label / run_folder::kEpisodesFile).size(), 2u) << label;
    }
  }
}

}  // namespace
}  // namespace quadplan
