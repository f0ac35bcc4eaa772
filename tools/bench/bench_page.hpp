// A bench folder's index.html: its tables, its plots and its stills on one page that a browser
// opens from the disk (relative links only, no scripts, nothing fetched from the network).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "tools/bench/bench_report.hpp"

namespace quadplan {

inline constexpr char kBenchPage[] = "index.html";
inline constexpr char kStillsFolder[] = "stills";

// One rendered still on the page.
struct BenchStill {
  std::string point_folder;  // the swept value's folder, "" without a sweep
  std::string label;         // the planner
  int episode = 0;
  std::string outcome;
  std::string file;  // relative to the bench folder
};

// Renders, for each planner at each swept value, episode 0 and the first failed episode (if
// any) into stills/<folder>/<label>/episode-I.png. Returns what it drew. Throws
// std::runtime_error when drawing fails, InputError for a bad run folder.
std::vector<BenchStill> render_bench_stills(const BenchData& bench);

// The page's HTML: the tables, the plots that exist in the folder, the stills.
std::string bench_page_html(const BenchData& bench, const std::vector<BenchStill>& stills);

// HTML-escaped text (& < > " ').
std::string html_escaped(const std::string& text);

// Reads the bench in `dir` and (re)writes its plots (when `plots`: write_bench_plots and
// render_bench_stills) and index.html, each file whole. Returns the files written, relative to
// `dir`. Throws InputError for a bad bench folder, std::runtime_error when a tool fails.
// `seconds`, when given, gets the time spent on the plots and on the stills.
struct BenchReportTimes {
  double plots_s = 0.0, stills_s = 0.0;
};
std::vector<std::string> write_bench_report(const std::filesystem::path& dir, bool plots,
                                            BenchReportTimes* seconds = nullptr);

}  // namespace quadplan
