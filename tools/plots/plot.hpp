// Plots drawn by gnuplot (Debian's gnuplot-nox), run as a child process as ffmpeg is for video.
#pragma once

#include <filesystem>
#include <string>

namespace quadplan {

// `text` as a gnuplot string literal (single quotes: nothing is expanded in it).
std::string gnuplot_quoted(const std::string& text);

// Runs the gnuplot `script` with its terminal set to a `width` x `height` PNG written to `png`
// (whole or not at all: drawn to a hidden sibling and renamed). The script may read files by
// absolute path. Throws std::runtime_error with gnuplot's message when it fails or is missing.
void plot_png(const std::filesystem::path& png, const std::string& script, int width = 900,
              int height = 600);

// plot_png, or an SVG of that size when `file` ends in .svg.
void plot_file(const std::filesystem::path& file, const std::string& script, int width = 900,
               int height = 600);

}  // namespace quadplan
