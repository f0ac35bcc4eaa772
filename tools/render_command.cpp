#include "tools/render_command.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "agents/scenario.hpp"
#include "planners/registry.hpp"
#include "render/png_writer.hpp"
#include "render/scene_renderer.hpp"
#include "render/video_writer.hpp"
#include "tools/runner.hpp"

namespace quadplan {
namespace fs = std::filesystem;
namespace {

std::optional<render::VideoFormat> video_format(const std::string& name) {
  if (name == "mp4") return render::VideoFormat::kMp4;
  if (name == "gif") return render::VideoFormat::kGif;
  return std::nullopt;
}

}  // namespace

render::Scene episode_scene(const Scenario& scenario, const EpisodeResult& e, int k) {
  render::Scene s;
  s.bounds = scenario.world.bounds;
  const std::size_t n = e.obstacle_radii.size();
  s.obstacle_centers.assign(e.obstacle_centers.begin() + k * n,
                            e.obstacle_centers.begin() + (k + 1) * n);
  s.obstacle_radii = e.obstacle_radii;
  s.starts = {e.start};
  s.goals = {e.goal};
  s.goal_radius = scenario.task.goal_tolerance;
  s.paths.emplace_back();
  for (int i = 0; i <= k; ++i) s.paths[0].points.push_back(e.trajectory[i].position);
  s.vehicle_position = e.trajectory[k].position;
  s.vehicle_velocity = e.trajectory[k].velocity;
  s.vehicle_radius = scenario.vehicle.radius;
  return s;
}

CLI::App* add_render_command(CLI::App& app, RenderArgs& args) {
  CLI::App* cmd = app.add_subcommand("render", "simulate one episode and draw it (PNG, video)");
  cmd->add_option("scenario", args.scenario, "scenario file (YAML)")->required();
  cmd->add_option("--episode", args.episode, "episode index")->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", args.out, "output folder (default out/<scenario name>-render)");
  cmd->add_option("--width", args.width, "image width, px")->check(CLI::Range(16, 8192));
  cmd->add_option("--height", args.height, "image height, px")->check(CLI::Range(16, 8192));
  cmd->add_option("--video", args.video, "video format")
      ->check(CLI::IsMember({"mp4", "gif", "none"}));
  cmd->add_option("--fps", args.fps, "video frame rate (default: the decision rate)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--set", args.sets, "override a field: key.path=value (repeatable)");
  return cmd;
}

int command_render(const RenderArgs& args) {
  const Scenario scenario = load_scenario(args.scenario, args.sets);
  make_planner(scenario.planner, scenario);  // reject a bad planner section before anything runs
  const fs::path out =
      args.out.empty() ? fs::path("out") / (scenario.name + "-render") : fs::path(args.out);
  const EpisodeResult episode = run_episode(scenario, args.episode);

  render::RenderParams params;
  params.width = args.width;
  params.height = args.height;
  render::SceneRenderer renderer(params);
  fs::create_directories(out);
  const std::string stem = "episode-" + std::to_string(args.episode);
  if (const auto format = video_format(args.video)) {
    const fs::path video = out / (stem + "." + args.video);
    const double fps = args.fps > 0 ? args.fps : scenario.task.decision_rate;
    render::VideoWriter writer(video, *format, args.width, args.height, fps);
    for (int k = 0; k <= episode.steps; ++k) {
      writer.add_frame(renderer.render(episode_scene(scenario, episode, k)));
    }
    writer.finish();
    std::cout << "video in " << video.string() << "\n";
  }
  const fs::path png = out / (stem + ".png");
  render::write_png(png, renderer.render(episode_scene(scenario, episode, episode.steps)));
  std::cout << "image in " << png.string() << " (" << outcome_name(episode.outcome) << " after "
            << episode.steps << " decisions)\n";
  return 0;
}

}  // namespace quadplan
