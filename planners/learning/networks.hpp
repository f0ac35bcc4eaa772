// The seed's networks, their inputs, and model files. Includes torch: only the learning module's
// own files include this header.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "agents/environment.hpp"

namespace quadplan::learning {

inline constexpr int kEgoFeatures = 6;    // velocity and goal offset, the first features
inline constexpr int kTokenFeatures = 7;  // per obstacle: relative position, velocity, radius

// One observation as network input rows.
struct EncodedObservation {
  std::vector<float> features;  // Observation::features: 6 + rays
  std::vector<float> tokens;    // kTokenFeatures per obstacle, relative to the vehicle
  int token_count() const { return static_cast<int>(tokens.size()) / kTokenFeatures; }
};
// With `walls`, six more tokens after the obstacles' (a model's NetSpec::walls): each face of the
// box the vehicle's centre must stay in as a point obstacle of radius 0 at its nearest point.
void encode(const Observation& observation, EncodedObservation& out, bool walls = false);
// The six wall tokens of a vehicle at `position` with `velocity`, appended to `tokens`.
void append_wall_tokens(const Bounds& inner, const Eigen::Vector3d& position,
                        const Eigen::Vector3d& velocity, const FeatureScales& scales,
                        std::vector<float>& tokens);

// What a collision needs, from tokens [..., 7]: per token the clearance now, the closing speed,
// and the clearance and time of the closest approach if nothing changed speed: [..., 4], in the
// tokens' units (time in range / speed units, at most 2).
inline constexpr int kGeometryFeatures = 4;
torch::Tensor token_geometry(const torch::Tensor& tokens);

// A batch. Tokens are padded to the batch's largest obstacle count; `padding` marks the fill.
struct NetInput {
  torch::Tensor features;  // [B, F]
  torch::Tensor tokens;    // [B, K, 7]
  torch::Tensor padding;   // [B, K] bool
  bool value = true;       // false: a network may leave NetOutput::value out (a planner acting)
};
NetInput make_input(const std::vector<const EncodedObservation*>& rows, bool with_tokens);

struct NetOutput {
  torch::Tensor head;                        // [B, 7]: Q-values (dqn) or policy logits (ppo)
  torch::Tensor value;                       // [B]: state value (ppo nets)
  torch::Tensor reconstruction, mu, logvar;  // vae only
};

// Everything needed to rebuild a network; stored in the model file.
struct NetSpec {
  std::string algo = "dqn";  // dqn or ppo
  std::string net = "mlp";   // dqn: mlp, dueling, ego_attention; ppo: cnn, vae, dueling
  int rays = 26;             // range readings in the features
  int hidden = 64;           // units per hidden layer
  int embed = 32;            // ego_attention: token embedding size
  int heads = 2;             // ego_attention: attention heads
  int latent = 16;           // vae: latent size
  int azimuth_cells = 8;     // cnn: range image columns
  int elevation_cells = 4;   // cnn: range image rows
  double gamma = 0.95;       // discount it was trained with (hybrid values leaves with it)
  bool walls = false;        // ego_attention: the box's six faces as tokens too (encode)
  bool geometry = false;     // ego_attention: each token's closest approach too (token_geometry)
  int feature_size() const { return kEgoFeatures + rays; }
  bool uses_tokens() const { return net == "ego_attention"; }
};
// The network names each algorithm accepts.
std::vector<std::string> network_names(const std::string& algo);

class NetworkImpl : public torch::nn::Module {
 public:
  virtual NetOutput forward(const NetInput& input) = 0;
};
using Network = std::shared_ptr<NetworkImpl>;
Network make_network(const NetSpec& spec);

// Running mean and variance of the features (ppo normalises its input; dqn keeps identity).
struct FeatureNormalizer {
  torch::Tensor mean;  // [F]
  torch::Tensor var;   // [F]
  double count = 0.0;
  static FeatureNormalizer identity(int size);
  void update(const torch::Tensor& batch);  // [N, F]
  torch::Tensor apply(const torch::Tensor& features) const;
};

struct Model {
  NetSpec spec;
  Network net;
  FeatureNormalizer normalizer;
  // The network's output for encoded rows, normalisation included. Without `value` the value head
  // may be skipped (acting needs the policy alone).
  NetOutput evaluate(const std::vector<const EncodedObservation*>& rows, bool value = true) const;
};
Model make_model(const NetSpec& spec);

// The largest sizes a model file may give: a model file is input, and these bound what loading
// one allocates (a dueling net at the limits has about 7 M parameters). Training refuses more.
inline constexpr int kMaxRays = 4096;
inline constexpr int kMaxHidden = 1024;
inline constexpr int kMaxEmbed = 512;
inline constexpr int kMaxHeads = 64;
inline constexpr int kMaxLatent = 512;
inline constexpr int kMaxCells = 32;  // azimuth or elevation cells (cnn)
inline constexpr std::uintmax_t kMaxModelBytes = 256u << 20;

// The model file's bytes (serialised in memory: a full disk is a write error, never an exception
// from inside torch's file writer).
std::string model_bytes(const Model& model);
// Written to a hidden file in `temp_dir` (default: beside it), then renamed. Throws
// std::runtime_error("PATH: cannot write: REASON") when it cannot.
void save_model(const std::string& path, const Model& model,
                const std::filesystem::path& temp_dir = {});
// Throws InputError("PATH: ...") for a missing, unreadable or foreign file, and for one whose
// metadata or parameters do not make a network within the limits above: wrong shapes, NaN or
// infinite values, sizes out of range.
Model load_model(const std::string& path);

// The same spec as text, for model files and error messages.
std::string describe(const NetSpec& spec);

}  // namespace quadplan::learning
