#include "tools/stress/stress_command.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "agents/episode_scenario.hpp"
#include "planners/registry.hpp"
#include "tools/frames/render_command.hpp"
#include "tools/plots/plot.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/outputs.hpp"
#include "tools/runs/progress.hpp"
#include "tools/runs/run_record.hpp"
#include "tools/runs/seed_option.hpp"
#include "tools/stress/stress.hpp"
#include "tools/stress/stress_shrink.hpp"

namespace quadplan {
namespace fs = std::filesystem;
namespace {

// The planner stress tests: --planner LABEL picks a compare: row; a scenario that compares
// several and names none is refused, as the search is of one planner.
void choose_planner(Scenario& scenario, const std::string& label) {
  std::string labels;
  for (const ConfigNode& row : scenario.compare) {
    labels += (labels.empty() ? "" : ", ") + planner_label(row);
  }
  if (!label.empty()) {
    for (const ConfigNode& row : scenario.compare) {
      if (planner_label(row) == label) {
        scenario.planner = row;
        scenario.compare.clear();
        return;
      }
    }
    throw InputError("--planner " + printable(label) + ": " + scenario.file +
                     (labels.empty()
                          ? " has no compare: list"
                          : " compares no planner of that label (labels: " + labels + ")"));
  }
  if (!scenario.planner && !scenario.compare.empty()) {
    throw InputError(scenario.error_at(
        "compare", "stress tests one planner and this scenario compares " +
                       std::to_string(scenario.compare.size()) + " (" + labels +
                       "): pick one with --planner LABEL or --set planner={kind: ...}"));
  }
  scenario.compare.clear();
}

std::string number_name(int k) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "%04d", k);
  return buffer;
}

std::string scenario_text(const Scenario& s, const std::string& header) {
  return header + resolved_yaml(with_resolved_planners(s));
}

// Loads the file written and flies it as `quadplan run` would, so every file handed back is
// known to fail the same way with the same trajectory.
EpisodeResult replay(const fs::path& file,
                     const std::function<std::unique_ptr<Planner>()>& planner_factory) {
  const Scenario s = load_scenario(file.string());
  return run_episode(s, 0, planner_factory);
}

// The first decision at which the replay's action (its direction, exactly) differs from the
// search's, or -1: a planner that is not deterministic given the episode's seed diverges there.
int first_divergence(const std::vector<Eigen::Vector3d>& directions,
                     const EpisodeResult& replayed) {
  const std::size_t n =
      std::min(directions.size(), static_cast<std::size_t>(std::max(0, replayed.steps)));
  for (std::size_t k = 0; k < n; ++k) {
    if (replayed.trajectory[k].direction != directions[k]) return static_cast<int>(k);
  }
  // One ended sooner: the shorter one's end is where they part.
  return directions.size() == static_cast<std::size_t>(replayed.steps) ? -1 : static_cast<int>(n);
}

struct SavedFailure {
  const StressEpisode* episode = nullptr;
  std::string file;
  Scenario scenario;
  EpisodeResult replayed;
  std::optional<ShrinkResult> shrunk;
  std::string shrunk_file;
  bool shrunk_replays = false;
};

std::string progress_csv(const std::vector<ProgressRow>& rows) {
  std::ostringstream out;
  out << "episodes,failures,best_robustness_m,elite_level_m\n";
  for (const ProgressRow& r : rows) {
    out << r.episodes << "," << r.failures << "," << format_number(r.best_robustness) << ","
        << (std::isnan(r.level) ? std::string("") : format_number(r.level)) << "\n";
  }
  return out.str();
}

// Failures found against episodes flown, and the best robustness so far on a second axis, under
// the estimate of P(failure) with its interval; a dotted line where the method's levels end
// (cem's search before its importance-sampling phase, subset's levels before its chains in the
// failure region), after which failures come faster by design, not at a rate of the prior. The
// rows go into the script as data (a datablock), never a path.
void plot_progress(const fs::path& dir, const std::vector<ProgressRow>& rows,
                   const std::string& title, const FailureEstimate& estimate) {
  std::ostringstream script;
  const auto g3 = [](double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", v);
    return std::string(text);
  };
  const std::string p = "P(failure) = " + g3(estimate.estimate) + ", 95% interval " +
                        g3(estimate.ci_low) + " to " + g3(estimate.ci_high) + " (" +
                        estimate.estimator + ", " + std::to_string(estimate.episodes) +
                        " episodes)";
  // The estimate on a line of its own under the title (a quoted text holds no newline).
  script << "set tmargin 5\nset title " << gnuplot_quoted(title) << " noenhanced offset 0, 1\n"
         << "set label " << gnuplot_quoted(p)
         << " at graph 0.5, graph 1 center offset 0, 1.2 noenhanced\n"
         << "set xlabel 'episodes flown'\nset ylabel 'failures found (so far)'\n"
         << "set y2label 'best robustness (m)'\nset y2tics\nset ytics nomirror\n"
         << "set key top left\nset grid\nset xrange [0:*]\nset yrange [0:*]\n";
  int levels_end = -1;
  for (const ProgressRow& r : rows) {
    if (!std::isnan(r.level)) levels_end = r.episodes;
  }
  if (levels_end > 0 && levels_end < rows.back().episodes) {
    script << "set arrow from " << levels_end << ", graph 0 to " << levels_end
           << ", graph 1 nohead dt 3 lw 1.5\n"
           << "set label 'levels end: the search before, sampling of failures after' at "
           << levels_end << ", graph 0.5 rotate by 90 offset -1, 0 center noenhanced\n";
  }
  script << "$progress << EOD\n";
  for (const ProgressRow& r : rows) {
    script << r.episodes << ' ' << r.failures << ' ' << format_number(r.best_robustness) << '\n';
  }
  script << "EOD\n"
         << "plot $progress using 1:2 with linespoints lw 2 pt 7 title 'failures found', "
         << "$progress using 1:3 axes x1y2 with lines lw 2 dt 2 title 'best robustness'\n";
  plot_png(dir / "failures.png", script.str());
}

nlohmann::json estimate_json(const FailureEstimate& e) {
  return {{"estimate", e.estimate}, {"ci95", {e.ci_low, e.ci_high}}, {"estimator", e.estimator},
          {"episodes", e.episodes}, {"failures", e.failures},        {"details", e.details}};
}

std::string table(const std::string& method, const StressResult& r, double wall) {
  std::ostringstream out;
  char p[96];
  if (r.estimate.failures == 0) {
    std::snprintf(p, sizeof p, "none found (< %.3g)", r.estimate.ci_high);
  } else {
    std::snprintf(p, sizeof p, "%.3g (%.3g-%.3g)", r.estimate.estimate, r.estimate.ci_low,
                  r.estimate.ci_high);
  }
  out << "| method | episodes | failures | distinct | first failure at | P(failure) (95% CI) | "
         "estimator | wall (s) |\n|---|---|---|---|---|---|---|---|\n"
      << "| " << method << " | " << r.episodes_simulated << " | " << r.failures_found << " | "
      << r.distinct_failures << " | "
      << (r.episodes_to_first_failure > 0 ? std::to_string(r.episodes_to_first_failure) : "-")
      << " | " << p << " | " << r.estimate.estimator << " | "
      << format_number(std::round(wall * 100) / 100) << " |\n";
  return out.str();
}

}  // namespace

CLI::App* add_stress_command(CLI::App& app, StressArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "stress",
      "search for the episodes where the scenario's planner fails; save them as scenarios");
  cmd->add_option("scenario", args.scenario, "scenario file (YAML)")->required();
  cmd->add_option("--method", args.method, "random, cem or subset (see docs/stress-testing.md)");
  cmd->add_option("--episodes", args.episodes, "simulation budget: episodes flown, shrinking apart")
      ->check(CLI::Range(1, 10000000));
  cmd->add_option("--seed", args.seed, "scenario seed (0 to 2^64 - 1)")->check(seed_validator());
  cmd->add_option("--threads", args.threads, "worker threads")->check(CLI::Range(1, 256));
  cmd->add_option("--failure", args.failure,
                  "outcomes that count as failures: collision,out_of_bounds[,time_limit]");
  cmd->add_flag("--shrink", args.shrink, "make each kept failure minimal (failures/NNNN-min.yaml)");
  cmd->add_option("--shrink-episodes", args.shrink_episodes,
                  "episodes shrinking may fly per failure")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--render", args.render, "draw the K most severe failures (PNG, MP4)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--keep", args.keep,
                  "most severe distinct failures saved (ast: and the most likely one)")
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--planner", args.planner, "the compare: row to test, by label");
  cmd->add_option("--param", args.params, "a method parameter: key=value (repeatable)");
  cmd->add_option("--out", args.out, "output folder (default out/<scenario name>-stress)");
  cmd->add_option("--set", args.sets, "override a field: key.path=value (repeatable)");
  cmd->add_flag("--force", args.force, "replace a non-empty output folder quadplan wrote");
  cmd->add_flag("--quiet", args.quiet, "no progress bar");
  return cmd;
}

int command_stress(const StressArgs& args) {
  std::vector<std::string> overrides = args.sets;
  if (!args.seed.empty()) overrides.push_back("seed=" + args.seed);
  Scenario scenario = load_scenario(args.scenario, overrides);
  choose_planner(scenario, args.planner);
  if (args.planner_factory) {
    YAML::Node section(YAML::NodeType::Map);
    section["kind"] = "python";
    section["class"] = args.planner_class;
    scenario.planner = ConfigNode::root(section, scenario.file);
  } else {
    // A bad planner section, or trees that would not fit the memory limit over the threads,
    // before anything runs.
    make_planner(scenario.planner, scenario, std::max(1, args.threads));
  }

  const StressMethodKind& kind = stress_method(args.method);
  const ConfigNode params = method_params(args.params);
  const std::unique_ptr<StressMethod> method = kind.make(params);
  const YAML::Node method_resolved = kind.resolve(method_params(args.params));
  StressOptions options;
  options.episodes = args.episodes;
  options.threads = args.threads;
  options.failure = parse_failure_kinds(args.failure);
  options.keep = args.keep;
  options.planner_factory = args.planner_factory;
  if (args.render > args.keep) {
    throw InputError("--render " + std::to_string(args.render) + ": only --keep " +
                     std::to_string(args.keep) + " failures are kept");
  }
  OutputFolder out(
      args.out.empty() ? fs::path("out") / (scenario.name + "-stress") : fs::path(args.out),
      args.force);
  const auto begin = std::chrono::steady_clock::now();

  Progress progress(!args.quiet);
  options.on_episode_done = [&](int done, int total) { progress.update(done, total); };
  const StressResult result = run_stress(scenario, *method, options);

  // Each kept failure as a scenario of its own, replayed from the file written.
  const fs::path dir = out.staging();
  fs::create_directories(dir / "failures");
  std::vector<SavedFailure> saved(result.kept.size());
  for (std::size_t k = 0; k < result.kept.size(); ++k) {
    const StressEpisode& e = result.kept[k];
    SavedFailure& f = saved[k];
    f.episode = &e;
    f.file = "failures/" + number_name(static_cast<int>(k)) + ".yaml";
    f.scenario = layout_scenario(scenario, e.index, *e.layout,
                                 scenario.name + "-stress-" + number_name(static_cast<int>(k)));
    write_file(dir / f.file,
               scenario_text(f.scenario,
                             "# Failure " + std::to_string(k) + " of quadplan stress (episode " +
                                 std::to_string(e.index) + ": " + outcome_name(e.outcome) + ")\n"));
  }
  std::atomic<int> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  // Planners are built on this thread: reading a section is not thread-safe.
  const int threads = std::max(1, std::min<int>(args.threads, saved.size()));
  std::vector<std::unique_ptr<Planner>> planners;
  std::vector<std::unique_ptr<Environment>> envs;
  if (args.shrink) {
    for (int t = 0; t < threads; ++t) {
      planners.push_back(args.planner_factory ? args.planner_factory()
                                              : make_planner(scenario.planner, scenario, threads));
      envs.push_back(std::make_unique<Environment>(scenario));
      envs.back()->set_clearance_source(planners.back()->clearance_source());
    }
  }
  Progress shrink_progress(!args.quiet && args.shrink, "failures replayed and shrunk");
  std::atomic<int> done{0};
  std::mutex text_mutex;
  auto work = [&](int t) {
    try {
      for (std::size_t k = next++; k < saved.size(); k = next++) {
        SavedFailure& f = saved[k];
        f.replayed = replay(dir / f.file, args.planner_factory);
        if (args.shrink) {
          // A candidate is what its file would load as: written and read back, as replay does.
          const fs::path scratch =
              dir / ("failures/." + number_name(static_cast<int>(k)) + ".yaml");
          const auto loadable = [&](const Scenario& candidate) {
            std::string text;
            {
              // The planner section is shared by every thread's scenario: reading it is not
              // thread-safe.
              std::lock_guard<std::mutex> lock(text_mutex);
              text = scenario_text(candidate, "");
            }
            fs::remove(scratch);  // write_file creates, never replaces
            write_file(scratch, text);
            try {
              load_scenario(scratch.string());
              return true;
            } catch (const InputError&) {
              return false;
            }
          };
          f.shrunk = shrink_failure(f.scenario, f.episode->outcome, args.shrink_episodes, *envs[t],
                                    *planners[t], loadable);
          fs::remove(scratch);
        }
        shrink_progress.update(++done, static_cast<int>(saved.size()));
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = static_cast<int>(saved.size());
    }
  };
  // A replay reads its own file, so its planner is built from a section no other thread reads.
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) workers.emplace_back(work, t);
  work(0);
  for (auto& w : workers) w.join();
  if (failure) std::rethrow_exception(failure);

  int shrink_episodes = 0;
  for (std::size_t k = 0; k < saved.size(); ++k) {
    SavedFailure& f = saved[k];
    if (!f.shrunk) continue;
    shrink_episodes += f.shrunk->episodes;
    f.shrunk_file = "failures/" + number_name(static_cast<int>(k)) + "-min.yaml";
    f.shrunk->scenario.name += "-min";
    write_file(dir / f.shrunk_file,
               scenario_text(f.shrunk->scenario,
                             "# Failure " + std::to_string(k) + " of quadplan stress, shrunk (" +
                                 std::to_string(f.shrunk->obstacles) + " of " +
                                 std::to_string(f.episode->obstacles) + " spheres)\n"));
    f.shrunk_replays = replay(dir / f.shrunk_file, args.planner_factory).trajectory_hash ==
                       f.shrunk->trajectory_hash;
  }

  write_file(dir / "progress.csv", progress_csv(result.progress));
  plot_progress(dir, result.progress,
                scenario.name + ": " + planner_label(scenario.planner) + ", " + args.method,
                result.estimate);

  if (args.render > 0) {
    EpisodeVideo how;
    how.halo = true;
    for (int k = 0; k < args.render && k < static_cast<int>(saved.size()); ++k) {
      EpisodeResult shown = saved[k].replayed;
      shown.index = k;  // render/episode-K.png is failures/000K.yaml
      render_episode(saved[k].scenario, shown, dir / "render", how);
    }
  }

  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  nlohmann::json failures = nlohmann::json::array();
  for (const SavedFailure& f : saved) {
    const StressEpisode& e = *f.episode;
    nlohmann::json row = {{"file", f.file},
                          {"episode", e.index},
                          {"outcome", outcome_name(e.outcome)},
                          {"robustness", e.robustness},
                          {"log_likelihood", e.log_likelihood},
                          {"noise_log_likelihood", e.noise_log_likelihood},
                          {"obstacles", e.obstacles},
                          {"trajectory_hash", hash_hex(e.trajectory_hash)},
                          {"replays", f.replayed.trajectory_hash == e.trajectory_hash &&
                                          f.replayed.outcome == e.outcome}};
    if (f.replayed.outcome == Outcome::kPlannerError)
      row["planner_error"] = f.replayed.planner_error;
    const int diverged = first_divergence(e.directions, f.replayed);
    row["diverged_at_decision"] =
        diverged >= 0 ? nlohmann::json(diverged) : nlohmann::json(nullptr);
    if (diverged >= 0 && args.report) {
      std::cerr << "quadplan stress: warning: " << f.file << " replays differently from decision "
                << diverged << " on: the planner is not deterministic given the episode's seed\n";
    }
    if (f.shrunk) {
      row["shrunk_file"] = f.shrunk_file;
      row["shrunk_obstacles"] = f.shrunk->obstacles;
      row["shrink_episodes"] = f.shrunk->episodes;
      row["shrunk_replays"] = f.shrunk_replays;
    }
    failures.push_back(row);
  }
  nlohmann::json summary = {
      {"scenario", scenario.name},
      {"scenario_file", scenario.file},
      {"planner", to_json(resolved_planner_section(scenario.planner))},
      {"method", {{"name", kind.name}, {"parameters", to_json(method_resolved)}}},
      {"seed", scenario.seed},
      {"threads", args.threads},
      {"failure_kinds", options.failure.text()},
      {"episodes_simulated", result.episodes_simulated},
      {"shrink_episodes", shrink_episodes},
      {"failures_found", result.failures_found},
      {"distinct_failures", result.distinct_failures},
      {"episodes_to_first_failure", result.episodes_to_first_failure > 0
                                        ? nlohmann::json(result.episodes_to_first_failure)
                                        : nlohmann::json(nullptr)},
      {"layouts_refused", result.layouts_refused},
      {"failure_probability", estimate_json(result.estimate)},
      {"failures", failures},
      {"most_likely_failure", result.most_likely >= 0
                                  ? nlohmann::json(saved[result.most_likely].file)
                                  : nlohmann::json(nullptr)},
      {"wall_time_s", wall},
      // Episodes differ in length (a chain near failure flies longer ones): the rate of
      // decisions compares methods' throughput where episodes per second cannot.
      {"decisions", result.decisions},
      {"decisions_per_s", wall > 0 ? result.decisions / wall : 0.0},
      {"record", run_record()},
  };
  write_file(dir / "summary.json", json_text(summary, 2) + "\n");
  out.commit();
  if (!args.report) return 0;
  std::cout << table(kind.name, result, wall);
  if (args.shrink) {
    std::cout << "shrinking flew " << shrink_episodes << " episodes besides the budget\n";
  }
  std::cout << "results in " << display_path(out.path()) << "/\n";
  return 0;
}

}  // namespace quadplan
