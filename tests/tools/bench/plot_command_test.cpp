// `quadplan plot` and `bench --plot` end to end: the plots are PNG and SVG files of the asked
// size with something drawn on them; bad folders exit 2 naming the file and write nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "tests/tools/image_check.hpp"
#include "tests/tools/run_quadplan.hpp"
#include "tools/plots/plot.hpp"

namespace {
namespace fs = std::filesystem;
using quadplan::testing::quadplan;
using quadplan::testing::read_png_info;
using quadplan::testing::text_of;

std::string data(const std::string& name) {
  return std::string(QUADPLAN_SOURCE_DIR) + "/tests/data/" + name;
}

class Plot : public quadplan::testing::TempDirTest {
 protected:
  // A plot of 900 x 600 px as PNG and SVG, with drawing on it.
  void expect_plot(const fs::path& dir, const std::string& name) {
    const auto png = read_png_info(dir / (name + ".png"));
    ASSERT_TRUE(png.ok) << dir / (name + ".png");
    EXPECT_EQ(png.width, 900);
    EXPECT_EQ(png.height, 600);
    EXPECT_GT(png.colours, 20) << name << ": a blank picture";
    EXPECT_GT(png.drawn, 0.01) << name << ": a blank picture";
    EXPECT_TRUE(quadplan::testing::is_svg(dir / (name + ".svg"), 900, 600));
  }
};

TEST_F(Plot, BenchPlotDrawsSuccessBarsDecisionBoxesStillsAndThePage) {
  const fs::path out = dir_ / "bench";
  const auto r =
      quadplan("bench " + data("tiny-bench.yaml") + " --quiet --plot --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  expect_plot(out, "success");
  expect_plot(out, "decision_time");
  for (const char* still : {"stills/hover/episode-0.png", "stills/greedy/episode-0.png"}) {
    const auto info = read_png_info(out / still);
    EXPECT_TRUE(info.ok) << still;
    EXPECT_EQ(info.width, 480) << still;
  }
  // The plots say what they draw: the x axis, what the whiskers and boxes are.
  EXPECT_NE(text_of(out / "success.svg").find("whiskers: Wilson 95% interval"), std::string::npos);
  EXPECT_NE(text_of(out / "decision_time.svg").find("box: quartiles"), std::string::npos);
  const std::string page = text_of(out / "index.html");
  EXPECT_NE(page.find("<img src=\"success.png\""), std::string::npos) << page;
  EXPECT_NE(page.find("stills/hover/episode-0.png"), std::string::npos) << page;
  // Decision times in a unit that separates hover's from the others', p99, steps, the machine.
  for (const char* part : {"<th>mean decision (us)</th><th>p99 decision (us)</th><th>mean "
                           "steps</th>",
                           "<p>Machine: "}) {
    EXPECT_NE(page.find(part), std::string::npos) << part;
  }
  // Still quadplan's folder: --force replaces it.
  EXPECT_EQ(quadplan("bench " + data("tiny-bench.yaml") + " --quiet --force --out " + out.string())
                .status,
            0);
  EXPECT_FALSE(fs::exists(out / "success.png"));  // a bench without --plot: the page alone
  EXPECT_TRUE(fs::exists(out / "index.html"));
}

TEST_F(Plot, PlotOfASweepAfterTheBenchKeepsTheFolderQuadplans) {
  const fs::path out = dir_ / "sweep";
  auto r = quadplan("bench " + data("tiny-bench.yaml") +
                    " --quiet --sweep task.max_steps=5,10,20 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  r = quadplan("plot " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("success.png"), std::string::npos) << r.out;
  expect_plot(out, "success");
  expect_plot(out, "decision_time");
  // One line and band per planner against the swept value: the legend names each.
  const std::string svg = text_of(out / "success.svg");
  for (const char* label : {"hover", "greedy", "uniform2"}) {
    EXPECT_NE(svg.find(std::string(">") + label + "<"), std::string::npos) << label;
  }
  EXPECT_NE(svg.find("3 episodes per planner and value"), std::string::npos);
  // No series hidden under another: tiny-bench's planners all fail (success 0 at every value),
  // and each line is still drawn apart (gnuplot's SVG: the legend's segment, then the data).
  std::set<std::string> lines;
  for (const char* label : {"hover", "greedy", "uniform2"}) {
    const auto group = svg.find(std::string("<title>") + label + "</title>");
    ASSERT_NE(group, std::string::npos) << label;
    const auto d = svg.find(" d='M", group);
    const auto data = svg.find(" M", d + 5);
    ASSERT_NE(data, std::string::npos) << label;
    lines.insert(svg.substr(data, svg.find('\'', data) - data));
  }
  EXPECT_EQ(lines.size(), 3u) << "two planners' lines coincide";
  EXPECT_NE(svg.find(">task.max_steps<"), std::string::npos);  // the x axis' label
  EXPECT_TRUE(fs::exists(out / "stills/task.max_steps=5/greedy/episode-0.png"));
  EXPECT_EQ(quadplan("bench " + data("tiny-bench.yaml") + " --quiet --force --out " + out.string())
                .status,
            0)
      << "the marker lists the plots";
}

TEST_F(Plot, LearningCurvesOfATrainingFolderAndOfCsvFiles) {
  const std::string curve =
      "env_steps,episodes,mean_return,success_rate,loss,exploration,extra\n"
      "1000,7,12.2,0,0.03,0.98,1000\n2000,14,10.6,0.1,0.004,0.96,2000\n"
      "3000,20,14.0,0.4,0.002,0.9,3000\n4000,31,18.5,0.7,,,\n";
  fs::create_directories(dir_ / "train");
  write("train/learning_curve.csv", curve);
  auto r = quadplan("plot " + (dir_ / "train").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto png = read_png_info(dir_ / "train/learning_curve.png");
  ASSERT_TRUE(png.ok);
  EXPECT_EQ(png.width, 800);
  EXPECT_EQ(png.height, 450);
  EXPECT_GT(png.drawn, 0.01);
  EXPECT_TRUE(quadplan::testing::is_svg(dir_ / "train/learning_curve.svg", 800, 450));
  // Steps in thousands with their decimals ("1k 2k 2k" was 1000, 1500, 2000 rounded).
  EXPECT_NE(text_of(dir_ / "train/learning_curve.svg").find("environment steps (thousands)"),
            std::string::npos);

  write("a.csv", curve);
  write("b.csv", curve);
  r = quadplan("plot " + (dir_ / "a.csv").string() + " " + (dir_ / "b.csv").string() + " --out " +
               (dir_ / "curves").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(read_png_info(dir_ / "curves/a.png").ok);
  EXPECT_TRUE(quadplan::testing::is_svg(dir_ / "curves/b.svg", 800, 450));
}

TEST_F(Plot, MissingOrMalformedFoldersExitTwoNamingTheFile) {
  const fs::path out = dir_ / "bench";
  ASSERT_EQ(quadplan("bench " + data("tiny-bench.yaml") + " --quiet --out " + out.string()).status,
            0);
  struct Case {
    std::string args, message;
  };
  fs::create_directories(dir_ / "empty");
  fs::create_directories(dir_ / "train");
  write("train/learning_curve.csv",
        "env_steps,episodes,mean_return,success_rate,loss,exploration,extra\n1000,7,x,0,,,\n");
  const Case cases[] = {
      {(dir_ / "nowhere").string(), "nowhere: no such file or folder"},
      {(dir_ / "empty").string(), "empty: neither a bench folder (no bench.json)"},
      {(dir_ / "train").string(), "learning_curve.csv:2: mean_return: not a number: 'x'"},
  };
  for (const Case& c : cases) {
    const auto r = quadplan("plot " + c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(dir_ / "train/learning_curve.png"));

  // Damaged bench folders: each message names the file, and no plot is written. (The copies
  // are no longer quadplan's folders as it wrote them, so the marker goes too.)
  const auto damaged = [&](const std::string& name, const std::string& file,
                           const std::string& text) {
    const fs::path copy = dir_ / name;
    fs::copy(out, copy, fs::copy_options::recursive);
    std::ofstream(copy / file) << text;
    return copy;
  };
  const std::pair<fs::path, std::string> broken[] = {
      {damaged("b1", "bench.json", "{\"scenario\": "), "bench.json: not a JSON object"},
      {damaged("b2", "greedy/episodes.jsonl", "{\"index\": 0}\n"),
       "greedy/episodes.jsonl:1: seed: missing"},
      {damaged("b3", "bench.json", "{\"scenario\": \"x\", \"seed\": 1, \"episodes\": 3}"),
       "bench.json: planners: missing"},
  };
  for (const auto& [dir, message] : broken) {
    const auto r = quadplan("plot " + dir.string());
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir / "success.png")) << dir;
  }
  // A folder that is no longer exactly as quadplan wrote it gets nothing added.
  write("bench/mine.txt", "x");
  const auto r = quadplan("plot " + out.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("exactly as quadplan wrote it"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "success.png"));
}

// Text reaches gnuplot as data: a line break in a title or label cannot end gnuplot's command
// and start another (before, `system "..."` on the next line ran as a command).
TEST_F(Plot, GnuplotRunsNoCommandFromText) {
  const std::string hostile = "x'\nsystem \"touch " + (dir_ / "PWNED").string() + "\"\n#";
  const std::string quoted = quadplan::gnuplot_quoted(hostile);
  EXPECT_EQ(quoted.find('\n'), std::string::npos) << quoted;
  EXPECT_EQ(quadplan::gnuplot_quoted("it's"), "'it''s'");
  quadplan::plot_png(dir_ / "p.png", "set title " + quoted + " noenhanced\nplot x\n");
  EXPECT_TRUE(read_png_info(dir_ / "p.png").ok);
  EXPECT_FALSE(fs::exists(dir_ / "PWNED"));
  // A folder name with a line break is no path in the script: gnuplot writes to its stdout.
  const fs::path odd = dir_ / "a\nset output 'stray.png'";
  fs::create_directories(odd);
  quadplan::plot_file(odd / "q.svg", "plot x\n");
  EXPECT_TRUE(quadplan::testing::is_svg(odd / "q.svg", 900, 600));
  EXPECT_FALSE(fs::exists(dir_ / "stray.png"));
  EXPECT_FALSE(fs::exists("stray.png"));
}

// An output path with a line break is refused before anything runs, as names are: nothing is
// written, inside or outside the working folder.
TEST_F(Plot, OutputPathsWithControlCharactersAreRefused) {
  for (const std::string& command :
       {"bench " + data("tiny-bench.yaml") + " --plot",
        "stress " + data("cone.yaml") + " --episodes 10", "run " + data("tiny.yaml")}) {
    const auto r = quadplan::testing::run_command(
        "cd " + dir_.string() + " && " + QUADPLAN_BINARY + " " + command +
        " --quiet --out 'b\nsystem \"touch PWNED\"\n#' 2>&1");  // real line breaks in '...'
    EXPECT_EQ(r.status, 2) << command << "\n" << r.out;
    EXPECT_NE(r.out.find("holds a control character"), std::string::npos) << r.out;
    EXPECT_TRUE(fs::is_empty(dir_)) << command;
  }
}

// bench.json is input: a tampered one whose text holds a control character is refused before
// anything reaches gnuplot, in every text field that reaches a plot, a page, a log or a database.
TEST_F(Plot, TamperedBenchTextIsRefusedAndRunsNothing) {
  const fs::path out = dir_ / "sweep";
  ASSERT_EQ(quadplan("bench " + data("tiny-bench.yaml") +
                     " --quiet --sweep task.max_steps=5,10 --out " + out.string())
                .status,
            0);
  const std::string bench = text_of(out / "bench.json");
  const std::string payload = "\\nsystem \\\"touch PWNED\\\"\\n#";  // JSON: \n, \"
  struct Case {
    std::string from, to, message;
  };
  const Case cases[] = {
      {"\"scenario\": \"tiny-bench\"", "\"scenario\": \"tiny-bench" + payload + "\"",
       "bench.json: scenario: holds a control character"},
      {"\"key\": \"task.max_steps\"", "\"key\": \"task.max_steps" + payload + "\"",
       "bench.json: sweep.key: holds a control character"},
      {"\"kind\": \"hover\"", "\"kind\": \"hover" + payload + "\"",
       "bench.json: sweep.results[0].planners[0].kind: holds a control character"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const auto at = bench.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from << "\n" << bench;
    const fs::path copy = dir_ / ("copy" + std::to_string(k++));
    fs::copy(out, copy, fs::copy_options::recursive);
    std::string tampered = bench;
    tampered.replace(at, c.from.size(), c.to);
    std::ofstream(copy / "bench.json") << tampered;
    const auto r = quadplan::testing::run_command("cd " + dir_.string() + " && " + QUADPLAN_BINARY +
                                                  " plot " + copy.string() + " 2>&1");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "PWNED")) << c.from;
    EXPECT_FALSE(fs::exists(copy / "success.png")) << c.from;
  }
}

}  // namespace
