// `quadplan render`: draws episodes as PNG stills and videos, simulating them (SCENARIO) or
// re-reading what `quadplan run` recorded (--from RUN_DIR); `quadplan run --render N` uses the
// same drawing for its first N episodes.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "agents/scenario.hpp"
#include "render/scene.hpp"
#include "render/scene_renderer.hpp"
#include "tools/runs/runner.hpp"

namespace quadplan {

struct RenderArgs {
  std::string scenario;             // simulate this scenario's episode, or
  std::string from;                 // re-render this `quadplan run` folder
  int episode = 0;                  // which episode
  bool overlay = false;             // every episode in one still instead
  std::string out;                  // empty: out/<scenario name>-render
  int width = 640;                  // px
  int height = 480;                 // px
  std::string video = "none";       // mp4, gif or none
  double fps = 0.0;                 // frames/s of the video; 0: real time
  std::string camera = "fixed";     // fixed, orbit, chase, top or side
  int supersample = 2;              // 1 or 2: anti-aliasing, at 4x the drawing cost
  std::string frames = "decision";  // a frame per decision, or per physics step
  bool halo = false;                // the safety-distance halo round the vehicle
  std::string label = "minimal";    // text on the frames: none, minimal or full
  bool quiet = false;               // no progress bar
  bool force = false;               // replace a non-empty output folder that quadplan wrote
  std::vector<std::string> sets;
};

// How episodes are drawn and written.
struct EpisodeVideo {
  render::RenderParams params;
  std::string video = "mp4";    // mp4, gif or none (the PNG alone)
  double fps = 0.0;             // frames/s; 0: real time (decision or physics rate)
  bool physics_frames = false;  // a frame at every physics step instead of every decision
  bool halo = false;            // a translucent sphere of safety distance round the vehicle
  // Text on the frames: none; minimal (scenario, planner, episode and seed, the time, and the
  // outcome on the last frame); full (minimal, and the speed and clearance on every frame).
  std::string label = "minimal";
};

// The labels (EpisodeVideo::label's `mode`) of the frame at `decision` and `time_s` (s); the last
// frame shows the outcome too. `line_height` and `image_height` in px lay them out.
std::vector<render::Scene::Label> frame_labels(const Scenario& scenario, const EpisodeResult& e,
                                               int decision, double time_s, bool last,
                                               const std::string& mode, int line_height,
                                               int image_height);

// The scene at decision `k` of a recorded episode: obstacles where they were then, the path up to
// there, the vehicle at that decision.
render::Scene episode_scene(const Scenario& scenario, const EpisodeResult& episode, int k);

// Writes `dir`/episode-I.png (the last frame: the whole path) and, unless video is none, the
// video beside it. `progress` gets (frames done, frames in all). Throws std::runtime_error when
// ffmpeg fails, InputError when the recorded actions do not replay (physics frames).
void render_episode(const Scenario& scenario, const EpisodeResult& episode,
                    const std::filesystem::path& dir, const EpisodeVideo& how,
                    const std::function<void(int, int)>& progress = {});

// render_episode with the defaults (PNG and MP4) for the first `count` episodes, into `dir`,
// with a progress bar over all their frames when `show_progress`.
void render_run(const std::filesystem::path& dir, const Scenario& scenario,
                const std::vector<EpisodeResult>& episodes, int count, bool show_progress);

// Every episode in one still, one colour per path, each with its start and goal; the obstacles
// are those of the first episode at its start (the same in every episode of a layout with only
// static placed spheres, such as scenarios/fan.yaml).
render::Scene overlay_scene(const Scenario& scenario, const std::vector<EpisodeResult>& episodes);
// overlay_scene's title (the scenario, the planner, whose spheres are drawn) and legend: a colour
// swatch per episode with its outcome (the first 20, then a count of the rest), `line_height` px
// apart.
std::vector<render::Scene::Label> overlay_legend(const Scenario& scenario,
                                                 const std::vector<EpisodeResult>& episodes,
                                                 int line_height);

// Registers the `render` subcommand, filling `args` when parsed.
CLI::App* add_render_command(CLI::App& app, RenderArgs& args);

// Throws InputError for bad input before anything is simulated or written.
int command_render(const RenderArgs& args);

}  // namespace quadplan
