// Portable random numbers: the same seed gives the same stream with any compiler and standard
// library (std:: distributions are implementation-defined, so they are not used).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace quadplan {

// SplitMix64 finaliser: a good 64-bit mix, used to derive independent seeds.
constexpr std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The seed of episode `index` of a scenario with seed `seed`: episodes can run in any order.
constexpr std::uint64_t episode_seed(std::uint64_t seed, std::uint64_t index) {
  return mix64(mix64(seed) ^ mix64(index + 0x51ed27cd5a4f1b1dULL));
}

// xoshiro256** generator with a few distributions.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0, std::uint64_t stream = 0) : Rng(Key{key(seed, stream)}) {}

  // One 64-bit number that names the stream of (seed, stream): Rng::from_key(key(s, t)) gives
  // the same numbers as Rng(s, t), so a stream can be written down as one integer.
  static constexpr std::uint64_t key(std::uint64_t seed, std::uint64_t stream) {
    return mix64(seed) ^ mix64(stream * 0x2545f4914f6cdd1dULL + 1);
  }
  static Rng from_key(std::uint64_t key) { return Rng(Key{key}); }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int below(int n) { return static_cast<int>(uniform() * n); }  // [0, n)
  double normal() {  // Box-Muller, one value per call for simplicity
    const double u1 = 1.0 - uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  struct Key {
    std::uint64_t value;
  };
  explicit Rng(Key key) {
    std::uint64_t x = key.value;
    for (auto& word : s_) word = x = mix64(x);
  }

  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace quadplan
