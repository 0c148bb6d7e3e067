#include "deform/node_sampling.hpp"

#include <algorithm>

namespace arapgs {

uint64_t SplitMix64::below(uint64_t bound) {
  unsigned __int128 m = static_cast<unsigned __int128>(next()) * bound;
  uint64_t low = static_cast<uint64_t>(m);
  if (low < bound) {
    const uint64_t threshold = -bound % bound;
    while (low < threshold) {
      m = static_cast<unsigned __int128>(next()) * bound;
      low = static_cast<uint64_t>(m);
    }
  }
  return static_cast<uint64_t>(m >> 64);
}

std::vector<int64_t> sample_nodes(const std::vector<int64_t>& candidates, int64_t count, uint64_t seed) {
  std::vector<int64_t> pool = candidates;
  const size_t n = pool.size();
  const size_t take = count <= 0 ? 0 : std::min<size_t>(n, static_cast<size_t>(count));
  if (take < n) {
    // Partial Fisher-Yates: the first `take` entries become a uniform sample.
    SplitMix64 rng(seed);
    for (size_t i = 0; i < take; ++i) {
      const size_t j = i + static_cast<size_t>(rng.below(n - i));
      std::swap(pool[i], pool[j]);
    }
    pool.resize(take);
  }
  std::sort(pool.begin(), pool.end());
  return pool;
}

}  // namespace arapgs
