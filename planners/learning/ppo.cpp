// PPO (Schulman et al. 2017): clipped surrogate objective, GAE(lambda), value loss, entropy bonus,
// minibatch epochs, feature normalisation, several environments stepped in parallel threads. The
// vae network adds its reconstruction and KL losses to the same objective.

#include "planners/learning/training.hpp"
#include "world/random.hpp"

namespace quadplan::learning {
namespace {

struct PpoParams {
  long long steps = 200000;     // environment steps over all environments (--steps overrides)
  int envs = 8;                 // environments collecting each rollout
  int rollout = 128;            // steps per environment per rollout
  int epochs = 4;               // passes over each rollout
  int minibatch = 256;          // samples per gradient step
  double gamma = 0.95;          // discount per decision
  double lambda = 0.95;         // GAE
  double clip = 0.2;            // surrogate clipping range
  double learning_rate = 3e-4;  // Adam
  double entropy = 0.01;        // entropy bonus weight
  double value_coef = 0.5;      // value loss weight
  double reconstruction = 1.0;  // vae: reconstruction loss weight
  double kl = 0.01;             // vae: KL weight
  double grad_clip = 0.5;       // gradient norm limit
  int hidden = 64;              // units per hidden layer
  int checkpoint_every = 20;    // rollouts between checkpoints
  std::string init;             // a ppo model file to start from (a distilled student, say)
};

PpoParams read_ppo_params(const ConfigNode& p, long long steps) {
  PpoParams d;
  d.steps = steps > 0 ? steps : d.steps;
  d.envs = p.positive_int("envs", d.envs);
  d.rollout = p.positive_int("rollout", d.rollout);
  d.epochs = p.positive_int("epochs", d.epochs);
  d.minibatch = p.positive_int("minibatch", d.minibatch);
  d.gamma = p.positive("gamma", d.gamma);
  if (d.gamma >= 1.0) p.child("gamma").fail("must be below 1");
  d.lambda = p.non_negative("lambda", d.lambda);
  d.clip = p.positive("clip", d.clip);
  d.learning_rate = p.positive("lr", d.learning_rate);
  d.entropy = p.non_negative("entropy", d.entropy);
  d.value_coef = p.non_negative("value_coef", d.value_coef);
  d.reconstruction = p.non_negative("reconstruction", d.reconstruction);
  d.kl = p.non_negative("kl", d.kl);
  d.grad_clip = p.positive("grad_clip", d.grad_clip);
  d.hidden = p.positive_int("hidden", d.hidden);
  d.checkpoint_every = p.positive_int("checkpoint_every", d.checkpoint_every);
  d.init = p.string("init", d.init);
  p.finish();
  return d;
}

struct Slot {
  EncodedObservation state;
  int action = 0;
  float log_prob = 0, value = 0, reward = 0;
  StepEnd end;
  EncodedObservation final_state;  // the last observation of a truncated episode
};

// The model --param init names, checked to be what this run trains (--net, --param hidden):
// PPO then improves it from there, its critic included; gamma is this run's.
Model initial_model(const std::string& path, const NetSpec& asked) {
  Model start;
  try {
    start = load_model(path);
  } catch (const InputError& e) {
    throw InputError(std::string("--param init=") + e.what());
  }
  if (start.spec.algo != "ppo" || start.spec.net != asked.net ||
      start.spec.hidden != asked.hidden || start.spec.rays != asked.rays) {
    throw InputError("--param init=" + path + ": holds a " + describe(start.spec) + " (hidden " +
                     std::to_string(start.spec.hidden) + "), not the " + describe(asked) +
                     " (hidden " + std::to_string(asked.hidden) + ") this run trains");
  }
  start.spec.gamma = asked.gamma;
  start.net->train();
  return start;
}

}  // namespace

int train_ppo(TrainSetup& setup) {
  const PpoParams params = read_ppo_params(setup.params, setup.options.steps);
  Model model = make_model(training_spec(setup, params.hidden, params.gamma));
  if (!params.init.empty()) model = initial_model(params.init, model.spec);
  const NetSpec& spec = model.spec;
  torch::optim::Adam optimizer(model.net->parameters(),
                               torch::optim::AdamOptions(params.learning_rate));
  Checkpoint at;
  if (setup.options.resume) {
    // Each start (the first and every resume, at most one per rollout) resets every environment.
    const long long starts = params.steps / (static_cast<long long>(params.envs) * params.rollout);
    at = load_checkpoint(setup, model, optimizer, params.steps,
                         params.steps + params.envs * (starts + 1));
  }
  prepare_output(setup);  // after everything read has been checked

  const int n = params.envs, horizon = params.rollout;
  std::vector<std::unique_ptr<Environment>> envs;
  for (int e = 0; e < n; ++e) envs.push_back(std::make_unique<Environment>(setup.scenario));
  EpisodeStats stats;
  stats.set_episodes(at.episodes);
  // Each reset takes the next training episode, in environment order: deterministic for any
  // thread count.
  long long next_episode = at.episodes;
  std::vector<EncodedObservation> current(n);
  std::vector<double> returns(n, 0.0);
  for (int e = 0; e < n; ++e)
    encode(envs[e]->reset(training_episode_seed(setup.options.seed, next_episode++)), current[e],
           spec.walls);

  LearningCurve curve(setup, at);
  std::vector<Slot> slots(static_cast<std::size_t>(n) * horizon);  // [t * n + e]
  std::vector<StepResult> results(n);
  std::vector<int> actions(n);
  std::vector<const EncodedObservation*> rows(n);
  const long long per_rollout = static_cast<long long>(n) * horizon;
  long long rollout_index = 0;

  for (long long steps = at.steps; steps < params.steps; steps += per_rollout) {
    // Collect.
    model.net->eval();
    for (int t = 0; t < horizon; ++t) {
      {
        const torch::NoGradGuard no_grad;
        for (int e = 0; e < n; ++e) rows[e] = &current[e];
        const NetOutput out = model.evaluate(rows);
        const torch::Tensor log_probs = torch::log_softmax(out.head, 1);
        const torch::Tensor chosen = torch::multinomial(log_probs.exp(), 1).squeeze(1);
        const torch::Tensor chosen_log_prob = log_probs.gather(1, chosen.unsqueeze(1)).squeeze(1);
        for (int e = 0; e < n; ++e) {
          Slot& slot = slots[t * n + e];
          slot.state = current[e];
          slot.action = actions[e] = static_cast<int>(chosen[e].item<std::int64_t>());
          slot.log_prob = chosen_log_prob[e].item<float>();
          slot.value = out.value[e].item<float>();
        }
      }
      parallel_for(n, setup.options.threads,
                   [&](int, int e) { results[e] = envs[e]->step(actions[e]); });
      for (int e = 0; e < n; ++e) {
        Slot& slot = slots[t * n + e];
        slot.reward = static_cast<float>(results[e].reward);
        slot.end = step_end(results[e], params.gamma);
        returns[e] += results[e].reward;
        if (slot.end.episode_over) {
          if (slot.end.bootstrap) encode(envs[e]->observation(), slot.final_state, spec.walls);
          stats.add(results[e].outcome == Outcome::kReached, returns[e]);
          returns[e] = 0;
          encode(envs[e]->reset(training_episode_seed(setup.options.seed, next_episode++)),
                 current[e], spec.walls);
        } else {
          encode(envs[e]->observation(), current[e], spec.walls);
        }
      }
    }

    // Values where the rollout stops, and at the ends of truncated episodes.
    std::vector<float> last_values(n), final_values(slots.size(), 0.0f);
    {
      const torch::NoGradGuard no_grad;
      for (int e = 0; e < n; ++e) rows[e] = &current[e];
      const torch::Tensor v = model.evaluate(rows).value;
      for (int e = 0; e < n; ++e) last_values[e] = v[e].item<float>();
      std::vector<const EncodedObservation*> finals;
      std::vector<std::size_t> where;
      for (std::size_t i = 0; i < slots.size(); ++i) {
        if (slots[i].end.episode_over && slots[i].end.bootstrap) {
          finals.push_back(&slots[i].final_state);
          where.push_back(i);
        }
      }
      if (!finals.empty()) {
        const torch::Tensor fv = model.evaluate(finals).value;
        for (std::size_t k = 0; k < where.size(); ++k) final_values[where[k]] = fv[k].item<float>();
      }
    }

    // GAE(lambda), backwards per environment.
    std::vector<float> advantages(slots.size()), targets(slots.size());
    for (int e = 0; e < n; ++e) {
      double gae = 0;
      for (int t = horizon - 1; t >= 0; --t) {
        const std::size_t i = static_cast<std::size_t>(t) * n + e;
        const Slot& s = slots[i];
        double next_value;
        if (s.end.episode_over) {
          next_value = s.end.bootstrap ? final_values[i] : s.end.terminal_value;
          gae = 0;  // the next slot belongs to another episode
        } else {
          next_value = t + 1 < horizon ? slots[i + n].value : last_values[e];
        }
        const double delta = s.reward + params.gamma * next_value - s.value;
        gae = delta + params.gamma * params.lambda * gae;
        advantages[i] = static_cast<float>(gae);
        targets[i] = static_cast<float>(gae + s.value);
      }
    }

    // Learn: the rollout's features are normalised with the statistics they were collected under.
    model.net->train();
    std::vector<const EncodedObservation*> all(slots.size());
    for (std::size_t i = 0; i < slots.size(); ++i) all[i] = &slots[i].state;
    const NetInput raw = make_input(all, spec.uses_tokens());
    std::vector<std::int64_t> action_list(slots.size());
    std::vector<float> old_log_probs(slots.size());
    for (std::size_t i = 0; i < slots.size(); ++i) {
      action_list[i] = slots[i].action;
      old_log_probs[i] = slots[i].log_prob;
    }
    const torch::Tensor features = model.normalizer.apply(raw.features);
    const torch::Tensor action_tensor = torch::tensor(action_list);
    const torch::Tensor old_log_prob_tensor = torch::tensor(old_log_probs);
    const torch::Tensor advantage_tensor = torch::tensor(advantages);
    const torch::Tensor target_tensor = torch::tensor(targets);
    double loss_sum = 0, entropy_sum = 0, reconstruction_sum = 0;
    int updates = 0;
    const auto total = static_cast<std::int64_t>(slots.size());
    for (int epoch = 0; epoch < params.epochs; ++epoch) {
      const torch::Tensor order = torch::randperm(total, torch::kLong);
      for (std::int64_t begin = 0; begin < total; begin += params.minibatch) {
        const torch::Tensor index =
            order.slice(0, begin, std::min(total, begin + params.minibatch));
        NetInput batch;
        batch.features = features.index_select(0, index);
        if (spec.uses_tokens()) {
          batch.tokens = raw.tokens.index_select(0, index);
          batch.padding = raw.padding.index_select(0, index);
        }
        const NetOutput out = model.net->forward(batch);
        const torch::Tensor log_probs = torch::log_softmax(out.head, 1);
        const torch::Tensor log_prob =
            log_probs.gather(1, action_tensor.index_select(0, index).unsqueeze(1)).squeeze(1);
        torch::Tensor advantage = advantage_tensor.index_select(0, index);
        advantage = (advantage - advantage.mean()) / (advantage.std() + 1e-8);
        const torch::Tensor ratio =
            torch::exp(log_prob - old_log_prob_tensor.index_select(0, index));
        const torch::Tensor surrogate = torch::min(
            ratio * advantage, torch::clamp(ratio, 1 - params.clip, 1 + params.clip) * advantage);
        const torch::Tensor policy_loss = -surrogate.mean();
        const torch::Tensor value_loss =
            (out.value - target_tensor.index_select(0, index)).square().mean();
        const torch::Tensor entropy = -(log_probs.exp() * log_probs).sum(1).mean();
        torch::Tensor loss =
            policy_loss + params.value_coef * value_loss - params.entropy * entropy;
        if (out.reconstruction.defined()) {
          const torch::Tensor reconstruction =
              (out.reconstruction - batch.features).square().mean();
          const torch::Tensor kl =
              -0.5 * (1 + out.logvar - out.mu.square() - out.logvar.exp()).sum(1).mean();
          loss = loss + params.reconstruction * reconstruction + params.kl * kl;
          reconstruction_sum += reconstruction.item<double>();
        }
        optimizer.zero_grad();
        loss.backward();
        torch::nn::utils::clip_grad_norm_(model.net->parameters(), params.grad_clip);
        optimizer.step();
        loss_sum += loss.item<double>();
        entropy_sum += entropy.item<double>();
        ++updates;
      }
    }
    model.normalizer.update(raw.features);

    const long long done = std::min(params.steps, steps + per_rollout);
    curve.add(done, stats, loss_sum / updates, entropy_sum / updates, reconstruction_sum / updates);
    show_progress(setup, done, params.steps, stats);
    ++rollout_index;
    if (rollout_index % params.checkpoint_every == 0 || done >= params.steps) {
      model.net->eval();
      save_checkpoint(setup, model, optimizer, {done, next_episode, {}});
    }
  }
  model.net->eval();
  save_model((setup.out / "model.pt").string(), model, temp_folder(setup));
  return 0;
}

}  // namespace quadplan::learning
