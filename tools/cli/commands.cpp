#include "tools/cli/commands.hpp"

#include <CLI/CLI.hpp>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iostream>

#include "agents/config_node.hpp"
#include "agents/scenario.hpp"
#include "planners/registry.hpp"
#include "tools/bench/bench_command.hpp"
#include "tools/bench/merge_command.hpp"
#include "tools/bench/plot_command.hpp"
#include "tools/bench/results_db.hpp"
#include "tools/cli/schema_command.hpp"
#include "tools/cli/train_command.hpp"
#include "tools/cli/usage.hpp"
#include "tools/frames/render_command.hpp"
#include "tools/mpi/mpi_runner.hpp"
#include "tools/runs/extract_command.hpp"
#include "tools/runs/learning_loader.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/outputs.hpp"
#include "tools/runs/progress.hpp"
#include "tools/runs/result_table.hpp"
#include "tools/runs/run_folder.hpp"
#include "tools/runs/run_record.hpp"
#include "tools/runs/run_writer.hpp"
#include "tools/runs/runner.hpp"
#include "tools/runs/seed_option.hpp"
#include "tools/runs/signal_cleanup.hpp"
#include "tools/stress/stress_command.hpp"

namespace quadplan {
namespace fs = std::filesystem;
namespace {

struct RunArgs {
  std::string scenario;
  std::string out;
  int episodes = 0;  // 0: the scenario's
  std::string seed;  // empty: the scenario's
  int threads = 1;
  std::vector<std::string> sets;
  bool force = false;
  bool quiet = false;
  int render = 0;                    // draw the first N episodes into render/ (PNG and MP4)
  std::string shard;                 // "K/N"; empty: the whole run
  std::string trajectories = "all";  // which episodes keep their trajectory files
  bool resume = false;
};

// --episodes and --seed are overrides like --set, so they get the file's checks.
std::vector<std::string> overrides_of(const RunArgs& args) {
  std::vector<std::string> overrides = args.sets;
  if (args.episodes != 0) overrides.push_back("episodes=" + std::to_string(args.episodes));
  if (!args.seed.empty()) overrides.push_back("seed=" + args.seed);
  return overrides;
}

int command_run(const RunArgs& args) {
  const Scenario scenario = load_scenario(args.scenario, overrides_of(args));
  make_planner(scenario.planner, scenario);  // reject a bad planner section before anything runs
  RunWriterOptions writing;
  writing.threads = args.threads;
  writing.trajectories = parse_kept_trajectories(args.trajectories);
  if (!args.shard.empty()) writing.shard = parse_shard(args.shard);
  // Plain names, not a structured binding: the lambdas below capture them.
  const std::pair<int, int> block = shard_episodes(scenario.episodes, writing.shard);
  const int first = block.first, end = block.second;
  if (args.render > end - first) {
    throw InputError("--render " + std::to_string(args.render) + ": the run has only " +
                     std::to_string(end - first) + " episodes");
  }
  std::string default_out = scenario.name;
  if (!writing.shard.whole()) {
    default_out += "-shard-" + std::to_string(writing.shard.index) + "-of-" +
                   std::to_string(writing.shard.count);
  }
  // Signals now stop the run and keep what it wrote, for --resume.
  StopOnSignal stop;
  // Claimed before the episodes run, so a second writer is refused at once.
  OutputFolder out(args.out.empty() ? fs::path("out") / default_out : fs::path(args.out),
                   args.force, args.resume);
  RunWriter writer(out.staging(), scenario, writing, out.resumed());
  if (writer.resumed_episodes() > 0 && !args.quiet) {
    std::cerr << "quadplan: resuming " << display_path(out.staging()) << ": "
              << writer.resumed_episodes() << " of " << end - first
              << " episodes were written before\n";
  }

  Progress progress(!args.quiet);
  RunOptions options;
  options.threads = args.threads;
  options.first_episode = writer.next_episode();
  options.end_episode = end;
  options.stop = &stop.flag();
  const int before = writer.resumed_episodes();
  options.on_episode_done = [&](int done, int) { progress.update(before + done, end - first); };
  std::vector<EpisodeResult> rendered;  // the first --render episodes, for the videos
  const auto begin = std::chrono::steady_clock::now();
  stream_episodes(scenario, options, [&](EpisodeResult&& e) {
    writer.write(e);
    if (e.index < first + args.render) rendered.push_back(std::move(e));
  });
  if (stop.requested()) {
    out.keep();
    std::cerr << "quadplan: stopped after " << writer.next_episode() - first << " of "
              << end - first << " episodes; they are kept in " << display_path(out.staging())
              << "\ncontinue with: " << resume_command() << "\n";
    return 128 + stop.signal();
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  const Summary summary = writer.finish(wall);
  // Episodes written by an earlier process are flown again for their videos (the same flight).
  for (int k = 0; k < std::min(args.render, before); ++k) {
    rendered.insert(rendered.begin() + k, run_episode(scenario, first + k));
  }
  // The videos go inside the run folder before it is moved into place: all or nothing.
  render_run(out.staging() / "render", scenario, rendered, args.render, !args.quiet);
  out.commit();
  std::cout << summary_table(scenario, summary);
  std::cout << "results in " << display_path(out.path()) << "/\n";
  return 0;
}

int command_validate(const RunArgs& args) {
  const Scenario scenario = load_scenario(args.scenario, overrides_of(args));
  make_planner(scenario.planner, scenario);
  // The compare: sections too: the loader reads only their labels.
  for (const ConfigNode& section : scenario.compare) make_planner(section, scenario);
  check_layouts(scenario);
  std::cout << resolved_yaml(with_resolved_planners(scenario)) << "\n";
  return 0;
}

// The planner parameter tables of scenarios/README.md, from the declarations (a test compares).
}  // namespace

namespace {

int run_command_line(int argc, char** argv);

}  // namespace

int main_command(int argc, char** argv) {
  install_signal_cleanup();
  // Under mpirun, ranks other than 0 fly episodes for rank 0 and run no command of their own.
  if (mpi::start(argc, argv)) {
    install_learned_planners();
    return mpi::serve();
  }
  return mpi::finish(run_command_line(argc, argv));
}

namespace {

int run_command_line(int argc, char** argv) {
  record_command_line(argc, argv);
  CLI::App app{"quadplan: quadrotor path planning among moving sphere obstacles"};
  app.require_subcommand(1);
  app.set_version_flag("--version", version_line,
                       "Print the version and the git revision and exit");
  RunArgs args;

  CLI::App* run = app.add_subcommand("run", "run a scenario's episodes headless");
  run->add_option("scenario", args.scenario, "scenario file (YAML)")->required();
  run->add_option("--out", args.out, "output folder (default out/<scenario name>)");
  run->add_option("--episodes", args.episodes, "number of episodes")->check(CLI::PositiveNumber);
  run->add_option("--seed", args.seed, "scenario seed (0 to 2^64 - 1)")->check(seed_validator());
  run->add_option("--threads", args.threads, "worker threads")->check(CLI::Range(1, 256));
  run->add_option("--set", args.sets, "override a field: key.path=value (repeatable)");
  run->add_flag("--force", args.force, "replace a non-empty output folder");
  run->add_flag("--quiet", args.quiet, "no progress bar");
  run->add_option("--render", args.render, "draw the first N episodes (PNG, MP4) into render/")
      ->check(CLI::NonNegativeNumber);
  add_scale_options(*run, args.shard, args.trajectories, args.resume);

  CLI::App* validate = app.add_subcommand("validate", "check a scenario and print it resolved");
  validate->add_option("scenario", args.scenario, "scenario file (YAML)")->required();
  validate->add_option("--set", args.sets, "override a field: key.path=value (repeatable)");

  bool markdown = false;
  std::string schema_part = "fields";
  CLI::App* schema = app.add_subcommand("schema",
                                        "print the declared scenario fields, planner and stress "
                                        "method parameters (scenarios/README.md)");
  schema->add_flag("--markdown", markdown, "as markdown tables (the only format so far)");
  schema
      ->add_option("--part", schema_part,
                   "fields (the scenario sections), planners or stress (the stress methods)")
      ->check(CLI::IsMember({"fields", "planners", "stress"}));

  ExtractArgs extract_args;
  CLI::App* extract = add_extract_command(app, extract_args);

  BenchArgs bench_args;
  CLI::App* bench = add_bench_command(app, bench_args);

  MergeArgs merge_args;
  CLI::App* merge = add_merge_command(app, merge_args);

  StressArgs stress_args;
  CLI::App* stress = add_stress_command(app, stress_args);

  PlotArgs plot_args;
  CLI::App* plot = add_plot_command(app, plot_args);

  DbArgs db_args;
  CLI::App* db = add_db_command(app, db_args);

  ExportArgs export_args;
  CLI::App* export_command = add_export_command(app, export_args);

  RenderArgs render_args;
  CLI::App* render = add_render_command(app, render_args);

  learning::TrainOptions train_options;
  CLI::App* train = add_train_command(app, train_options);
  install_learned_planners();

  // No command, as git: the list of them, and a non-zero status since nothing ran.
  if (argc == 1) {
    std::cout << command_list(app);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // A first word that is no command (CLI11 says only "A subcommand is required"). A first word
    // with a dash is left to CLI11: the app has no options of its own but --help and --version.
    if (argv[1][0] != '-' && !names_command(app, argv[1])) {
      std::cerr << unknown_command_message(app, argv[1]) << "\n";
      return 2;
    }
    std::cerr << "quadplan: " << e.what() << " (see quadplan --help)\n";
    return 2;
  }

  try {
    if (run->parsed()) return command_run(args);
    if (validate->parsed()) return command_validate(args);
    if (schema->parsed()) {
      std::cout << markdown_reference(schema_part);
      return 0;
    }
    if (extract->parsed()) return command_extract(extract_args);
    if (bench->parsed()) return command_bench(bench_args);
    if (stress->parsed()) return command_stress(stress_args);
    if (merge->parsed()) return command_merge(merge_args);
    if (render->parsed()) return command_render(render_args);
    if (plot->parsed()) return command_plot(plot_args);
    if (db->parsed()) return command_db(db_args);
    if (export_command->parsed()) return command_export(export_args);
    if (train->parsed()) return command_train(train_options);
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "quadplan: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

}  // namespace quadplan
