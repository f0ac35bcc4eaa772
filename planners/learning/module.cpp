// The learning module's entry point, `train`, and what the two trainers share.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "planners/learning/checked_write.hpp"
#include "planners/learning/checkpoint_file.hpp"
#include "planners/learning/training.hpp"
#include "world/random.hpp"

namespace quadplan::learning {
namespace fs = std::filesystem;

std::uint64_t training_episode_seed(std::uint64_t seed, std::uint64_t index) {
  return episode_seed(mix64(seed ^ 0x747261696e696e67ULL), index);  // "training"
}

StepEnd step_end(const StepResult& step, double gamma) {
  StepEnd end;
  end.episode_over = step.terminated || step.truncated;
  if (step.terminated) {
    end.bootstrap = false;
    end.terminal_value = step.outcome == Outcome::kReached ? goal_value(gamma) : 0.0;
  }
  return end;
}

void EpisodeStats::add(bool success, double episode_return) {
  recent_.emplace_back(success, episode_return);
  if (recent_.size() > window_) recent_.pop_front();
  ++episodes_;
}

double EpisodeStats::success_rate() const {
  if (recent_.empty()) return 0.0;
  double n = 0;
  for (const auto& [success, r] : recent_) n += success;
  return n / recent_.size();
}

double EpisodeStats::mean_return() const {
  if (recent_.empty()) return 0.0;
  double sum = 0;
  for (const auto& [success, r] : recent_) sum += r;
  return sum / recent_.size();
}

namespace {

constexpr const char* kCurveHeader =
    "env_steps,episodes,mean_return,success_rate,loss,exploration,extra";
// distil's rows: one expert label per step flown; success and return of the held-out validation
// episodes the student flies alone; the expert's share of the steps; the student's agreement
// with the expert on its last minibatches.
constexpr const char* kDistilCurveHeader =
    "expert_labels,episodes,validation_return,validation_success,loss,expert_share,agreement";

std::string curve_header(const TrainSetup& setup) {
  return setup.options.algo == "distil" ? kDistilCurveHeader : kCurveHeader;
}
constexpr std::uintmax_t kMaxCurveBytes = 256u << 20;
constexpr std::size_t kMaxCurveLine = 1024;

[[noreturn]] void cannot_write(const fs::path& file) {
  throw std::runtime_error(file.string() + ": cannot write: " + std::strerror(errno));
}

void write_all(int fd, const std::string& text, const fs::path& file) {
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = ENOSPC;
      cannot_write(file);
    }
    done += static_cast<std::size_t>(n);
  }
}

// learning_curve.csv's header and rows up to `steps`. An earlier interrupted run may have left
// rows past its checkpoint, followed by the resumed run's repeat of them: a row at or before an
// earlier one replaces the rows from its step on, so what is kept is the history that led here.
std::string curve_up_to(const fs::path& file, long long steps, const std::string& header) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return header + "\n";
  const std::string text = read_input(file, kMaxCurveBytes, "a learning curve");
  std::vector<std::pair<long long, std::string>> kept;
  std::size_t begin = 0;
  for (int line = 1; begin < text.size(); ++line) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    const std::string row = text.substr(begin, end - begin);
    begin = end + 1;
    const std::string where = file.string() + ":" + std::to_string(line) + ": ";
    if (row.size() > kMaxCurveLine) {
      throw InputError(where + "line longer than " + std::to_string(kMaxCurveLine) + " characters");
    }
    if (line == 1) {
      if (row != header) {
        throw InputError(where + "header: expected '" + header + "'");
      }
      continue;
    }
    if (row.empty()) continue;
    if (std::count(row.begin(), row.end(), ',') != 6) {
      throw InputError(where + "expected 7 fields");
    }
    const std::string first = row.substr(0, row.find(','));
    long long at = 0;
    const auto [stop, error] = std::from_chars(first.data(), first.data() + first.size(), at);
    if (error != std::errc() || stop != first.data() + first.size() || at <= 0) {
      throw InputError(where + "env_steps: expected a whole number > 0, got '" + first + "'");
    }
    while (!kept.empty() && kept.back().first >= at) kept.pop_back();
    kept.emplace_back(at, row);
  }
  std::string curve = header + "\n";
  for (const auto& [at, row] : kept) {
    if (at <= steps) curve += row + "\n";
  }
  return curve;
}

}  // namespace

LearningCurve::LearningCurve(const TrainSetup& setup, const Checkpoint& resumed)
    : file_(setup.out / "learning_curve.csv") {
  // Resuming rewrites the curve (through the temporary folder) to end at the checkpoint.
  write_output(setup, "learning_curve.csv",
               setup.options.resume ? resumed.curve : curve_header(setup) + "\n");
  fd_ = ::open(file_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) cannot_write(file_);
}

LearningCurve::~LearningCurve() {
  if (fd_ >= 0) ::close(fd_);
}

void LearningCurve::add(long long steps, const EpisodeStats& stats, double loss, double exploration,
                        double extra) {
  std::ostringstream row;
  row << steps << ',' << stats.episodes() << ',' << std::setprecision(6) << stats.mean_return()
      << ',' << stats.success_rate() << ',' << loss << ',' << exploration << ',' << extra << '\n';
  write_all(fd_, row.str(), file_);
}

void show_progress(const TrainSetup& setup, long long steps, long long total,
                   const EpisodeStats& stats) {
  if (setup.options.quiet || !::isatty(2)) return;
  std::fprintf(stderr, "\r%s %s: %lld/%lld steps, %lld episodes, success %.2f (last %zu)   ",
               setup.options.algo.c_str(), setup.options.net.c_str(), steps, total,
               stats.episodes(), stats.success_rate(), stats.window());
  if (steps >= total) std::fputc('\n', stderr);
}

void write_output(const TrainSetup& setup, const std::string& name, const std::string& bytes) {
  write_file_checked(setup.out / name, bytes, temp_folder(setup) / name);
}

void save_checkpoint(const TrainSetup& setup, const Model& model,
                     torch::optim::Optimizer& optimizer, const Checkpoint& checkpoint) {
  // Everything is serialised in memory first: torch's file writer throws from a destructor
  // (std::terminate) when the disk is full.
  const std::string model_file = model_bytes(model);
  std::ostringstream optimizer_file;
  torch::save(optimizer, optimizer_file);
  const std::string counters =
      nlohmann::json{{"steps", checkpoint.steps}, {"episodes", checkpoint.episodes}}.dump() + "\n";
  // checkpoint.json last: it names the step the other two hold.
  write_output(setup, "checkpoint.pt", model_file);
  write_output(setup, "optimizer.pt", std::move(optimizer_file).str());
  write_output(setup, "checkpoint.json", counters);
}

Checkpoint load_checkpoint(const TrainSetup& setup, Model& model,
                           torch::optim::Optimizer& optimizer, long long total_steps,
                           long long max_episodes) {
  // The counters first: they are the cheapest to check.
  const CheckpointCounters counters =
      read_checkpoint_counters(setup.out / "checkpoint.json", total_steps, max_episodes);
  Checkpoint checkpoint;
  checkpoint.steps = counters.steps;
  checkpoint.episodes = counters.episodes;

  const fs::path file = setup.out / "checkpoint.pt";
  Model loaded = load_model(file.string());
  if (describe(loaded.spec) != describe(model.spec) || loaded.spec.hidden != model.spec.hidden) {
    throw InputError(file.string() + ": holds a " + describe(loaded.spec) + ", not the " +
                     describe(model.spec) + " asked for");
  }
  model.net = loaded.net;
  model.normalizer = loaded.normalizer;
  model.net->train();
  const fs::path optimizer_file = setup.out / "optimizer.pt";
  // Adam keeps two tensors per parameter: about twice the model.
  input_size(optimizer_file, 3 * kMaxModelBytes, "an optimizer state");
  try {
    // The optimizer's state refers to the parameters it was built on: rebuild it on the new ones.
    optimizer.param_groups().front().params() = model.net->parameters();
    torch::load(optimizer, optimizer_file.string());
  } catch (const std::exception& e) {
    throw InputError(optimizer_file.string() + ": cannot resume (torch cannot read it)");
  }
  // Loading replaces Adam's moment tensors whatever their shapes: they must fit the parameters.
  for (const torch::Tensor& p : optimizer.param_groups().front().params()) {
    const auto it = optimizer.state().find(c10::guts::to_string(p.unsafeGetTensorImpl()));
    if (it == optimizer.state().end()) continue;
    const auto* adam = dynamic_cast<const torch::optim::AdamParamState*>(it->second.get());
    const bool fits = adam && adam->step() >= 0 && adam->exp_avg().sizes() == p.sizes() &&
                      adam->exp_avg_sq().sizes() == p.sizes() &&
                      torch::isfinite(adam->exp_avg()).all().item<bool>() &&
                      torch::isfinite(adam->exp_avg_sq()).all().item<bool>();
    if (!fits) {
      throw InputError(optimizer_file.string() + ": its state does not fit " + file.string() +
                       "'s parameters (not saved with it?)");
    }
  }
  checkpoint.curve =
      curve_up_to(setup.out / "learning_curve.csv", checkpoint.steps, curve_header(setup));
  return checkpoint;
}

NetSpec training_spec(const TrainSetup& setup, int hidden, double gamma) {
  NetSpec spec;
  spec.algo = setup.options.algo;
  spec.net = setup.options.net;
  spec.rays = setup.scenario.sensor.rays;
  if (spec.rays > kMaxRays) {
    const auto at = setup.scenario.locations.find("sensor.rays");
    throw InputError((at == setup.scenario.locations.end() ? setup.options.scenario : at->second) +
                     ": sensor.rays: a learned planner takes at most " + std::to_string(kMaxRays) +
                     " rays, got " + std::to_string(spec.rays));
  }
  if (hidden > kMaxHidden) {
    throw InputError("--param hidden=" + std::to_string(hidden) + ": hidden: must be at most " +
                     std::to_string(kMaxHidden));
  }
  spec.hidden = hidden;
  spec.gamma = gamma;
  return spec;
}

void prepare_output(const TrainSetup& setup) {
  fs::create_directories(setup.out);
  // A temporary folder left by a process that was killed holds nothing to keep.
  fs::remove_all(temp_folder(setup));
  fs::create_directory(temp_folder(setup));
  write_output(setup, "scenario.yaml", resolved_yaml(setup.scenario) + "\n");
}

int train(const TrainOptions& options) {
  if (options.algo != "dqn" && options.algo != "ppo" && options.algo != "distil") {
    throw InputError("--algo " + options.algo + ": expected dqn, ppo or distil");
  }
  // distil's students are ppo networks (a policy and a value head).
  const std::vector<std::string> nets =
      network_names(options.algo == "distil" ? "ppo" : options.algo);
  if (std::find(nets.begin(), nets.end(), options.net) == nets.end()) {
    std::string list;
    for (const std::string& n : nets) list += (list.empty() ? "" : ", ") + n;
    throw InputError("--net " + options.net + ": " + options.algo + " trains " + list);
  }
  TrainSetup setup{load_scenario(options.scenario, options.sets), options,
                   options.out.empty()
                       ? fs::path("out") / ("train-" + options.algo + "-" + options.net)
                       : fs::path(options.out),
                   key_value_section(options.params, "--param")};
  if (setup.scenario.task.actions == ActionSpace::kContinuous) {
    throw InputError(setup.scenario.error_at(
        "task.actions",
        "continuous, but quadplan train learns the seed's 7 discrete actions; "
        "train a continuous policy in Python on quadplan.Env (a Box action space)"));
  }
  if (options.resume) {
    if (!fs::is_regular_file(setup.out / "checkpoint.pt")) {
      throw InputError("--resume: " + (setup.out / "checkpoint.pt").string() + " does not exist");
    }
  } else if (fs::exists(setup.out) && !fs::is_empty(setup.out)) {
    throw InputError(setup.out.string() +
                     ": output folder exists and is not empty (use --resume to continue)");
  }
  // One intra-op thread: results do not depend on the machine, and environments use the cores.
  torch::set_num_threads(1);
  torch::manual_seed(options.seed);
  std::error_code ec;
  const bool out_existed = fs::exists(setup.out, ec);
  try {
    const int status = options.algo == "dqn"   ? train_dqn(setup)
                       : options.algo == "ppo" ? train_ppo(setup)
                                               : train_distil(setup);
    fs::remove_all(temp_folder(setup));
    return status;
  } catch (...) {
    fs::remove_all(temp_folder(setup), ec);
    // A fresh run that failed before its first checkpoint leaves nothing to resume from: remove
    // what it wrote (the folder was empty or absent). A checkpoint is kept for --resume.
    if (!options.resume && !fs::exists(setup.out / "checkpoint.json", ec)) {
      if (!out_existed) {
        fs::remove_all(setup.out, ec);
      } else {
        for (const char* name : {"scenario.yaml", "learning_curve.csv", "checkpoint.pt",
                                 "optimizer.pt", "model.pt", "labels.pt"}) {
          fs::remove(setup.out / name, ec);
        }
      }
    }
    throw;
  }
}

}  // namespace quadplan::learning
