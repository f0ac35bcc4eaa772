// The bench's index.html: relative links to files that exist, no script, nothing from the network,
// and a real browser (headless Chromium) that shows its plots.
// std::regex at -O1 with ASan: GCC 12 warns inside libstdc++, a known false positive (PR105616).
#if defined(__SANITIZE_ADDRESS__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>

#include "tests/tools/image_check.hpp"
#include "tests/tools/run_quadplan.hpp"

namespace {
namespace fs = std::filesystem;
using quadplan::testing::quadplan;
using quadplan::testing::read_png_info;
using quadplan::testing::run_command;
using quadplan::testing::text_of;

std::string data(const std::string& name) {
  return std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/" + name;
}

// %XX back to bytes.
std::string url_decoded(const std::string& url) {
  std::string out;
  for (std::size_t i = 0; i < url.size(); ++i) {
    if (url[i] == '%' && i + 2 < url.size()) {
      out.push_back(static_cast<char>(std::stoi(url.substr(i + 1, 2), nullptr, 16)));
      i += 2;
    } else {
      out.push_back(url[i]);
    }
  }
  return out;
}

class BenchPage : public quadplan::testing::TempDirTest {};

TEST_F(BenchPage, LinksOnlyToFilesInTheFolderAndRunsNoScript) {
  const fs::path out = dir_ / "sweep";
  const auto r =
      quadplan("bench " + data("tiny-bench.yaml") +
               " --quiet --plot --episodes 2 --sweep 'world.obstacles.speed=[0.2,0.5],1' --out " +
               out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string page = text_of(out / "index.html");
  EXPECT_EQ(page.find("<script"), std::string::npos);
  EXPECT_EQ(page.find("http"), std::string::npos) << "nothing from the network";
  const std::regex link("(src|href)=\"([^\"]*)\"");
  int links = 0, images = 0;
  for (auto it = std::sregex_iterator(page.begin(), page.end(), link); it != std::sregex_iterator();
       ++it) {
    const std::string target = url_decoded((*it)[2]);
    EXPECT_FALSE(fs::path(target).is_absolute()) << target;
    EXPECT_TRUE(fs::exists(out / target)) << target;
    ++links;
    images += (*it)[1] == "src";
  }
  EXPECT_GE(images, 2 + 2 * 3) << "two plots and a still per planner and value";
  EXPECT_GT(links, images);
  EXPECT_NE(page.find("world.obstacles.speed=[0.2,0.5]"), std::string::npos);
}

TEST_F(BenchPage, ChromiumShowsThePlots) {
  const fs::path out = dir_ / "bench";
  auto r = quadplan("bench " + data("tiny-bench.yaml") + " --quiet --plot --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const fs::path shot = dir_ / "shot.png";
  // Its own profile folder; as root it needs --no-sandbox. The page is 1000 px wide so that
  // the plots (900 px) show unscaled.
  const std::string browser = "chromium --headless --no-sandbox --disable-gpu --user-data-dir=" +
                              (dir_ / "profile").string() + " --screenshot=" + shot.string() +
                              " --window-size=1000,2600 --hide-scrollbars file://" +
                              (out / "index.html").string() + " 2>&1";
  // tools/install-deps installs chromium, so a missing or broken one is a failure, never a skip.
  // The timeout only turns a hung browser into a failure.
  r = run_command("timeout 300 " + browser);
  ASSERT_TRUE(fs::exists(shot)) << "chromium wrote no screenshot (exit " << r.status
                                << "; tools/install-deps installs it): " << r.out.substr(0, 300);
  const auto png = read_png_info(shot);
  ASSERT_TRUE(png.ok);
  EXPECT_EQ(png.width, 1000);
  EXPECT_EQ(png.height, 2600);
  // Loaded plots show their frames, lines of dark pixels far longer than any text or table
  // border (#bbb); loaded stills show their sky's blue-white, used nowhere else on the page.
  int longest = 0, sky = 0;
  for (int y = 0; y < png.height; ++y) {
    int run = 0;
    for (int x = 0; x < png.width; ++x) {
      const std::uint8_t* p = &png.rgba[(static_cast<std::size_t>(y) * png.width + x) * 4];
      run = p[0] + p[1] + p[2] < 3 * 100 ? run + 1 : 0;
      longest = std::max(longest, run);
      sky += std::abs(p[0] - 245) <= 4 && std::abs(p[1] - 247) <= 4 && p[2] >= 251;
    }
  }
  EXPECT_GE(longest, 600) << "the plots did not load: " << shot;
  EXPECT_GT(sky, 20000) << "the stills did not load: " << shot;
}

}  // namespace
