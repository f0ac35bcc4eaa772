// The planners that act with a trained network: dqn and ppo (greedy on the network's output),
// and hybrid (a uniform look-ahead on the planning model whose leaves the network values).
#include <set>

#include "planners/learned_params.hpp"
#include "planners/learning/learning.hpp"
#include "planners/learning/networks.hpp"
#include "planners/model_view.hpp"
#include "world/occupancy_map.hpp"

namespace quadplan::learning {
namespace {

// The model file of the `model` field, and where it was named for later messages.
struct LoadedModel {
  Model model;
  std::string path;
  std::string location;  // FILE:LINE of the field, for later messages
};

// `kind` the planner's, `algos` the algorithms whose models it takes.
LoadedModel load(const ModelFile& file, const std::set<std::string>& algos,
                 const std::string& kind) {
  LoadedModel loaded;
  loaded.path = file.path;
  loaded.location = file.field ? file.field->location() : "";
  try {
    loaded.model = load_model(loaded.path);
  } catch (const InputError& e) {
    file.fail(e.what());
  }
  if (algos.count(loaded.model.spec.algo) == 0) {
    file.fail(loaded.path + " holds a " + describe(loaded.model.spec) + ", not a " + kind +
              " model");
  }
  return loaded;
}

class NetworkPlanner : public Planner {
 public:
  explicit NetworkPlanner(LoadedModel loaded) : loaded_(std::move(loaded)) {}

  void check_scenario(const Scenario& scenario) const override {
    const int rays = loaded_.model.spec.rays;
    if (scenario.sensor.rays != rays) {
      throw InputError(loaded_.location + ": model: " + loaded_.path + " was trained with " +
                       std::to_string(rays) + " range rays; the scenario's sensor.rays is " +
                       std::to_string(scenario.sensor.rays));
    }
  }

 protected:
  LoadedModel loaded_;
};

// dqn: the action of highest Q-value; ppo: the policy's most likely action.
class GreedyNetworkPlanner final : public NetworkPlanner {
 public:
  using NetworkPlanner::NetworkPlanner;

  int decide(const Observation& observation) override {
    const torch::InferenceMode no_autograd;
    encode(observation, row_, loaded_.model.spec.walls);
    const NetOutput out = loaded_.model.evaluate({&row_}, /*value=*/false);
    return static_cast<int>(out.head.argmax(1).item<std::int64_t>());
  }

 private:
  EncodedObservation row_;
};

// Uniform look-ahead to `depth` on the exact planning model (rewards, collisions, the goal), then
// every surviving leaf valued by the network in one batch: max Q for a dqn model, the critic's V
// for a ppo model. The search keeps the near future exact; the network supplies the far one that
// a deep tree would otherwise pay for.
class HybridPlanner final : public NetworkPlanner {
 public:
  HybridPlanner(LoadedModel loaded, const HybridParams& params)
      : NetworkPlanner(std::move(loaded)), params_(params), view_(params.options) {
    if (params_.gamma == 0.0) params_.gamma = loaded_.model.spec.gamma;
    directions_ = sphere_directions(loaded_.model.spec.rays);
  }

  int decide(const Observation& observation) override {
    const torch::InferenceMode no_autograd;
    steps_ = 0;
    leaves_.clear();
    const PlanningModel root = view_.root(observation);
    for (int a = 0; a < kActionCount; ++a) expand(root, a, a, 0.0, 1.0, params_.depth);

    // Value the leaves still flying with the network; terminal ones are absorbing.
    rows_.resize(leaves_.size());
    batch_.clear();
    for (std::size_t i = 0; i < leaves_.size(); ++i) {
      if (leaves_[i].state.terminal()) continue;
      leaf_features(observation, leaves_[i].state, rows_[i]);
      batch_.push_back(&rows_[i]);
    }
    std::vector<float> values;
    if (!batch_.empty()) {
      const NetOutput out = loaded_.model.evaluate(batch_);
      const torch::Tensor v =
          loaded_.model.spec.algo == "dqn" ? std::get<0>(out.head.max(1)) : out.value;
      const torch::Tensor contiguous = v.contiguous();
      values.assign(contiguous.data_ptr<float>(),
                    contiguous.data_ptr<float>() + contiguous.numel());
    }

    std::array<double, kActionCount> best;
    best.fill(-1e300);
    std::size_t next_value = 0;
    for (const Leaf& leaf : leaves_) {
      const double tail = leaf.state.terminal()
                              ? leaf.state.absorbing_reward() / (1.0 - params_.gamma)
                              : values[next_value++];
      best[leaf.first_action] =
          std::max(best[leaf.first_action], leaf.reward_sum + leaf.discount * tail);
    }
    return static_cast<int>(std::max_element(best.begin(), best.end()) - best.begin());
  }
  ClearanceSource clearance_source() const override { return params_.options.clearance; }
  std::int64_t model_steps() const override { return steps_; }

 private:
  struct Leaf {
    PlanningModel state;
    int first_action;
    double reward_sum;  // discounted rewards on the way
    double discount;    // gamma^depth
  };

  void expand(const PlanningModel& node, int action, int first, double sum, double discount,
              int depth) {
    PlanningModel child = node;
    const double reward = child.step(action);
    ++steps_;
    sum += discount * reward;
    discount *= params_.gamma;
    if (depth == 1 || child.terminal()) {
      // A terminal state repeats its reward, so the absorbing value covers the rest of the depth.
      leaves_.push_back({child, first, sum, discount});
      return;
    }
    for (int a = 0; a < kActionCount; ++a) expand(child, a, first, sum, discount, depth - 1);
  }

  // The features the environment would observe at a predicted state: the range readings by
  // ray-sphere intersection with the obstacles where they will be then.
  void leaf_features(const Observation& now, const PlanningModel& leaf,
                     EncodedObservation& out) const {
    const FeatureScales& s = now.scales;
    const Eigen::Vector3d& p = leaf.position();
    out.features.resize(kEgoFeatures + directions_.size());
    for (int a = 0; a < 3; ++a) {
      out.features[a] = static_cast<float>(leaf.velocity()[a] / s.speed);
      out.features[3 + a] = static_cast<float>((now.goal[a] - p[a]) / s.distance);
    }
    // Obstacles relative to the leaf once, then every ray against them.
    const std::size_t n = now.obstacles.size();
    offsets_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const ObstacleView& ob = now.obstacles[i];
      const Eigen::Vector3d o = ob.center + ob.velocity * leaf.time() - p;
      offsets_[i] = {o.cast<float>(), static_cast<float>(o.squaredNorm() - ob.radius * ob.radius)};
    }
    const auto max_range = static_cast<float>(s.range);
    for (std::size_t r = 0; r < directions_.size(); ++r) {
      const Eigen::Vector3f d = directions_[r].cast<float>();
      float range = max_range;
      for (const Offset& o : offsets_) {
        const float along = o.offset.dot(d);
        // |o + t d|^2 = r^2 has real roots when along^2 >= |o|^2 - r^2.
        const float h2 = along * along - o.excess;
        if (h2 < 0.0f) continue;
        const float h = std::sqrt(h2);
        if (along + h < 0.0f) continue;  // behind the vehicle
        range = std::min(range, std::max(0.0f, along - h));
      }
      out.features[kEgoFeatures + r] = range / max_range;
    }
    out.tokens.clear();
    if (!loaded_.model.spec.uses_tokens()) return;
    for (const ObstacleView& ob : now.obstacles) {
      const Eigen::Vector3d offset = ob.center + ob.velocity * leaf.time() - p;
      const Eigen::Vector3d relative_velocity = ob.velocity - leaf.velocity();
      for (int a = 0; a < 3; ++a) out.tokens.push_back(static_cast<float>(offset[a] / s.range));
      for (int a = 0; a < 3; ++a)
        out.tokens.push_back(static_cast<float>(relative_velocity[a] / s.speed));
      out.tokens.push_back(static_cast<float>(ob.radius / s.range));
    }
    if (loaded_.model.spec.walls && now.planning) {
      append_wall_tokens(now.planning->inner_bounds, p, leaf.velocity(), s, out.tokens);
    }
  }

  HybridParams params_;
  ModelView view_;
  struct Offset {
    Eigen::Vector3f offset;  // obstacle centre minus leaf position, m
    float excess;            // |offset|^2 - radius^2
  };
  std::vector<Eigen::Vector3d> directions_;
  mutable std::vector<Offset> offsets_;
  std::vector<Leaf> leaves_;
  std::vector<EncodedObservation> rows_;
  std::vector<const EncodedObservation*> batch_;
  std::int64_t steps_ = 0;
};

}  // namespace

std::unique_ptr<Planner> make_learned_planner(const ConfigNode& section) {
  // One intra-op thread: the runner already gives each worker thread its own planner.
  torch::set_num_threads(1);
  const std::string kind = section.string("kind", "");
  if (kind == "hybrid") {
    const HybridParams params = read_hybrid_params(section);
    return std::make_unique<HybridPlanner>(load(params.model, {"dqn", "ppo"}, kind), params);
  }
  return std::make_unique<GreedyNetworkPlanner>(
      load(read_network_params(section).model, {kind}, kind));
}

}  // namespace quadplan::learning
