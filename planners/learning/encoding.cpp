// Observations as network input: the features, the obstacle (and wall) tokens, and batches.
#include <algorithm>

#include "planners/learning/networks.hpp"

namespace quadplan::learning {

void append_wall_tokens(const Bounds& inner, const Eigen::Vector3d& position,
                        const Eigen::Vector3d& velocity, const FeatureScales& scales,
                        std::vector<float>& tokens) {
  for (int axis = 0; axis < 3; ++axis) {
    for (const double face : {inner.min[axis], inner.max[axis]}) {
      for (int a = 0; a < 3; ++a)
        tokens.push_back(a == axis ? static_cast<float>((face - position[a]) / scales.range)
                                   : 0.0f);
      for (int a = 0; a < 3; ++a) tokens.push_back(static_cast<float>(-velocity[a] / scales.speed));
      tokens.push_back(0.0f);  // a point
    }
  }
}

void encode(const Observation& observation, EncodedObservation& out, bool walls) {
  out.features = observation.features;
  out.tokens.resize(observation.obstacles.size() * kTokenFeatures);
  const VehicleState& v = observation.vehicle;
  const FeatureScales& s = observation.scales;
  float* t = out.tokens.data();
  for (const ObstacleView& ob : observation.obstacles) {
    for (int a = 0; a < 3; ++a) {
      t[a] = static_cast<float>((ob.center[a] - v.position[a]) / s.range);
      t[3 + a] = static_cast<float>((ob.velocity[a] - v.velocity[a]) / s.speed);
    }
    t[6] = static_cast<float>(ob.radius / s.range);
    t += kTokenFeatures;
  }
  if (walls && observation.planning) {
    append_wall_tokens(observation.planning->inner_bounds, v.position, v.velocity, s, out.tokens);
  }
}

NetInput make_input(const std::vector<const EncodedObservation*>& rows, bool with_tokens) {
  const auto batch = static_cast<std::int64_t>(rows.size());
  const auto size = static_cast<std::int64_t>(rows.front()->features.size());
  NetInput input;
  input.features = torch::empty({batch, size});
  float* f = input.features.data_ptr<float>();
  for (const EncodedObservation* row : rows)
    f = std::copy(row->features.begin(), row->features.end(), f);
  if (!with_tokens) return input;
  int tokens = 0;
  for (const EncodedObservation* row : rows) tokens = std::max(tokens, row->token_count());
  input.tokens = torch::zeros({batch, tokens, kTokenFeatures});
  input.padding = torch::ones({batch, tokens}, torch::kBool);
  float* t = input.tokens.data_ptr<float>();
  bool* pad = input.padding.data_ptr<bool>();
  for (std::int64_t b = 0; b < batch; ++b) {
    const EncodedObservation& row = *rows[b];
    std::copy(row.tokens.begin(), row.tokens.end(), t + b * tokens * kTokenFeatures);
    std::fill(pad + b * tokens, pad + b * tokens + row.token_count(), false);
  }
  return input;
}

}  // namespace quadplan::learning
