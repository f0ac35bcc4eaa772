// Output folders: no --out, --force or scenario name deletes or replaces what quadplan did not
// write; a second writer is refused; signals, write failures and killed runs leave nothing.
// Each case runs the binary in a sandbox folder of sentinel files and checks every one survives.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

#include "tests/tools/background_run.hpp"
#include "tests/tools/run_quadplan.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/run_folder.hpp"

namespace {
namespace fs = std::filesystem;
using quadplan::testing::BackgroundRun;
using quadplan::testing::CommandResult;
using quadplan::testing::run_command;

const std::string kTiny = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/tiny.yaml";

class OutputFolderTest : public quadplan::testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    sandbox_ = dir_ / "sandbox";
    fs::create_directories(sandbox_ / "notes");
    write("sandbox/a.txt", "a");
    write("sandbox/notes/b.txt", "b");
    home_ = dir_ / "home";
    fs::create_directories(home_);
    write("home/.profile", "p");
  }
  // quadplan run from inside the sandbox.
  CommandResult in_sandbox(const std::string& args) {
    // HOME exported first, so that "$HOME" in `args` is the test's too.
    return run_command("cd '" + sandbox_.string() + "' && export HOME='" + home_.string() +
                       "' && " + QUADPLAN_BINARY + " " + args + " 2>&1");
  }
  void expect_sentinels() {
    EXPECT_TRUE(fs::exists(sandbox_ / "a.txt"));
    EXPECT_TRUE(fs::exists(sandbox_ / "notes" / "b.txt"));
    EXPECT_TRUE(fs::exists(home_ / ".profile"));
  }
  // Every name in `folder` (recursively) that ends in ".partial".
  static std::vector<std::string> partials(const fs::path& folder) {
    std::vector<std::string> found;
    for (const auto& entry : fs::recursive_directory_iterator(folder)) {
      const std::string name = entry.path().filename().string();
      if (name.size() > 8 && name.substr(name.size() - 8) == ".partial") found.push_back(name);
      if (name.find(".tmp") != std::string::npos) found.push_back(name);
    }
    return found;
  }
  fs::path sandbox_;
  fs::path home_;
};

TEST_F(OutputFolderTest, PlacesThatAreNoOutputFolderAreRefusedWithExitTwo) {
  const std::string dotdot = write("dotdot.yaml", "name: ..\nepisodes: 1\n");
  fs::create_directories(sandbox_ / "out");
  struct Case {
    std::string args;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"run " + kTiny + " --out . --force", "is the working folder"},
      {"run " + kTiny + " --out ./ --force", "is the working folder"},
      {"run " + kTiny + " --out notes/.. --force", "is the working folder"},
      {"run " + kTiny + " --out .. --force", "a parent of the working folder"},
      {"run " + kTiny + " --out / --force", "the root folder"},
      {"run " + kTiny + " --out \"$HOME\" --force", "home folder"},
      {"run " + dotdot, "name"},
      {"run " + dotdot + " --force", "name"},
      {"run " + kTiny + " --out a.txt", "is not a folder"},
      {"run " + kTiny + " --out a.txt/x", "a file"},
      {"run " + kTiny + " --out notes", "not empty"},
      {"run " + kTiny + " --out notes/ --force", "no .quadplan-output"},
      {"bench " + std::string(QUADPLAN_SOURCE_DIR) +
           "/tests/data/tiny-bench.yaml --out notes --force",
       "no .quadplan-output"},
      {"render " + kTiny + " --out notes --force", "no .quadplan-output"},
      {"train " + kTiny + " --algo dqn --net mlp --steps 10 --out .", "the working folder"},
  };
  for (const Case& c : cases) {
    const CommandResult r = in_sandbox(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expected), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.args << "\n" << r.out;
    expect_sentinels();
  }
  // Nothing was created either: the sandbox holds only what the test put there.
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(sandbox_)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"a.txt", "notes", "out"}));
  EXPECT_TRUE(fs::is_empty(sandbox_ / "out"));
}

TEST_F(OutputFolderTest, TrailingSlashAndDotSegmentsNameTheSameFolder) {
  CommandResult r = in_sandbox("run " + kTiny + " --quiet --out runs/first/");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(sandbox_ / "runs" / "first" / "summary.json"));
  EXPECT_NE(r.out.find("results in runs/first/"), std::string::npos) << r.out;
  // An existing empty folder is filled, not deleted.
  fs::create_directories(sandbox_ / "empty");
  r = in_sandbox("run " + kTiny + " --quiet --out ./notes/../empty/");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(sandbox_ / "empty" / "summary.json"));
  EXPECT_TRUE(partials(sandbox_).empty());
  expect_sentinels();
}

TEST_F(OutputFolderTest, ForceReplacesOnlyAFolderExactlyAsQuadplanWroteIt) {
  CommandResult r = in_sandbox("run " + kTiny + " --quiet --out run");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(sandbox_ / "run" / ".quadplan-output"));
  r = in_sandbox("run " + kTiny + " --quiet --out run");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("use --force"), std::string::npos) << r.out;
  r = in_sandbox("run " + kTiny + " --quiet --out run --force --episodes 1");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_FALSE(fs::exists(sandbox_ / "run" / quadplan::run_folder::trajectory_file(1)));

  // A file the user added, even deep inside, makes it theirs.
  write("sandbox/run/trajectories/my-notes.txt", "mine");
  r = in_sandbox("run " + kTiny + " --quiet --out run --force");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("exactly as it wrote it"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(sandbox_ / "run" / "trajectories" / "my-notes.txt"));
  // A forged marker is not enough either.
  write("sandbox/notes/.quadplan-output", "{\"format\": \"quadplan-output\"}");
  r = in_sandbox("run " + kTiny + " --quiet --out notes --force");
  EXPECT_EQ(r.status, 2) << r.out;
  expect_sentinels();
  EXPECT_TRUE(partials(sandbox_).empty());
}

TEST_F(OutputFolderTest, SymbolicLinksAreRefused) {
  fs::create_directories(sandbox_ / "target");
  fs::create_directory_symlink(sandbox_ / "target", sandbox_ / "link");
  fs::create_directory_symlink(sandbox_ / "nowhere", sandbox_ / "dangling");
  for (const char* link : {"link", "dangling", "link/"}) {
    const CommandResult r = in_sandbox("run " + kTiny + " --quiet --out " + link);
    EXPECT_EQ(r.status, 2) << link << "\n" << r.out;
    EXPECT_NE(r.out.find("symbolic link"), std::string::npos) << r.out;
  }
  EXPECT_TRUE(fs::is_symlink(sandbox_ / "link"));
  EXPECT_TRUE(fs::is_symlink(sandbox_ / "dangling"));
  EXPECT_TRUE(fs::is_empty(sandbox_ / "target"));
  EXPECT_FALSE(fs::exists(sandbox_ / "nowhere"));
}

// quadplan in the background, started from `sandbox`, its output in background.log beside it.
std::unique_ptr<BackgroundRun> start(const fs::path& sandbox, const std::string& args) {
  return std::make_unique<BackgroundRun>(BackgroundRun::Options{
      .dir = sandbox, .args = args, .log = sandbox.parent_path() / "background.log"});
}

// Lines written so far into `file` (complete ones).
int lines_of(const fs::path& file) {
  const std::string text = quadplan::testing::text_of(file);
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// run and bench keep what a signal stopped, for --resume (tests/tools/cli/scale_test.cpp resumes
// it): the folder is then refused to a command without --resume. Each of the four signals ends
// the run with 128 + its number (README, "--resume"); the signal is sent while the run is held
// still (SIGSTOP) with its start written, so it cannot have finished or not yet begun. A run
// that died by the signal instead, or exited 1 or 0, fails the status check.
TEST_F(OutputFolderTest, ASecondWriterIsRefusedAndASignalKeepsTheRunForResume) {
  for (const auto& [signal, status] : std::vector<std::pair<int, int>>{
           {SIGTERM, 143}, {SIGINT, 130}, {SIGHUP, 129}, {SIGQUIT, 131}}) {
    SCOPED_TRACE(::strsignal(signal));
    const auto first = start(sandbox_, "run " + kTiny + " --quiet --episodes 5000 --out run");
    ASSERT_TRUE(first->stop_when([&] {
      return fs::exists(sandbox_ / "run.partial" / quadplan::kResumeFile);
    })) << first->ending()
        << "\n"
        << first->log();
    const CommandResult second = in_sandbox("run " + kTiny + " --quiet --out run");
    EXPECT_EQ(second.status, 1) << second.out;
    EXPECT_NE(second.out.find("run is being written by PID " + std::to_string(first->pid())),
              std::string::npos)
        << second.out;
    first->send(signal);
    first->resume();
    const quadplan::testing::Ending ending = first->wait();
    EXPECT_TRUE(ending.exited_with(status)) << ending << "\n" << first->log();
    EXPECT_NE(first->log().find("continue with:"), std::string::npos) << first->log();
    EXPECT_NE(first->log().find("--resume"), std::string::npos);
    EXPECT_TRUE(fs::exists(sandbox_ / "run.partial" / quadplan::kResumeFile));
    EXPECT_FALSE(fs::exists(sandbox_ / "run"));
    const CommandResult again = in_sandbox("run " + kTiny + " --quiet --out run");
    EXPECT_EQ(again.status, 2) << again.out;
    EXPECT_NE(again.out.find("--resume"), std::string::npos) << again.out;
    EXPECT_TRUE(fs::exists(sandbox_ / "run.partial" / quadplan::kResumeFile));
    fs::remove_all(sandbox_ / "run.partial");
    expect_sentinels();
  }
}

// "A second signal stops at once, still keeping it": both are sent while the run is held still
// in its episodes, so the second arrives while the first is still finishing the episodes in
// flight. Two different signals, as a second of the same kind sent before the first is taken
// would merge with it. A run that ignored the second (finishing its episodes, exit 130) or
// removed the folder fails; so does one that never stopped (the deadline).
TEST_F(OutputFolderTest, ASecondSignalStopsTheRunAtOnceAndKeepsIt) {
  const auto first =
      start(sandbox_, "run " + kTiny + " --quiet --episodes 300 --threads 2 --out run");
  ASSERT_TRUE(first->stop_when([&] {
    return lines_of(sandbox_ / "run.partial" / "episodes.jsonl") >= 1;
  })) << first->ending()
      << "\n"
      << first->log();
  first->send(SIGINT);
  first->send(SIGTERM);
  first->resume();
  const quadplan::testing::Ending ending = first->wait();
  EXPECT_TRUE(ending.exited_with(128 + SIGTERM)) << ending << "\n" << first->log();
  EXPECT_NE(first->log().find("stopped at once; the temporary folder is kept"), std::string::npos)
      << first->log();
  EXPECT_TRUE(fs::exists(sandbox_ / "run.partial" / quadplan::kResumeFile));
  EXPECT_FALSE(fs::exists(sandbox_ / "run"));
  // What it kept continues.
  const CommandResult resumed =
      in_sandbox("run " + kTiny + " --quiet --episodes 300 --threads 2 --out run --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  EXPECT_EQ(lines_of(sandbox_ / "run" / "episodes.jsonl"), 300);
  expect_sentinels();
}

TEST_F(OutputFolderTest, BenchInterruptedIsKeptAndRenderLeavesNothing) {
  const std::string bench =
      "bench " + std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/tiny-bench.yaml --quiet";
  // Each is interrupted once it is writing: bench in its episodes, render while ffmpeg encodes.
  const fs::path partial = sandbox_ / "b.partial";
  const auto has_file = [&](const std::string& fragment) {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(partial, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (it->path().filename().string().find(fragment) != std::string::npos) return true;
    }
    return false;
  };
  const std::vector<std::pair<std::string, std::string>> commands = {
      {bench + " --episodes 3000 --out b", ".quadplan-owner"},
      {"render " + kTiny + " --quiet --video mp4 --frames physics --out b", ".mp4.tmp"},
  };
  for (const auto& [args, writing] : commands) {
    SCOPED_TRACE(args);
    const auto first = start(sandbox_, args);
    ASSERT_TRUE(first->stop_when([&] { return has_file(writing); })) << first->ending();
    first->send(SIGINT);
    first->resume();
    const quadplan::testing::Ending ending = first->wait();
    // ffmpeg, if it was writing, has ended too (the [.] keeps pgrep from matching its shell).
    const std::string pattern = sandbox_.string() + "/b[.]partial";
    EXPECT_TRUE(quadplan::testing::wait_until(
        [&] { return run_command("pgrep -f '" + pattern + "'").status != 0; }));
    const bool resumable = args.rfind("bench", 0) == 0;
    // bench stops and exits 130; render removes its folder and lets SIGINT end it, as a shell
    // sees it (also 130 there). Either the other way round fails.
    if (resumable) {
      EXPECT_TRUE(ending.exited_with(130)) << ending << "\n" << first->log();
    } else {
      EXPECT_TRUE(ending.ended_by(SIGINT)) << ending << "\n" << first->log();
    }
    EXPECT_EQ(fs::exists(sandbox_ / "b.partial" / quadplan::kResumeFile), resumable);
    EXPECT_EQ(fs::exists(sandbox_ / "b.partial"), resumable);
    EXPECT_FALSE(fs::exists(sandbox_ / "b"));
    fs::remove_all(sandbox_ / "b.partial");
    expect_sentinels();
  }
}

// A stop signal removes the parents a command created for --out (only those, only when empty),
// as an error does; each of the four then ends render as it would have (README: Ctrl-C, SIGTERM,
// SIGHUP and SIGQUIT). A render that exited instead, or left its folders, fails.
TEST_F(OutputFolderTest, AStopSignalRemovesTheParentsTheCommandCreated) {
  fs::create_directories(sandbox_ / "kept");
  const fs::path partial = sandbox_ / "kept" / "new" / "deeper" / "v.partial";
  for (const int signal : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) {
    SCOPED_TRACE(::strsignal(signal));
    const auto render =
        start(sandbox_,
              "render " + kTiny + " --quiet --video mp4 --frames physics --out kept/new/deeper/v");
    ASSERT_TRUE(render->stop_when([&] {
      std::error_code ec;
      for (auto it = fs::directory_iterator(partial, ec); !ec && it != fs::directory_iterator();
           it.increment(ec)) {
        if (it->path().filename().string().find(".mp4.tmp") != std::string::npos) return true;
      }
      return false;
    })) << render->ending();
    render->send(signal);
    render->resume();
    const quadplan::testing::Ending ending = render->wait();
    EXPECT_TRUE(ending.ended_by(signal)) << ending << "\n" << render->log();
    EXPECT_FALSE(fs::exists(sandbox_ / "kept" / "new")) << render->log();
    EXPECT_TRUE(fs::is_directory(sandbox_ / "kept"));  // there before: not the command's
    expect_sentinels();
  }
}

TEST_F(OutputFolderTest, AClaimLeftByAKilledRunIsTakenOverAndAStrangerIsNot) {
  const auto killed = start(sandbox_, "run " + kTiny + " --quiet --episodes 5000 --out run");
  // Killed once the run's start is written (the claim alone is a different case, below).
  ASSERT_TRUE(killed->stop_when(
      [&] { return fs::exists(sandbox_ / "run.partial" / quadplan::kResumeFile); }));
  killed->send(SIGKILL);
  EXPECT_TRUE(killed->wait().ended_by(SIGKILL));
  ASSERT_TRUE(fs::exists(sandbox_ / "run.partial"));  // nothing can catch SIGKILL
  // It holds the start of a run: --resume continues it, nothing else empties it.
  CommandResult r = in_sandbox("run " + kTiny + " --quiet --out run");
  ASSERT_EQ(r.status, 2) << r.out;
  r = in_sandbox("run " + kTiny + " --quiet --episodes 5000 --out run --resume");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_FALSE(fs::exists(sandbox_ / "run.partial"));
  EXPECT_TRUE(fs::exists(sandbox_ / "run" / "summary.json"));

  // A claim with no run's start in it (a command killed before writing one) is taken over.
  fs::create_directories(sandbox_ / "other.partial");
  write("sandbox/other.partial/.quadplan-owner", "99999999\n");
  write("sandbox/other.partial/half-written.csv", "1,2");
  r = in_sandbox("run " + kTiny + " --quiet --out other");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_FALSE(fs::exists(sandbox_ / "other.partial"));
  EXPECT_FALSE(fs::exists(sandbox_ / "other" / "half-written.csv"));

  // A folder of the user's that happens to have the name.
  fs::create_directories(sandbox_ / "mine.partial");
  write("sandbox/mine.partial/data.txt", "keep");
  r = in_sandbox("run " + kTiny + " --quiet --out mine");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("was not made by quadplan"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(sandbox_ / "mine.partial" / "data.txt"));
  EXPECT_FALSE(fs::exists(sandbox_ / "mine"));
}

TEST_F(OutputFolderTest, TrainingIsLockedAgainstASecondWriterAndASignalLeavesNoTemporaryFile) {
  const std::string train = "train " + kTiny + " --algo dqn --net mlp --quiet --out t";
  const auto first = start(sandbox_, train + " --steps 10000000");
  ASSERT_TRUE(first->stop_when([&] { return fs::exists(sandbox_ / "t" / "scenario.yaml"); }))
      << first->ending() << "\n"
      << first->log();
  const CommandResult second = in_sandbox(train + " --steps 100");
  EXPECT_EQ(second.status, 1) << second.out;
  EXPECT_NE(second.out.find("t is being written by PID " + std::to_string(first->pid())),
            std::string::npos)
      << second.out;
  first->send(SIGTERM);
  first->resume();
  // Training has nothing to resume from a signal: it removes its temporary files and lets the
  // signal end it.
  const quadplan::testing::Ending ending = first->wait();
  EXPECT_TRUE(ending.ended_by(SIGTERM)) << ending << "\n" << first->log();
  for (const auto& entry : fs::recursive_directory_iterator(sandbox_ / "t")) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name != ".partial" && name.find(".tmp") == std::string::npos) << name;
  }
  expect_sentinels();
}

// A small file system of its own, to fill or make read-only. Mounting needs root, as CI has:
// skipped only for a user who is not root (tools/test lists the skips and accepts only these);
// as root a mount that fails is a failure, not a skip.
class SmallFileSystem : public OutputFolderTest {
 protected:
  void SetUp() override {
    OutputFolderTest::SetUp();
    mount_ = dir_ / "small";
    fs::create_directories(mount_);
    if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
    ASSERT_EQ(::mount("tmpfs", mount_.c_str(), "tmpfs", 0, "size=48k"), 0)
        << "cannot mount a tmpfs as root: " << std::strerror(errno);
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount(mount_.c_str());
    OutputFolderTest::TearDown();
  }
  fs::path mount_;
  bool mounted_ = false;
};

TEST_F(SmallFileSystem, AFullDiskIsExitOneNamingThePathAndLeavesNothing) {
  const CommandResult r =
      in_sandbox("run " + kTiny + " --quiet --episodes 40 --out " + (mount_ / "run").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("No space left on device"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(mount_.string()), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_empty(mount_)) << r.out;
}

TEST_F(SmallFileSystem, AReadOnlyDiskIsExitOneNamingThePath) {
  ASSERT_EQ(::mount("tmpfs", mount_.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, "size=48k"), 0);
  const CommandResult r =
      in_sandbox("run " + kTiny + " --quiet --out " + (mount_ / "run").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("Read-only file system"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_empty(mount_)) << r.out;
}

// Fills the file system at `mount` but `spare` bytes, with the file `mount`/filler.
void fill(const fs::path& mount, std::size_t spare) {
  const fs::path filler = mount / "filler";
  {
    std::FILE* f = std::fopen(filler.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    const std::string block(4096, 'x');
    while (std::fwrite(block.data(), 1, block.size(), f) == block.size() && std::fflush(f) == 0) {
    }
    std::fclose(f);
  }
  const auto size = fs::file_size(filler);
  fs::resize_file(filler, size > spare ? size - spare : 0);
}

// The claim is all or nothing: a full disk while .quadplan-owner is written leaves no DIR.partial
// to block the next command.
TEST_F(SmallFileSystem, AFullDiskWhileClaimingLeavesNoClaim) {
  fill(mount_, 0);
  const std::string run = "run " + kTiny + " --quiet --out " + (mount_ / "run").string();
  CommandResult r = in_sandbox(run);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("No space left on device"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(mount_ / "run.partial")) << r.out;
  r = in_sandbox(run + " --resume");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_FALSE(fs::exists(mount_ / "run.partial")) << r.out;
  fs::remove(mount_ / "filler");
  r = in_sandbox(run);
  EXPECT_EQ(r.status, 0) << r.out;
}

// plot stopped by a full disk half-way leaves the bench folder quadplan's: bench --force then
// replaces it.
TEST_F(SmallFileSystem, PlotOnAFullDiskLeavesTheBenchFolderForBenchForce) {
  ASSERT_EQ(::mount("tmpfs", mount_.c_str(), "tmpfs", MS_REMOUNT, "size=8m"), 0);
  const std::string bench = "bench " + std::string(QUADPLAN_SOURCE_DIR) +
                            "/tests/data/tiny-bench.yaml --quiet --trajectories none --out " +
                            (mount_ / "b").string();
  CommandResult r = in_sandbox(bench);
  ASSERT_EQ(r.status, 0) << r.out;
  fill(mount_, 16 << 10);
  r = in_sandbox("plot " + (mount_ / "b").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find((mount_ / "b").string()), std::string::npos) << r.out;
  fs::remove(mount_ / "filler");
  EXPECT_TRUE(quadplan::written_by_quadplan(mount_ / "b"));
  r = in_sandbox(bench + " --force");
  EXPECT_EQ(r.status, 0) << r.out;
}

}  // namespace
