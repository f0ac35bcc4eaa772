// Replays the fuzz harnesses' inputs (tests/fuzz/) through the same code paths, in the normal
// suite: the committed seed corpora, and the findings saved under tests/data/fuzz/HARNESS/. Each
// must end in success or an InputError. Findings whose bug is not fixed yet wait in
// tests/data/fuzz/HARNESS/known/ when a finding is saved before its fix (not replayed: add a
// DISABLED_ test for it then); move the file up out of known/ with the fix.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <typeinfo>
#include <vector>

#include "tests/fuzz/fuzz_targets.hpp"

namespace quadplan::fuzz {
namespace {

namespace fs = std::filesystem;

using Target = Outcome (*)(std::string_view, const ScratchDir&);

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Replay {
  int files = 0;
  int accepted = 0;
};

// Feeds every file of `dir` to `target`; any exception but InputError fails the test.
Replay replay(const fs::path& dir, Target target) {
  const ScratchDir scratch("test");
  Replay r;
  for (const fs::path& file : files_in(dir)) {
    SCOPED_TRACE(file.string());
    ++r.files;
    try {
      if (target(read_bytes(file), scratch) == Outcome::accepted) ++r.accepted;
    } catch (const std::exception& e) {
      ADD_FAILURE() << file.string() << ": uncaught " << typeid(e).name() << ": " << e.what();
    }
  }
  return r;
}

const fs::path kSource = QUADPLAN_SOURCE_DIR;

TEST(FuzzInput, SplitsSectionsAtKnownHeadersOnly) {
  const auto sections =
      split_sections("a: 1\n==> x <==\nb\n==> y <==\nc\n==> x <==\nd", {"x", "z"});
  ASSERT_EQ(sections.size(), 3u);
  EXPECT_EQ(sections[0].name, "");
  EXPECT_EQ(sections[0].text, "a: 1\n");
  EXPECT_EQ(sections[1].name, "x");
  EXPECT_EQ(sections[1].text, "b\n==> y <==\nc\n");
  EXPECT_EQ(sections[2].text, "d");
  EXPECT_EQ(split_lines("p=1\n\nq=2\n"), (std::vector<std::string>{"p=1", "", "q=2"}));
  EXPECT_EQ(split_lines(""), std::vector<std::string>{});
}

// The seed corpora prove the replay works even before anything was found: every file ends
// cleanly, and the valid ones (the shipped scenarios, a real run folder) are accepted.
TEST(FuzzRegression, ScenarioCorpus) {
  const Replay r = replay(kSource / "tests/fuzz/corpus/scenario", run_scenario_input);
  EXPECT_GT(r.files, 0);
  EXPECT_GT(r.accepted, 0);
}

TEST(FuzzRegression, RunFolderCorpus) {
  const Replay r = replay(kSource / "tests/fuzz/corpus/run_folder", run_run_folder_input);
  EXPECT_GT(r.files, 0);
  EXPECT_GT(r.accepted, 0);
}

TEST(FuzzRegression, CheckpointCorpus) {
  const Replay r = replay(kSource / "tests/fuzz/corpus/checkpoint", run_checkpoint_input);
  EXPECT_GT(r.files, 0);
  EXPECT_GT(r.accepted, 0);
}

TEST(FuzzRegression, ResultsCorpus) {
  const Replay r = replay(kSource / "tests/fuzz/corpus/results", run_results_input);
  EXPECT_GT(r.files, 0);
  EXPECT_GT(r.accepted, 0);
}

// Findings whose bugs are fixed: they must stay fixed.
TEST(FuzzRegression, ScenarioFindings) {
  replay(kSource / "tests/data/fuzz/scenario", run_scenario_input);
}

TEST(FuzzRegression, RunFolderFindings) {
  replay(kSource / "tests/data/fuzz/run_folder", run_run_folder_input);
}

TEST(FuzzRegression, CheckpointFindings) {
  replay(kSource / "tests/data/fuzz/checkpoint", run_checkpoint_input);
}

TEST(FuzzRegression, ResultsFindings) {
  replay(kSource / "tests/data/fuzz/results", run_results_input);
}

}  // namespace
}  // namespace quadplan::fuzz
