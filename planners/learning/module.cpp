// The learning module's entry point, `train`, and what the two trainers share.
#include <unistd.h>

#include <cstdio>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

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
    end.terminal_value = step.outcome == Outcome::kReached ? 1.0 / (1.0 - gamma) : 0.0;
  }
  return end;
}

namespace {
constexpr std::size_t kRecentEpisodes = 50;
}

void EpisodeStats::add(bool success, double episode_return) {
  recent_.emplace_back(success, episode_return);
  if (recent_.size() > kRecentEpisodes) recent_.pop_front();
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

LearningCurve::LearningCurve(const fs::path& file, bool append)
    : out_(file, append ? std::ios::app : std::ios::trunc) {
  if (!out_) throw std::runtime_error("cannot write " + file.string());
  if (!append) out_ << "env_steps,episodes,mean_return,success_rate,loss,exploration,extra\n";
}

void LearningCurve::add(long long steps, const EpisodeStats& stats, double loss, double exploration,
                        double extra) {
  out_ << steps << ',' << stats.episodes() << ',' << std::setprecision(6) << stats.mean_return()
       << ',' << stats.success_rate() << ',' << loss << ',' << exploration << ',' << extra << '\n';
  out_.flush();
}

void show_progress(const TrainSetup& setup, long long steps, long long total,
                   const EpisodeStats& stats) {
  if (setup.options.quiet || !::isatty(2)) return;
  std::fprintf(stderr, "\r%s %s: %lld/%lld steps, %lld episodes, success %.2f (last %zu)   ",
               setup.options.algo.c_str(), setup.options.net.c_str(), steps, total,
               stats.episodes(), stats.success_rate(), kRecentEpisodes);
  if (steps >= total) std::fputc('\n', stderr);
}

void save_checkpoint(const TrainSetup& setup, const Model& model,
                     torch::optim::Optimizer& optimizer, const Checkpoint& checkpoint) {
  save_model((setup.out / "checkpoint.pt").string(), model);
  const fs::path optimizer_file = setup.out / "optimizer.pt";
  const fs::path temp = setup.out / ".optimizer.pt.tmp";
  torch::save(optimizer, temp.string());
  fs::rename(temp, optimizer_file);
  std::ofstream counters(setup.out / ".checkpoint.json.tmp");
  counters << nlohmann::json{{"steps", checkpoint.steps}, {"episodes", checkpoint.episodes}}.dump()
           << "\n";
  counters.close();
  fs::rename(setup.out / ".checkpoint.json.tmp", setup.out / "checkpoint.json");
}

Checkpoint load_checkpoint(const TrainSetup& setup, Model& model,
                           torch::optim::Optimizer& optimizer) {
  const fs::path file = setup.out / "checkpoint.pt";
  Model loaded = load_model(file.string());
  if (describe(loaded.spec) != describe(model.spec) || loaded.spec.hidden != model.spec.hidden) {
    throw InputError(file.string() + ": holds a " + describe(loaded.spec) + ", not the " +
                     describe(model.spec) + " asked for");
  }
  model.net = loaded.net;
  model.normalizer = loaded.normalizer;
  model.net->train();
  Checkpoint checkpoint;
  try {
    // The optimizer's state refers to the parameters it was built on: rebuild it on the new ones.
    optimizer.param_groups().front().params() = model.net->parameters();
    torch::load(optimizer, (setup.out / "optimizer.pt").string());
    std::ifstream counters(setup.out / "checkpoint.json");
    const nlohmann::json json = nlohmann::json::parse(counters);
    checkpoint.steps = json.at("steps");
    checkpoint.episodes = json.at("episodes");
  } catch (const std::exception& e) {
    throw InputError((setup.out / "checkpoint.json").string() + ": cannot resume (" + e.what() +
                     ")");
  }
  return checkpoint;
}

NetSpec training_spec(const TrainSetup& setup, int hidden, double gamma) {
  NetSpec spec;
  spec.algo = setup.options.algo;
  spec.net = setup.options.net;
  spec.rays = setup.scenario.sensor.rays;
  spec.hidden = hidden;
  spec.gamma = gamma;
  return spec;
}

void prepare_output(const TrainSetup& setup) {
  fs::create_directories(setup.out);
  std::ofstream resolved(setup.out / "scenario.yaml");
  resolved << resolved_yaml(setup.scenario) << "\n";
}

namespace {

ConfigNode read_params(const std::vector<std::string>& params) {
  YAML::Node map(YAML::NodeType::Map);
  std::map<std::string, std::string> where;
  for (const std::string& text : params) {
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError("--param " + text + ": expected key=value");
    }
    const std::string key = text.substr(0, eq);
    YAML::Node value;
    try {
      value = YAML::Load(text.substr(eq + 1));
    } catch (const YAML::Exception&) {
      throw InputError("--param " + text + ": the value is not valid YAML");
    }
    map[key] = value;
    where[key] = "--param " + text;
  }
  return ConfigNode::root(map, "--param", where);
}

}  // namespace

int train(const TrainOptions& options) {
  if (options.algo != "dqn" && options.algo != "ppo") {
    throw InputError("--algo " + options.algo + ": expected dqn or ppo");
  }
  const std::vector<std::string> nets = network_names(options.algo);
  if (std::find(nets.begin(), nets.end(), options.net) == nets.end()) {
    std::string list;
    for (const std::string& n : nets) list += (list.empty() ? "" : ", ") + n;
    throw InputError("--net " + options.net + ": " + options.algo + " trains " + list);
  }
  TrainSetup setup{load_scenario(options.scenario, options.sets), options,
                   options.out.empty()
                       ? fs::path("out") / ("train-" + options.algo + "-" + options.net)
                       : fs::path(options.out),
                   read_params(options.params)};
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
  return options.algo == "dqn" ? train_dqn(setup) : train_ppo(setup);
}

}  // namespace quadplan::learning
