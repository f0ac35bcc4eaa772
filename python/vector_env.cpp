#include "python/vector_env.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <string>

#include "agents/quadrotor.hpp"

namespace quadplan::python {

WorkerPool::WorkerPool(int threads) {
  for (int t = 1; t < std::max(1, threads); ++t) workers_.emplace_back([this, t] { loop(t); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (std::thread& w : workers_) w.join();
}

namespace {

// A step's job comes every few hundred microseconds while a learner runs; waking a sleeping
// thread costs tens of them on a virtual machine, so a thread polls this long before it sleeps.
constexpr auto kSpin = std::chrono::microseconds(200);

template <class Ready>
void spin_until(const Ready& ready) {
  const auto end = std::chrono::steady_clock::now() + kSpin;
  while (!ready() && std::chrono::steady_clock::now() < end) {
  }
}

}  // namespace

void WorkerPool::loop(int t) {
  std::uint64_t seen = 0;
  for (;;) {
    const std::function<void(int)>* job = nullptr;
    spin_until([&] { return stop_ || generation_ != seen; });
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
    }
    std::exception_ptr failure;
    try {
      (*job)(t);
    } catch (...) {
      failure = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (failure && !failure_) failure_ = failure;
    if (--pending_ == 0) finished_.notify_one();
  }
}

void WorkerPool::run(const std::function<void(int)>& job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &job;
    pending_ = static_cast<int>(workers_.size());
    failure_ = nullptr;
    ++generation_;
  }
  start_.notify_all();
  std::exception_ptr failure;
  try {
    job(0);
  } catch (...) {
    failure = std::current_exception();
  }
  spin_until([&] { return pending_ == 0; });
  std::unique_lock<std::mutex> lock(mutex_);
  finished_.wait(lock, [&] { return pending_ == 0; });
  if (!failure) failure = failure_;
  if (failure) std::rethrow_exception(failure);
}

namespace {

int checked(const char* name, int value, int most) {
  if (value < 1 || value > most) {
    throw InputError(std::string(name) + ": must be in [1, " + std::to_string(most) + "], got " +
                     std::to_string(value));
  }
  return value;
}

}  // namespace

VectorEnv::VectorEnv(const Scenario& scenario, int num_envs, int threads,
                     const GymEnvOptions& options, Autoreset autoreset)
    : autoreset_(autoreset),
      pool_(std::min(checked("threads", threads, kMaxThreads),
                     checked("num_envs", num_envs, kMaxEnvs))) {
  for (int i = 0; i < num_envs; ++i) {
    envs_.push_back(std::make_unique<GymEnv>(scenario, options));
    envs_.back()->set_stream({scenario.seed, scenario.first_episode + i, num_envs});
  }
  const std::size_t rows = num_envs, size = rows * obs_size();
  if (obs_type() == ObsType::kFeatures) {
    features_.assign(size, 0.0f);
    final_features_.assign(size, 0.0f);
  } else {
    state_.assign(size, 0.0);
    final_state_.assign(size, 0.0);
  }
  rewards_.assign(rows, 0.0);
  clearances_.assign(rows, 0.0);
  times_.assign(rows, 0.0);
  terminated_.assign(rows, 0);
  truncated_.assign(rows, 0);
  outcomes_.assign(rows, 0);
  seeds_.assign(rows, 0);
  final_outcomes_.assign(rows, 0);
  final_clearances_.assign(rows, 0.0);
  final_times_.assign(rows, 0.0);
  final_seeds_.assign(rows, 0);
}

void VectorEnv::record_row(int i, bool final_row) {
  const GymEnv& e = *envs_[i];
  (final_row ? final_outcomes_ : outcomes_)[i] = static_cast<std::int8_t>(e.last_step().outcome);
  (final_row ? final_clearances_ : clearances_)[i] = e.last_step().clearance;
  (final_row ? final_times_ : times_)[i] = e.observation().time;
  (final_row ? final_seeds_ : seeds_)[i] = e.episode_seed();
  copy_obs(i, final_row);
}

void VectorEnv::close() {
  for (auto& e : envs_) e->close();
}

void VectorEnv::copy_obs(int i, bool final_row) {
  const GymEnv& e = *envs_[i];
  const std::size_t n = obs_size(), at = static_cast<std::size_t>(i) * n;
  if (e.obs_type() == ObsType::kFeatures) {
    float* to = (final_row ? final_features_ : features_).data() + at;
    std::memcpy(to, e.obs_data(), n * sizeof(float));
  } else {
    double* to = (final_row ? final_state_ : state_).data() + at;
    std::memcpy(to, e.obs_data(), n * sizeof(double));
  }
}

void VectorEnv::reset(const std::vector<std::uint64_t>& seeds) {
  if (!seeds.empty() && seeds.size() != envs_.size()) {
    throw InputError("seed: expected one seed or " + std::to_string(envs_.size()) + ", got " +
                     std::to_string(seeds.size()));
  }
  std::atomic<int> next{0};
  pool_.run([&](int) {
    for (int i = next++; i < num_envs(); i = next++) {
      if (seeds.empty())
        envs_[i]->reset_next();
      else
        envs_[i]->reset(seeds[i]);
      rewards_[i] = 0.0;
      terminated_[i] = truncated_[i] = 0;
      record_row(i, false);
    }
  });
}

void VectorEnv::step(const std::vector<int>& actions) {
  if (continuous()) {
    throw InputError("actions: task.actions is continuous: give an (N, 3) array of directions");
  }
  check_count(actions.size());
  for (std::size_t i = 0; i < actions.size(); ++i) {
    if (actions[i] < 0 || actions[i] >= kActionCount) {
      throw InputError("actions[" + std::to_string(i) + "] = " + std::to_string(actions[i]) +
                       ": must be in [0, " + std::to_string(kActionCount) + ")");
    }
  }
  step_each(actions, [](GymEnv& e, int action) { return e.step(action); });
}

void VectorEnv::step(const std::vector<Eigen::Vector3d>& directions) {
  if (!continuous()) {
    throw InputError("actions: directions, but task.actions is discrete: give N actions in [0, " +
                     std::to_string(kActionCount) + ")");
  }
  check_count(directions.size());
  for (std::size_t i = 0; i < directions.size(); ++i) {
    if (!directions[i].allFinite()) {
      throw InputError("actions[" + std::to_string(i) + "]: a direction of finite numbers");
    }
  }
  step_each(directions, [](GymEnv& e, const Eigen::Vector3d& direction) {
    return e.step_direction(direction);
  });
}

void VectorEnv::check_count(std::size_t actions) const {
  if (actions != envs_.size()) {
    throw InputError("actions: expected " + std::to_string(envs_.size()) + ", got " +
                     std::to_string(actions));
  }
  for (const auto& e : envs_) {
    if (!e->started()) throw InputError("step() before reset()");
  }
}

template <class Action, class Step>
void VectorEnv::step_each(const std::vector<Action>& actions, Step step) {
  // Envs are handed out one at a time, not in fixed shares: a thread the machine runs late then
  // takes fewer, instead of holding the others up. Each env's results do not depend on which.
  std::atomic<int> next{0};
  pool_.run([&](int) {
    for (int i = next++; i < num_envs(); i = next++) {
      GymEnv& e = *envs_[i];
      if (e.done()) {  // next-step: this step only resets
        e.reset_next();
        rewards_[i] = 0.0;
        terminated_[i] = truncated_[i] = 0;
        record_row(i, false);
        continue;
      }
      const StepResult s = step(e, actions[i]);
      rewards_[i] = s.reward;
      terminated_[i] = s.terminated;
      truncated_[i] = s.truncated;
      if (e.done() && autoreset_ == Autoreset::kSameStep) {
        record_row(i, true);
        e.reset_next();
      }
      record_row(i, false);
    }
  });
}

}  // namespace quadplan::python
