#include "tools/bench/bench_page.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>

#include "render/png_writer.hpp"
#include "render/scene_renderer.hpp"
#include "tools/frames/render_command.hpp"
#include "tools/runs/outputs.hpp"
#include "tools/runs/result_table.hpp"
#include "tools/runs/run_folder.hpp"

namespace quadplan {
namespace fs = std::filesystem;
namespace {

// A relative link: each path component percent-encoded where a URL would misread it
// (a swept folder is "key.path=value", which may hold spaces, brackets or '#').
std::string url_of(const std::string& relative) {
  std::string out;
  for (const unsigned char c : relative) {
    if (std::isalnum(c) || c == '/' || c == '.' || c == '-' || c == '_' || c == '=' || c == ',') {
      out.push_back(static_cast<char>(c));
    } else {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      out += hex;
    }
  }
  return out;
}

// Decision times span 1e-7 s (hover) to seconds: microseconds to 3 significant digits separate
// them all, where a fixed number of decimals of milliseconds showed 0.000 for several.
std::string microseconds(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", seconds * 1e6);
  return text;
}

std::string planner_table_html(const BenchPointData& point) {
  std::ostringstream t;
  t << "<table>\n<tr><th>label</th><th>kind</th><th>episodes</th><th>success</th><th>95% CI</th>"
       "<th>collisions</th><th>out of bounds</th><th>time limits</th><th>planner errors</th>"
       "<th>mean decision (us)</th><th>p99 decision (us)</th><th>mean steps</th>"
       "<th>mean path length (m)</th><th>wall (s)</th></tr>\n";
  for (const BenchPlanner& p : point.planners) {
    int collisions = 0, out_of_bounds = 0, time_limits = 0, planner_errors = 0;
    double path = 0.0, steps = 0.0;
    for (const EpisodeRecord& r : p.runs) {
      collisions += r.outcome == "collision";
      out_of_bounds += r.outcome == "out_of_bounds";
      time_limits += r.outcome == "time_limit";
      planner_errors += r.outcome == "planner_error";
      path += r.path_length;
      steps += r.steps;
    }
    const double runs = std::max<double>(1.0, static_cast<double>(p.runs.size()));
    t << "<tr><td><a href=\"" << url_of(fs::path(point.folder) / p.label / "") << "\">"
      << html_escaped(p.label) << "</a></td><td>" << html_escaped(p.kind) << "</td><td>"
      << p.episodes << "</td><td>" << fixed(p.success_fraction, 3) << "</td><td>"
      << fixed(p.ci_low, 3) << "-" << fixed(p.ci_high, 3) << "</td><td>" << collisions
      << "</td><td>" << out_of_bounds << "</td><td>" << time_limits << "</td><td>" << planner_errors
      << "</td><td>" << microseconds(p.mean_decision_time) << "</td><td>"
      << microseconds(p.p99_decision_time) << "</td><td>" << fixed(steps / runs, 1) << "</td><td>"
      << fixed(path / runs, 2) << "</td><td>" << fixed(p.wall_time, 2) << "</td></tr>\n";
  }
  t << "</table>\n";
  return t.str();
}

std::string plot_html(const BenchData& bench, const char* name, const std::string& caption) {
  std::error_code ec;
  const std::string png = std::string(name) + ".png", svg = std::string(name) + ".svg";
  if (!fs::is_regular_file(bench.dir / png, ec)) return "";
  std::string html = "<figure><img src=\"" + png + "\" alt=\"" + html_escaped(caption) +
                     "\" width=\"900\" height=\"600\"><figcaption>" + html_escaped(caption);
  if (fs::is_regular_file(bench.dir / svg, ec)) html += " (<a href=\"" + svg + "\">SVG</a>)";
  return html + "</figcaption></figure>\n";
}

}  // namespace

std::string html_escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out.push_back(c);
    }
  }
  return out;
}

std::vector<BenchStill> render_bench_stills(const BenchData& bench) {
  std::vector<BenchStill> stills;
  render::RenderParams params;
  params.width = 480;  // px: a thumbnail-sized still, cheap to draw
  params.height = 360;
  // One renderer (an OSMesa context and the font's atlas) for every still: making one per still
  // cost more than the drawing.
  render::SceneRenderer renderer(params);
  const int line = renderer.text().line_height();
  for (const BenchPointData& point : bench.points) {
    for (const BenchPlanner& p : point.planners) {
      std::vector<int> wanted = {p.runs.front().index};
      for (const EpisodeRecord& r : p.runs) {
        if (!r.success()) {
          if (r.index != wanted.front()) wanted.push_back(r.index);
          break;
        }
      }
      // Only episodes that kept their files (--trajectories failures or none keeps fewer).
      std::error_code ec;
      wanted.erase(
          std::remove_if(
              wanted.begin(), wanted.end(),
              [&](int i) { return !fs::exists(p.run_dir / run_folder::trajectory_file(i), ec); }),
          wanted.end());
      if (wanted.empty()) continue;
      const Scenario scenario = load_run_scenario(p.run_dir);
      const std::vector<EpisodeResult> episodes = load_run_episodes(p.run_dir, wanted);
      const fs::path relative = fs::path(kStillsFolder) / point.folder / p.label;
      fs::create_directories(bench.dir / relative);
      for (const EpisodeResult& e : episodes) {
        // The last frame, as render_episode's still: the whole path.
        const int last = static_cast<int>(e.trajectory.size()) - 1;
        render::Scene scene = episode_scene(scenario, e, last);
        scene.labels = frame_labels(scenario, e, last, e.trajectory[last].time, true, "minimal",
                                    line, params.height);
        const render::CameraTarget target{1.0, e.trajectory[last].position,
                                          e.trajectory[last].velocity};
        char name[32];
        std::snprintf(name, sizeof name, "episode-%d.png", e.index);
        render::write_png(bench.dir / relative / name, renderer.render(scene, target));
        stills.push_back(
            {point.folder, p.label, e.index, outcome_name(e.outcome), (relative / name).string()});
      }
    }
  }
  return stills;
}

std::string bench_page_html(const BenchData& bench, const std::vector<BenchStill>& stills) {
  std::ostringstream h;
  const std::string title = "quadplan bench: " + bench.scenario +
                            (bench.sweep_key.empty() ? "" : ", sweeping " + bench.sweep_key);
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
    << html_escaped(title) << "</title>\n<style>\n"
    << "body { font-family: sans-serif; margin: 1em 2em; }\n"
    << "table { border-collapse: collapse; margin: 0.5em 0 1.5em; }\n"
    << "th, td { border: 1px solid #bbb; padding: 0.2em 0.6em; text-align: right; "
       "white-space: nowrap; }\n"
    << "th { background: #eee; } td:first-child, td:nth-child(2) { text-align: left; }\n"
    << "figure { display: inline-block; margin: 0.5em; vertical-align: top; }\n"
    << "img { max-width: 100%; height: auto; border: 1px solid #ddd; }\n"
    << "</style>\n</head>\n<body>\n<h1>" << html_escaped(title) << "</h1>\n<p>" << bench.episodes
    << " episodes per planner from " << html_escaped(bench.scenario_file) << ", seed " << bench.seed
    << ": every planner flies the same episodes. "
    << "Files: <a href=\"table.md\">table.md</a>, <a href=\"bench.json\">bench.json</a>.</p>\n";
  const std::string plots =
      plot_html(bench, kSuccessPlot,
                bench.sweep_key.empty()
                    ? "Success fraction with its Wilson 95% interval"
                    : "Success fraction against " + bench.sweep_key + " with Wilson 95% bands") +
      plot_html(bench, kDecisionTimePlot, "Mean decision time per episode (log scale)");
  h << plots;
  for (const BenchPointData& point : bench.points) {
    if (!point.folder.empty()) h << "<h2>" << html_escaped(point.folder) << "</h2>\n";
    h << planner_table_html(point);
  }
  if (!stills.empty()) {
    h << "<h2>Stills</h2>\n<p>Episode 0 of each planner, and its first failure if it has "
         "one.</p>\n";
    for (const BenchStill& s : stills) {
      const std::string caption = (s.point_folder.empty() ? "" : s.point_folder + ", ") + s.label +
                                  ", episode " + std::to_string(s.episode) + ": " + s.outcome;
      h << "<figure><img src=\"" << url_of(s.file) << "\" alt=\"" << html_escaped(caption)
        << "\" width=\"480\" height=\"360\"><figcaption>" << html_escaped(caption)
        << "</figcaption></figure>\n";
    }
  }
  const auto text_of = [&](const char* key) {
    const auto found = bench.record.find(key);
    return found != bench.record.end() && found->is_string() ? found->get<std::string>() : "";
  };
  const auto cores = bench.record.find("cores");
  std::string machine = text_of("cpu");
  if (cores != bench.record.end() && cores->is_number_integer()) {
    machine += ", " + std::to_string(cores->get<long long>()) + " cores";
  }
  if (!text_of("hostname").empty()) machine += " (" + text_of("hostname") + ")";
  if (!machine.empty()) h << "<p>Machine: " << html_escaped(machine) << "</p>\n";
  const std::string command = text_of("command");
  if (!command.empty()) h << "<p>Command: <code>" << html_escaped(command) << "</code></p>\n";
  h << "</body>\n</html>\n";
  return h.str();
}

std::vector<std::string> write_bench_report(const fs::path& dir, bool plots,
                                            BenchReportTimes* seconds) {
  using Clock = std::chrono::steady_clock;
  const auto since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  const BenchData bench = read_bench(dir);
  std::vector<std::string> written;
  std::vector<BenchStill> stills;
  if (plots) {
    auto begin = Clock::now();
    written = write_bench_plots(bench);
    if (seconds) seconds->plots_s = since(begin);
    begin = Clock::now();
    std::error_code ec;
    fs::remove_all(bench.dir / kStillsFolder, ec);  // quadplan's own: redrawn whole
    stills = render_bench_stills(bench);
    if (seconds) seconds->stills_s = since(begin);
    written.push_back(kStillsFolder);
  }
  // Whole or not at all: a hidden sibling renamed over the old page.
  const fs::path temp = bench.dir / ".index.html.tmp";
  std::error_code ec;
  fs::remove(temp, ec);  // a killed run's
  write_file(temp, bench_page_html(bench, stills));
  fs::rename(temp, bench.dir / kBenchPage);
  written.push_back(kBenchPage);
  return written;
}

}  // namespace quadplan
