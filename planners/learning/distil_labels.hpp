// DAgger's labels (distil.cpp): what one episode adds, their aggregate, and labels.pt, the file
// that keeps them with each checkpoint so that --resume continues exactly.
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <string>
#include <vector>

#include "planners/learning/networks.hpp"

namespace quadplan::learning {

// What one episode adds to the labels.
struct Labelled {
  std::vector<EncodedObservation> states;  // as the student sees them
  std::vector<std::int64_t> actions;       // the expert's, per state
  std::vector<float> targets;              // kActionCount per state: what the student imitates
  std::vector<float> returns;              // discounted return from each state
  long long steps = 0;
  bool reached = false;
  double episode_return = 0;
};

// The aggregated labels, kept with checkpoints (labels.pt) so --resume continues DAgger exactly.
struct Labels {
  std::vector<EncodedObservation> states;
  std::vector<std::int64_t> actions;
  std::vector<float> targets;  // kActionCount per label
  std::vector<float> returns;
  std::size_t size() const { return actions.size(); }
  void add(Labelled& e) {
    std::move(e.states.begin(), e.states.end(), std::back_inserter(states));
    actions.insert(actions.end(), e.actions.begin(), e.actions.end());
    targets.insert(targets.end(), e.targets.begin(), e.targets.end());
    returns.insert(returns.end(), e.returns.begin(), e.returns.end());
  }
};

// labels.pt's bytes for `labels` of `feature_size` features each.
std::string labels_bytes(const Labels& labels, int feature_size);
// The first `expected` labels of labels.pt; InputError naming the file for anything else.
Labels load_labels(const std::filesystem::path& file, int feature_size, std::size_t expected);

}  // namespace quadplan::learning
