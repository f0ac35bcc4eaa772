#include "tools/frames/render_command.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>

#include "agents/config_node.hpp"
#include "agents/environment.hpp"
#include "planners/registry.hpp"
#include "render/png_writer.hpp"
#include "render/video_writer.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/progress.hpp"
#include "tools/runs/run_folder.hpp"
#include "world/obstacles.hpp"
#include "world/world.hpp"

namespace quadplan {
namespace fs = std::filesystem;
namespace {

std::optional<render::VideoFormat> video_format(const std::string& name) {
  if (name == "mp4") return render::VideoFormat::kMp4;
  if (name == "gif") return render::VideoFormat::kGif;
  return std::nullopt;
}

// One frame: the vehicle and the obstacles at that instant, and the last decision before it.
struct Frame {
  Eigen::Vector3d position, velocity;
  std::vector<Eigen::Vector3d> obstacles;
  int decision = 0;
  double time = 0.0;  // s
};

Frame decision_frame(const EpisodeResult& e, int k) {
  const std::size_t n = e.obstacle_radii.size();
  return {e.trajectory[k].position,
          e.trajectory[k].velocity,
          {e.obstacle_centers.begin() + k * n, e.obstacle_centers.begin() + (k + 1) * n},
          k,
          e.trajectory[k].time};
}

std::vector<Frame> decision_frames(const EpisodeResult& e) {
  std::vector<Frame> frames;
  for (int k = 0; k < static_cast<int>(e.trajectory.size()); ++k) {
    frames.push_back(decision_frame(e, k));
  }
  return frames;
}

// Replays the recorded actions through a fresh environment reset from the episode's seed, keeping
// every physics step; the environment ends the episode as it did in the run, mid-decision if need
// be. The replay must meet every recorded decision state: a mismatch (an edited scenario, another
// build's physics) is an error, not a wrong video.
std::vector<Frame> physics_frames(const Scenario& s, const EpisodeResult& e) {
  Environment env(s);
  std::vector<Frame> frames;
  frames.reserve(static_cast<std::size_t>(e.steps) * env.physics_steps_per_decision() + 1);
  int decision = 0;
  const double physics_dt = 1.0 / s.world.physics_rate;
  auto keep = [&frames, &decision, physics_dt](const World& world) {
    Frame f{world.vehicle().position,
            world.vehicle().velocity,
            {},
            decision,
            static_cast<double>(frames.size()) * physics_dt};
    f.obstacles.reserve(world.obstacles().size());
    for (const Obstacle& o : world.obstacles()) f.obstacles.push_back(o.center);
    frames.push_back(std::move(f));
  };
  env.reset(e.seed);
  keep(env.world());
  env.set_physics_observer(keep);
  for (int k = 0; k < e.steps; ++k) {
    decision = k;
    env.step(e.trajectory[k].direction);
    frames.back().decision = k + 1;
    if ((env.observation().vehicle.position - e.trajectory[k + 1].position).norm() > 1e-6) {
      throw InputError("episode " + std::to_string(e.index) + ": decision " +
                       std::to_string(k + 1) +
                       ": replaying the recorded actions does not reach the recorded position; "
                       "was the scenario changed after the run?");
    }
  }
  return frames;
}

render::Scene frame_scene(const Scenario& s, const EpisodeResult& e, const Frame& f, bool halo) {
  render::Scene scene;
  scene.bounds = s.world.bounds;
  scene.obstacle_centers = f.obstacles;
  scene.obstacle_radii = e.obstacle_radii;
  scene.starts = {e.start};
  scene.goals = {e.goal};
  scene.goal_radius = s.task.goal_tolerance;
  scene.paths.emplace_back();
  auto& path = scene.paths[0].points;
  for (int i = 0; i <= f.decision; ++i) path.push_back(e.trajectory[i].position);
  if ((path.back() - f.position).norm() > 1e-9) path.push_back(f.position);
  scene.vehicle_position = f.position;
  scene.vehicle_velocity = f.velocity;
  scene.vehicle_radius = s.vehicle.radius;
  // The clearance counts from the vehicle's surface: an obstacle inside the halo is closer than
  // the safety distance.
  if (halo) scene.halo_radius = s.vehicle.radius + s.task.safety_distance;
  return scene;
}

// Distinct hues, none of them the obstacles' red, the goals' black or the start's green.
// Ten colours far apart (no two blues: episodes 0 and 7 were told apart by their legend only),
// none red or black, the spheres' and the goals' colours.
const Eigen::Vector3f kPalette[] = {
    {0.12f, 0.47f, 0.71f}, {1.00f, 0.50f, 0.05f}, {0.17f, 0.63f, 0.17f}, {0.80f, 0.10f, 0.80f},
    {0.58f, 0.40f, 0.74f}, {0.55f, 0.34f, 0.29f}, {0.89f, 0.47f, 0.76f}, {0.50f, 0.95f, 0.10f},
    {0.74f, 0.74f, 0.13f}, {0.09f, 0.75f, 0.81f}};

std::string episode_stem(int index) {
  return "episode-" + std::to_string(index);
}

}  // namespace

render::Scene episode_scene(const Scenario& scenario, const EpisodeResult& e, int k) {
  return frame_scene(scenario, e, decision_frame(e, k), false);
}

void render_episode(const Scenario& s, const EpisodeResult& e, const fs::path& dir,
                    const EpisodeVideo& how, const std::function<void(int, int)>& progress) {
  const std::vector<Frame> frames = how.physics_frames ? physics_frames(s, e) : decision_frames(e);
  render::SceneRenderer renderer(how.params);
  const int count = static_cast<int>(frames.size());
  auto target = [&](int i) {
    const double phase = count > 1 ? static_cast<double>(i) / (count - 1) : 0.0;
    return render::CameraTarget{phase, frames[i].position, frames[i].velocity};
  };
  const int line = how.label == "none" ? 0 : renderer.text().line_height();
  auto draw = [&](int i) {
    render::Scene scene = frame_scene(s, e, frames[i], how.halo);
    if (how.label != "none") {
      scene.labels = frame_labels(s, e, frames[i].decision, frames[i].time, i == count - 1,
                                  how.label, line, how.params.height);
    }
    return renderer.render(scene, target(i));
  };
  fs::create_directory(dir);  // inside a temporary folder: never recreate one a signal removed
  const std::string stem = episode_stem(e.index);
  if (const auto format = video_format(how.video)) {
    const double real_time = how.physics_frames ? s.world.physics_rate : s.task.decision_rate;
    render::VideoWriter writer(dir / (stem + "." + how.video), *format, how.params.width,
                               how.params.height, how.fps > 0 ? how.fps : real_time);
    for (int i = 0; i < count; ++i) {
      writer.add_frame(draw(i));
      if (progress) progress(i + 1, count + 1);
    }
    writer.finish();
  }
  render::write_png(dir / (stem + ".png"), draw(count - 1));
  if (progress) progress(count + 1, count + 1);
}

void render_run(const fs::path& dir, const Scenario& scenario,
                const std::vector<EpisodeResult>& episodes, int count, bool show_progress) {
  count = std::min(count, static_cast<int>(episodes.size()));
  if (count <= 0) return;
  int total = 0;
  for (int i = 0; i < count; ++i) total += static_cast<int>(episodes[i].trajectory.size()) + 1;
  Progress progress(show_progress, "frames rendered");
  int before = 0;
  for (int i = 0; i < count; ++i) {
    render_episode(scenario, episodes[i], dir, EpisodeVideo{},
                   [&](int done, int) { progress.update(before + done, total); });
    before += static_cast<int>(episodes[i].trajectory.size()) + 1;
  }
}

std::vector<render::Scene::Label> frame_labels(const Scenario& s, const EpisodeResult& e,
                                               int decision, double time_s, bool last,
                                               const std::string& mode, int line,
                                               int image_height) {
  std::vector<render::Scene::Label> labels;
  if (mode == "none") return labels;
  const std::string planner = planner_label(s.planner);
  // Three short lines, so that they fit a thumbnail: what, which episode, when.
  const int margin = 8, step = line + 4;  // px
  labels.push_back({s.name + " | " + planner, margin, margin});
  char text[160];
  std::snprintf(text, sizeof text, "episode %d, seed %llu", e.index,
                static_cast<unsigned long long>(e.seed));
  labels.push_back({text, margin, margin + step});
  std::snprintf(text, sizeof text, "t = %.1f s", time_s);
  std::string status = text;
  if (mode == "full") {
    // The clearance at the end of the step that led here (none yet at the start).
    const int k = std::clamp(decision, 0, static_cast<int>(e.trajectory.size()) - 1);
    std::snprintf(text, sizeof text, "   speed %.2f m/s", e.trajectory[k].velocity.norm());
    status += text;
    if (k > 0) {
      std::snprintf(text, sizeof text, "   clearance %.2f m", e.trajectory[k - 1].clearance);
      status += text;
    }
  }
  labels.push_back({status, margin, margin + 2 * step});
  if (last) {
    const double end = e.trajectory.back().time;
    const char* what = e.outcome == Outcome::kReached        ? "reached the goal"
                       : e.outcome == Outcome::kCollision    ? "collision"
                       : e.outcome == Outcome::kOutOfBounds  ? "out of bounds"
                       : e.outcome == Outcome::kTimeLimit    ? "time limit"
                       : e.outcome == Outcome::kPlannerError ? "planner error"
                                                             : "running";
    std::snprintf(text, sizeof text, "%s at t = %.1f s", what, end);
    render::Scene::Label outcome{text, margin, image_height - margin - line};
    if (e.outcome != Outcome::kReached) outcome.color = {0.8f, 0.05f, 0.05f};
    labels.push_back(outcome);
  }
  return labels;
}

std::vector<render::Scene::Label> overlay_legend(const Scenario& s,
                                                 const std::vector<EpisodeResult>& episodes,
                                                 int line) {
  std::vector<render::Scene::Label> labels;
  const int margin = 8, shown = std::min<int>(20, static_cast<int>(episodes.size()));
  // What the still is, and whose spheres it draws (one episode's: each has its own).
  std::string title =
      s.name + ": " + std::to_string(episodes.size()) + " episodes of " + planner_label(s.planner);
  if (!episodes.empty()) {
    title += "; spheres of episode " + std::to_string(episodes.front().index) + " at its start";
  }
  labels.push_back({title, margin, margin});
  for (int i = 0; i < shown; ++i) {
    const EpisodeResult& e = episodes[i];
    render::Scene::Label l{"episode " + std::to_string(e.index) + ": " + outcome_name(e.outcome),
                           margin, margin + (i + 1) * (line + 6)};
    l.swatch = true;
    l.swatch_color = kPalette[i % std::size(kPalette)];
    labels.push_back(l);
  }
  if (static_cast<int>(episodes.size()) > shown) {
    labels.push_back({"... and " + std::to_string(episodes.size() - shown) + " more", margin,
                      margin + (shown + 1) * (line + 6)});
  }
  return labels;
}

render::Scene overlay_scene(const Scenario& s, const std::vector<EpisodeResult>& episodes) {
  render::Scene scene;
  scene.bounds = s.world.bounds;
  scene.goal_radius = s.task.goal_tolerance;
  scene.show_vehicle = false;
  if (!episodes.empty()) {
    const EpisodeResult& first = episodes.front();
    scene.obstacle_radii = first.obstacle_radii;
    scene.obstacle_centers.assign(first.obstacle_centers.begin(),
                                  first.obstacle_centers.begin() + first.obstacle_radii.size());
  }
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    const EpisodeResult& e = episodes[i];
    if (std::find(scene.starts.begin(), scene.starts.end(), e.start) == scene.starts.end()) {
      scene.starts.push_back(e.start);
    }
    scene.goals.push_back(e.goal);
    render::Path path;
    path.color = kPalette[i % std::size(kPalette)];
    for (const TrajectoryRow& row : e.trajectory) path.points.push_back(row.position);
    scene.paths.push_back(std::move(path));
  }
  return scene;
}

CLI::App* add_render_command(CLI::App& app, RenderArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "render",
      "draw an episode (PNG, video): simulated from SCENARIO or read from --from RUN_DIR");
  cmd->add_option("scenario", args.scenario, "scenario file (YAML)");
  cmd->add_option("--from", args.from, "a quadplan run output folder to re-render");
  // Not CLI::NonNegativeNumber: its message names the largest double, 309 digits long.
  cmd->add_option("--episode", args.episode, "episode index")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            long long value = 0;
            const char* end = text.data() + text.size();
            const auto [stop, error] = std::from_chars(text.data(), end, value);
            if (error == std::errc::result_out_of_range) {
              return "must be at most " + std::to_string(std::numeric_limits<int>::max()) +
                     ", got " + text;
            }
            if (error != std::errc() || stop != end) return "expected a whole number, got " + text;
            if (value < 0) return "must be >= 0, got " + text;
            if (value > std::numeric_limits<int>::max()) {
              return "must be at most " + std::to_string(std::numeric_limits<int>::max()) +
                     ", got " + text;
            }
            return "";
          },
          "INDEX >= 0"));
  cmd->add_flag("--overlay", args.overlay, "every episode in one still (overlay.png)");
  cmd->add_option("--out", args.out, "output folder (default out/<scenario name>-render)");
  // 4096 at 2x supersampling already takes 0.5 GB of framebuffers.
  cmd->add_option("--width", args.width, "image width, px")->check(CLI::Range(16, 4096));
  cmd->add_option("--height", args.height, "image height, px")->check(CLI::Range(16, 4096));
  cmd->add_option("--video", args.video, "video format")
      ->check(CLI::IsMember({"mp4", "gif", "none"}));
  cmd->add_option("--fps", args.fps, "video frame rate (default: real time)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--camera", args.camera, "view")
      ->check(CLI::IsMember({"fixed", "orbit", "chase", "top", "side"}));
  cmd->add_option("--supersample", args.supersample, "anti-aliasing: 2 (default) or 1 (4x faster)")
      ->check(CLI::IsMember({1, 2}));
  cmd->add_option("--frames", args.frames, "a frame at every decision or every physics step")
      ->check(CLI::IsMember({"decision", "physics"}));
  cmd->add_flag("--halo", args.halo, "a translucent safety-distance sphere round the vehicle");
  cmd->add_option("--label", args.label,
                  "text on the frames: none, minimal (scenario, planner, episode, seed, time, "
                  "outcome; a legend with --overlay) or full (also speed and clearance)")
      ->check(CLI::IsMember({"none", "minimal", "full"}));
  cmd->add_flag("--quiet", args.quiet, "no progress bar");
  cmd->add_flag("--force", args.force, "replace a non-empty output folder quadplan wrote");
  cmd->add_option("--set", args.sets, "override a field: key.path=value (repeatable)");
  return cmd;
}

int command_render(const RenderArgs& args) {
  if (args.scenario.empty() == args.from.empty()) {
    throw InputError("quadplan render: give either SCENARIO or --from RUN_DIR (see --help)");
  }
  if (!args.from.empty() && !args.sets.empty()) {
    throw InputError("--set: not with --from (the run folder's scenario.yaml is what ran)");
  }
  // Everything is read and checked before anything is simulated or written.
  Scenario scenario;
  std::vector<EpisodeResult> episodes;
  if (!args.from.empty()) {
    scenario = load_run_scenario(args.from);
    episodes = load_run_episodes(
        args.from, args.overlay ? std::vector<int>{} : std::vector<int>{args.episode});
  } else {
    scenario = load_scenario(args.scenario, args.sets);
    make_planner(scenario.planner);  // reject a bad planner section before anything runs
    check_layouts(scenario);
    if (!args.overlay && args.episode >= scenario.episodes) {
      throw InputError("--episode " + std::to_string(args.episode) + ": " + args.scenario +
                       " has " + std::to_string(scenario.episodes) + " episodes (0 to " +
                       std::to_string(scenario.episodes - 1) + ")");
    }
  }
  EpisodeVideo how;
  how.params.width = args.width;
  how.params.height = args.height;
  how.params.supersample = args.supersample;
  how.params.camera.kind = *render::camera_kind(args.camera);
  how.video = args.video;
  how.fps = args.fps;
  how.physics_frames = args.frames == "physics";
  how.halo = args.halo;
  how.label = args.label;
  // Like a run folder: claimed now, filled in its temporary sibling, moved into place at the end.
  OutputFolder out(
      args.out.empty() ? fs::path("out") / (scenario.name + "-render") : fs::path(args.out),
      args.force);

  if (args.overlay) {
    if (episodes.empty()) {
      Progress progress(!args.quiet);
      RunOptions options;
      options.on_episode_done = [&](int done, int total) { progress.update(done, total); };
      episodes = run_episodes(scenario, options);
    }
    render::SceneRenderer renderer(how.params);
    render::Scene scene = overlay_scene(scenario, episodes);
    if (how.label != "none")
      scene.labels = overlay_legend(scenario, episodes, renderer.text().line_height());
    render::write_png(out.staging() / "overlay.png", renderer.render(scene));
    out.commit();
    std::cout << "image in " << display_path(out.path() / "overlay.png") << " (" << episodes.size()
              << " episodes)\n";
    return 0;
  }
  const EpisodeResult episode =
      episodes.empty() ? run_episode(scenario, args.episode) : episodes.front();
  Progress progress(!args.quiet, "frames");
  render_episode(scenario, episode, out.staging(), how,
                 [&](int done, int total) { progress.update(done, total); });
  out.commit();
  const std::string stem = display_path(out.path() / episode_stem(episode.index));
  if (video_format(args.video)) std::cout << "video in " << stem << "." << args.video << "\n";
  std::cout << "image in " << stem << ".png (" << outcome_name(episode.outcome) << " after "
            << episode.steps << " decisions)\n";
  return 0;
}

}  // namespace quadplan
