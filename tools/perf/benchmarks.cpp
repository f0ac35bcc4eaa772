// Speed of the foundation, with Google Benchmark. Scenes come from the shipped scenario files, so
// what is measured is also what is tested and run. Report medians of repetitions:
//   build/bin/quadplan_perf --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "agents/environment.hpp"
#include "agents/scenario.hpp"
#include "planners/registry.hpp"
#include "render/scene_renderer.hpp"
#include "render/video_writer.hpp"
#include "tools/frames/render_command.hpp"
#include "tools/runs/learning_loader.hpp"
#include "tools/runs/runner.hpp"
#include "world/random.hpp"
#include "world/world.hpp"

namespace quadplan {
namespace {

// scenarios/moving.yaml with `count` random spheres (plus its two placed ones).
Scenario moving_scene(int count, std::vector<std::string> extra = {}) {
  extra.push_back("world.obstacles.count=" + std::to_string(count));
  if (const char* cap = std::getenv("CAP"))
    extra.push_back(std::string("world.map_max_distance=") + cap);
  return load_scenario(std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/moving.yaml", extra);
}

// One physics step of the Bullet world: obstacle motion, friction force, FCL refit.
void BM_PhysicsStep(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  Scenario s = moving_scene(count, {"world.obstacles.placed=[]"});
  World world(s.world, s.vehicle, s.sensor);
  world.reset(make_layout(s.world, s.vehicle, episode_seed(s.seed, 0)));
  const Eigen::Vector3d accel(0.3, 0.1, 0.0);
  for (auto _ : state) {
    world.step(accel);
    benchmark::DoNotOptimize(world.vehicle_collides());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["obstacles"] = count;
}
BENCHMARK(BM_PhysicsStep)->Arg(0)->Arg(10)->Arg(50);

// Planning-model steps: what tree searches do thousands of times per decision.
void BM_PlanningModelStep(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  Scenario s = moving_scene(count, {"world.obstacles.placed=[]"});
  Environment env(s);
  const Observation& obs = env.reset(episode_seed(s.seed, 0));
  const PlanningModel root = obs.model();
  PlanningModel model = root;
  int k = 0;
  double sum = 0.0;
  for (auto _ : state) {
    sum += model.step(k % kActionCount);
    if (++k % 8 == 0) model = root;  // tree-search-like: short branches from the root
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlanningModelStep)->Arg(0)->Arg(25)->Arg(50);

// The occupancy and distance map update at one decision, obstacles moving at up to 1 m/s.
// The distance map's work at a decision: the moved spheres' voxels written, and the distances
// brought up to date (on demand: nothing more; a field: repaired). Args: movers, and 1 for
// world.map_distances: field.
void BM_DistanceMapUpdate(benchmark::State& state) {
  Scenario s = moving_scene(
      static_cast<int>(state.range(0)),
      {state.range(1) ? "world.map_distances=field" : "world.map_distances=on_demand"});
  World world(s.world, s.vehicle, s.sensor);
  world.enable_distance_map(true);
  world.reset(make_layout(s.world, s.vehicle, episode_seed(s.seed, 0)));
  const int physics_per_decision = static_cast<int>(s.world.physics_rate / s.task.decision_rate);
  for (auto _ : state) {
    state.PauseTiming();
    for (int i = 0; i < physics_per_decision; ++i) world.step(Eigen::Vector3d::Zero());
    state.ResumeTiming();
    world.sync_map();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DistanceMapUpdate)->Args({25, 0})->Args({25, 1})->Unit(benchmark::kMillisecond);

// Whole decisions of an opd planner that reads the distance map (clearance: map) among 25
// movers: its decision, then the environment's step with the map brought up to date, so what
// the map costs is counted wherever it is paid (on demand: in the planner's queries). Args:
// budget, and how clearance is had: 0 the map on demand, 1 the map as a field, 2 no map (the
// spheres), the baseline.
void BM_MapDecision(benchmark::State& state) {
  const int how = static_cast<int>(state.range(1));
  Scenario s =
      moving_scene(25, {"task.max_steps=100000", "episodes=1",
                        how == 1 ? "world.map_distances=field" : "world.map_distances=on_demand"});
  Environment env(s);
  auto planner = make_planner(
      ConfigNode::root(YAML::Load("{kind: opd, budget: " + std::to_string(state.range(0)) +
                                  (how == 2 ? "}" : ", clearance: map}")),
                       "bench"));
  env.set_clearance_source(planner->clearance_source());
  planner->reset(1);
  int episode = 0;
  const Observation* obs = &env.reset(episode_seed(s.seed, episode));
  for (auto _ : state) {
    const StepResult r = env.step(planner->decide(*obs));
    if (r.terminated) obs = &env.reset(episode_seed(s.seed, ++episode));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MapDecision)
    ->Args({700, 0})
    ->Args({700, 1})
    ->Args({700, 2})
    ->Args({7000, 0})
    ->Args({7000, 1})
    ->Args({7000, 2})
    ->Unit(benchmark::kMicrosecond);

// The map at an episode's start (static obstacles: paid once per episode): the tree written,
// and the distances made ready. Arg: 1 for world.map_distances: field (a full build).
void BM_DistanceMapBuild(benchmark::State& state) {
  Scenario s = moving_scene(
      25, {state.range(0) ? "world.map_distances=field" : "world.map_distances=on_demand"});
  World world(s.world, s.vehicle, s.sensor);
  world.enable_distance_map(true);
  const EpisodeLayout layout = make_layout(s.world, s.vehicle, episode_seed(s.seed, 0));
  for (auto _ : state) world.reset(layout);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DistanceMapBuild)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// One whole environment decision step: 20 physics steps, the map sync and the range scan.
void BM_EnvironmentStep(benchmark::State& state) {
  // One episode at the step limit: never a time limit here, and within the obstacle-row limit.
  Scenario s = moving_scene(25, {"task.max_steps=100000", "episodes=1"});
  Environment env(s);
  env.reset(episode_seed(s.seed, 0));
  int k = 0;
  for (auto _ : state) {
    const StepResult r = env.step(k++ % 2 ? kPlusX : kMinusX);  // stays near the start
    if (r.terminated) env.reset(episode_seed(s.seed, k));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EnvironmentStep)->Unit(benchmark::kMicrosecond);

// The obstacle layout at the limit of 10^4 spheres (tests/world/obstacles_test.cpp checks what
// it places; the times are here, not there). Arg 0: 10^4 spheres of 0.2-0.6 m in a 200 m box
// beside one placed sphere of 30 m; target < 2 s (the old all-pairs search took seconds). Arg 1:
// 10^4 spheres of 1.5 m in the default 20 m box with 10^5 tries each, given up at the first that
// cannot fit; target < 5 s.
void BM_Layout(benchmark::State& state) {
  const bool hopeless = state.range(0) == 1;
  WorldConfig w;
  w.obstacles.count = 10000;
  w.obstacles.motion = MotionKind::kStatic;
  w.obstacles.speed = {0, 0};
  if (hopeless) {
    w.obstacles.radius = {1.5, 1.5};
    w.obstacles.placement_tries = 100000;
  } else {
    w.bounds.min = {-100, -100, 0};
    w.bounds.max = {100, 100, 100};
    w.obstacles.radius = {0.2, 0.6};
    PlacedObstacle wide;
    wide.center = {0, 50, 50};
    wide.radius = 30;
    w.obstacles.placed = {wide};
  }
  VehicleConfig v;
  v.start = {-7, -7, 2};
  v.goal = Eigen::Vector3d(7, 7, 6);
  for (auto _ : state) {
    try {
      benchmark::DoNotOptimize(make_layout(w, v, hopeless ? 1 : 3));
    } catch (const LayoutError&) {
      if (!hopeless) throw;
    }
  }
}
BENCHMARK(BM_Layout)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Whole episodes of scenarios/paper-table1-moving.yaml (25 linear movers, an orbit, a random
// walk) flown by opd-700, its row of the bench table: episodes 0-19, the same in every repetition.
// The episodes_per_s counter is what a stress campaign or a bench row gets per thread.
void BM_Episode(benchmark::State& state) {
  const Scenario s =
      load_scenario(std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/paper-table1-moving.yaml",
                    {"planner={kind: opd, budget: 700, gamma: 0.9}"});
  int index = 0;
  std::int64_t decisions = 0;
  for (auto _ : state) {
    const EpisodeResult e = run_episode(s, index++ % s.episodes);
    decisions += e.steps;
  }
  state.counters["episodes_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["decisions_per_s"] =
      benchmark::Counter(static_cast<double>(decisions), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Episode)->Iterations(20)->Unit(benchmark::kMillisecond);

// Decision time against budget for each tree search on scenarios/paper.yaml's first episode
// (30 static spheres), and the planning-model steps per second inside each planner, tree
// bookkeeping included. Arg: budget in model steps (uniform: depth).
void planner_decision(benchmark::State& state, const std::string& section) {
  const Scenario s = load_scenario(std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/paper.yaml", {});
  Environment env(s);
  auto planner = make_planner(ConfigNode::root(YAML::Load(section), "bench"));
  env.set_clearance_source(planner->clearance_source());
  planner->reset(1);
  const Observation& obs = env.reset(episode_seed(s.seed, 0));
  std::int64_t steps = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(planner->decide(obs));
    steps += planner->model_steps();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["model_steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}

// A planner of one's own through the plugin ABI against the built-in kind it equals: the
// difference is the plugin's overhead per decision (the observation copied into the C struct,
// 30 spheres here, and the call). Arg 0: hover, 1: examples/plugin_hover.c.
void BM_PluginDecision(benchmark::State& state) {
  planner_decision(state, state.range(0) == 0 ? std::string("{kind: hover}")
                                              : "{kind: plugin, library: " QUADPLAN_PLUGIN_HOVER
                                                "}");
}
BENCHMARK(BM_PluginDecision)->Arg(0)->Arg(1)->Unit(benchmark::kNanosecond);

// A planner of one's own as another process, against hover: the difference is the protocol's
// cost per decision (the observation written as a JSON line, the pipe's round trip, the answer
// parsed). Arg 1: examples/process_hover.c, which parses nothing (the protocol alone); 2: the
// hover of tests/planners/process_test_planner.py (Python's json module on top).
void BM_ProcessDecision(benchmark::State& state) {
  const std::string python = "{kind: process, command: [python3, " QUADPLAN_SOURCE_DIR
                             "/tests/planners/process_test_planner.py]}";
  planner_decision(state, state.range(0) == 0 ? std::string("{kind: hover}")
                          : state.range(0) == 1
                              ? "{kind: process, command: [" QUADPLAN_PROCESS_HOVER "]}"
                              : python);
}
BENCHMARK(BM_ProcessDecision)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

void BM_UniformDecision(benchmark::State& state) {
  planner_decision(state, "{kind: uniform, depth: " + std::to_string(state.range(0)) + "}");
}
BENCHMARK(BM_UniformDecision)->Arg(3)->Arg(4)->Arg(5)->Unit(benchmark::kMicrosecond);

void BM_OpdDecision(benchmark::State& state) {
  planner_decision(state, "{kind: opd, budget: " + std::to_string(state.range(0)) + "}");
}
BENCHMARK(BM_OpdDecision)
    ->Arg(700)
    ->Arg(7000)
    ->Arg(21000)
    ->Arg(70000)
    ->Unit(benchmark::kMicrosecond);

void BM_MctsDecision(benchmark::State& state) {
  planner_decision(state, "{kind: mcts, budget: " + std::to_string(state.range(0)) + "}");
}
BENCHMARK(BM_MctsDecision)->Arg(700)->Arg(7000)->Arg(21000)->Unit(benchmark::kMicrosecond);

void BM_RobustDecision(benchmark::State& state) {
  planner_decision(state, "{kind: robust, budget: " + std::to_string(state.range(0)) + "}");
}
BENCHMARK(BM_RobustDecision)->Arg(700)->Arg(7000)->Arg(21000)->Unit(benchmark::kMicrosecond);

// Learned planners with the shipped models (scenarios/models/), through the learning module as
// quadplan loads it. Torch allocates its tensors per call; these include that.
void learned_decision(benchmark::State& state, const std::string& kind, const std::string& model,
                      const std::string& extra = "") {
  install_learned_planners();
  const std::string path = std::string(QUADPLAN_SOURCE_DIR) + "/scenarios/models/" + model + ".pt";
  try {
    planner_decision(state, "{kind: " + kind + ", model: " + path + extra + "}");
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}
BENCHMARK_CAPTURE(learned_decision, dqn_mlp, "dqn", "dqn-mlp")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(learned_decision, dqn_dueling, "dqn", "dqn-dueling")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(learned_decision, dqn_ego_attention, "dqn", "dqn-ego_attention")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(learned_decision, ppo_cnn, "ppo", "ppo-cnn")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(learned_decision, ppo_vae, "ppo", "ppo-vae")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(learned_decision, ppo_dueling, "ppo", "ppo-dueling")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(learned_decision, hybrid_d1, "hybrid", "dqn-mlp", ", depth: 1")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(learned_decision, hybrid_d2, "hybrid", "dqn-mlp", ", depth: 2")
    ->Unit(benchmark::kMicrosecond);

// One recorded episode of scenarios/moving.yaml with 48 random spheres plus its 2 placed ones
// (50 obstacles), for the rendering benchmarks.
const EpisodeResult& render_episode(Scenario& scenario) {
  static Scenario s = moving_scene(48);
  static const EpisodeResult episode = run_episode(s, 0);
  scenario = s;
  return episode;
}

// With QUADPLAN_BENCH_VIDEO_DIR set, the video benchmarks keep their MP4s there, and
// BM_VideoEncode also writes the 600 frames it fed (frames-640x480-rgb24.raw), so that quality
// can be measured against a lossless encode of the same frames:
//   ffmpeg -f rawvideo -pix_fmt rgb24 -s 640x480 -r 30 -i DIR/frames-640x480-rgb24.raw
//          -c:v ffv1 DIR/lossless.mkv
//   ffmpeg -i DIR/render-video-2.mp4 -i DIR/lossless.mkv -lavfi psnr -f null -
// CPU seconds of the child processes waited for so far (ffmpeg, once its pclose returned): the
// benchmarks' CPU column counts this process only.
double children_cpu_s() {
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

bool keep_bench_videos() {
  return std::getenv("QUADPLAN_BENCH_VIDEO_DIR") != nullptr;
}
std::filesystem::path bench_video_path(const std::string& name) {
  if (const char* dir = std::getenv("QUADPLAN_BENCH_VIDEO_DIR")) {
    std::filesystem::create_directories(dir);
    return std::filesystem::path(dir) / name;
  }
  return std::filesystem::temp_directory_path() / ("quadplan-bench-" + name);
}

// One 640x480 frame of that episode with its whole trajectory: drawing, anti-aliasing and
// reading the pixels back, what a still or each video frame costs. Arg: supersampling per axis
// (2, the default, anti-aliases; 1 shows what it costs). Real time, since llvmpipe draws on
// threads; the CPU column is this process's CPU time over all its threads.
void BM_RenderFrame(benchmark::State& state) {
  Scenario s;
  const EpisodeResult& episode = render_episode(s);
  render::RenderParams params;
  params.supersample = static_cast<int>(state.range(0));
  render::SceneRenderer renderer(params);
  const render::Scene scene = episode_scene(s, episode, episode.steps);
  for (auto _ : state) benchmark::DoNotOptimize(renderer.render(scene).rgb.data());
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.counters["obstacles"] = static_cast<double>(scene.obstacle_centers.size());
}
BENCHMARK(BM_RenderFrame)
    ->Arg(2)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// A 20 s video at 30 fps (600 frames, 640x480) of that episode encoded to MP4 through ffmpeg,
// start and finish of ffmpeg included: real time is 20 s, the target is <= 2 s. Arg: supersampling.
// The CPU column leaves out ffmpeg's own CPU time (another process): that is ffmpeg_cpu_s.
void BM_RenderVideo(benchmark::State& state) {
  Scenario s;
  const EpisodeResult& episode = render_episode(s);
  render::RenderParams params;
  params.supersample = static_cast<int>(state.range(0));
  render::SceneRenderer renderer(params);
  const auto path = bench_video_path("render-video-" + std::to_string(state.range(0)) + ".mp4");
  constexpr int kFrames = 600;
  const double ffmpeg_before = children_cpu_s();
  for (auto _ : state) {
    render::VideoWriter writer(path, render::VideoFormat::kMp4, 640, 480, 30.0);
    for (int i = 0; i < kFrames; ++i) {
      writer.add_frame(renderer.render(episode_scene(s, episode, i % (episode.steps + 1))));
    }
    writer.finish();
  }
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kFrames, benchmark::Counter::kIsRate);
  state.counters["ffmpeg_cpu_s"] = (children_cpu_s() - ffmpeg_before) / state.iterations();
  state.counters["mp4_bytes"] = static_cast<double>(std::filesystem::file_size(path));
  if (!keep_bench_videos()) std::filesystem::remove(path);
}
BENCHMARK(BM_RenderVideo)
    ->Arg(2)
    ->Arg(1)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// The encoding alone: the same 600 frames as BM_RenderVideo, drawn beforehand, piped into
// ffmpeg. What is left of BM_RenderVideo's time is the drawing's share.
void BM_VideoEncode(benchmark::State& state) {
  Scenario s;
  const EpisodeResult& episode = render_episode(s);
  render::SceneRenderer renderer;
  std::vector<render::Image> frames;
  for (int k = 0; k <= episode.steps; ++k) {
    frames.push_back(renderer.render(episode_scene(s, episode, k)));
  }
  const auto path = bench_video_path("encode.mp4");
  constexpr int kFrames = 600;
  const double ffmpeg_before = children_cpu_s();
  for (auto _ : state) {
    render::VideoWriter writer(path, render::VideoFormat::kMp4, 640, 480, 30.0);
    for (int i = 0; i < kFrames; ++i) writer.add_frame(frames[i % frames.size()]);
    writer.finish();
  }
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kFrames, benchmark::Counter::kIsRate);
  state.counters["ffmpeg_cpu_s"] = (children_cpu_s() - ffmpeg_before) / state.iterations();
  state.counters["mp4_bytes"] = static_cast<double>(std::filesystem::file_size(path));
  if (keep_bench_videos()) {
    // The frames as fed, for a lossless reference: see bench_video_path.
    std::ofstream raw(path.parent_path() / "frames-640x480-rgb24.raw", std::ios::binary);
    for (int i = 0; i < kFrames; ++i) {
      const auto& rgb = frames[i % frames.size()].rgb;
      raw.write(reinterpret_cast<const char*>(rgb.data()),
                static_cast<std::streamsize>(rgb.size()));
    }
  } else {
    std::filesystem::remove(path);
  }
}
BENCHMARK(BM_VideoEncode)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace quadplan

BENCHMARK_MAIN();
