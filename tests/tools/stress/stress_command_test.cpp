// `quadplan stress` as a command: its output folder (a signal removes DIR.partial and the folders
// made for it, a non-empty folder is refused) and the files --render writes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/tools/background_run.hpp"
#include "tests/tools/image_check.hpp"
#include "tests/tools/run_quadplan.hpp"
#include "tools/runs/output_folder.hpp"

namespace quadplan {
namespace {
namespace fs = std::filesystem;
using testing::run_command;
using testing::text_of;

const std::string kCone = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/cone.yaml";
// The cone with a 4 m sphere: one episode in ~8 collides, so 40 random episodes find several.
const std::string kWideCone =
    "stress " + kCone +
    " --set 'world.obstacles.placed=[{center: [8, 0, 0], radius: 4, motion: linear, speed: 2.0}]'"
    " --method random --episodes 40 --quiet";

class StressCommandTest : public testing::TempDirTest {
 protected:
  testing::CommandResult in_dir(const std::string& args) {
    return run_command("cd '" + dir_.string() + "' && " + QUADPLAN_BINARY + " " + args + " 2>&1");
  }
};

// A stress search has nothing to resume: SIGINT, SIGTERM, SIGHUP and SIGQUIT remove its
// temporary folder and the parents it created, and end it as the signal would. The signal is
// sent once the claim is written (its .quadplan-owner), so after quadplan took the signals over
// and registered the folder; the search (10^7 episodes) cannot have finished. A broken cleanup
// that kept the folder (as run and bench do), or removed only the folder and not the parents
// it made, leaves something under new/; one that caught the signal and went on would not end.
TEST_F(StressCommandTest, ASignalRemovesThePartialFolderAndTheFoldersMadeForIt) {
  for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) {
    SCOPED_TRACE(::strsignal(sig));
    const fs::path partial = dir_ / "new" / "deeper" / "s.partial";
    testing::BackgroundRun stress(
        {.dir = dir_,
         .args = "stress " + kCone + " --episodes 10000000 --quiet --out new/deeper/s",
         .log = dir_ / "stress.log"});
    ASSERT_TRUE(stress.stop_when([&] { return fs::exists(partial / ".quadplan-owner"); }))
        << stress.ending() << "\n"
        << stress.log();
    stress.send(sig);
    stress.resume();
    const testing::Ending ending = stress.wait();
    EXPECT_TRUE(ending.ended_by(sig)) << ending << "\n" << stress.log();
    EXPECT_FALSE(fs::exists(dir_ / "new")) << stress.log();
    fs::remove_all(dir_ / "new");
  }
}

// A non-empty --out is refused (exit 2) unless quadplan wrote it and --force is given. A broken
// stress that passed --force on (or ignored the folder) would replace the user's file or a
// folder quadplan wrote without being asked; each case checks the folder is as it was.
TEST_F(StressCommandTest, RefusesANonEmptyFolderUnlessQuadplanWroteItAndForce) {
  fs::create_directories(dir_ / "mine");
  write("mine/notes.txt", "the user's");
  auto r = in_dir(kWideCone + " --out mine");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("mine: --out folder is not empty"), std::string::npos) << r.out;
  r = in_dir(kWideCone + " --out mine --force");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("mine: --force replaces only a folder quadplan wrote"), std::string::npos)
      << r.out;
  EXPECT_EQ(text_of(dir_ / "mine" / "notes.txt"), "the user's");
  EXPECT_FALSE(fs::exists(dir_ / "mine" / "summary.json"));
  EXPECT_FALSE(fs::exists(dir_ / "mine.partial"));

  ASSERT_EQ(in_dir(kWideCone + " --out s").status, 0);
  const std::string summary = text_of(dir_ / "s" / "summary.json");
  r = in_dir(kWideCone + " --seed 9 --out s");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("s: --out folder is not empty"), std::string::npos) << r.out;
  EXPECT_EQ(text_of(dir_ / "s" / "summary.json"), summary);
  r = in_dir(kWideCone + " --seed 9 --out s --force");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(text_of(dir_ / "s" / "summary.json"))["seed"], 9);
  EXPECT_FALSE(fs::exists(dir_ / "s.partial"));
}

// --render K draws the K most severe kept failures: render/episode-K.png and .mp4 for K below
// the count, failure K's (failures/000K.yaml) with the halo on, nothing past K. Failure 0's still
// is byte for byte what `quadplan render failures/0000.yaml --halo` draws (and differs without
// the halo); failure 1's video has a frame per decision of that failure's replay. A broken
// --render that drew the first episodes flown, another failure, no halo, too many or too few
// fails one of these. The folder's marker lists the render files (--force can replace it).
TEST_F(StressCommandTest, RenderDrawsTheMostSevereFailuresWithTheHalo) {
  const auto r = in_dir(kWideCone + " --keep 3 --render 2 --out s");
  ASSERT_EQ(r.status, 0) << r.out;
  const fs::path s = dir_ / "s";
  const nlohmann::json summary = nlohmann::json::parse(text_of(s / "summary.json"));
  ASSERT_EQ(summary["failures"].size(), 3u) << summary;
  std::vector<std::string> rendered;
  for (const auto& entry : fs::directory_iterator(s / "render")) {
    rendered.push_back(entry.path().filename());
  }
  std::sort(rendered.begin(), rendered.end());
  EXPECT_EQ(rendered, (std::vector<std::string>{"episode-0.mp4", "episode-0.png", "episode-1.mp4",
                                                "episode-1.png"}));
  for (const char* still : {"episode-0.png", "episode-1.png"}) {
    const auto png = testing::read_png_info(s / "render" / still);
    EXPECT_TRUE(png.ok && png.colours > 8) << still;
  }

  ASSERT_EQ(in_dir("render s/failures/0000.yaml --halo --video none --quiet --out halo").status, 0);
  ASSERT_EQ(in_dir("render s/failures/0000.yaml --video none --quiet --out plain").status, 0);
  const std::string still = text_of(s / "render" / "episode-0.png");
  EXPECT_TRUE(still == text_of(dir_ / "halo" / "episode-0.png"))
      << "render/episode-0.png is not failure 0 drawn with the halo";
  EXPECT_FALSE(still == text_of(dir_ / "plain" / "episode-0.png"));

  ASSERT_EQ(in_dir("run s/failures/0001.yaml --quiet --out replay").status, 0);
  const int steps =
      nlohmann::json::parse(text_of(dir_ / "replay" / "episodes.jsonl"))["steps"].get<int>();
  const std::string probe = run_command(
                                "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                                "stream=nb_read_frames -of default=nw=1 '" +
                                (s / "render" / "episode-1.mp4").string() + "' 2>&1")
                                .out;
  EXPECT_NE(probe.find("nb_read_frames=" + std::to_string(steps + 1) + "\n"), std::string::npos)
      << probe << " for " << steps << " steps";
  EXPECT_TRUE(written_by_quadplan(s));
}

// Each failure is replayed from its file; a planner that is not deterministic given the
// episode's seed (random actions from the OS here) is caught there: the failure's row says the
// decision where the replay parted from the search, and a warning names the file. A
// deterministic one replays exactly (the folder's other tests, the MPI and Python ones).
TEST_F(StressCommandTest, AReplayThatDivergesSaysAtWhichDecision) {
  const std::string planner = " --set 'planner={kind: process, command: [python3, " +
                              std::string(QUADPLAN_SOURCE_DIR) +
                              "/tests/planners/process_test_planner.py], params: {random: true}}'";
  const auto r =
      in_dir("stress " + std::string(QUADPLAN_SOURCE_DIR) +
             "/scenarios/moving.yaml --method random --episodes 30 --keep 3 --out s" + planner);
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json summary = nlohmann::json::parse(text_of(dir_ / "s" / "summary.json"));
  ASSERT_GT(summary["failures"].size(), 0u) << summary;
  int diverged = 0;
  for (const nlohmann::json& row : summary["failures"]) {
    // A short failure may replay alike by chance (1 in 7 for one decision): then it replays.
    diverged += row["diverged_at_decision"].is_number_integer();
    EXPECT_EQ(row["replays"].get<bool>(), row["diverged_at_decision"].is_null()) << row;
  }
  EXPECT_GT(diverged, 0) << summary;
  EXPECT_NE(r.out.find("quadplan stress: warning: failures/000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(".yaml replays differently from decision "), std::string::npos) << r.out;
}

}  // namespace
}  // namespace quadplan
