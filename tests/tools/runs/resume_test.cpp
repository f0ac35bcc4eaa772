// --resume and merge refuse what another run wrote (a different shard, --trajectories, quadplan
// version or revision), and a resumed run or bench drops what a kill cut short and flies it again.
// A kill is simulated without racing it: what SIGKILL leaves mid-episode is a finished run folder
// cut mid-line, with the claim and start files (.quadplan-owner, .quadplan-run) of a real run
// stopped by SIGINT once its N-th line appeared (a run of 10^8 episodes, which cannot finish).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "tests/tools/background_run.hpp"
#include "tests/tools/run_folder_compare.hpp"
#include "tests/tools/run_quadplan.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/run_folder.hpp"

namespace quadplan {
namespace {
namespace fs = std::filesystem;
using testing::BackgroundRun;
using testing::run_command;
using testing::text_of;

// Lines ended by a newline in `file` (0 when it cannot be read).
int lines_in(const fs::path& file) {
  const std::string text = text_of(file);
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

const std::string kTiny = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/tiny.yaml";
const std::string kBench = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/tiny-bench.yaml";
// tiny.yaml flown by greedy: each episode's flight differs (the spheres move it), unlike hover's.
const std::string kRun = "run " + kTiny + " --set planner.kind=greedy";
constexpr const char* kOwnerFile = ".quadplan-owner";
// A run stopped by a signal for its start files: it cannot finish first.
constexpr const char* kForever = " --episodes 100000000";

// Every regular file under `dir` (relative name -> bytes), the claim's PID file aside (a refused
// --resume rewrites it with its own PID before it reads the folder).
std::map<std::string, std::string> files_of(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file() || entry.path().filename() == kOwnerFile) continue;
    files[entry.path().lexically_relative(dir).string()] = text_of(entry.path());
  }
  return files;
}

// The names directly inside `dir`.
std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename());
  return names;
}

// A JSON document without what the clock or the machine decides.
nlohmann::json without_clock(nlohmann::json j) {
  if (j.is_object()) {
    for (const char* key : {"mean_decision_time_s", "p50_decision_time_s", "p99_decision_time_s",
                            "wall_time_s", "record"}) {
      j.erase(key);
    }
    for (auto& [key, value] : j.items()) value = without_clock(value);
  } else if (j.is_array()) {
    for (auto& value : j) value = without_clock(value);
  }
  return j;
}

nlohmann::json json_of(const fs::path& file) {
  return nlohmann::json::parse(text_of(file));
}

// The same run folder as an uninterrupted run's: every episode line (decision times aside), the
// summary (clock aside) and every other file byte for byte.
void expect_same_run(const fs::path& want, const fs::path& got) {
  SCOPED_TRACE(got.string());
  EXPECT_EQ(testing::episodes_without_times(want), testing::episodes_without_times(got));
  EXPECT_EQ(without_clock(json_of(want / run_folder::kSummaryFile)),
            without_clock(json_of(got / run_folder::kSummaryFile)));
  auto others = [](const fs::path& dir) {
    auto files = files_of(dir);
    for (const char* name : {run_folder::kSummaryFile, run_folder::kEpisodesFile, kOutputMarker}) {
      files.erase(name);
    }
    return files;
  };
  EXPECT_TRUE(others(want) == others(got)) << "the trajectory or scenario files differ";
}

// The first `n` lines of a file, each with its newline.
std::string first_lines(const fs::path& file, int n) {
  const std::string text = text_of(file);
  std::size_t end = 0;
  for (int k = 0; k < n; ++k) end = text.find('\n', end) + 1;
  return text.substr(0, end);
}

// Cuts `file` in the middle of its line `line` (from 0): what a kill during its write leaves.
void cut_in_line(const fs::path& file, int line) {
  const std::string kept = first_lines(file, line);
  const std::string next = first_lines(file, line + 1).substr(kept.size());
  ASSERT_GT(next.size(), 2u);
  std::ofstream(file, std::ios::trunc) << kept << next.substr(0, next.size() / 2);
}

class ResumeTest : public testing::TempDirTest {
 protected:
  testing::CommandResult in_dir(const std::string& args) {
    return run_command("cd '" + dir_.string() + "' && " + QUADPLAN_BINARY + " " + args + " 2>&1");
  }
  // Starts `args` in dir_, holds it still (SIGSTOP) once `lines_file` holds `lines` lines, sends
  // SIGINT then, so the run cannot have finished meanwhile, and expects the status of a stop (130)
  // and the command that continues it.
  void stop_after(const std::string& args, const fs::path& lines_file, int lines) {
    BackgroundRun command({.dir = dir_, .args = args, .log = dir_ / "stopped.log"});
    ASSERT_TRUE(command.stop_when([&] { return lines_in(lines_file) >= lines; }))
        << command.ending() << "\n"
        << command.log();
    command.send(SIGINT);
    command.resume();
    const testing::Ending ending = command.wait();
    ASSERT_TRUE(ending.exited_with(130)) << ending << "\n" << command.log();
    EXPECT_NE(command.log().find("continue with: "), std::string::npos) << command.log();
  }
  // A temporary folder as a kill leaves it: `finished`'s files without what a run writes at its
  // end (summary.json, the marker), with the claim and start files of `stopped` (a real one;
  // a bench's planner folder has no claim file of its own).
  void as_killed(const fs::path& finished, const fs::path& partial, const fs::path& stopped) {
    fs::copy(finished, partial, fs::copy_options::recursive);
    fs::remove(partial / run_folder::kSummaryFile);
    fs::remove(partial / kOutputMarker);
    for (const char* name : {kOwnerFile, kResumeFile}) {
      if (fs::exists(stopped / name)) fs::copy_file(stopped / name, partial / name);
    }
    // Nothing more, nothing less than the stopped run's folder holds.
    EXPECT_EQ(names_in(partial), names_in(stopped));
  }
  // NAME.partial: a 6-episode run with `options` as a kill leaves it after its first `kept`
  // episodes: NAME-whole (the finished run) cut there, with the start files of a real run with
  // those options stopped by SIGINT (NAME-real.partial).
  void killed_run(const std::string& name, const std::string& options, int kept) {
    const fs::path whole = dir_ / (name + "-whole"), partial = dir_ / (name + ".partial");
    ASSERT_EQ(in_dir(kRun + " --quiet --episodes 6" + options + " --out " + name + "-whole").status,
              0);
    ASSERT_NO_FATAL_FAILURE(
        stop_after(kRun + " --quiet" + kForever + options + " --out " + name + "-real",
                   dir_ / (name + "-real.partial") / run_folder::kEpisodesFile, 1));
    as_killed(whole, partial, dir_ / (name + "-real.partial"));
    const auto episodes = testing::episodes_without_times(whole);
    ASSERT_GT(episodes.size(), static_cast<std::size_t>(kept));
    std::ofstream(partial / run_folder::kEpisodesFile, std::ios::trunc)
        << first_lines(whole / run_folder::kEpisodesFile, kept);
    for (std::size_t k = kept; k < episodes.size(); ++k) {
      const int index = episodes[k]["index"];
      fs::remove(partial / run_folder::trajectory_file(index));
      fs::remove(partial / run_folder::obstacles_file(index));
    }
  }
};

// A broken --resume that compared only the scenario (or any one field fewer) would continue a
// folder another build or other options wrote: it would exit 0 (the run is short, so a resume
// that goes ahead finishes at once), not 2, or name another difference. Each refusal must leave
// every file as it was; the same command then resumes it into the uninterrupted run's folder,
// so the refusals are not of every resume.
TEST_F(ResumeTest, RefusesAnotherShardTrajectoriesVersionOrRevisionAndKeepsTheFolder) {
  ASSERT_NO_FATAL_FAILURE(killed_run("r", "", 3));
  const fs::path partial = dir_ / "r.partial";
  const std::string run = kRun + " --quiet --episodes 6 --out r";
  const auto before = files_of(partial);
  const std::string state_text = text_of(partial / kResumeFile);
  const nlohmann::json state = nlohmann::json::parse(state_text);

  const auto expect_refused = [&](const std::string& args, const std::string& message) {
    SCOPED_TRACE(args);
    const auto r = in_dir(run + args + " --resume");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("r.partial: --resume: " + message), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "r"));
    EXPECT_TRUE(files_of(partial) == before) << "a refused --resume changed the folder";
  };
  expect_refused(" --shard 0/2", "--shard differs: [0,1] there, [0,2] now");
  expect_refused(" --shard 1/2", "--shard differs: [0,1] there, [1,2] now");
  expect_refused(" --trajectories none", "--trajectories differs: \"all\" there, \"none\" now");
  expect_refused(" --trajectories failures", "--trajectories differs: \"all\" there");

  // Another build: the revision (or version) recorded in the folder's start file differs.
  for (const auto& [key, what] : std::vector<std::pair<std::string, std::string>>{
           {"git_revision", "the quadplan revision"},
           {"quadplan_version", "the quadplan version"}}) {
    nlohmann::json other = state;
    other[key] = "0000000-other-build";
    std::ofstream(partial / kResumeFile, std::ios::trunc) << other.dump(2) << "\n";
    auto edited = before;
    edited[kResumeFile] = text_of(partial / kResumeFile);
    const auto r = in_dir(run + " --resume");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(
        r.out.find(what + " differs: \"0000000-other-build\" there, " + state[key].dump() + " now"),
        std::string::npos)
        << r.out;
    EXPECT_TRUE(files_of(partial) == edited) << key;
    std::ofstream(partial / kResumeFile, std::ios::trunc) << state_text;
  }

  const auto r = in_dir(run + " --resume");
  ASSERT_EQ(r.status, 0) << r.out;
  expect_same_run(dir_ / "r-whole", dir_ / "r");
}

// A folder stopped with --shard or --trajectories none is refused to a command without them, and
// resumed by the command with both.
TEST_F(ResumeTest, RefusesTheWholeRunOrAllTrajectoriesForAShardOrNone) {
  ASSERT_NO_FATAL_FAILURE(killed_run("s", " --shard 1/3 --trajectories none", 1));
  const std::string run = kRun + " --quiet --episodes 6 --out s";
  const auto before = files_of(dir_ / "s.partial");
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {" --trajectories none", "--shard differs: [1,3] there, [0,1] now"},
           {" --shard 1/3", "--trajectories differs: \"none\" there, \"all\" now"}}) {
    SCOPED_TRACE(args);
    const auto r = in_dir(run + args + " --resume");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
    EXPECT_TRUE(files_of(dir_ / "s.partial") == before);
  }
  const auto r = in_dir(run + " --shard 1/3 --trajectories none --resume");
  ASSERT_EQ(r.status, 0) << r.out;
  expect_same_run(dir_ / "s-whole", dir_ / "s");
}

// A kill while an episode is written leaves its episodes.jsonl line cut, or (its files come
// first) its trajectory CSV or obstacle CSV cut, the line not written. --resume must drop the cut
// line, fly that episode again and rewrite its files. A broken one that kept the cut line would
// refuse the folder or write a line that does not parse; one that counted it as done would lose
// the episode (5 of 6 lines); one that kept an existing CSV would keep the cut one, and one that
// never replaced it would fail to create it (exit 1). The kept lines stay byte for byte (their
// decision times are the clock's: flown again, they would differ).
TEST_F(ResumeTest, ALineCutByAKillIsDroppedAndItsEpisodeFlownAgain) {
  ASSERT_EQ(in_dir(kRun + " --quiet --episodes 6 --out whole").status, 0);
  ASSERT_NO_FATAL_FAILURE(stop_after(kRun + " --quiet" + kForever + " --out real",
                                     dir_ / "real.partial/episodes.jsonl", 1));
  const fs::path whole = dir_ / "whole";
  const std::string whole_lines = text_of(whole / run_folder::kEpisodesFile);

  enum class Cut { kLine, kTrajectory, kObstacles };
  for (const auto& [name, cut] :
       std::vector<std::pair<std::string, Cut>>{{"line", Cut::kLine},
                                                {"trajectory", Cut::kTrajectory},
                                                {"obstacles", Cut::kObstacles}}) {
    SCOPED_TRACE(name);
    const fs::path partial = dir_ / (name + ".partial");
    as_killed(whole, partial, dir_ / "real.partial");
    const fs::path lines = partial / run_folder::kEpisodesFile;
    // Episodes 0-2 are written; the kill hits episode 3. Nothing of 4 and 5 exists yet.
    for (const int later : {4, 5}) {
      fs::remove(partial / run_folder::trajectory_file(later));
      fs::remove(partial / run_folder::obstacles_file(later));
    }
    if (cut == Cut::kLine) {
      ASSERT_NO_FATAL_FAILURE(cut_in_line(lines, 3));
    } else {
      std::ofstream(lines, std::ios::trunc) << first_lines(whole / run_folder::kEpisodesFile, 3);
    }
    if (cut == Cut::kTrajectory) {
      ASSERT_NO_FATAL_FAILURE(cut_in_line(partial / run_folder::trajectory_file(3), 10));
      fs::remove(partial / run_folder::obstacles_file(3));
    }
    if (cut == Cut::kObstacles) {
      ASSERT_NO_FATAL_FAILURE(cut_in_line(partial / run_folder::obstacles_file(3), 10));
    }

    const auto r = in_dir(kRun + " --episodes 6 --out " + name + " --resume");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("resuming " + name + ".partial: 3 of 6 episodes were written before"),
              std::string::npos)
        << r.out;
    EXPECT_FALSE(fs::exists(partial));
    expect_same_run(whole, dir_ / name);
    EXPECT_EQ(first_lines(dir_ / name / run_folder::kEpisodesFile, 3),
              first_lines(whole / run_folder::kEpisodesFile, 3));
    EXPECT_NE(text_of(dir_ / name / run_folder::kEpisodesFile), whole_lines)
        << "episodes 3 to 5 were not flown again";
  }
}

// bench --resume: a planner that finished before the kill is read back, not flown again (its
// episodes file stays byte for byte); the one the kill cut continues after its last complete
// line; the ones not started are flown; the bench folder then equals an uninterrupted bench's.
// A broken bench --resume that started over would fly every planner again (other decision
// times), one that skipped the cut planner would write no greedy/summary.json, and one that
// kept the cut line would fail to parse it.
TEST_F(ResumeTest, BenchResumeContinuesTheCutPlannerAndReadsBackTheFinishedOnes) {
  const std::string bench = "bench " + kBench + " --quiet";
  ASSERT_EQ(in_dir(bench + " --episodes 4 --out whole").status, 0);
  ASSERT_NO_FATAL_FAILURE(
      stop_after(bench + kForever + " --out real", dir_ / "real.partial/hover/episodes.jsonl", 1));
  const fs::path whole = dir_ / "whole", real = dir_ / "real.partial", partial = dir_ / "b.partial";

  // Killed in greedy's third episode: hover done, greedy two lines and a cut one, uniform2 not
  // begun. Each folder as a stopped bench leaves it (real.partial and its hover/).
  fs::create_directory(partial);
  fs::copy_file(real / kOwnerFile, partial / kOwnerFile);
  fs::copy_file(real / kResumeFile, partial / kResumeFile);
  fs::copy(whole / "hover", partial / "hover", fs::copy_options::recursive);
  as_killed(whole / "greedy", partial / "greedy", real / "hover");
  ASSERT_NO_FATAL_FAILURE(cut_in_line(partial / "greedy" / run_folder::kEpisodesFile, 2));
  fs::remove(partial / "greedy" / run_folder::trajectory_file(3));
  fs::remove(partial / "greedy" / run_folder::obstacles_file(3));
  EXPECT_EQ(names_in(real), (std::set<std::string>{kOwnerFile, kResumeFile, "hover"}));

  // Other --trajectories: refused by the cut planner's start file, the folder kept.
  const auto before = files_of(partial);
  auto r = in_dir(bench + " --episodes 4 --trajectories none --out b --resume");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("greedy: --resume: --trajectories differs"), std::string::npos) << r.out;
  EXPECT_TRUE(files_of(partial) == before);

  r = in_dir(bench + " --episodes 4 --out b --resume");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_FALSE(fs::exists(partial));
  const fs::path b = dir_ / "b";
  for (const char* label : {"hover", "greedy", "uniform2"})
    expect_same_run(whole / label, b / label);
  EXPECT_EQ(text_of(b / "hover" / run_folder::kEpisodesFile),
            text_of(whole / "hover" / run_folder::kEpisodesFile))
      << "the finished planner was flown again";
  EXPECT_EQ(first_lines(b / "greedy" / run_folder::kEpisodesFile, 2),
            first_lines(whole / "greedy" / run_folder::kEpisodesFile, 2));
  EXPECT_EQ(without_clock(json_of(b / "bench.json")), without_clock(json_of(whole / "bench.json")));
  EXPECT_EQ(names_in(b), names_in(whole));
}

// merge checks the quadplan version and revision each shard's summary.json records: a broken
// merge that compared only scenario.yaml would join shards of two builds (exit 0). The shard
// named is the one that differs, nothing is written, and with the record restored the same
// merge succeeds, so the edit alone made the difference. For a bench, the record of one
// planner's folder is enough.
TEST_F(ResumeTest, MergeRefusesShardsOfAnotherVersionOrRevision) {
  const std::string run = kRun + " --quiet --episodes 4";
  const std::string bench = "bench " + kBench + " --quiet --episodes 2";
  for (int k = 0; k < 2; ++k) {
    const std::string shard = " --shard " + std::to_string(k) + "/2 --out ";
    ASSERT_EQ(in_dir(run + shard + "s" + std::to_string(k)).status, 0);
    ASSERT_EQ(in_dir(bench + shard + "b" + std::to_string(k)).status, 0);
  }
  const nlohmann::json record = json_of(dir_ / "s0" / run_folder::kSummaryFile)["record"];
  const std::string version = record["quadplan_version"], revision = record["git_revision"];
  const struct {
    std::string shards, edited, key, message;
  } cases[] = {
      {"s0 s1", "s1/summary.json", "git_revision",
       "s1: written by quadplan " + version + " 0000000, s0 by " + version + " " + revision},
      {"s1 s0", "s1/summary.json", "quadplan_version",
       "s0: written by quadplan " + version + " " + revision + ", s1 by 0000000 " + revision},
      {"b0 b1", "b1/greedy/summary.json", "git_revision",
       "b1: written by quadplan " + version + " 0000000, b0 by " + version + " " + revision},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.shards + ", " + c.key);
    const fs::path file = dir_ / c.edited;
    const std::string original = text_of(file);
    nlohmann::json edited = nlohmann::json::parse(original);
    edited["record"][c.key] = "0000000";
    std::ofstream(file, std::ios::trunc) << edited.dump(2) << "\n";
    auto r = in_dir("merge --out merged " + c.shards);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(c.message + "; nothing was merged"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "merged"));
    EXPECT_FALSE(fs::exists(dir_ / "merged.partial"));
    std::ofstream(file, std::ios::trunc) << original;
    r = in_dir("merge --out merged " + c.shards);
    EXPECT_EQ(r.status, 0) << r.out;
    fs::remove_all(dir_ / "merged");
  }
}

}  // namespace
}  // namespace quadplan
