// N environments stepped together on a few threads of their own, with Gymnasium's vector API:
// arrays of N rows; an episode that ends is reset at the next step (Gymnasium's default) or within
// the same step, its last observation then kept apart. Each env is a GymEnv, so env i flies
// exactly what a lone GymEnv given the same seeds and actions flies.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "python/gym_env.hpp"

namespace quadplan::python {

// Runs one job on `threads` threads (the caller's among them) and waits for all of them; the
// threads live as long as the pool, since starting them anew costs more than a step.
class WorkerPool {
 public:
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  // job(t) for t = 0 .. threads() - 1; job(0) on the calling thread. Rethrows the first
  // exception any of them threw, after all have finished.
  void run(const std::function<void(int)>& job);

 private:
  void loop(int t);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, finished_;
  const std::function<void(int)>* job_ = nullptr;
  // Written under mutex_; atomic so that a thread can spin on them before it sleeps.
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
  std::exception_ptr failure_;
};

// Each env holds a whole world (Bullet, FCL, OctoMap): a few MB, so thousands would exhaust
// memory; threads as for `quadplan run --threads`.
inline constexpr int kMaxEnvs = 1024;
inline constexpr int kMaxThreads = 256;

// When an env whose episode ended is reset, as Gymnasium's AutoresetMode names them.
enum class Autoreset {
  kNextStep,  // the ending step returns the last observation; the next step resets (no reward)
  kSameStep,  // the ending step resets at once and returns the new first observation
};

class VectorEnv {
 public:
  // Env i's seedless episodes are the scenario's episodes i, i + N, i + 2N, ...
  // Throws InputError for num_envs outside [1, kMaxEnvs] or threads outside [1, kMaxThreads].
  VectorEnv(const Scenario& scenario, int num_envs, int threads, const GymEnvOptions& options,
            Autoreset autoreset = Autoreset::kNextStep);

  // Resets every env: from the stream, or env i with seeds[i] (seeds empty or of size N).
  void reset(const std::vector<std::uint64_t>& seeds);
  // Steps env i with actions[i] (N of them, each checked first); an env whose episode ended is
  // reset from its stream, at this step or the next as `autoreset` says (a next-step reset
  // ignores the action). Throws InputError for a bad action or a layout that cannot be built.
  void step(const std::vector<int>& actions);
  // task.actions: continuous: env i flies directions[i] (GymEnv::step_direction).
  void step(const std::vector<Eigen::Vector3d>& directions);
  // Env i's scene (GymEnv::render); needs options.record.
  render::Image render(int i, const render::RenderParams& params) {
    return envs_[i]->render(params);
  }
  void close();  // frees the renderers
  bool continuous() const { return envs_.front()->continuous(); }

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int obs_size() const { return envs_.front()->obs_size(); }
  ObsType obs_type() const { return envs_.front()->obs_type(); }
  int threads() const { return pool_.threads(); }
  const GymEnv& env(int i) const { return *envs_[i]; }
  Autoreset autoreset() const { return autoreset_; }
  std::atomic<bool> busy{false};  // as GymEnv::busy

  // The step's results, row i for env i; storage fixed for the VectorEnv's lifetime.
  std::vector<float>& features() { return features_; }              // N x obs_size (features)
  std::vector<double>& state() { return state_; }                   // N x obs_size (state)
  std::vector<float>& final_features() { return final_features_; }  // where an episode ended
  std::vector<double>& final_state() { return final_state_; }
  std::vector<double>& rewards() { return rewards_; }
  std::vector<std::uint8_t>& terminated() { return terminated_; }
  std::vector<std::uint8_t>& truncated() { return truncated_; }
  // Of the episode in the row's observation (after a same-step reset, the new one's).
  std::vector<std::int8_t>& outcomes() { return outcomes_; }  // its Outcome, as int
  std::vector<double>& clearances() { return clearances_; }   // m, now
  std::vector<double>& times() { return times_; }             // s, episode time now
  std::vector<std::uint64_t>& seeds() { return seeds_; }      // its episode seed
  // Of the episode that ended in this step, where one did (same-step only).
  std::vector<std::int8_t>& final_outcomes() { return final_outcomes_; }
  std::vector<double>& final_clearances() { return final_clearances_; }
  std::vector<double>& final_times() { return final_times_; }
  std::vector<std::uint64_t>& final_seeds() { return final_seeds_; }

 private:
  void copy_obs(int i, bool final_row);
  void record_row(int i, bool final_row);
  void check_count(std::size_t actions) const;  // N of them, every env reset
  // Steps every env with step(env, actions[i]) on the pool, resetting ended ones (see step()).
  template <class Action, class Step>
  void step_each(const std::vector<Action>& actions, Step step);

  std::vector<std::unique_ptr<GymEnv>> envs_;
  Autoreset autoreset_;
  WorkerPool pool_;
  std::vector<float> features_, final_features_;
  std::vector<double> state_, final_state_;
  std::vector<double> rewards_, clearances_, times_;
  std::vector<std::uint8_t> terminated_, truncated_;
  std::vector<std::int8_t> outcomes_, final_outcomes_;
  std::vector<double> final_clearances_, final_times_;
  std::vector<std::uint64_t> seeds_, final_seeds_;
};

}  // namespace quadplan::python
