// Replays the fuzz harnesses' inputs (tests/fuzz/) through the same code paths, in the normal
// suite: the committed seed corpora, and the findings saved under tests/data/fuzz/HARNESS/. Each
// must end in success or an InputError. Findings whose bug is not fixed yet wait in
// tests/data/fuzz/HARNESS/known/ when a finding is saved before its fix (not replayed: add a
// DISABLED_ test for it then); move the file up out of known/ with the fix.
// std::regex at -O1 with ASan: GCC 12 warns inside libstdc++, a known false positive (PR105616).
#if defined(__SANITIZE_ADDRESS__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>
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

// Every entry of a folder, files or not.
int entries_in(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  return static_cast<int>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

// The seed corpora prove the replay works even before anything was found: every file ends
// cleanly, and the valid ones (the shipped scenarios, a real run folder) are accepted. A corpus
// missing or empty replays nothing and fails; so does a subfolder, which the replay would skip.
void replay_corpus(const std::string& harness, Target target) {
  const fs::path dir = kSource / "tests/fuzz/corpus" / harness;
  const Replay r = replay(dir, target);
  EXPECT_GT(r.files, 0) << dir;
  EXPECT_EQ(r.files, entries_in(dir)) << dir << " holds something that is not a file";
  EXPECT_GT(r.accepted, 0) << dir;
}

TEST(FuzzRegression, ScenarioCorpus) {
  replay_corpus("scenario", run_scenario_input);
}

TEST(FuzzRegression, RunFolderCorpus) {
  replay_corpus("run_folder", run_run_folder_input);
}

TEST(FuzzRegression, CheckpointCorpus) {
  replay_corpus("checkpoint", run_checkpoint_input);
}

TEST(FuzzRegression, ResultsCorpus) {
  replay_corpus("results", run_results_input);
}

// The fixed findings tests/data/fuzz/README.md lists for `harness` (its table's `HARNESS/FILE`
// cells), so a finding deleted, renamed or moved under a subfolder, or a path typo here, shows
// up as a difference instead of replaying nothing and passing.
std::set<std::string> listed_findings(const std::string& harness) {
  std::ifstream in(kSource / "tests/data/fuzz/README.md");
  EXPECT_TRUE(in.good()) << "tests/data/fuzz/README.md missing";
  const std::regex row("^\\| `([a-z_]+)/([^`/]+)` \\|.*");
  std::set<std::string> names;
  bool fixed = false;
  std::smatch m;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## ", 0) == 0) fixed = line.rfind("## Fixed", 0) == 0;
    if (fixed && std::regex_match(line, m, row) && m[1] == harness) names.insert(m[2]);
  }
  return names;
}

// Replays tests/data/fuzz/HARNESS/ and checks it replayed exactly the findings the README lists
// (the files on disk, no more, no fewer); returns how many. Anything else in the folder than
// files and known/ would be skipped by the replay, so it fails too.
std::size_t replay_findings(const std::string& harness, Target target) {
  const fs::path dir = kSource / "tests/data/fuzz" / harness;
  std::set<std::string> on_disk;
  std::error_code ec;
  if (fs::is_directory(dir, ec)) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (entry.is_regular_file()) {
        on_disk.insert(name);
      } else {
        EXPECT_TRUE(name == "known" && entry.is_directory()) << entry.path() << " is not replayed";
      }
    }
  }
  const std::set<std::string> listed = listed_findings(harness);
  EXPECT_EQ(on_disk, listed) << dir << " against tests/data/fuzz/README.md";
  const Replay r = replay(dir, target);
  EXPECT_EQ(static_cast<std::size_t>(r.files), listed.size());
  return static_cast<std::size_t>(r.files);
}

// Findings whose bugs are fixed: they must stay fixed. The harnesses that have findings must keep
// them (a test that replays zero files proves nothing); results has none yet, and any file saved
// there must be listed in the README like the others.
TEST(FuzzRegression, ScenarioFindings) {
  EXPECT_GT(replay_findings("scenario", run_scenario_input), 0u);
}

TEST(FuzzRegression, RunFolderFindings) {
  EXPECT_GT(replay_findings("run_folder", run_run_folder_input), 0u);
}

TEST(FuzzRegression, CheckpointFindings) {
  EXPECT_GT(replay_findings("checkpoint", run_checkpoint_input), 0u);
}

TEST(FuzzRegression, ResultsFindings) {
  replay_findings("results", run_results_input);
}

}  // namespace
}  // namespace quadplan::fuzz
