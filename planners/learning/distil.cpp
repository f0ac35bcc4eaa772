// DAgger (Ross, Gordon & Bagnell 2011): a tree search distilled into one of the seed's policy
// networks. Each iteration flies training episodes in which every step is the expert's with
// probability beta_i = beta_decay^i and the student's otherwise; the expert labels every state
// visited, the labels are aggregated over all iterations, and the student is refitted on the
// whole set: cross-entropy on the expert's action plus the value head regressed on the discounted
// return that followed (hybrid values its leaves with it). The student is a ppo network, so
// `kind: ppo` flies it and `kind: hybrid` values with it.
#include <algorithm>
#include <array>
#include <cmath>

#include "planners/learning/distil_labels.hpp"
#include "planners/learning/training.hpp"
#include "planners/registry.hpp"
#include "world/random.hpp"

namespace quadplan::learning {
namespace {

struct DistilParams {
  long long steps = 40000;      // environment steps flown for labels (--steps overrides)
  int episodes = 100;           // training episodes per iteration
  std::string expert;           // a compare: label of the scenario; empty: opd-21000, ramped
  bool search_targets = false;  // imitate the expert's search shares, not only its action
  double temperature = 1.0;     // search targets: shares^(1 / temperature), renormalised
  double beta_decay = 0.7;      // the expert's share of steps in iteration i: beta_decay^i
  double noise = 0.0;           // share of steps flown with a random action instead (DART)
  int updates = 4000;           // gradient steps per iteration, on the aggregated labels
  int minibatch = 256;          // labels per gradient step
  double learning_rate = 1e-3;  // Adam
  double gamma = 0.95;          // discount of the value targets
  double value_coef = 0.5;      // value loss weight
  double reconstruction = 1.0;  // vae: reconstruction loss weight
  double kl = 0.01;             // vae: KL weight
  double grad_clip = 1.0;       // gradient norm limit
  int hidden = 256;             // units per hidden layer
  int embed = 32;               // ego_attention: token embedding size
  int heads = 2;                // ego_attention: attention heads (dividing embed)
  int validation = 100;         // held-out episodes flown by the student after each iteration
  bool walls = true;            // ego_attention: the box's faces as tokens (the rays miss them)
  bool geometry = true;         // ego_attention: each token's closest approach as input too
};

DistilParams read_distil_params(const ConfigNode& p, long long steps) {
  DistilParams d;
  d.steps = steps > 0 ? steps : d.steps;
  d.episodes = p.positive_int("episodes", d.episodes);
  d.expert = p.string("expert", d.expert);
  const std::string targets = p.string("targets", "action");
  if (targets != "action" && targets != "search")
    p.child("targets").fail("expected action or search, got '" + targets + "'");
  d.search_targets = targets == "search";
  d.temperature = p.positive("temperature", d.temperature);
  if (d.temperature > 1.0) p.child("temperature").fail("must be at most 1");
  d.beta_decay = p.non_negative("beta_decay", d.beta_decay);
  if (d.beta_decay > 1.0) p.child("beta_decay").fail("must be at most 1");
  d.noise = p.non_negative("noise", d.noise);
  if (d.noise > 1.0) p.child("noise").fail("must be at most 1");
  d.updates = p.positive_int("updates", d.updates);
  d.minibatch = p.positive_int("minibatch", d.minibatch);
  d.learning_rate = p.positive("lr", d.learning_rate);
  d.gamma = p.positive("gamma", d.gamma);
  if (d.gamma >= 1.0) p.child("gamma").fail("must be below 1");
  d.value_coef = p.non_negative("value_coef", d.value_coef);
  d.reconstruction = p.non_negative("reconstruction", d.reconstruction);
  d.kl = p.non_negative("kl", d.kl);
  d.grad_clip = p.positive("grad_clip", d.grad_clip);
  d.hidden = p.positive_int("hidden", d.hidden);
  d.embed = p.positive_int("embed", d.embed);
  d.heads = p.positive_int("heads", d.heads);
  if (d.embed > kMaxEmbed) p.child("embed").fail("must be at most " + std::to_string(kMaxEmbed));
  if (d.heads > kMaxHeads || d.embed % d.heads != 0) {
    (p.has("heads") ? p.child("heads") : p.child("embed"))
        .fail("must divide embed (" + std::to_string(d.embed) + ") and be at most " +
              std::to_string(kMaxHeads));
  }
  d.validation = p.non_negative_int("validation", d.validation);
  d.walls = p.boolean("walls", d.walls);
  d.geometry = p.boolean("geometry", d.geometry);
  p.finish();
  return d;
}

// The expert's planner section: the compare: row labelled `label`, else opd at budget 21000 with
// the ramp inside the safety distance (with the seed's zero there its labels say hover where a
// student, unlike the expert, gets close: the student learns to drift into spheres).
ConfigNode expert_section(const TrainSetup& setup, const std::string& label) {
  if (label.empty()) {
    YAML::Node node;
    node["kind"] = "opd";
    node["budget"] = 21000;
    node["gamma"] = 0.9;
    node["inside_safety"] = "ramp";
    return ConfigNode::root(node, "the default expert");
  }
  for (const ConfigNode& row : setup.scenario.compare) {
    if (row.string("label", "") == label) return row;
  }
  std::string labels;
  for (const ConfigNode& row : setup.scenario.compare)
    labels += (labels.empty() ? "" : ", ") + row.string("label", "");
  throw InputError(
      "--param expert=" + label + ": " + setup.options.scenario +
      " has no compare: row labelled so" +
      (labels.empty() ? std::string(" (it has no compare: rows)") : " (" + labels + ")"));
}

// Validation episodes: a stream of their own, apart from training's and from the evaluation
// episodes `quadplan run` flies.
std::uint64_t validation_episode_seed(std::uint64_t seed, std::uint64_t index) {
  return episode_seed(mix64(seed ^ 0x76616c6964617465ULL), index);  // "validate"
}

int student_action(const Model& model, const EncodedObservation& row) {
  const torch::InferenceMode no_autograd;
  return static_cast<int>(
      model.evaluate({&row}, /*value=*/false).head.argmax(1).item<std::int64_t>());
}

float student_value(const Model& model, const EncodedObservation& row) {
  const torch::InferenceMode no_autograd;
  return model.evaluate({&row}).value[0].item<float>();
}

// One worker: its environment and expert (a search planner holds state between calls).
struct Worker {
  std::unique_ptr<Environment> env;
  std::unique_ptr<Planner> expert;
};

// The student's target for one state: the expert's action, or how its search shared itself
// among the actions (the action alone when the search has nothing to say: a terminal root).
void add_target(const Planner& expert, int label, bool search_targets, double temperature,
                std::vector<float>& targets) {
  std::array<double, kActionCount> shares{};
  if (search_targets) expert.search_shares(shares);  // train_distil checked that it can
  // A search spreads itself widely (siblings' rewards differ little): sharpened, the shares
  // say which actions it preferred. Relative to the largest, so no power underflows to 0/0.
  const double most = *std::max_element(shares.begin(), shares.end());
  if (most > 0.0)
    for (double& share : shares) share = std::pow(share / most, 1.0 / temperature);
  double total = 0.0;
  for (double share : shares) total += share;
  if (total <= 0.0) {
    shares.fill(0.0);
    shares[label] = 1.0;
    total = 1.0;
  }
  for (double share : shares) targets.push_back(static_cast<float>(share / total));
}

// A training episode: each step the expert's with probability beta, else the student's; the
// expert labels every state.
Labelled fly_training(Worker& w, const Model& student, std::uint64_t seed, double beta,
                      double noise, double gamma, bool search_targets, double temperature) {
  const bool walls = student.spec.walls;
  Labelled out;
  Rng coin(seed, 0xbe7a);
  const Observation* obs = &w.env->reset(seed);
  w.expert->reset(seed);
  EncodedObservation row;
  std::vector<float> rewards;
  StepEnd end;
  for (;;) {
    encode(*obs, row, walls);
    out.states.push_back(row);
    const int label = w.expert->decide(*obs);
    out.actions.push_back(label);
    add_target(*w.expert, label, search_targets, temperature, out.targets);
    int action = coin.uniform() < beta ? label : student_action(student, row);
    // A random action now and then: the student sees how to recover, its value head what a
    // wrong move costs (Laskey et al. 2017's noise injection).
    if (coin.uniform() < noise) action = coin.below(kActionCount);
    const StepResult step = w.env->step(action);
    rewards.push_back(static_cast<float>(step.reward));
    out.episode_return += step.reward;
    ++out.steps;
    end = step_end(step, gamma);
    obs = &w.env->observation();
    if (end.episode_over) {
      out.reached = step.outcome == Outcome::kReached;
      break;
    }
  }
  // A truncated episode's tail is the student's value of where it stopped; a terminal state is
  // absorbing.
  double tail = end.terminal_value;
  if (end.bootstrap) {
    encode(*obs, row, walls);
    tail = student_value(student, row);
  }
  out.returns.resize(rewards.size());
  for (std::size_t t = rewards.size(); t-- > 0;) {
    tail = rewards[t] + gamma * tail;
    out.returns[t] = static_cast<float>(tail);
  }
  return out;
}

// A validation episode flown by the student alone.
std::pair<bool, double> fly_validation(Environment& env, const Model& student, std::uint64_t seed) {
  const Observation* obs = &env.reset(seed);
  EncodedObservation row;
  double episode_return = 0;
  for (;;) {
    encode(*obs, row, student.spec.walls);
    const StepResult step = env.step(student_action(student, row));
    episode_return += step.reward;
    if (step.terminated || step.truncated)
      return {step.outcome == Outcome::kReached, episode_return};
    obs = &env.observation();
  }
}

}  // namespace

int train_distil(TrainSetup& setup) {
  const DistilParams params = read_distil_params(setup.params, setup.options.steps);
  NetSpec spec = training_spec(setup, params.hidden, params.gamma);
  spec.algo = "ppo";  // a policy and a value head: kind ppo flies it, hybrid values with it
  spec.embed = params.embed;
  spec.heads = params.heads;
  spec.walls = params.walls && spec.uses_tokens();
  spec.geometry = params.geometry && spec.uses_tokens();
  const ConfigNode section = expert_section(setup, params.expert);
  const int threads = std::max(1, setup.options.threads);
  std::vector<Worker> workers(threads);
  for (Worker& w : workers) {
    w.env = std::make_unique<Environment>(setup.scenario);
    w.expert = make_planner(section, setup.scenario, threads);
    w.env->set_clearance_source(w.expert->clearance_source());
  }
  if (params.search_targets) {
    // One decision of the first training episode tells whether the expert reports its search.
    Worker& w = workers.front();
    const std::uint64_t seed = training_episode_seed(setup.options.seed, 0);
    const Observation& first = w.env->reset(seed);
    w.expert->reset(seed);
    std::array<double, kActionCount> shares{};
    w.expert->decide(first);
    if (!w.expert->search_shares(shares)) {
      throw InputError(
          "--param targets=search: the expert does not search (opd without reuse_subtree and "
          "mcts do)");
    }
  }
  Model model = make_model(spec);
  torch::optim::Adam optimizer(model.net->parameters(),
                               torch::optim::AdamOptions(params.learning_rate));
  Checkpoint at;
  Labels labels;
  const int features = spec.feature_size();
  // The counters: steps flown, training episodes; the labels are one per step flown.
  if (setup.options.resume) {
    // An iteration ends past --steps by at most its episodes' longest flights.
    const long long most_steps =
        params.steps + static_cast<long long>(params.episodes) * setup.scenario.task.max_steps;
    at = load_checkpoint(setup, model, optimizer, most_steps,
                         static_cast<long long>(params.episodes) * (params.steps + 1));
    if (at.episodes % params.episodes != 0) {
      throw InputError((setup.out / "checkpoint.json").string() + ": episodes: " +
                       std::to_string(at.episodes) + " is not a whole number of iterations of " +
                       std::to_string(params.episodes) + " (--param episodes)");
    }
    labels = load_labels(setup.out / "labels.pt", features, static_cast<std::size_t>(at.steps));
  }
  prepare_output(setup);  // after everything read has been checked
  LearningCurve curve(setup, at);
  EpisodeStats validation;
  long long steps = at.steps, episodes = at.episodes;
  for (int iteration = static_cast<int>(episodes / params.episodes); steps < params.steps;
       ++iteration) {
    // Collect: the episodes of this iteration in order, whatever the thread count.
    const double beta = std::pow(params.beta_decay, iteration);
    // Each iteration's own torch seed (the minibatches): a resumed run repeats what would follow.
    torch::manual_seed(mix64(setup.options.seed ^ static_cast<std::uint64_t>(iteration)));
    model.net->eval();
    std::vector<Labelled> flown(params.episodes);
    parallel_for(params.episodes, threads, [&](int t, int i) {
      Worker& w = workers[t];
      flown[i] =
          fly_training(w, model, training_episode_seed(setup.options.seed, episodes + i), beta,
                       params.noise, params.gamma, params.search_targets, params.temperature);
    });
    for (Labelled& e : flown) {
      labels.add(e);
      steps += e.steps;
    }
    episodes += params.episodes;

    // Refit on every label so far. The features are normalised by the statistics of the labels.
    const auto n = static_cast<std::int64_t>(labels.size());
    std::vector<const EncodedObservation*> all(labels.size());
    for (std::size_t i = 0; i < labels.size(); ++i) all[i] = &labels.states[i];
    model.normalizer = FeatureNormalizer::identity(features);
    model.normalizer.update(make_input(all, false).features);
    const torch::Tensor all_actions =
        torch::from_blob(labels.actions.data(), {n}, torch::kLong).clone();
    const torch::Tensor all_returns = torch::from_blob(labels.returns.data(), {n}).clone();
    const torch::Tensor all_targets =
        torch::from_blob(labels.targets.data(), {n, kActionCount}).clone();
    model.net->train();
    double loss_sum = 0, agreed = 0, compared = 0;
    std::vector<const EncodedObservation*> rows;
    for (int u = 0; u < params.updates; ++u) {
      const torch::Tensor index =
          torch::randint(n, {std::min<std::int64_t>(n, params.minibatch)}, torch::kLong);
      rows.clear();
      const auto* picked = index.data_ptr<std::int64_t>();
      for (std::int64_t k = 0; k < index.size(0); ++k) rows.push_back(all[picked[k]]);
      NetInput batch = make_input(rows, spec.uses_tokens());
      batch.features = model.normalizer.apply(batch.features);
      const NetOutput out = model.net->forward(batch);
      // Cross-entropy on the targets (the expert's action: one-hot).
      const torch::Tensor policy_loss =
          -(all_targets.index_select(0, index) * torch::log_softmax(out.head, 1)).sum(1).mean();
      const torch::Tensor value_loss =
          (out.value - all_returns.index_select(0, index)).square().mean();
      torch::Tensor loss = policy_loss + params.value_coef * value_loss;
      if (out.reconstruction.defined()) {
        const torch::Tensor kl =
            -0.5 * (1 + out.logvar - out.mu.square() - out.logvar.exp()).sum(1).mean();
        loss = loss +
               params.reconstruction * (out.reconstruction - batch.features).square().mean() +
               params.kl * kl;
      }
      optimizer.zero_grad();
      loss.backward();
      torch::nn::utils::clip_grad_norm_(model.net->parameters(), params.grad_clip);
      optimizer.step();
      loss_sum += policy_loss.item<double>();
      if (4 * u >= 3 * params.updates) {  // the last quarter: the fit this iteration ends with
        agreed += (out.head.argmax(1) == all_actions.index_select(0, index)).sum().item<double>();
        compared += static_cast<double>(index.size(0));
      }
    }
    model.net->eval();

    // Validate: the student alone on held-out episodes.
    std::vector<std::pair<bool, double>> outcomes(params.validation);
    parallel_for(params.validation, threads, [&](int t, int i) {
      Worker& w = workers[t];
      outcomes[i] = fly_validation(*w.env, model, validation_episode_seed(setup.options.seed, i));
    });
    validation = EpisodeStats(std::max(1, params.validation));
    for (const auto& [reached, episode_return] : outcomes) validation.add(reached, episode_return);
    validation.set_episodes(episodes);  // the curve counts training episodes
    curve.add(steps, validation, loss_sum / params.updates, beta,
              compared > 0 ? agreed / compared : 0.0);
    show_progress(setup, std::min(steps, params.steps), params.steps, validation);
    write_output(setup, "labels.pt", labels_bytes(labels, features));
    save_checkpoint(setup, model, optimizer, {steps, episodes, {}});
  }
  save_model((setup.out / "model.pt").string(), model, temp_folder(setup));
  return 0;
}

}  // namespace quadplan::learning
