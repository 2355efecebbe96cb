#include "stwp/core/random.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace stwp {
namespace {

// SplitMix64 (Steele, Lea, Flood 2014) seeded with 0 produces 0xe220a8397b1dcdaf and then
// 0x6e789e6aa1b965f4; Mix64(x) is one step of it from state x.
TEST(RandomTest, Mix64IsTheSplitMix64Step) {
  EXPECT_EQ(Mix64(0), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(Mix64(0x9e3779b97f4a7c15ULL), 0x6e789e6aa1b965f4ULL);
}

TEST(RandomTest, DeriveSeedIsDeterministic) {
  for (std::uint64_t seed : {0ULL, 1ULL, 42ULL, 0xffffffffffffffffULL}) {
    for (std::uint64_t ep = 0; ep < 5; ++ep) {
      EXPECT_EQ(DeriveSeed(seed, ep, "scenario"), DeriveSeed(seed, ep, "scenario"));
      // A component name held in a different string object gives the same seed.
      const std::string name = std::string("sce") + "nario";
      EXPECT_EQ(DeriveSeed(seed, ep, name), DeriveSeed(seed, ep, "scenario"));
    }
  }
  // Calls in a different order do not change the results.
  const std::uint64_t a = DeriveSeed(7, 3, "frontend");
  DeriveSeed(7, 4, "backend");
  DeriveSeed(9, 3, "frontend");
  EXPECT_EQ(DeriveSeed(7, 3, "frontend"), a);
}

TEST(RandomTest, DeriveSeedDiffersAcrossSeedsEpisodesAndComponents) {
  const std::vector<std::string> components = {"scenario", "simulator", "frontend", "backend",
                                               "local",    "global",    "crowd",    "",
                                               "a",        "b",         "ab",       "ba"};
  std::set<std::uint64_t> seen;
  std::size_t count = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    for (std::uint64_t ep = 0; ep < 50; ++ep) {
      for (const std::string& c : components) {
        seen.insert(DeriveSeed(seed, ep, c));
        ++count;
      }
    }
  }
  EXPECT_EQ(seen.size(), count) << "collisions among derived seeds";
  // Swapping seed and episode is not a symmetry.
  EXPECT_NE(DeriveSeed(1, 2, "x"), DeriveSeed(2, 1, "x"));
}

TEST(RandomTest, GeneratorsAreReproducibleAndIndependent) {
  auto a = MakeRng(5, 0, "crowd");
  auto b = MakeRng(5, 0, "crowd");
  auto c = MakeRng(5, 1, "crowd");
  auto d = MakeRng(5, 0, "sensor");
  int same_c = 0, same_d = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t x = a();
    EXPECT_EQ(x, b());
    same_c += x == c();
    same_d += x == d();
  }
  EXPECT_EQ(same_c, 0);
  EXPECT_EQ(same_d, 0);
}

TEST(RandomTest, UniformRealAndIndexStayInRangeAndCoverIt) {
  auto rng = MakeRng(11, 0, "uniform");
  double sum = 0.0, lo_seen = 1e9, hi_seen = -1e9;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double x = UniformReal(rng, -2.0, 3.0);
    ASSERT_GE(x, -2.0);
    ASSERT_LT(x, 3.0);
    sum += x;
    lo_seen = std::min(lo_seen, x);
    hi_seen = std::max(hi_seen, x);
  }
  EXPECT_NEAR(sum / n, 0.5, 0.05);  // mean of U(-2, 3); sd of the mean ~0.01
  EXPECT_LT(lo_seen, -1.99);
  EXPECT_GT(hi_seen, 2.99);
  std::vector<int> hist(7, 0);
  for (int i = 0; i < 7000; ++i) {
    const std::uint64_t k = UniformIndex(rng, 7);
    ASSERT_LT(k, 7u);
    ++hist[k];
  }
  for (int h : hist) EXPECT_GT(h, 800);  // expected 1000 each
}

}  // namespace
}  // namespace stwp
