// `quadplan plot`: the plots of a bench folder (success with its Wilson band, decision-time box
// plots, stills and index.html, into that folder) or the learning curve of a training folder or
// of learning-curve CSV files (scenarios/models/NAME.csv), drawn by gnuplot.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

namespace quadplan {

struct PlotArgs {
  std::vector<std::string> inputs;  // one bench or training folder, or learning-curve CSV files
  std::string out;  // for CSV files: the folder to write NAME.png/.svg into (new, or --force)
  bool force = false;
};

CLI::App* add_plot_command(CLI::App& app, PlotArgs& args);

// Throws InputError (exit 2) naming the file for a missing or malformed input.
int command_plot(const PlotArgs& args);

// The learning curve in `csv` (learning_curve.csv's columns) as `stem`.png and `stem`.svg:
// success rate and mean return against environment steps. Throws InputError for a malformed
// file, std::runtime_error when gnuplot fails.
void plot_learning_curve(const std::filesystem::path& csv, const std::filesystem::path& stem);

}  // namespace quadplan
