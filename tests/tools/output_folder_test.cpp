// Output folders: no --out, --force or scenario name deletes or replaces what quadplan did not
// write; a second writer is refused; signals, write failures and killed runs leave nothing.
// Each case runs the binary in a sandbox folder of sentinel files and checks every one survives.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "tests/tools/run_quadplan.hpp"
#include "tools/output_folder.hpp"
#include "tools/run_folder.hpp"

namespace {
namespace fs = std::filesystem;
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

// A long run in the background, with the PID of quadplan itself.
struct Background {
  int pid = 0;
  std::string log;
};

Background start(const fs::path& sandbox, const std::string& args) {
  Background b;
  b.log = (sandbox.parent_path() / "background.log").string();
  const CommandResult r = run_command("cd '" + sandbox.string() + "' && { " + QUADPLAN_BINARY +
                                      " " + args + " > '" + b.log + "' 2>&1 & echo $!; }");
  b.pid = std::stoi(r.out);
  return b;
}

bool wait_for(const std::function<bool()>& condition) {
  for (int i = 0; i < 600; ++i) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// Waits for `pid` (not our child: polled) to end.
bool wait_gone(int pid) {
  return wait_for([&] { return !fs::exists("/proc/" + std::to_string(pid)); });
}

// run and bench keep what a signal stopped, for --resume (tests/tools/resume_test.cpp): the
// folder is then refused to a command without --resume.
TEST_F(OutputFolderTest, ASecondWriterIsRefusedAndASignalKeepsTheRunForResume) {
  for (const auto& [signal, status] :
       std::vector<std::pair<std::string, int>>{{"TERM", 143}, {"INT", 130}, {"HUP", 129}}) {
    SCOPED_TRACE(signal);
    const Background first = start(sandbox_, "run " + kTiny + " --quiet --episodes 5000 --out run");
    ASSERT_TRUE(wait_for([&] { return fs::exists(sandbox_ / "run.partial"); }));
    const CommandResult second = in_sandbox("run " + kTiny + " --quiet --out run");
    EXPECT_EQ(second.status, 1) << second.out;
    EXPECT_NE(second.out.find("run is being written by PID " + std::to_string(first.pid)),
              std::string::npos)
        << second.out;
    run_command("kill -" + signal + " " + std::to_string(first.pid));
    ASSERT_TRUE(wait_gone(first.pid));
    EXPECT_EQ(quadplan::testing::text_of(first.log).find("continue with:") != std::string::npos,
              true)
        << quadplan::testing::text_of(first.log);
    EXPECT_NE(quadplan::testing::text_of(first.log).find("--resume"), std::string::npos);
    EXPECT_TRUE(fs::exists(sandbox_ / "run.partial" / quadplan::kResumeFile));
    EXPECT_FALSE(fs::exists(sandbox_ / "run"));
    const CommandResult again = in_sandbox("run " + kTiny + " --quiet --out run");
    EXPECT_EQ(again.status, 2) << again.out;
    EXPECT_NE(again.out.find("--resume"), std::string::npos) << again.out;
    EXPECT_TRUE(fs::exists(sandbox_ / "run.partial" / quadplan::kResumeFile));
    fs::remove_all(sandbox_ / "run.partial");
    expect_sentinels();
    (void)status;
  }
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
    const Background first = start(sandbox_, args);
    ASSERT_TRUE(wait_for([&] { return has_file(writing); }));
    run_command("kill -INT " + std::to_string(first.pid));
    ASSERT_TRUE(wait_gone(first.pid));
    // ffmpeg, if it was writing, has ended too (the [.] keeps pgrep from matching its shell).
    const std::string pattern = sandbox_.string() + "/b[.]partial";
    EXPECT_TRUE(wait_for([&] { return run_command("pgrep -f '" + pattern + "'").status != 0; }));
    const bool resumable = args.rfind("bench", 0) == 0;
    EXPECT_EQ(fs::exists(sandbox_ / "b.partial" / quadplan::kResumeFile), resumable);
    EXPECT_EQ(fs::exists(sandbox_ / "b.partial"), resumable);
    EXPECT_FALSE(fs::exists(sandbox_ / "b"));
    fs::remove_all(sandbox_ / "b.partial");
    expect_sentinels();
  }
}

// A stop signal removes the parents a command created for --out (only those, only when empty),
// as an error does.
TEST_F(OutputFolderTest, AStopSignalRemovesTheParentsTheCommandCreated) {
  fs::create_directories(sandbox_ / "kept");
  const fs::path partial = sandbox_ / "kept" / "new" / "deeper" / "v.partial";
  const Background render =
      start(sandbox_,
            "render " + kTiny + " --quiet --video mp4 --frames physics --out kept/new/deeper/v");
  ASSERT_TRUE(wait_for([&] {
    std::error_code ec;
    for (auto it = fs::directory_iterator(partial, ec); !ec && it != fs::directory_iterator();
         it.increment(ec)) {
      if (it->path().filename().string().find(".mp4.tmp") != std::string::npos) return true;
    }
    return false;
  }));
  run_command("kill -INT " + std::to_string(render.pid));
  ASSERT_TRUE(wait_gone(render.pid));
  EXPECT_FALSE(fs::exists(sandbox_ / "kept" / "new")) << quadplan::testing::text_of(render.log);
  EXPECT_TRUE(fs::is_directory(sandbox_ / "kept"));  // there before: not the command's
  expect_sentinels();
}

TEST_F(OutputFolderTest, AClaimLeftByAKilledRunIsTakenOverAndAStrangerIsNot) {
  const Background killed = start(sandbox_, "run " + kTiny + " --quiet --episodes 5000 --out run");
  ASSERT_TRUE(wait_for([&] { return fs::exists(sandbox_ / "run.partial" / ".quadplan-owner"); }));
  run_command("kill -KILL " + std::to_string(killed.pid));
  ASSERT_TRUE(wait_gone(killed.pid));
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
  const Background first = start(sandbox_, train + " --steps 10000000");
  ASSERT_TRUE(wait_for([&] { return fs::exists(sandbox_ / "t" / "scenario.yaml"); }));
  const CommandResult second = in_sandbox(train + " --steps 100");
  EXPECT_EQ(second.status, 1) << second.out;
  EXPECT_NE(second.out.find("t is being written by PID " + std::to_string(first.pid)),
            std::string::npos)
      << second.out;
  run_command("kill -TERM " + std::to_string(first.pid));
  ASSERT_TRUE(wait_gone(first.pid));
  for (const auto& entry : fs::recursive_directory_iterator(sandbox_ / "t")) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name != ".partial" && name.find(".tmp") == std::string::npos) << name;
  }
  expect_sentinels();
}

// A small file system of its own, to fill or make read-only (needs root, as CI has).
class SmallFileSystem : public OutputFolderTest {
 protected:
  void SetUp() override {
    OutputFolderTest::SetUp();
    mount_ = dir_ / "small";
    fs::create_directories(mount_);
    if (::mount("tmpfs", mount_.c_str(), "tmpfs", 0, "size=48k") != 0) {
      GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
    }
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
