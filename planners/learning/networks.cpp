#include "planners/learning/networks.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "planners/learning/checked_write.hpp"
#include "world/occupancy_map.hpp"

namespace quadplan::learning {
namespace fs = std::filesystem;
namespace nn = torch::nn;

std::vector<std::string> network_names(const std::string& algo) {
  if (algo == "dqn") return {"mlp", "dueling", "ego_attention"};
  if (algo == "ppo") return {"cnn", "vae", "dueling", "ego_attention"};
  return {};
}

namespace {

NetOutput q_values(torch::Tensor q) {
  NetOutput out;
  out.head = std::move(q);
  return out;
}

NetOutput policy_and_value(torch::Tensor logits, torch::Tensor value) {
  NetOutput out;
  out.head = std::move(logits);
  out.value = std::move(value);
  return out;
}

nn::Sequential mlp(int in, int hidden, int out) {
  return nn::Sequential(nn::Linear(in, hidden), nn::ReLU(), nn::Linear(hidden, hidden), nn::ReLU(),
                        nn::Linear(hidden, out));
}

// DQN: features -> Q-values.
class MlpNet final : public NetworkImpl {
 public:
  explicit MlpNet(const NetSpec& s)
      : body_(register_module("body", mlp(s.feature_size(), s.hidden, kActionCount))) {}
  NetOutput forward(const NetInput& input) override {
    return q_values(body_->forward(input.features));
  }

 private:
  nn::Sequential body_;
};

// A shared trunk, then value and advantage streams. DQN combines them into Q = V + A - mean(A);
// PPO takes the advantage stream as policy logits and the value stream as its critic.
class DuelingNet final : public NetworkImpl {
 public:
  explicit DuelingNet(const NetSpec& s)
      : for_dqn_(s.algo == "dqn"),
        trunk_(register_module("trunk",
                               nn::Sequential(nn::Linear(s.feature_size(), s.hidden), nn::ReLU(),
                                              nn::Linear(s.hidden, s.hidden), nn::ReLU()))),
        value_(register_module("value", nn::Sequential(nn::Linear(s.hidden, s.hidden), nn::ReLU(),
                                                       nn::Linear(s.hidden, 1)))),
        advantage_(
            register_module("advantage", nn::Sequential(nn::Linear(s.hidden, s.hidden), nn::ReLU(),
                                                        nn::Linear(s.hidden, kActionCount)))) {}

  NetOutput forward(const NetInput& input) override {
    const torch::Tensor h = trunk_->forward(input.features);
    const torch::Tensor value = value_->forward(h);
    const torch::Tensor advantage = advantage_->forward(h);
    if (for_dqn_) return q_values(value + advantage - advantage.mean(1, true));
    return policy_and_value(advantage, value.squeeze(1));
  }

 private:
  bool for_dqn_;
  nn::Sequential trunk_, value_, advantage_;
};

}  // namespace

torch::Tensor token_geometry(const torch::Tensor& tokens) {
  const torch::Tensor p = tokens.narrow(-1, 0, 3);  // obstacle - vehicle
  const torch::Tensor v = tokens.narrow(-1, 3, 3);  // its velocity - the vehicle's
  const torch::Tensor r = tokens.narrow(-1, 6, 1);
  const torch::Tensor distance = p.norm(2, -1, true);
  const torch::Tensor pv = (p * v).sum(-1, true);
  const torch::Tensor closing = -pv / distance.clamp_min(1e-6);
  const torch::Tensor when = (-pv / v.square().sum(-1, true).clamp_min(1e-6)).clamp(0.0, 2.0);
  const torch::Tensor miss = (p + v * when).norm(2, -1, true) - r;
  return torch::cat({distance - r, closing, miss, when}, -1);
}

namespace {

// Ego-attention (Leurent & Mercat 2019): the vehicle's own features form the query, each obstacle
// (and the vehicle itself, so a query always has a key) a key and value token; padding is masked,
// so the network takes any number of obstacles.
class EgoAttentionNet final : public NetworkImpl {
 public:
  explicit EgoAttentionNet(const NetSpec& s)
      : geometry_(s.geometry),
        ego_(register_module("ego", nn::Sequential(nn::Linear(kEgoFeatures, s.embed), nn::ReLU()))),
        token_(register_module(
            "token", nn::Sequential(
                         nn::Linear(kTokenFeatures + (s.geometry ? kGeometryFeatures : 0), s.embed),
                         nn::ReLU()))),
        attention_(register_module(
            "attention", nn::MultiheadAttention(nn::MultiheadAttentionOptions(s.embed, s.heads)))),
        head_(register_module("head", mlp(2 * s.embed, s.hidden, kActionCount))) {
    // A ppo network (and distil's students) also values the state, from the same input.
    if (s.algo != "dqn") value_ = register_module("value", mlp(2 * s.embed, s.hidden, 1));
  }

  NetOutput forward(const NetInput& input) override {
    const torch::Tensor ego = ego_->forward(input.features.slice(1, 0, kEgoFeatures));  // [B, E]
    const std::int64_t batch = ego.size(0);
    torch::Tensor keys = ego.unsqueeze(1);  // [B, 1, E]
    torch::Tensor padding = torch::zeros({batch, 1}, torch::kBool);
    if (input.tokens.defined() && input.tokens.size(1) > 0) {
      const torch::Tensor tokens =
          geometry_ ? torch::cat({input.tokens, token_geometry(input.tokens)}, 2) : input.tokens;
      keys = torch::cat({keys, token_->forward(tokens)}, 1);
      padding = torch::cat({padding, input.padding}, 1);
    }
    // MultiheadAttention wants [length, batch, embed].
    const torch::Tensor query = ego.unsqueeze(0);
    const torch::Tensor kv = keys.transpose(0, 1);
    const torch::Tensor attended =
        std::get<0>(attention_->forward(query, kv, kv, padding)).squeeze(0);
    const torch::Tensor joined = torch::cat({ego, attended}, 1);
    if (value_.is_empty() || !input.value) return q_values(head_->forward(joined));
    return policy_and_value(head_->forward(joined), value_->forward(joined).squeeze(1));
  }

 private:
  bool geometry_;
  nn::Sequential ego_, token_;
  nn::MultiheadAttention attention_;
  nn::Sequential head_, value_{nullptr};
};

// The range readings resampled onto an azimuth x elevation grid (each cell takes its nearest
// ray), convolved, then joined with the vehicle's own features.
class CnnNet final : public NetworkImpl {
 public:
  explicit CnnNet(const NetSpec& s) : rows_(s.elevation_cells), cols_(s.azimuth_cells) {
    const std::vector<Eigen::Vector3d> rays = sphere_directions(s.rays);
    std::vector<std::int64_t> nearest;
    for (int row = 0; row < rows_; ++row) {
      const double elevation = std::numbers::pi * ((row + 0.5) / rows_ - 0.5);
      for (int col = 0; col < cols_; ++col) {
        const double azimuth = 2.0 * std::numbers::pi * (col + 0.5) / cols_;
        const Eigen::Vector3d d(std::cos(elevation) * std::cos(azimuth),
                                std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
        std::int64_t best = 0;
        for (std::size_t i = 1; i < rays.size(); ++i) {
          if (rays[i].dot(d) > rays[best].dot(d)) best = static_cast<std::int64_t>(i);
        }
        nearest.push_back(kEgoFeatures + best);
      }
    }
    cells_ = register_buffer("cells", torch::tensor(nearest, torch::kLong));
    conv_ = register_module(
        "conv",
        nn::Sequential(nn::Conv2d(nn::Conv2dOptions(1, 8, 3).padding(1)), nn::ReLU(),
                       nn::Conv2d(nn::Conv2dOptions(8, 16, 3).padding(1)), nn::ReLU(),
                       nn::Flatten(), nn::Linear(16 * rows_ * cols_, s.hidden), nn::ReLU()));
    ego_ = register_module("ego", nn::Sequential(nn::Linear(kEgoFeatures, s.hidden), nn::ReLU()));
    trunk_ =
        register_module("trunk", nn::Sequential(nn::Linear(2 * s.hidden, s.hidden), nn::ReLU()));
    policy_ = register_module("policy", nn::Linear(s.hidden, kActionCount));
    value_ = register_module("value", nn::Linear(s.hidden, 1));
  }

  NetOutput forward(const NetInput& input) override {
    const std::int64_t batch = input.features.size(0);
    const torch::Tensor image =
        input.features.index_select(1, cells_).view({batch, 1, rows_, cols_});
    const torch::Tensor ego = ego_->forward(input.features.slice(1, 0, kEgoFeatures));
    const torch::Tensor h = trunk_->forward(torch::cat({conv_->forward(image), ego}, 1));
    return policy_and_value(policy_->forward(h), value_->forward(h).squeeze(1));
  }

 private:
  int rows_, cols_;
  torch::Tensor cells_;
  nn::Sequential conv_{nullptr}, ego_{nullptr}, trunk_{nullptr};
  nn::Linear policy_{nullptr}, value_{nullptr};
};

// A variational autoencoder of the features; the policy and value heads read its latent mean.
class VaeNet final : public NetworkImpl {
 public:
  explicit VaeNet(const NetSpec& s)
      : encoder_(register_module(
            "encoder", nn::Sequential(nn::Linear(s.feature_size(), s.hidden), nn::ReLU()))),
        mu_(register_module("mu", nn::Linear(s.hidden, s.latent))),
        logvar_(register_module("logvar", nn::Linear(s.hidden, s.latent))),
        decoder_(register_module("decoder", mlp(s.latent, s.hidden, s.feature_size()))),
        policy_(register_module("policy", mlp(s.latent, s.hidden, kActionCount))),
        value_(register_module("value", mlp(s.latent, s.hidden, 1))) {}

  NetOutput forward(const NetInput& input) override {
    const torch::Tensor h = encoder_->forward(input.features);
    NetOutput out;
    out.mu = mu_->forward(h);
    out.logvar = logvar_->forward(h).clamp(-10.0, 10.0);
    // Sample while training (reparameterisation); use the mean when acting.
    const torch::Tensor z =
        is_training() ? out.mu + torch::randn_like(out.mu) * torch::exp(0.5 * out.logvar) : out.mu;
    out.reconstruction = decoder_->forward(z);
    out.head = policy_->forward(out.mu);
    out.value = value_->forward(out.mu).squeeze(1);
    return out;
  }

 private:
  nn::Sequential encoder_;
  nn::Linear mu_, logvar_;
  nn::Sequential decoder_, policy_, value_;
};

}  // namespace

Network make_network(const NetSpec& spec) {
  const std::vector<std::string> names = network_names(spec.algo);
  if (std::find(names.begin(), names.end(), spec.net) == names.end()) {
    throw InputError("network " + spec.net + " is not one of " + spec.algo + "'s networks");
  }
  if (spec.net == "mlp") return std::make_shared<MlpNet>(spec);
  if (spec.net == "dueling") return std::make_shared<DuelingNet>(spec);
  if (spec.net == "ego_attention") return std::make_shared<EgoAttentionNet>(spec);
  if (spec.net == "cnn") return std::make_shared<CnnNet>(spec);
  return std::make_shared<VaeNet>(spec);
}

FeatureNormalizer FeatureNormalizer::identity(int size) {
  return {torch::zeros({size}), torch::ones({size}), 0.0};
}

void FeatureNormalizer::update(const torch::Tensor& batch) {
  // Chan et al.'s parallel update of mean and variance.
  const double n = static_cast<double>(batch.size(0));
  const torch::Tensor batch_mean = batch.mean(0);
  const torch::Tensor batch_var = batch.var(0, false);
  const double total = count + n;
  const torch::Tensor delta = batch_mean - mean;
  mean = mean + delta * (n / total);
  var = (var * count + batch_var * n + delta.square() * (count * n / total)) / total;
  count = total;
}

torch::Tensor FeatureNormalizer::apply(const torch::Tensor& features) const {
  return ((features - mean) / torch::sqrt(var + 1e-8)).clamp(-10.0, 10.0);
}

NetOutput Model::evaluate(const std::vector<const EncodedObservation*>& rows, bool value) const {
  NetInput input = make_input(rows, spec.uses_tokens());
  input.value = value;
  input.features = normalizer.apply(input.features);
  return net->forward(input);
}

Model make_model(const NetSpec& spec) {
  return {spec, make_network(spec), FeatureNormalizer::identity(spec.feature_size())};
}

std::string describe(const NetSpec& spec) {
  return spec.algo + "/" + spec.net + " with " + std::to_string(spec.rays) + " range rays" +
         (spec.walls ? " and wall tokens" : "") + (spec.geometry ? ", closest approaches" : "");
}

namespace {

constexpr const char* kMetaKey = "quadplan.meta";
constexpr const char* kFormat = "quadplan-model-1";

std::string meta_json(const Model& model) {
  const NetSpec& s = model.spec;
  const nlohmann::json meta = {{"format", kFormat},
                               {"algo", s.algo},
                               {"net", s.net},
                               {"rays", s.rays},
                               {"hidden", s.hidden},
                               {"embed", s.embed},
                               {"heads", s.heads},
                               {"latent", s.latent},
                               {"azimuth_cells", s.azimuth_cells},
                               {"elevation_cells", s.elevation_cells},
                               {"gamma", s.gamma},
                               {"walls", s.walls},
                               {"geometry", s.geometry},
                               {"normalizer_count", model.normalizer.count}};
  return meta.dump();
}

}  // namespace

std::string model_bytes(const Model& model) {
  torch::serialize::OutputArchive archive;
  model.net->save(archive);
  archive.write(kMetaKey, c10::IValue(meta_json(model)));
  archive.write("quadplan.feature_mean", model.normalizer.mean, true);
  archive.write("quadplan.feature_var", model.normalizer.var, true);
  std::ostringstream bytes;
  archive.save_to(bytes);
  return std::move(bytes).str();
}

void save_model(const std::string& path, const Model& model, const fs::path& temp_dir) {
  const fs::path target(path);
  std::string name = ".";
  name += target.filename().string();
  name += ".tmp-" + std::to_string(::getpid());
  write_file_checked(target, model_bytes(model),
                     (temp_dir.empty() ? target.parent_path() : temp_dir) / name);
}

namespace {

// One whole-number field of the metadata, within [lo, hi].
int meta_int(const nlohmann::json& meta, const char* key, int lo, int hi, const std::string& path) {
  const std::string name = path + ": " + kMetaKey + "." + key + ": ";
  if (!meta.contains(key)) throw InputError(name + "missing");
  const nlohmann::json& v = meta[key];
  if (!v.is_number_integer()) throw InputError(name + "expected a whole number, got " + v.dump());
  const bool in_range = v.is_number_unsigned()
                            ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(hi) &&
                                  static_cast<long long>(v.get<std::uint64_t>()) >= lo
                            : v.get<long long>() >= lo && v.get<long long>() <= hi;
  if (!in_range) {
    throw InputError(name + "must be between " + std::to_string(lo) + " and " + std::to_string(hi) +
                     ", got " + v.dump());
  }
  return v.get<int>();
}

double meta_number(const nlohmann::json& meta, const char* key, const std::string& path) {
  const std::string name = path + ": " + kMetaKey + "." + key + ": ";
  if (!meta.contains(key)) throw InputError(name + "missing");
  const nlohmann::json& v = meta[key];
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    throw InputError(name + "expected a finite number, got " + v.dump());
  }
  return v.get<double>();
}

std::string meta_string(const nlohmann::json& meta, const char* key, const std::string& path) {
  const std::string name = path + ": " + kMetaKey + "." + key + ": ";
  if (!meta.contains(key)) throw InputError(name + "missing");
  if (!meta[key].is_string()) throw InputError(name + "expected a string, got " + meta[key].dump());
  return meta[key].get<std::string>();
}

NetSpec read_meta(const std::string& text, const std::string& path, double& normalizer_count) {
  const nlohmann::json meta = nlohmann::json::parse(text, nullptr, false);
  if (meta.is_discarded() || !meta.is_object()) {
    throw InputError(path + ": " + kMetaKey + ": not a JSON object");
  }
  const std::string format = meta_string(meta, "format", path);
  if (format != kFormat) throw InputError(path + ": unknown model format '" + format + "'");
  NetSpec s;
  s.algo = meta_string(meta, "algo", path);
  s.net = meta_string(meta, "net", path);
  s.rays = meta_int(meta, "rays", 1, kMaxRays, path);
  s.hidden = meta_int(meta, "hidden", 1, kMaxHidden, path);
  s.embed = meta_int(meta, "embed", 1, kMaxEmbed, path);
  s.heads = meta_int(meta, "heads", 1, kMaxHeads, path);
  if (s.embed % s.heads != 0) {
    throw InputError(path + ": " + kMetaKey + ".heads: must divide embed (" +
                     std::to_string(s.embed) + "), got " + std::to_string(s.heads));
  }
  s.latent = meta_int(meta, "latent", 1, kMaxLatent, path);
  s.azimuth_cells = meta_int(meta, "azimuth_cells", 1, kMaxCells, path);
  s.elevation_cells = meta_int(meta, "elevation_cells", 1, kMaxCells, path);
  s.gamma = meta_number(meta, "gamma", path);
  if (!(s.gamma > 0 && s.gamma < 1)) {
    throw InputError(path + ": " + kMetaKey + ".gamma: must be > 0 and < 1, got " +
                     meta["gamma"].dump());
  }
  if (meta.contains("walls")) {  // absent from model files written before it existed
    if (!meta["walls"].is_boolean()) {
      throw InputError(path + ": " + kMetaKey + ".walls: expected true or false, got " +
                       meta["walls"].dump());
    }
    s.walls = meta["walls"].get<bool>();
  }
  if (meta.contains("geometry")) {  // likewise
    if (!meta["geometry"].is_boolean()) {
      throw InputError(path + ": " + kMetaKey + ".geometry: expected true or false, got " +
                       meta["geometry"].dump());
    }
    s.geometry = meta["geometry"].get<bool>();
  }
  normalizer_count = meta_number(meta, "normalizer_count", path);
  if (normalizer_count < 0) {
    throw InputError(path + ": " + kMetaKey + ".normalizer_count: must be >= 0, got " +
                     meta["normalizer_count"].dump());
  }
  return s;
}

// Loading a tensor replaces it whatever its shape: check every one against a fresh network's.
void check_tensor(const torch::Tensor& got, const torch::Tensor& fresh, const std::string& name,
                  const std::string& path, const NetSpec& s) {
  if (!got.defined() || got.scalar_type() != fresh.scalar_type() || got.sizes() != fresh.sizes()) {
    throw InputError(path + ": " + name + ": its shape does not fit " + describe(s) + " (hidden " +
                     std::to_string(s.hidden) + ")");
  }
  if (!torch::isfinite(got).all().item<bool>()) {
    throw InputError(path + ": " + name + ": holds NaN or infinite values");
  }
}

}  // namespace

Model load_model(const std::string& path) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) throw InputError(path + ": no such model file");
  const std::uintmax_t size = fs::file_size(path, error);
  if (error) throw InputError(path + ": cannot read: " + error.message());
  if (size > kMaxModelBytes) {
    throw InputError(path + ": too large for a model file: " + std::to_string(size) +
                     " bytes (at most " + std::to_string(kMaxModelBytes) + ")");
  }
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const std::exception&) {
    throw InputError(path + ": not a model file (torch cannot read it)");
  }
  c10::IValue meta_value;
  try {
    if (!archive.try_read(kMetaKey, meta_value) || !meta_value.isString()) {
      throw InputError(path + ": not a quadplan model file (no " + kMetaKey + ")");
    }
  } catch (const c10::Error&) {
    throw InputError(path + ": not a quadplan model file (no " + kMetaKey + ")");
  }
  double normalizer_count = 0.0;
  const NetSpec s = read_meta(meta_value.toStringRef(), path, normalizer_count);
  Model model;
  try {
    model = make_model(s);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
  // What a fresh network holds: the parameters' shapes, and the buffers (derived from the spec,
  // such as the cnn's ray indices) as they must be.
  std::map<std::string, torch::Tensor> fresh, loaded;
  for (const auto& p : model.net->named_parameters()) fresh[p.key()] = p->detach().clone();
  std::map<std::string, torch::Tensor> buffers;
  for (const auto& b : model.net->named_buffers()) buffers[b.key()] = b->clone();
  // Clones: reading a tensor replaces its contents in place.
  const torch::Tensor mean = model.normalizer.mean.clone(), var = model.normalizer.var.clone();
  try {
    model.net->load(archive);
    archive.read("quadplan.feature_mean", model.normalizer.mean, true);
    archive.read("quadplan.feature_var", model.normalizer.var, true);
  } catch (const std::exception&) {
    throw InputError(path + ": its parameters do not fit " + describe(s));
  }
  for (const auto& p : model.net->named_parameters()) loaded[p.key()] = p.value();
  for (const auto& [name, want] : fresh) check_tensor(loaded[name], want, name, path, s);
  for (const auto& b : model.net->named_buffers()) {
    const auto it = buffers.find(b.key());
    if (it == buffers.end() || !b->defined() || b->scalar_type() != it->second.scalar_type() ||
        b->sizes() != it->second.sizes() || !torch::equal(*b, it->second)) {
      throw InputError(path + ": " + b.key() + ": does not match " + describe(s));
    }
  }
  check_tensor(model.normalizer.mean, mean, "quadplan.feature_mean", path, s);
  check_tensor(model.normalizer.var, var, "quadplan.feature_var", path, s);
  if ((model.normalizer.var < 0).any().item<bool>()) {
    throw InputError(path + ": quadplan.feature_var: holds negative variances");
  }
  model.normalizer.count = normalizer_count;
  model.net->eval();
  return model;
}

}  // namespace quadplan::learning
