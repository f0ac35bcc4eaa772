// Double DQN (van Hasselt et al. 2016) with a target network, a replay buffer, a linear epsilon
// schedule, Huber loss, Adam and optional n-step returns.
#include "planners/learning/training.hpp"
#include "world/random.hpp"

namespace quadplan::learning {
namespace {

struct DqnParams {
  long long steps = 60000;       // environment steps (--steps overrides)
  double gamma = 0.95;           // discount per decision
  double learning_rate = 5e-4;   // Adam
  int batch = 64;                // transitions per gradient step
  int buffer = 50000;            // replay capacity, transitions
  int learning_starts = 1000;    // steps of experience before the first update
  int train_every = 1;           // environment steps per gradient step
  int target_update = 1000;      // steps between target-network copies
  double epsilon_start = 1.0;    // exploration at step 0
  double epsilon_end = 0.05;     // exploration after the decay
  double epsilon_decay = 0.3;    // fraction of the steps the decay takes
  int n_step = 1;                // steps summed before bootstrapping
  double grad_clip = 10.0;       // gradient norm limit
  int hidden = 64;               // units per hidden layer
  int report_every = 1000;       // steps between learning-curve rows
  int checkpoint_every = 10000;  // steps between checkpoints
};

DqnParams read_dqn_params(const ConfigNode& p, long long steps) {
  DqnParams d;
  d.steps = steps > 0 ? steps : d.steps;
  d.gamma = p.positive("gamma", d.gamma);
  if (d.gamma >= 1.0) p.child("gamma").fail("must be below 1");
  d.learning_rate = p.positive("lr", d.learning_rate);
  d.batch = p.positive_int("batch", d.batch);
  d.buffer = p.positive_int("buffer", d.buffer);
  d.learning_starts = p.positive_int("learning_starts", d.learning_starts);
  d.train_every = p.positive_int("train_every", d.train_every);
  d.target_update = p.positive_int("target_update", d.target_update);
  d.epsilon_start = p.non_negative("epsilon_start", d.epsilon_start);
  d.epsilon_end = p.non_negative("epsilon_end", d.epsilon_end);
  d.epsilon_decay = p.positive("epsilon_decay", d.epsilon_decay);
  d.n_step = p.positive_int("n_step", d.n_step);
  d.grad_clip = p.positive("grad_clip", d.grad_clip);
  d.hidden = p.positive_int("hidden", d.hidden);
  d.report_every = p.positive_int("report_every", d.report_every);
  d.checkpoint_every = p.positive_int("checkpoint_every", d.checkpoint_every);
  p.finish();
  return d;
}

struct Transition {
  EncodedObservation state, next;
  int action = 0;
  float reward = 0;          // discounted sum over the n steps
  float discount = 0;        // gamma^n
  float terminal_value = 0;  // used instead of the next state's value when !bootstrap
  bool bootstrap = true;
};

// A ring of transitions; the slots are reused, so after it fills nothing allocates.
class ReplayBuffer {
 public:
  explicit ReplayBuffer(int capacity) : slots_(capacity) {}
  Transition& next_slot() {
    Transition& slot = slots_[head_];
    head_ = (head_ + 1) % slots_.size();
    size_ = std::min(size_ + 1, slots_.size());
    return slot;
  }
  std::size_t size() const { return size_; }
  const Transition& at(std::size_t i) const { return slots_[i]; }

 private:
  std::vector<Transition> slots_;
  std::size_t head_ = 0, size_ = 0;
};

// Holds the last n steps and emits n-step transitions into the buffer.
class NStepQueue {
 public:
  NStepQueue(int n, double gamma) : n_(n), gamma_(gamma) {}

  void push(const EncodedObservation& state, int action, double reward) {
    pending_.push_back({state, action, reward});
  }
  // After a step to `next`: emits the oldest pending step once it has n rewards, or all of them
  // when the episode ended.
  void emit(const EncodedObservation& next, const StepEnd& end, ReplayBuffer& buffer) {
    if (!end.episode_over && static_cast<int>(pending_.size()) < n_) return;
    while (!pending_.empty()) {
      Transition& t = buffer.next_slot();
      double sum = 0, discount = 1;
      for (const Pending& p : pending_) {
        sum += discount * p.reward;
        discount *= gamma_;
      }
      t.state = pending_.front().state;
      t.action = pending_.front().action;
      t.next = next;
      t.reward = static_cast<float>(sum);
      t.discount = static_cast<float>(discount);
      t.bootstrap = end.bootstrap;
      t.terminal_value = static_cast<float>(end.terminal_value);
      pending_.pop_front();
      if (!end.episode_over) return;
    }
  }

 private:
  struct Pending {
    EncodedObservation state;
    int action;
    double reward;
  };
  int n_;
  double gamma_;
  std::deque<Pending> pending_;
};

int greedy_action(const Model& model, const EncodedObservation& row) {
  const torch::NoGradGuard no_grad;
  return static_cast<int>(model.evaluate({&row}).head.argmax(1).item<std::int64_t>());
}

}  // namespace

int train_dqn(TrainSetup& setup) {
  const DqnParams params = read_dqn_params(setup.params, setup.options.steps);
  const NetSpec spec = training_spec(setup, params.hidden, params.gamma);
  Model online = make_model(spec);
  torch::optim::Adam optimizer(online.net->parameters(),
                               torch::optim::AdamOptions(params.learning_rate));
  Checkpoint at;
  if (setup.options.resume) {
    at = load_checkpoint(setup, online, optimizer, params.steps, params.steps);
  }
  prepare_output(setup);  // after everything read has been checked
  Model target = make_model(spec);
  auto copy_to_target = [&] {
    const torch::NoGradGuard no_grad;
    const auto from = online.net->parameters();
    auto to = target.net->parameters();
    for (std::size_t i = 0; i < from.size(); ++i) to[i].copy_(from[i]);
  };
  copy_to_target();
  target.net->eval();

  Environment env(setup.scenario);
  Rng rng(mix64(setup.options.seed ^ static_cast<std::uint64_t>(at.steps)));
  ReplayBuffer buffer(params.buffer);
  NStepQueue queue(params.n_step, params.gamma);
  LearningCurve curve(setup, at);
  EpisodeStats stats;
  stats.set_episodes(at.episodes);

  EncodedObservation state, next;
  encode(env.reset(training_episode_seed(setup.options.seed, stats.episodes())), state);
  double episode_return = 0, loss_sum = 0;
  int loss_count = 0;
  std::vector<const EncodedObservation*> states(params.batch), nexts(params.batch);
  std::vector<std::int64_t> actions(params.batch);
  std::vector<float> rewards(params.batch), discounts(params.batch), terminal(params.batch),
      bootstrap(params.batch);

  for (long long step = at.steps + 1; step <= params.steps; ++step) {
    const double progress = std::min(1.0, step / (params.epsilon_decay * params.steps));
    const double epsilon =
        params.epsilon_start + progress * (params.epsilon_end - params.epsilon_start);
    const int action =
        rng.uniform() < epsilon ? rng.below(kActionCount) : greedy_action(online, state);
    const StepResult result = env.step(action);
    const StepEnd end = step_end(result, params.gamma);
    episode_return += result.reward;
    encode(env.observation(), next);
    queue.push(state, action, result.reward);
    queue.emit(next, end, buffer);
    if (end.episode_over) {
      stats.add(result.outcome == Outcome::kReached, episode_return);
      episode_return = 0;
      encode(env.reset(training_episode_seed(setup.options.seed, stats.episodes())), state);
    } else {
      std::swap(state, next);
    }

    if (step >= params.learning_starts && step % params.train_every == 0 &&
        buffer.size() >= static_cast<std::size_t>(params.batch)) {
      for (int b = 0; b < params.batch; ++b) {
        const Transition& t =
            buffer.at(static_cast<std::size_t>(rng.below(static_cast<int>(buffer.size()))));
        states[b] = &t.state;
        nexts[b] = &t.next;
        actions[b] = t.action;
        rewards[b] = t.reward;
        discounts[b] = t.discount;
        terminal[b] = t.terminal_value;
        bootstrap[b] = t.bootstrap ? 1.0f : 0.0f;
      }
      torch::Tensor targets;
      {
        const torch::NoGradGuard no_grad;
        // Double DQN: the online network picks the next action, the target network values it.
        const torch::Tensor next_actions = online.evaluate(nexts).head.argmax(1, true);
        const torch::Tensor next_values =
            target.evaluate(nexts).head.gather(1, next_actions).squeeze(1);
        const torch::Tensor keep = torch::tensor(bootstrap);
        const torch::Tensor tail = keep * next_values + (1 - keep) * torch::tensor(terminal);
        targets = torch::tensor(rewards) + torch::tensor(discounts) * tail;
      }
      const torch::Tensor q =
          online.evaluate(states).head.gather(1, torch::tensor(actions).unsqueeze(1)).squeeze(1);
      const torch::Tensor loss = torch::nn::functional::huber_loss(q, targets);
      optimizer.zero_grad();
      loss.backward();
      torch::nn::utils::clip_grad_norm_(online.net->parameters(), params.grad_clip);
      optimizer.step();
      loss_sum += loss.item<double>();
      ++loss_count;
    }
    if (step % params.target_update == 0) copy_to_target();
    if (step % params.report_every == 0 || step == params.steps) {
      curve.add(step, stats, loss_count ? loss_sum / loss_count : 0.0, epsilon, buffer.size());
      loss_sum = 0;
      loss_count = 0;
      show_progress(setup, step, params.steps, stats);
    }
    if (step % params.checkpoint_every == 0 || step == params.steps) {
      save_checkpoint(setup, online, optimizer, {step, stats.episodes(), {}});
    }
  }
  online.net->eval();
  save_model((setup.out / "model.pt").string(), online, temp_folder(setup));
  return 0;
}

}  // namespace quadplan::learning
