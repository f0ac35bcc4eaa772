#include "world/variates.hpp"

#include <cmath>
#include <numbers>

namespace quadplan {

std::string DrawSite::name() const {
  static constexpr const char* kNames[] = {
      "friction x", "friction y", "friction z", "goal x", "goal y", "goal z", "radius",
      "centre x", "centre y", "centre z", "speed"};
  const int q = static_cast<int>(quantity);
  std::string what;
  if (q < static_cast<int>(std::size(kNames))) {
    what = kNames[q];
  } else if (quantity == DrawQuantity::kSpeedFraction) {
    what = "initial speed fraction";
  } else {
    const bool second = q >= static_cast<int>(DrawQuantity::kSecondDirection);
    const int part = q - static_cast<int>(second ? DrawQuantity::kSecondDirection
                                                 : DrawQuantity::kDirection);
    what = std::string(second ? "second direction" : "direction") + " " + "xyz"[part];
  }
  if (stream == kLayoutStream) return "random sphere " + std::to_string(slot) + ": " + what;
  if (stream >= kPlacedStreamBase) return "placed sphere " + std::to_string(slot) + ": " + what;
  return what;
}

double Variates::normal(const DrawSite& site) {
  const double u1 = 1.0 - uniform(site);
  const double u2 = uniform(site);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

double SeededVariates::uniform(const DrawSite& site) {
  for (auto& [stream, rng] : streams_) {
    if (stream == site.stream) return rng.uniform();
  }
  streams_.emplace_back(site.stream, Rng(seed_, site.stream));
  return streams_.back().second.uniform();
}

}  // namespace quadplan
