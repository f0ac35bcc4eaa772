// Encodes short videos through the ffmpeg command and checks them with ffprobe.
#include "render/video_writer.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "render/scene_renderer.hpp"
#include "tests/tools/run_quadplan.hpp"

namespace quadplan::render {
namespace {
namespace fs = std::filesystem;

std::string output_of(const std::string& command) {
  return quadplan::testing::run_command(command).out;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("quadplan-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Scene moving_scene(int k) {
  Scene s;
  s.obstacle_centers = {{2.0, 0.5 * k - 2.0, 3.0}};
  s.obstacle_radii = {1.0};
  s.goals = {{6.0, 6.0, 3.0}};
  s.paths.emplace_back();
  for (int i = 0; i <= k; ++i) s.paths[0].points.push_back({-6.0 + i, -6.0 + i, 2.0});
  s.vehicle_position = s.paths[0].points.back();
  return s;
}

TEST(VideoWriterTest, TenFrameMp4HasFrameCountSizeAndCodec) {
  const fs::path dir = fresh_dir("video-mp4");
  const fs::path path = dir / "clip.mp4";
  RenderParams params;
  params.width = 160;
  params.height = 120;
  SceneRenderer renderer(params);
  VideoWriter writer(path, VideoFormat::kMp4, params.width, params.height, 10.0);
  for (int k = 0; k < 10; ++k) writer.add_frame(renderer.render(moving_scene(k)));
  writer.finish();
  ASSERT_TRUE(fs::exists(path));
  const std::string probe = output_of(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=codec_name,width,height,pix_fmt,nb_read_frames -of default=nw=1 '" +
      path.string() + "'");
  EXPECT_NE(probe.find("codec_name=h264"), std::string::npos) << probe;
  EXPECT_NE(probe.find("width=160"), std::string::npos) << probe;
  EXPECT_NE(probe.find("height=120"), std::string::npos) << probe;
  EXPECT_NE(probe.find("pix_fmt=yuv420p"), std::string::npos) << probe;
  EXPECT_NE(probe.find("nb_read_frames=10"), std::string::npos) << probe;
  // Only the video is left: no temporary file or log.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

TEST(VideoWriterTest, FailedFfmpegIsAClearErrorAndLeavesNoFile) {
  const fs::path dir = fresh_dir("video-bad");
  const fs::path path = dir / "clip.mp4";
  Image frame{32, 32, std::vector<std::uint8_t>(32 * 32 * 3, 128)};
  try {
    // A negative frame rate: ffmpeg refuses it.
    VideoWriter writer(path, VideoFormat::kMp4, 32, 32, -1.0);
    for (int k = 0; k < 5; ++k) writer.add_frame(frame);
    writer.finish();
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ffmpeg"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST(VideoWriterTest, MissingFfmpegIsSaidPlainlyAndLeavesNoFile) {
  const fs::path dir = fresh_dir("video-missing");
  const fs::path path = dir / "clip.mp4";
  const std::string saved_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  setenv("PATH", "/nonexistent", 1);
  std::string error;
  try {
    // More frames than the writer queues: whichever call notices first says it.
    VideoWriter writer(path, VideoFormat::kMp4, 32, 32, 10.0);
    for (int k = 0; k < 10; ++k) writer.add_frame(Image{32, 32, std::vector<std::uint8_t>(3072)});
    writer.finish();
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  setenv("PATH", saved_path.c_str(), 1);
  EXPECT_NE(error.find("ffmpeg not found"), std::string::npos) << error;
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST(VideoWriterTest, CopiedAndMovedFramesGiveTheSameVideo) {
  const fs::path dir = fresh_dir("video-copy");
  std::vector<Image> frames;
  for (int k = 0; k < 8; ++k) {
    frames.push_back(
        Image{32, 32, std::vector<std::uint8_t>(3072, static_cast<std::uint8_t>(30 * k))});
  }
  VideoWriter copied(dir / "copied.mp4", VideoFormat::kMp4, 32, 32, 10.0);
  for (const Image& f : frames) copied.add_frame(f);
  copied.finish();
  VideoWriter moved(dir / "moved.mp4", VideoFormat::kMp4, 32, 32, 10.0);
  for (Image& f : frames) moved.add_frame(std::move(f));
  moved.finish();
  const auto hash = [](const fs::path& p) {
    return output_of("ffmpeg -v error -i '" + p.string() + "' -f framemd5 -");
  };
  EXPECT_FALSE(hash(dir / "copied.mp4").empty());
  EXPECT_EQ(hash(dir / "copied.mp4"), hash(dir / "moved.mp4"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace quadplan::render
