// `quadplan render`: simulates one episode and draws it, as a PNG and optionally a video.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "agents/scenario.hpp"
#include "render/scene.hpp"
#include "tools/runner.hpp"

namespace quadplan {

struct RenderArgs {
  std::string scenario;
  int episode = 0;
  std::string out;             // empty: out/<scenario name>-render
  int width = 640;             // px
  int height = 480;            // px
  std::string video = "none";  // mp4, gif or none
  double fps = 0.0;            // frames/s of the video; 0: the scenario's decision rate
  std::vector<std::string> sets;
};

// The scene at decision `k` of a recorded episode: obstacles where they were then, the path up to
// there, the vehicle at that decision.
render::Scene episode_scene(const Scenario& scenario, const EpisodeResult& episode, int k);

// Registers the `render` subcommand, filling `args` when parsed.
CLI::App* add_render_command(CLI::App& app, RenderArgs& args);

// Throws InputError for bad input before anything is simulated or written.
int command_render(const RenderArgs& args);

}  // namespace quadplan
