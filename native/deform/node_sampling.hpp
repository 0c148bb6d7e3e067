// Choosing the representative subset Q of Gaussians that carries the ARAP graph.
#pragma once

#include <cstdint>
#include <vector>

namespace arapgs {

// A small, fast, portable random generator (SplitMix64), so a seed gives the
// same subset on every platform and standard library.
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, bound), without modulo bias (Lemire's method).
  uint64_t below(uint64_t bound);

 private:
  uint64_t state_;
};

// `count` distinct entries of `candidates`, uniformly at random from `seed`
// (all of them when count >= candidates.size()), in ascending order.
std::vector<int64_t> sample_nodes(const std::vector<int64_t>& candidates, int64_t count, uint64_t seed);

}  // namespace arapgs
