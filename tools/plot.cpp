#include "tools/plot.hpp"

#include <sys/wait.h>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace quadplan {
namespace fs = std::filesystem;
namespace {

// `text` in single quotes for sh (which expands nothing inside them).
std::string shell_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out.append("'\\''");
    } else {
      out.push_back(c);
    }
  }
  out.push_back('\'');
  return out;
}

}  // namespace

std::string gnuplot_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out.push_back('\'');  // '' is a quote inside a gnuplot '...' string
    out.push_back(c);
  }
  out.push_back('\'');
  return out;
}

void plot_png(const fs::path& png, const std::string& script, int width, int height) {
  plot_file(png, script, width, height);
}

void plot_file(const fs::path& png, const std::string& script, int width, int height) {
  // Hidden siblings; appended piece by piece (GCC 12 warns falsely on "." + std::string).
  std::string hidden = ".";
  hidden += png.filename().string();
  const fs::path temp = png.parent_path() / (hidden + ".tmp");
  const fs::path log = png.parent_path() / (hidden + ".log");
  std::ostringstream full;
  if (png.extension() == ".svg") {
    // A fixed size (not `dynamic`): pages and tests know it; white, as the PNGs are.
    full << "set terminal svg size " << width << "," << height
         << " font 'sans,10' background '#ffffff'\n";
  } else {
    full << "set terminal pngcairo size " << width << "," << height << " font 'sans,10'\n";
  }
  full << "set output " << gnuplot_quoted(temp.string()) << "\n" << script << "\nset output\n";
  signal(SIGPIPE, SIG_IGN);  // a dead gnuplot must give an error from fwrite, not kill us
  const std::string command = "gnuplot 2>" + shell_quoted(log.string());
  FILE* pipe = popen(command.c_str(), "w");
  if (pipe == nullptr) throw std::runtime_error("cannot start gnuplot for " + png.string());
  const std::string text = full.str();
  const bool written = std::fwrite(text.data(), 1, text.size(), pipe) == text.size();
  const int status = pclose(pipe);
  std::string detail;
  {
    std::ifstream in(log);
    std::getline(in, detail, '\0');
  }
  std::error_code ignored;
  fs::remove(log, ignored);
  const bool ok = written && status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0 &&
                  detail.find("rror") == std::string::npos && fs::exists(temp, ignored);
  if (!ok) {
    fs::remove(temp, ignored);
    const bool missing = status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 127;
    throw std::runtime_error(
        (missing ? std::string("gnuplot not found (install gnuplot-nox)") : "gnuplot failed") +
        " for " + png.string() + (detail.empty() ? "" : ": " + detail));
  }
  fs::rename(temp, png);
}

}  // namespace quadplan
