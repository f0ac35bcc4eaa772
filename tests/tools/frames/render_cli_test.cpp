// `quadplan render` end to end: bad input exits 2 with one line naming the file and field, and
// writes nothing; stills and videos have the asked size, frame count and codec; re-rendering a
// recorded run gives the same picture as simulating it.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "render/scene_renderer.hpp"
#include "tests/tools/image_check.hpp"
#include "tests/tools/run_quadplan.hpp"
#include "tools/frames/render_command.hpp"
#include "tools/runs/run_folder.hpp"

namespace quadplan {
namespace {
namespace fs = std::filesystem;
using testing::quadplan;

const std::string kDefault = std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/default.yaml";
const std::string kTiny = std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/tiny.yaml";

std::string output_of(const std::string& command) {
  return quadplan::testing::run_command(command).out;
}

std::string bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string probe(const fs::path& video) {
  return output_of(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=codec_name,width,height,pix_fmt,nb_read_frames -of default=nw=1 '" +
      video.string() + "'");
}

class RenderCliTest : public testing::TempDirTest {
 protected:
  std::string out(const std::string& name) const { return (dir_ / name).string(); }
  // A recorded run of tests/data/tiny.yaml (or another scenario).
  fs::path tiny_run(const std::string& scenario = kTiny) {
    const auto r = quadplan("run " + scenario + " --quiet --out " + out("run"));
    EXPECT_EQ(r.status, 0) << r.out;
    return dir_ / "run";
  }
  // Expects exit status 2, one line of output containing every one of `parts`, nothing written.
  void expect_refused(const std::string& args, const std::vector<std::string>& parts) {
    const auto r = quadplan("render " + args + " --out " + out("refused"));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    for (const std::string& p : parts) EXPECT_NE(r.out.find(p), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "refused"));
  }
};

TEST_F(RenderCliTest, BadPlannerExitsTwoAndWritesNothing) {
  expect_refused(kDefault + " --set planner.depth=-1", {"planner.depth"});
}

TEST_F(RenderCliTest, BadOptionsExitTwo) {
  EXPECT_EQ(quadplan("render " + kDefault + " --width 3").status, 2);
  EXPECT_EQ(quadplan("render " + kDefault + " --video avi").status, 2);
  EXPECT_EQ(quadplan("render " + kDefault + " --episode -1").status, 2);
  EXPECT_EQ(quadplan("render " + kDefault + " --camera fisheye").status, 2);
  EXPECT_EQ(quadplan("render " + kDefault + " --frames all").status, 2);
  EXPECT_EQ(quadplan("render " + kDefault + " --supersample 3").status, 2);
  expect_refused("", {"SCENARIO or --from"});
  expect_refused(kDefault + " --episode 5", {"--episode 5", "5 episodes"});
}

TEST_F(RenderCliTest, WritesThePngOfTheEpisodeAtTheAskedSize) {
  const auto r =
      quadplan("render " + kDefault + " --episode 2 --width 200 --height 100 --out " + out("png"));
  ASSERT_EQ(r.status, 0) << r.out;
  const fs::path png = dir_ / "png" / "episode-2.png";
  ASSERT_TRUE(fs::exists(png)) << r.out;
  // PNG signature, then the IHDR chunk: width and height, big-endian, at bytes 16 and 20.
  const std::string head = bytes_of(png).substr(0, 24);
  auto be32 = [&](int at) {
    int v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(head[at + i]);
    return v;
  };
  EXPECT_EQ(head.substr(1, 3), "PNG");
  EXPECT_EQ(be32(16), 200);
  EXPECT_EQ(be32(20), 100);
  // The still and the marker that says quadplan wrote the folder.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "png"), fs::directory_iterator()), 2);
  EXPECT_TRUE(fs::exists(dir_ / "png" / ".quadplan-output"));
}

TEST_F(RenderCliTest, Mp4HasOneFramePerDecisionAtTheAskedSizeInH264) {
  const auto r =
      quadplan("render " + kTiny + " --video mp4 --width 160 --height 120 --out " + out("mp4"));
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string p = probe(dir_ / "mp4" / "episode-0.mp4");
  // The hovering planner runs to the time limit: 20 decisions, 21 states.
  EXPECT_NE(p.find("nb_read_frames=21"), std::string::npos) << p;
  EXPECT_NE(p.find("codec_name=h264"), std::string::npos) << p;
  EXPECT_NE(p.find("width=160"), std::string::npos) << p;
  EXPECT_NE(p.find("height=120"), std::string::npos) << p;
  EXPECT_NE(p.find("pix_fmt=yuv420p"), std::string::npos) << p;
}

TEST_F(RenderCliTest, PhysicsFramesReplayEveryPhysicsStep) {
  const fs::path run = tiny_run();
  const auto r = quadplan("render --from " + run.string() +
                          " --frames physics --video gif --supersample 1 --width 64 --height 48 "
                          "--camera top --halo --out " +
                          out("gif"));
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string p = probe(dir_ / "gif" / "episode-0.gif");
  // 100 Hz physics, 5 Hz decisions: 20 physics steps per decision, 20 decisions.
  EXPECT_NE(p.find("nb_read_frames=401"), std::string::npos) << p;
  EXPECT_NE(p.find("codec_name=gif"), std::string::npos) << p;
}

TEST_F(RenderCliTest, PhysicsReplayOfAFlyingPlannerMeetsEveryRecordedDecision) {
  // The replay checks itself against the recorded positions: exit 0 means it met all of them.
  const fs::path run = tiny_run(kDefault);
  for (const char* episode : {"0", "3"}) {
    const auto r = quadplan("render --from " + run.string() + " --episode " + episode +
                            " --frames physics --supersample 1 --width 64 --height 48 --out " +
                            out("physics") + " --force");
    EXPECT_EQ(r.status, 0) << r.out;
  }
  // An edited action no longer reaches the next recorded position: refused, not drawn wrong.
  const fs::path csv = run / run_folder::trajectory_file(0);
  std::string text = bytes_of(csv);
  const auto at = text.find(",+x,");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 4, ",-z,");
  std::ofstream(csv) << text;
  expect_refused("--from " + run.string() + " --frames physics", {"episode 0", "replaying"});
}

TEST_F(RenderCliTest, ReRenderingARunGivesTheSimulatedPicture) {
  // default.yaml: a planner that flies, among moving spheres.
  const fs::path run = tiny_run(kDefault);
  for (const char* camera : {"fixed", "chase"}) {
    const std::string opts = std::string(" --episode 1 --force --camera ") + camera + " --out ";
    ASSERT_EQ(quadplan("render " + kDefault + opts + out("sim")).status, 0);
    const auto r = quadplan("render --from " + run.string() + opts + out("rec"));
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(bytes_of(dir_ / "sim" / "episode-1.png"), bytes_of(dir_ / "rec" / "episode-1.png"))
        << camera;
  }
}

TEST_F(RenderCliTest, BadRunFoldersExitTwoNamingFileAndField) {
  expect_refused("--from " + out("nowhere"), {"nowhere", "--from", "no such folder"});
  const fs::path run = tiny_run();
  expect_refused("--from " + run.string() + " --episode 2", {"--episode 2", "episodes.jsonl"});
  expect_refused("--from " + run.string() + " --set seed=3", {"--set"});

  auto broken = [&](const std::string& name) {
    const fs::path copy = dir_ / name;
    fs::copy(run, copy, fs::copy_options::recursive);
    return copy;
  };
  auto replace_line = [](const fs::path& file, int line, const std::string& text) {
    std::ifstream in(file);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    lines.at(line - 1) = text;
    std::ofstream o(file);
    for (const auto& l : lines) o << l << "\n";
  };

  const fs::path no_yaml = broken("no-yaml");
  fs::remove(no_yaml / "scenario.yaml");
  expect_refused("--from " + no_yaml.string(), {"scenario.yaml", "missing"});

  const fs::path no_csv = broken("no-csv");
  fs::remove(no_csv / run_folder::obstacles_file(0));
  expect_refused("--from " + no_csv.string(), {"episode-0000000-obstacles.csv", "missing"});

  const fs::path bad_json = broken("bad-json");
  replace_line(bad_json / "episodes.jsonl", 1, "{\"index\": 0, oops");
  expect_refused("--from " + bad_json.string(), {"episodes.jsonl:1", "JSON"});

  const fs::path bad_goal = broken("bad-goal");
  replace_line(bad_goal / "episodes.jsonl", 1,
               "{\"index\":0,\"seed\":1,\"steps\":20,\"outcome\":\"time_limit\","
               "\"start\":[0,0,2],\"goal\":[1,2]}");
  expect_refused("--from " + bad_goal.string(), {"episodes.jsonl:1", "goal", "[x, y, z]"});

  const fs::path bad_number = broken("bad-number");
  replace_line(bad_number / run_folder::trajectory_file(0), 3, "1,0.2,abc,0,0,0,0,0,hover,0,0");
  expect_refused("--from " + bad_number.string(), {"episode-0000000.csv:3", "x", "abc"});

  const fs::path short_csv = broken("short-csv");
  replace_line(short_csv / run_folder::trajectory_file(0), 2, "0,0,1,2");
  expect_refused("--from " + short_csv.string(), {"episode-0000000.csv:2", "11 fields"});

  const fs::path bad_action = broken("bad-action");
  replace_line(bad_action / run_folder::trajectory_file(0), 2, "0,0,-5,-5,2,0,0,0,sideways,0,0");
  expect_refused("--from " + bad_action.string(), {"episode-0000000.csv:2", "action", "sideways"});
}

TEST_F(RenderCliTest, EpisodeBelowZeroIsAShortMessage) {
  // CLI11's NonNegativeNumber printed its upper bound, the largest double: 309 digits.
  const auto r = quadplan("render " + kDefault + " --episode -1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--episode: must be >= 0, got -1"), std::string::npos) << r.out;
  EXPECT_LT(r.out.size(), 100u) << r.out;
  const auto huge = quadplan("render " + kDefault + " --episode 99999999999");
  EXPECT_EQ(huge.status, 2) << huge.out;
  EXPECT_NE(huge.out.find("--episode: must be at most 2147483647"), std::string::npos) << huge.out;
  EXPECT_EQ(quadplan("render " + kDefault + " --episode two").status, 2);
}

// A copy of a recorded run of tiny.yaml (2 episodes, 20 steps at most, 3 spheres) with one file
// changed.
class HostileRunTest : public RenderCliTest {
 protected:
  void SetUp() override {
    RenderCliTest::SetUp();
    run_ = tiny_run();
  }
  fs::path copy(const std::string& name) {
    const fs::path to = dir_ / name;
    fs::copy(run_, to, fs::copy_options::recursive);
    return to;
  }
  // episodes.jsonl with `line` (1-based) replaced by a JSON object of the first episode's fields
  // with `field` set to `value`.
  fs::path with_field(const std::string& name, const std::string& field, const std::string& value) {
    const fs::path to = copy(name);
    std::ifstream in(to / "episodes.jsonl");
    std::string first, second;
    std::getline(in, first);
    std::getline(in, second);
    in.close();
    const std::string key = "\"" + field + "\":";
    const auto at = first.find(key);
    EXPECT_NE(at, std::string::npos) << first;
    const auto end = first.find_first_of(",}", at + key.size());
    first.replace(at + key.size(), end - at - key.size(), value);
    std::ofstream(to / "episodes.jsonl") << first << "\n" << second << "\n";
    return to;
  }
  fs::path run_;
};

TEST_F(HostileRunTest, EpisodeFieldsAreCheckedAgainstTheScenario) {
  // 99999999999 once wrapped to 1215752192 in an int, and a CSV of that many rows was read.
  expect_refused("--from " + with_field("steps", "steps", "99999999999").string(),
                 {"episodes.jsonl:1: steps: must be at most 20 (task.max_steps in scenario.yaml), "
                  "got 99999999999"});
  expect_refused("--from " + with_field("negative", "steps", "-1").string(),
                 {"episodes.jsonl:1: steps: must be >= 0, got -1"});
  expect_refused("--from " + with_field("float", "steps", "1e300").string(),
                 {"episodes.jsonl:1: steps: expected a whole number"});
  expect_refused("--from " + with_field("index", "index", "7").string() + " --overlay",
                 {"episodes.jsonl:1: index: must be at most 1 (episodes in scenario.yaml is 2)"});
  expect_refused("--from " + with_field("twice", "index", "1").string() + " --overlay",
                 {"episodes.jsonl:2: index: 1 is listed twice (also on line 1)"});
  expect_refused("--from " + with_field("seed", "seed", "-3").string(),
                 {"episodes.jsonl:1: seed: expected a whole number >= 0, got -3"});
  // Once a JSON type error, exit status 1.
  expect_refused("--from " + with_field("outcome", "outcome", "5").string(),
                 {"episodes.jsonl:1: outcome: unknown 5"});
}

TEST_F(HostileRunTest, FilesLargerThanTheScenarioAllowsAreNotRead) {
  // A 339 MB trajectory took 6.1 GB before "expected 29 rows": now its size refuses it (sparse,
  // so the test writes nothing).
  const fs::path big = copy("big");
  fs::resize_file(big / run_folder::trajectory_file(0), 339'000'000);
  expect_refused("--from " + big.string(), {"episode-0000000.csv: too large: 339000000 bytes",
                                            "21 rows (steps + 1 in episodes.jsonl:1)"});

  // Within the size, more rows than steps + 1: reading stops at the first one too many.
  const fs::path rows = copy("rows");
  {
    std::ofstream csv(rows / run_folder::trajectory_file(0), std::ios::app);
    for (int i = 0; i < 100; ++i) csv << "21,4.2,0,0,2,0,0,0,,,\n";
  }
  expect_refused("--from " + rows.string(),
                 {"episode-0000000.csv:23: more lines than expected", "21 rows"});

  const fs::path obstacles = copy("obstacles");
  {
    std::ofstream csv(obstacles / run_folder::obstacles_file(0), std::ios::app);
    csv << "0,0,3,1,1,1,1\n";
  }
  expect_refused("--from " + obstacles.string(),
                 {"episode-0000000-obstacles.csv:65: more lines than expected",
                  "63 rows (a row for each of the 3 obstacles of scenario.yaml at each of the 21 "
                  "decisions)"});

  const fs::path long_line = copy("long-line");
  {
    std::ofstream csv(long_line / run_folder::trajectory_file(0), std::ios::app);
    csv << std::string(5000, '7') << "\n";
  }
  expect_refused("--from " + long_line.string(),
                 {"episode-0000000.csv:23: line longer than 1024 characters"});

  const fs::path lines = copy("lines");
  {
    std::ofstream jsonl(lines / "episodes.jsonl", std::ios::app);
    jsonl << "{}\n";
  }
  expect_refused("--from " + lines.string(),
                 {"episodes.jsonl:3: more lines than expected",
                  "2 lines, one per episode (episodes in scenario.yaml)"});
}

TEST_F(RenderCliTest, RunWithRenderPutsTheFirstEpisodesVideosInTheRunFolder) {
  const auto r = quadplan("run " + kTiny + " --quiet --render 1 --out " + out("run"));
  ASSERT_EQ(r.status, 0) << r.out;
  const fs::path render = dir_ / "run" / "render";
  EXPECT_TRUE(fs::exists(render / "episode-0.png"));
  EXPECT_FALSE(fs::exists(render / "episode-1.png"));
  const std::string p = probe(render / "episode-0.mp4");
  EXPECT_NE(p.find("nb_read_frames=21"), std::string::npos) << p;
  EXPECT_NE(p.find("width=640"), std::string::npos) << p;
  // The results are the same as without --render.
  EXPECT_TRUE(fs::exists(dir_ / "run" / "episodes.jsonl"));
  EXPECT_TRUE(fs::exists(dir_ / "run" / run_folder::trajectory_file(1)));
  const auto too_many = quadplan("run " + kTiny + " --render 3 --out " + out("three"));
  EXPECT_EQ(too_many.status, 2) << too_many.out;
  EXPECT_NE(too_many.out.find("--render 3"), std::string::npos) << too_many.out;
  EXPECT_FALSE(fs::exists(dir_ / "three"));
}

TEST_F(RenderCliTest, MissingFfmpegIsAClearErrorAndLeavesNoRunFolder) {
  // No ffmpeg on this PATH: the shell that starts it reports 127.
  const std::string command = "PATH=/nonexistent " + std::string(QUADPLAN_BINARY) + " run " +
                              kTiny + " --quiet --render 1 --out " + out("run") + " 2>&1";
  const std::string text = output_of(command + "; echo \"status=$?\"");
  EXPECT_NE(text.find("ffmpeg not found"), std::string::npos) << text;
  EXPECT_NE(text.find("status=1"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
  // Nothing half-written beside it either.
  EXPECT_TRUE(fs::is_empty(dir_)) << text;
}

TEST_F(RenderCliTest, OverlayDrawsEveryEpisodeInItsOwnColour) {
  const fs::path run = tiny_run();
  const auto r = quadplan("render --from " + run.string() + " --overlay --out " + out("overlay"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "overlay" / "overlay.png"));
  // The scene behind it: both episodes, each its own colour, with its goal.
  const Scenario s = load_run_scenario(run);
  const std::vector<EpisodeResult> episodes = load_run_episodes(run);
  ASSERT_EQ(episodes.size(), 2u);
  const render::Scene scene = overlay_scene(s, episodes);
  ASSERT_EQ(scene.paths.size(), 2u);
  EXPECT_NE(scene.paths[0].color, scene.paths[1].color);
  EXPECT_EQ(scene.goals.size(), 2u);
  EXPECT_EQ(scene.paths[1].points.size(), episodes[1].trajectory.size());
  // A title that says what is drawn and whose spheres, then the legend.
  const auto labels = overlay_legend(s, episodes, 12);
  ASSERT_EQ(labels.size(), 3u);
  EXPECT_EQ(labels[0].text, "tiny: 2 episodes of hover; spheres of episode 0 at its start");
  EXPECT_EQ(labels[1].swatch_color, scene.paths[0].color);
  // Ten colours apart: no two alike, and no two saturated ones of nearly one hue (episodes 0 and
  // 7 were both saturated blues, 11 degrees apart, told apart by the legend only).
  std::vector<EpisodeResult> ten(10, episodes[0]);
  const render::Scene many = overlay_scene(s, ten);
  const auto hue = [](const Eigen::Vector3f& c) {  // degrees, HSV's
    const float hi = c.maxCoeff(), lo = c.minCoeff(), d = hi - lo;
    float h = hi == c[0] ? std::fmod((c[1] - c[2]) / d, 6.0f)
                         : (hi == c[1] ? (c[2] - c[0]) / d + 2 : (c[0] - c[1]) / d + 4);
    return std::fmod(60 * h + 360, 360.0f);
  };
  const auto saturated = [](const Eigen::Vector3f& c) {
    return c.maxCoeff() - c.minCoeff() >= 0.6f * c.maxCoeff();
  };
  for (int a = 0; a < 10; ++a) {
    for (int b = a + 1; b < 10; ++b) {
      const Eigen::Vector3f &x = many.paths[a].color, &y = many.paths[b].color;
      EXPECT_GT((x - y).norm(), 0.25f) << a << " " << b;
      if (saturated(x) && saturated(y)) {
        const float apart = std::abs(hue(x) - hue(y));
        EXPECT_GE(std::min(apart, 360 - apart), 15.0f) << a << " " << b;
      }
    }
  }
  // Simulated instead of read: the same still.
  ASSERT_EQ(quadplan("render " + kTiny + " --overlay --quiet --out " + out("sim")).status, 0);
  EXPECT_EQ(bytes_of(dir_ / "sim" / "overlay.png"), bytes_of(dir_ / "overlay" / "overlay.png"));
}

TEST(OverlaySceneTest, EachPathIsDrawnInItsOwnColour) {
  // Two straight episodes far apart, seen from the top: each path's middle has its colour.
  const Scenario s = load_scenario(kTiny);
  std::vector<EpisodeResult> episodes(2);
  for (int i = 0; i < 2; ++i) {
    EpisodeResult& e = episodes[i];
    e.index = i;
    const double y = i == 0 ? -4.0 : 4.0;
    for (int k = 0; k <= 10; ++k) {
      TrajectoryRow row;
      row.position = {-6.0 + 1.2 * k, y, 2.0};
      e.trajectory.push_back(row);
    }
    e.start = e.trajectory.front().position;
    e.goal = e.trajectory.back().position;
  }
  const render::Scene scene = overlay_scene(s, episodes);
  render::RenderParams params;
  params.camera.kind = render::CameraKind::kTop;
  params.path_radius = 0.15;
  render::SceneRenderer renderer(params);
  const render::Image image = renderer.render(scene);
  const render::Camera cam = renderer.camera(scene.bounds);
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector2d p =
        cam.project(episodes[i].trajectory[5].position, image.width, image.height);
    const std::uint8_t* px = image.at(static_cast<int>(p.x()), static_cast<int>(p.y()));
    const Eigen::Vector3f want = scene.paths[i].color * 255.0f;
    // Lit, so darker or lighter, but the same hue: the channel order matches the colour's.
    const int order_want =
        (want.x() > want.y()) + 2 * (want.y() > want.z()) + 4 * (want.x() > want.z());
    const int order_got = (px[0] > px[1]) + 2 * (px[1] > px[2]) + 4 * (px[0] > px[2]);
    EXPECT_EQ(order_got, order_want)
        << i << ": " << int(px[0]) << "," << int(px[1]) << "," << int(px[2]);
  }
}

// The labels: text where the header and the outcome go, more of it with --label full, and
// with --label none the frame as it was; the rest of the frame is the same in all three.
TEST_F(RenderCliTest, LabelsNameTheEpisodeAndNoneLeavesTheFrameBare) {
  const fs::path run = tiny_run();
  std::map<std::string, testing::PngInfo> still;
  for (const std::string mode : {"none", "minimal", "full"}) {
    const auto r = quadplan("render --from " + run.string() + " --episode 0 --quiet --label " +
                            mode + " --out " + out(mode));
    ASSERT_EQ(r.status, 0) << r.out;
    still[mode] = testing::read_png_info(dir_ / mode / "episode-0.png");
    ASSERT_TRUE(still[mode].ok) << mode;
  }
  const auto dark = [](const testing::PngInfo& png, int x0, int y0, int x1, int y1) {
    int n = 0;
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        const std::uint8_t* p = &png.rgba[(static_cast<std::size_t>(y) * png.width + x) * 4];
        n += p[0] + p[1] + p[2] < 3 * 90;
      }
    }
    return n;
  };
  const int h = still["none"].height;
  // Header (scenario and planner; episode and seed; the time), and the outcome at the bottom.
  EXPECT_GT(dark(still["minimal"], 5, 5, 400, 30), dark(still["none"], 5, 5, 400, 30) + 50);
  EXPECT_GT(dark(still["minimal"], 5, h - 30, 300, h - 3),
            dark(still["none"], 5, h - 30, 300, h - 3) + 30);
  // full adds the speed and the clearance to the time's line (the third).
  EXPECT_GT(dark(still["full"], 90, 44, 400, 70), dark(still["minimal"], 90, 44, 400, 70) + 30);
  // The right half of the frame is untouched by any of them.
  int changed = 0;
  for (std::size_t i = 0; i < still["none"].rgba.size(); i += 4) {
    const int x = static_cast<int>(i / 4) % still["none"].width;
    if (x < 420) continue;
    changed += still["none"].rgba[i] != still["full"].rgba[i] ||
               still["none"].rgba[i + 1] != still["minimal"].rgba[i + 1];
  }
  EXPECT_EQ(changed, 0);
  // --overlay's legend: one swatch per episode.
  const auto r =
      quadplan("render --from " + run.string() + " --overlay --quiet --out " + out("overlay"));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto overlay = testing::read_png_info(dir_ / "overlay" / "overlay.png");
  EXPECT_GT(dark(overlay, 5, 5, 250, 60), 50) << "the legend's text";
}

}  // namespace
}  // namespace quadplan
