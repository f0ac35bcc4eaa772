#include "world/random.hpp"

#include <gtest/gtest.h>

#include <set>

namespace quadplan {
namespace {

TEST(Rng, SameSeedSameStream) {
  Rng a(42, 7), b(42, 7);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next(), b.next());
}

TEST(Rng, StreamsDiffer) {
  Rng a(42, 1), b(42, 2);
  int equal = 0;
  for (int i = 0; i < 100; ++i) equal += a.next() == b.next();
  EXPECT_EQ(equal, 0);
}

TEST(Rng, UniformInUnitIntervalWithRightMean) {
  Rng rng(3);
  double sum = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / 100000, 0.5, 0.01);
}

TEST(Rng, NormalHasUnitVariance) {
  Rng rng(5);
  double sum = 0.0, sq = 0.0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    sum += x;
    sq += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.02);
  EXPECT_NEAR(sq / n, 1.0, 0.02);
}

// How many (seed, index) pairs of a 64 x 256 grid share their episode seed with another.
template <class F>
int seed_collisions(F seed_of) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t seed = 0; seed < 64; ++seed) {
    for (std::uint64_t index = 0; index < 256; ++index) seen.insert(seed_of(seed, index));
  }
  return 64 * 256 - static_cast<int>(seen.size());
}

// Every episode of every scenario seed nearby gets its own episode seed: a shared one would make
// two episodes of a run, or of two seeds' runs, the same episode. A seed that ignored its index
// or its scenario seed, or mixed them symmetrically (seed + index, seed ^ index: seed 1 index 2
// is seed 2 index 1), collides thousands of times on this grid, as the check below shows.
TEST(EpisodeSeed, DistinctPerIndexAndSeed) {
  EXPECT_EQ(seed_collisions(episode_seed), 0);
  EXPECT_GT(seed_collisions([](std::uint64_t s, std::uint64_t i) { return mix64(s + i); }), 1000);
  EXPECT_GT(seed_collisions([](std::uint64_t s, std::uint64_t i) { return mix64(s ^ i); }), 1000);
  static_assert(episode_seed(9, 4) != episode_seed(4, 9), "seed and index mixed symmetrically");
}

}  // namespace
}  // namespace quadplan
