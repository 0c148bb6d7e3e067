// Node sampling and Morton ordering: properties not visible from Python.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <set>

#include "deform/node_sampling.hpp"
#include "spatial/morton.hpp"

namespace {

TEST(SplitMix64, BelowIsUniformAndInRange) {
  arapgs::SplitMix64 rng(42);
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 70000; ++i) {
    const uint64_t v = rng.below(7);
    ASSERT_LT(v, 7u);
    ++counts[v];
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);  // ~4 sigma
}

TEST(SampleNodes, DistinctSortedDeterministicAndAllWhenFewer) {
  std::vector<int64_t> candidates(1000);
  std::iota(candidates.begin(), candidates.end(), 5);
  const auto a = arapgs::sample_nodes(candidates, 100, 7);
  const auto b = arapgs::sample_nodes(candidates, 100, 7);
  const auto c = arapgs::sample_nodes(candidates, 100, 8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(a.size(), 100u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::set<int64_t>(a.begin(), a.end()).size(), 100u);
  for (int64_t v : a) EXPECT_TRUE(v >= 5 && v < 1005);
  EXPECT_EQ(arapgs::sample_nodes(candidates, 5000, 1), candidates);
}

TEST(MortonOrder, IsAPermutationThatKeepsNeighboursClose) {
  std::vector<float> pts;
  for (int x = 0; x < 16; ++x)
    for (int y = 0; y < 16; ++y)
      for (int z = 0; z < 16; ++z) {
        pts.push_back(float(x));
        pts.push_back(float(y));
        pts.push_back(float(z));
      }
  const int64_t n = int64_t(pts.size() / 3);
  const auto order = arapgs::morton_order(pts.data(), n);
  std::vector<int64_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int64_t i = 0; i < n; ++i) ASSERT_EQ(sorted[i], i);
  // On a Z-order curve the first 8 points form a 2x2x2 cube.
  for (int k = 0; k < 8; ++k)
    for (int a = 0; a < 3; ++a) EXPECT_LE(pts[3 * order[k] + a], 1.0f);
}

}  // namespace
