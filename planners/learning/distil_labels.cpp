#include "planners/learning/distil_labels.hpp"

#include <sstream>

#include "planners/learning/training.hpp"

namespace quadplan::learning {
namespace {

constexpr std::uintmax_t kMaxLabelBytes = 1u << 30;
constexpr std::int64_t kMaxTokens = 4096;  // obstacles a state may carry (limits allow less)

}  // namespace

// features [N, F], tokens [T, 7] (every state's in order), token counts [N], actions [N], returns
// [N], targets [N, kActionCount].
std::string labels_bytes(const Labels& labels, int feature_size) {
  const auto n = static_cast<std::int64_t>(labels.size());
  std::vector<float> features, tokens;
  std::vector<std::int64_t> counts;
  for (const EncodedObservation& s : labels.states) {
    features.insert(features.end(), s.features.begin(), s.features.end());
    tokens.insert(tokens.end(), s.tokens.begin(), s.tokens.end());
    counts.push_back(s.token_count());
  }
  const auto t = static_cast<std::int64_t>(tokens.size()) / kTokenFeatures;
  std::vector<torch::Tensor> tensors = {
      torch::from_blob(features.data(), {n, feature_size}).clone(),
      torch::from_blob(tokens.data(), {t, kTokenFeatures}).clone(),
      torch::from_blob(counts.data(), {n}, torch::kLong).clone(),
      torch::from_blob(const_cast<std::int64_t*>(labels.actions.data()), {n}, torch::kLong).clone(),
      torch::from_blob(const_cast<float*>(labels.returns.data()), {n}).clone(),
      torch::from_blob(const_cast<float*>(labels.targets.data()), {n, kActionCount}).clone()};
  std::ostringstream out;
  torch::save(tensors, out);
  return std::move(out).str();
}

// labels.pt is input: every tensor of the shape and type written, counts and actions in range,
// numbers finite. Labels only grow, and labels.pt is written before the checkpoint that counts
// them: a kill between the two leaves more labels than checkpoint.json counts, whose first
// `expected` are the checkpoint's. Fewer is an error.
Labels load_labels(const std::filesystem::path& file, int feature_size, std::size_t expected) {
  input_size(file, kMaxLabelBytes, "a label set");
  std::vector<torch::Tensor> t;
  try {
    torch::load(t, file.string());
  } catch (const std::exception&) {
    throw InputError(file.string() + ": cannot resume (torch cannot read it)");
  }
  const auto n = static_cast<std::int64_t>(expected);
  const std::int64_t held = t.size() == 6 && t[0].dim() == 2 ? t[0].size(0) : -1;
  const auto shaped = [](const torch::Tensor& x, torch::ScalarType type,
                         std::vector<std::int64_t> sizes) {
    return x.defined() && x.scalar_type() == type && x.sizes() == torch::IntArrayRef(sizes);
  };
  const bool fits =
      held >= n && shaped(t[0], torch::kFloat, {held, feature_size}) && t[1].dim() == 2 &&
      shaped(t[1], torch::kFloat, {t[1].size(0), kTokenFeatures}) &&
      shaped(t[2], torch::kLong, {held}) && shaped(t[3], torch::kLong, {held}) &&
      shaped(t[4], torch::kFloat, {held}) && shaped(t[5], torch::kFloat, {held, kActionCount});
  const std::string where = file.string() + ": ";
  if (!fits) {
    throw InputError(where + "not the " + std::to_string(expected) + " labels of " +
                     std::to_string(feature_size) + " features checkpoint.json counts");
  }
  const torch::Tensor features = t[0].slice(0, 0, n).contiguous();
  const torch::Tensor counts = t[2].slice(0, 0, n).contiguous();
  const torch::Tensor actions = t[3].slice(0, 0, n).contiguous();
  const torch::Tensor returns = t[4].slice(0, 0, n).contiguous();
  const torch::Tensor targets = t[5].slice(0, 0, n).contiguous();
  const std::int64_t token_rows = n > 0 ? counts.sum().item<std::int64_t>() : 0;
  if (n > 0 && (counts.min().item<std::int64_t>() < 0 ||
                counts.max().item<std::int64_t>() > kMaxTokens || token_rows > t[1].size(0))) {
    throw InputError(where + "the token counts do not fit its tokens");
  }
  const torch::Tensor tokens = t[1].slice(0, 0, token_rows).contiguous();
  if (!torch::isfinite(features).all().item<bool>() ||
      !torch::isfinite(tokens).all().item<bool>() || !torch::isfinite(returns).all().item<bool>()) {
    throw InputError(where + "a feature, token or return is not finite");
  }
  if (n > 0 && (!(targets >= 0).all().item<bool>() ||
                !((targets.sum(1) - 1).abs() < 1e-3).all().item<bool>())) {
    throw InputError(where + "a target is not a distribution over the actions");
  }
  if (n > 0 && (actions.min().item<std::int64_t>() < 0 ||
                actions.max().item<std::int64_t>() >= kActionCount)) {
    throw InputError(where + "an action outside 0 to " + std::to_string(kActionCount - 1));
  }
  Labels labels;
  const float* f = features.data_ptr<float>();
  const float* token = tokens.data_ptr<float>();
  const std::int64_t* count = counts.data_ptr<std::int64_t>();
  labels.states.resize(expected);
  for (std::int64_t i = 0; i < n; ++i) {
    EncodedObservation& s = labels.states[i];
    s.features.assign(f + i * feature_size, f + (i + 1) * feature_size);
    s.tokens.assign(token, token + count[i] * kTokenFeatures);
    token += count[i] * kTokenFeatures;
  }
  labels.actions.assign(actions.data_ptr<std::int64_t>(), actions.data_ptr<std::int64_t>() + n);
  labels.returns.assign(returns.data_ptr<float>(), returns.data_ptr<float>() + n);
  labels.targets.assign(targets.data_ptr<float>(), targets.data_ptr<float>() + n * kActionCount);
  return labels;
}

}  // namespace quadplan::learning
