// Hostile input through the quadplan binary and the image writers (issue 23, items 3, 14 and 16):
// each ends with exit status 2 and one message naming the place, or with the reason for a failed
// write, never a hang or a silently different value.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "render/png_writer.hpp"
#include "render/video_writer.hpp"
#include "tests/agents/alias_bomb.hpp"
#include "tests/tools/run_quadplan.hpp"

namespace {
namespace fs = std::filesystem;

using quadplan::testing::quadplan;
using Result = quadplan::testing::CommandResult;
using InputHardening = quadplan::testing::TempDirTest;

std::string tiny() {
  return std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/tiny.yaml";
}

// The one line a refused command prints: exit 2, starting with `prefix`, holding `part`.
void expect_refused(const std::string& args, const std::string& prefix, const std::string& part) {
  const Result r = quadplan(args);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.out.substr(0, 400);
  EXPECT_EQ(r.out.rfind(prefix, 0), 0u) << args << "\n" << r.out.substr(0, 400);
  EXPECT_NE(r.out.find(part), std::string::npos) << args << "\n" << r.out.substr(0, 400);
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "one line: " << r.out.substr(0, 400);
}

// 12 levels of 10 aliases: 10^12 nodes written out, from about 600 bytes.
std::string alias_bomb(const std::string& first = "a0: &a0 [x]\n",
                       const std::string& separator = "\n") {
  return quadplan::testing::alias_bomb(12, first, separator);
}

TEST_F(InputHardening, AliasBombIsRefusedByEveryCommand) {
  const std::string bomb = write("bomb.yaml", alias_bomb());
  const std::string expansion = "with its aliases (*name) written out";
  expect_refused("validate " + bomb, bomb + ":8: ", expansion);
  expect_refused("run " + bomb + " --out " + (dir_ / "out").string(), bomb + ":8: ", expansion);
  expect_refused("run " + bomb + " --seed 3 --set episodes=1 --out " + (dir_ / "out").string(),
                 bomb + ":8: ", expansion);
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  // As a --set value (a flow map of the same anchors).
  std::string flow = alias_bomb("{a0: &a0 [x], ", ", ");
  flow.resize(flow.size() - 2);
  flow += '}';
  expect_refused("validate " + tiny() + " --set 'planner.x=" + flow + "'", "--set planner.x={a0",
                 expansion);
}

TEST_F(InputHardening, SeedIsUnsigned64Bit) {
  for (const std::string bad : {"18446744073709551616", "1e23", "-1", "5.5", "0x10", "''"}) {
    const Result r =
        quadplan("run " + tiny() + " --seed " + bad + " --out " + (dir_ / "never").string());
    EXPECT_EQ(r.status, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("--seed"), std::string::npos) << bad << ": " << r.out;
  }
  EXPECT_FALSE(fs::exists(dir_ / "never"));
  // stress and train read --seed the same way (stress saturated at 2^63 - 1 before).
  for (const std::string& command : {"stress " + tiny() + " --episodes 2",
                                     "train " + tiny() + " --algo dqn --net mlp --steps 10"}) {
    for (const std::string bad : {"18446744073709551616", "1e23", "-1"}) {
      const Result r = quadplan(command + " --seed " + bad + " --out " + (dir_ / "never").string());
      EXPECT_EQ(r.status, 2) << command << " --seed " << bad << ": " << r.out;
      EXPECT_NE(r.out.find("--seed"), std::string::npos) << bad << ": " << r.out;
    }
  }
  EXPECT_FALSE(fs::exists(dir_ / "never"));
  const Result stressed = quadplan("stress " + tiny() + " --episodes 2 --quiet --seed " +
                                   "18446744073709551615 --out " + (dir_ / "s").string());
  ASSERT_EQ(stressed.status, 0) << stressed.out;
  {
    std::ifstream in(dir_ / "s" / "summary.json");
    EXPECT_EQ(nlohmann::json::parse(in)["seed"].get<std::uint64_t>(), 18446744073709551615ull);
  }
  const Result negative = quadplan("run " + tiny() + " --seed -1 --out " + (dir_ / "n").string());
  EXPECT_NE(negative.out.find("must be >= 0, got -1"), std::string::npos) << negative.out;
  const Result big =
      quadplan("run " + tiny() + " --seed 18446744073709551616 --out " + (dir_ / "n").string());
  EXPECT_NE(big.out.find("must be at most 18446744073709551615"), std::string::npos) << big.out;

  // The largest seed flies itself, exactly as the same seed given with --set.
  const std::string max = "18446744073709551615";
  const Result with_seed =
      quadplan("run " + tiny() + " --quiet --seed " + max + " --out " + (dir_ / "a").string());
  ASSERT_EQ(with_seed.status, 0) << with_seed.out;
  const Result with_set =
      quadplan("run " + tiny() + " --quiet --set seed=" + max + " --out " + (dir_ / "b").string());
  ASSERT_EQ(with_set.status, 0) << with_set.out;
  const auto summary = [](const fs::path& dir) {
    std::ifstream in(dir / "summary.json");
    return nlohmann::json::parse(in);
  };
  EXPECT_EQ(summary(dir_ / "a")["seed"].get<std::uint64_t>(), 18446744073709551615ull);
  EXPECT_EQ(summary(dir_ / "a")["seed"], summary(dir_ / "b")["seed"]);
  const auto flown = [](const fs::path& dir) {
    std::ifstream in(dir / "episodes.jsonl");
    std::vector<std::pair<std::uint64_t, std::string>> episodes;
    for (std::string line; std::getline(in, line);) {
      const nlohmann::json e = nlohmann::json::parse(line);
      episodes.emplace_back(e["seed"].get<std::uint64_t>(), e["trajectory_hash"]);
    }
    return episodes;
  };
  EXPECT_EQ(flown(dir_ / "a").size(), 2u);
  EXPECT_EQ(flown(dir_ / "a"), flown(dir_ / "b"));
  EXPECT_NE(quadplan::testing::text_of(dir_ / "a" / "scenario.yaml").find("seed: " + max),
            std::string::npos);
}

TEST_F(InputHardening, NamesAndValuesAreCheckedByValidate) {
  const std::string long_name = write("long.yaml", "name: " + std::string(300, 'n') + "\n");
  expect_refused("validate " + long_name,
                 long_name + ":1: name: ", "must be at most 206 bytes, got 300");
  for (const std::string value : {"5.0", "5e0", "1e9"}) {
    expect_refused("validate " + tiny() + " --set episodes=" + value,
                   "--set episodes=" + value + ": episodes: expected an integer, got '" + value,
                   "no decimal point or exponent");
  }
  expect_refused("validate " + tiny() + " --set 'seed=!!str 5'",
                 "--set seed=!!str 5: seed: ", "(tagged !!str, so not a plain value)");
  expect_refused("validate " + tiny() + " --set \"$(printf 'seed=1\\n---\\n2')\"", "--set seed=1",
                 "holds 2 YAML documents");
}

// A planner of the user's own that cannot be used: exit 2 before any output, naming the field.
TEST_F(InputHardening, BadPluginAndProcessPlannersAreRefusedBeforeAnyOutput) {
  const std::string out = " --out " + (dir_ / "out").string();
  expect_refused("run " + tiny() + " --set 'planner={kind: plugin, library: /no/lib.so}'" + out,
                 "--set planner={kind: plugin, library: /no/lib.so}: planner.library: ",
                 "cannot load the plugin: /no/lib.so");
  const std::string bad = write("bad.yaml", "planner:\n  kind: process\n  command: [/no/prog]\n");
  expect_refused("run " + bad + out, bad + ":3: planner.command: cannot start `/no/prog` in ",
                 "No such file or directory");
  const std::string refusing =
      write("refusing.yaml", "planner: {kind: process, command: [python3, '" +
                                 std::string(QUADPLAN_SOURCE_DIR) +
                                 "/examples/process_greedy.py'], params: {brake: fast}}\n");
  expect_refused("stress " + refusing + " --episodes 10" + out, refusing + ":1: planner.command: ",
                 "refused its params: brake: must be a number >= 0 (s)");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// A noisy image, which compresses badly: its PNG is larger than the limits below.
quadplan::render::Image noise(int size) {
  quadplan::render::Image image{size, size, std::vector<std::uint8_t>(size * size * 3)};
  std::mt19937 random(1);
  for (auto& byte : image.rgb) byte = static_cast<std::uint8_t>(random());
  return image;
}

// What `write` throws in a child process whose files may hold at most `limit` bytes (the
// kernel's EFBIG stands in for a full disk), or "" when it throws nothing.
template <class Write>
std::string error_under_file_limit(rlim_t limit, Write write) {
  int fds[2];
  if (pipe(fds) != 0) return "pipe failed";
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    signal(SIGXFSZ, SIG_IGN);
    const rlimit small{limit, limit};
    setrlimit(RLIMIT_FSIZE, &small);
    std::string message;
    try {
      write();
    } catch (const std::exception& e) {
      message = e.what();
    }
    if (!message.empty() && ::write(fds[1], message.data(), message.size()) < 0) _exit(2);
    _exit(0);
  }
  close(fds[1]);
  std::string message;
  char buffer[512];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof buffer)) > 0;) message.append(buffer, n);
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) message += " (the child failed)";
  return message;
}

TEST_F(InputHardening, PngWriteErrorsSayWhy) {
  try {
    quadplan::render::write_png(dir_ / "missing" / "a.png", noise(16));
    FAIL() << "wrote into a missing folder";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a.png: No such file or directory"), std::string::npos)
        << e.what();
  }
  const fs::path png = dir_ / "big.png";
  const std::string full =
      error_under_file_limit(4096, [&] { quadplan::render::write_png(png, noise(256)); });
  EXPECT_EQ(full, "cannot write PNG " + png.string() + ": File too large");
  EXPECT_FALSE(fs::exists(png));
}

TEST_F(InputHardening, VideoWriteErrorsSayWhy) {
  if (quadplan::testing::run_command("command -v ffmpeg >/dev/null 2>&1").status != 0) {
    GTEST_SKIP() << "no ffmpeg";
  }
  try {
    quadplan::render::VideoWriter video(dir_ / "missing" / "a.mp4",
                                        quadplan::render::VideoFormat::kMp4, 16, 16, 5);
    video.add_frame(noise(16));
    video.finish();
    FAIL() << "wrote into a missing folder";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a.mp4: No such file or directory"), std::string::npos)
        << e.what();
  }
}

}  // namespace
