#include "tools/bench/plot_command.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "agents/config_node.hpp"
#include "tools/bench/bench_page.hpp"
#include "tools/bench/bench_report.hpp"
#include "tools/plots/plot.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/run_folder_input.hpp"
#include "tools/runs/signal_cleanup.hpp"

namespace quadplan {
namespace fs = std::filesystem;
namespace {

constexpr char kCurveFile[] = "learning_curve.csv";
// The two curves quadplan train writes: reinforcement learning's (dqn, ppo) and distil's.
struct CurveKind {
  const char* header;
  const char* x_label;
  const char* success_label;
  const char* return_label;
};
constexpr CurveKind kCurveKinds[] = {
    {"env_steps,episodes,mean_return,success_rate,loss,exploration,extra",
     "environment steps (thousands)", "success rate (last 50 training episodes)",
     "mean return (last 50 training episodes)"},
    {"expert_labels,episodes,validation_return,validation_success,loss,expert_share,agreement",
     "expert labels seen (thousands)", "success rate (held-out validation episodes)",
     "mean return (validation episodes)"},
};
constexpr std::uintmax_t kMaxCurveBytes = 64u << 20;

// The curve's rows, checked: 7 numbers each (loss, exploration and extra may be empty), steps
// increasing, success in [0, 1]. Returned as gnuplot data lines.
struct CheckedCurve {
  std::string data;
  const CurveKind* kind = nullptr;
};
CheckedCurve checked_curve(const fs::path& csv) {
  std::error_code ec;
  if (!fs::is_regular_file(csv, ec))
    bad_input(csv, 0, "missing (a quadplan train folder holds one)");
  if (fs::file_size(csv, ec) > kMaxCurveBytes) bad_input(csv, 0, "larger than 64 MiB");
  std::ifstream in(csv);
  std::string line;
  CheckedCurve curve;
  if (std::getline(in, line)) {
    for (const CurveKind& kind : kCurveKinds) {
      if (line == kind.header) curve.kind = &kind;
    }
  }
  if (!curve.kind) {
    bad_input(csv, 1,
              std::string("expected the header ") + kCurveKinds[0].header + " (or distil's " +
                  kCurveKinds[1].header + ")");
  }
  std::vector<std::string> names;
  for (std::stringstream header(line); std::getline(header, line, ',');) names.push_back(line);
  std::ostringstream data;
  data.precision(10);
  double last_steps = -1;
  int rows = 0;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::stringstream cells(line);
    std::string cell;
    double values[7] = {};
    int column = 0;
    for (; std::getline(cells, cell, ','); ++column) {
      if (column >= 7) bad_input(csv, number, "more than 7 columns");
      if (cell.empty() && column >= 4) continue;
      char* end = nullptr;
      values[column] = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || !std::isfinite(values[column])) {
        bad_input(csv, number, names[column] + ": not a number: '" + cell + "'");
      }
    }
    if (column < 4) bad_input(csv, number, "fewer than 4 columns");
    if (values[0] <= last_steps) bad_input(csv, number, names[0] + ": not increasing");
    if (values[3] < 0 || values[3] > 1) bad_input(csv, number, names[3] + ": not in [0, 1]");
    last_steps = values[0];
    data << values[0] << ' ' << values[2] << ' ' << values[3] << '\n';
    ++rows;
  }
  if (rows == 0) bad_input(csv, 0, "no rows");
  curve.data = data.str();
  return curve;
}

void plot_into(const fs::path& csv, const fs::path& stem, const std::string& title) {
  const CheckedCurve curve = checked_curve(csv);
  const std::string& data = curve.data;
  std::ostringstream s;
  s << "set title " << gnuplot_quoted(title) << " noenhanced\n"
    << "set xlabel '" << curve.kind->x_label << "'\n"
    << "set ylabel '" << curve.kind->success_label
    << "'\n"
    // From 0, so that a flat return reads flat (autoscaled, 3.60 to 3.68 looked like a peak).
    << "set y2label '" << curve.kind->return_label << "'\nset yrange [0:1.05]\n"
    << "set y2range [0:*]\nset ytics nomirror\nset y2tics\n"
    << "set grid\nset key bottom right\nset format x '%g'\n"
    << "$c << EOD\n"
    << data << "EOD\n"
    << "plot $c using ($1/1000):3 with lines lw 2 title 'success rate', "
       "$c using ($1/1000):2 axes x1y2 with lines lw 1.5 dt 2 title 'mean return'\n";
  for (const char* extension : {".png", ".svg"}) {
    fs::path file = stem;
    file += extension;
    plot_file(file, s.str(), 800, 450);
  }
}

int plot_bench(const fs::path& dir) {
  const auto begin = std::chrono::steady_clock::now();
  if (!written_by_quadplan(dir)) {
    throw InputError(display_path(dir) +
                     ": quadplan plot adds its files only to a bench folder exactly as quadplan "
                     "wrote it (its .quadplan-output lists something else)");
  }
  // Recorded as quadplan's even when a full disk stops it half-way: bench --force replaces it.
  FolderAdditions added(dir);
  BenchReportTimes times;
  const std::vector<std::string> written = write_bench_report(dir, true, &times);
  added.commit();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  std::cout << "wrote";
  for (const std::string& name : written) std::cout << ' ' << name;
  std::printf(" in %s/ (%.2f s: plots %.2f s, stills %.2f s)\n", display_path(dir).c_str(), wall,
              times.plots_s, times.stills_s);
  return 0;
}

int plot_training(const fs::path& dir) {
  const fs::path csv = dir / kCurveFile;
  checked_curve(csv);  // bad input first, before a file is written
  const fs::path stem = dir / "learning_curve";
  RemovedOnSignal png(fs::path(stem).concat(".png")), svg(fs::path(stem).concat(".svg"));
  plot_into(csv, stem, "Learning curve: " + dir.filename().string());
  std::cout << "wrote learning_curve.png learning_curve.svg in " << display_path(dir) << "/\n";
  return 0;
}

}  // namespace

void plot_learning_curve(const fs::path& csv, const fs::path& stem) {
  plot_into(csv, stem, "Learning curve: " + csv.stem().string());
}

CLI::App* add_plot_command(CLI::App& app, PlotArgs& args) {
  CLI::App* plot = app.add_subcommand(
      "plot",
      "plot a bench folder (into it, with index.html), a training folder's learning "
      "curve, or learning-curve CSV files (gnuplot)");
  plot->add_option("inputs", args.inputs,
                   "BENCH_DIR, TRAIN_DIR, or learning-curve CSV files (with --out)")
      ->required();
  plot->add_option("--out", args.out, "for CSV files: the folder for NAME.png and NAME.svg");
  plot->add_flag("--force", args.force, "replace --out if quadplan wrote it");
  return plot;
}

int command_plot(const PlotArgs& args) {
  std::error_code ec;
  const fs::path first = args.inputs.front();
  if (fs::is_directory(first, ec)) {
    if (args.inputs.size() > 1) throw InputError("quadplan plot: one folder at a time");
    if (!args.out.empty())
      throw InputError("--out: only for CSV files; a folder is plotted into itself");
    if (is_bench_folder(first)) return plot_bench(first);
    if (fs::exists(first / kCurveFile, ec)) return plot_training(first);
    throw InputError(first.string() +
                     ": neither a bench folder (no bench.json) nor a training folder (no " +
                     kCurveFile + ")");
  }
  if (args.out.empty()) {
    throw InputError(first.string() + (fs::exists(first, ec) ? ": a CSV file needs --out DIR"
                                                             : ": no such file or folder"));
  }
  for (const std::string& input : args.inputs) checked_curve(input);  // all checked first
  OutputFolder out(args.out, args.force);
  for (const std::string& input : args.inputs) {
    plot_learning_curve(input, out.staging() / fs::path(input).stem());
  }
  out.commit();
  std::cout << "wrote " << args.inputs.size() << " learning curves (PNG, SVG) in "
            << display_path(out.path()) << "/\n";
  return 0;
}

}  // namespace quadplan
