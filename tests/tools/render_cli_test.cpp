// `quadplan render` end to end: bad input exits 2 and writes nothing; a run writes the PNG.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/tools/run_quadplan.hpp"

namespace quadplan {
namespace {
namespace fs = std::filesystem;
using testing::quadplan;

const std::string kDefault = std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/default.yaml";

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("quadplan-" + name);
  fs::remove_all(dir);
  return dir;
}

TEST(RenderCliTest, BadPlannerExitsTwoAndWritesNothing) {
  const fs::path dir = fresh_dir("render-bad");
  const auto r =
      quadplan("render " + kDefault + " --out " + dir.string() + " --set planner.depth=-1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_FALSE(fs::exists(dir));
}

TEST(RenderCliTest, BadOptionsExitTwo) {
  EXPECT_EQ(quadplan("render " + kDefault + " --width 3").status, 2);
  EXPECT_EQ(quadplan("render " + kDefault + " --video avi").status, 2);
  EXPECT_EQ(quadplan("render " + kDefault + " --episode -1").status, 2);
}

TEST(RenderCliTest, WritesThePngOfTheEpisodeAtTheAskedSize) {
  const fs::path dir = fresh_dir("render-png");
  const auto r = quadplan("render " + kDefault + " --episode 2 --width 200 --height 100 --out " +
                          dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const fs::path png = dir / "episode-2.png";
  ASSERT_TRUE(fs::exists(png)) << r.out;
  // PNG signature, then the IHDR chunk: width and height, big-endian, at bytes 16 and 20.
  std::ifstream in(png, std::ios::binary);
  std::vector<unsigned char> head(24);
  in.read(reinterpret_cast<char*>(head.data()), head.size());
  EXPECT_EQ(head[1], 'P');
  EXPECT_EQ((head[16] << 24) | (head[17] << 16) | (head[18] << 8) | head[19], 200);
  EXPECT_EQ((head[20] << 24) | (head[21] << 16) | (head[22] << 8) | head[23], 100);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace quadplan
