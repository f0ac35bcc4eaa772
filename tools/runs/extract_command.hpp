// `quadplan extract RUN_DIR --episode I [--out FILE]`: one episode of a run as a standalone
// scenario file (agents/episode_scenario.hpp).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace quadplan {

struct ExtractArgs {
  std::string run_dir;
  int episode = 0;
  std::string out;  // empty: standard output
};

CLI::App* add_extract_command(CLI::App& app, ExtractArgs& args);
// Throws InputError for a bad folder, index or output path.
int command_extract(const ExtractArgs& args);

}  // namespace quadplan
