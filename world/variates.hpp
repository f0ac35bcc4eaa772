// Where an episode's random draws come from. make_layout asks for every uniform number by its
// site (which sphere, which quantity), so a stress search can tilt the draws of one site while
// the prior, SeededVariates, gives exactly the numbers of the episode seed's streams.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "world/random.hpp"

namespace quadplan {

// The seeded streams of an episode, so that adding draws to one leaves the others unchanged.
inline constexpr std::uint64_t kLayoutStream = 1;  // the random spheres, in placement order
inline constexpr std::uint64_t kGoalStream = 2;
inline constexpr std::uint64_t kFrictionStream = 3;
inline constexpr std::uint64_t kPlacedStreamBase = 1000;  // + the placed sphere's index

// What one draw decides. A direction is three standard normals (normalised).
enum class DrawQuantity : int {
  kFrictionX, kFrictionY, kFrictionZ,
  kGoalX, kGoalY, kGoalZ,
  kRadius,
  kCentreX, kCentreY, kCentreZ,
  kSpeed,
  kDirection,  // kDirection + 0..2: normals of the first direction (motion or orbit axis u)
  kSecondDirection = kDirection + 3,  // + 0..2: an orbit's second axis
  kSpeedFraction = kSecondDirection + 3,  // a random walk's initial speed, as a fraction of its cap
  kCount
};

struct DrawSite {
  std::uint64_t stream = 0;  // the seeded stream the prior draws it from
  int slot = 0;              // the sphere: placed index, or random sphere in placement order
  DrawQuantity quantity = DrawQuantity::kRadius;

  // One number per site, for maps keyed by site.
  std::uint64_t key() const {
    return mix64(stream * 0x9e3779b97f4a7c15ULL ^ (std::uint64_t(slot) << 8) ^
                 std::uint64_t(quantity));
  }
  std::string name() const;  // "random sphere 3: centre z", for reports
};

class Variates {
 public:
  virtual ~Variates() = default;
  virtual double uniform(const DrawSite& site) = 0;  // in [0, 1)
  // A standard normal: Box-Muller from two uniforms of the site (Rng::normal's numbers), the
  // cosine branch only.
  virtual double normal(const DrawSite& site);
};

// The scenario's own sampler: each site's stream seeded from the episode seed, draws in the
// order they are asked for (so make_layout gives the episodes `quadplan run` gives).
class SeededVariates final : public Variates {
 public:
  explicit SeededVariates(std::uint64_t episode_seed) : seed_(episode_seed) {}
  double uniform(const DrawSite& site) override;

 private:
  std::uint64_t seed_;
  std::vector<std::pair<std::uint64_t, Rng>> streams_;  // a few per layout: found by scanning
};

}  // namespace quadplan
