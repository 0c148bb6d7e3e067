// The codebooks SOG quantises through: a 256-entry 1-D codebook (scales, DC colour,
// the SH palette's values) and the SH palette itself (k-means over f_rest vectors).
// Both are deterministic: the same input gives the same output on any thread count.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "formats/sog_layout.hpp"

namespace arapgs {

// 256 values, ascending; a value is stored as the index of its nearest entry.
using Codebook1D = std::array<float, sog::kCodebookSize>;

// A 1-D k-means over `n` finite values on a 2^16-bin histogram of them (one pass
// over the data): the least-squares optimum over 2048 merged runs of bins (dynamic
// programming), refined by Lloyd's algorithm over the bins. Fewer distinct values than entries: each
// keeps its own entry (the last repeated).
Codebook1D fit_codebook_1d(const float* values, int64_t n);

// The index of the entry nearest `v` (the lower one on an exact tie).
uint8_t nearest_entry(const Codebook1D& codebook, float v);

// Labels for `n` values at once (in parallel).
void label_values(const Codebook1D& codebook, const float* values, int64_t n, uint8_t* labels);

struct ShPalette {
  int64_t entries = 0;           // rows of `centroids`
  int dims = 0;                  // 3 * SH coefficients per channel, channel-major like f_rest
  std::vector<float> centroids;  // entries * dims
  std::vector<uint32_t> labels;  // per vector, < entries
};

// k-means (Lloyd) with `k` centroids over `n` vectors of `dims` floats: seeds are
// k distinct vectors drawn with a fixed seed; each step assigns every vector to
// its exact nearest centroid (a kd-tree over the centroids, searched from the
// distance to the vector's previous centroid) and moves every centroid to its
// members' mean (an emptied centroid is reseeded at a drawn vector). Stops after
// `iterations` steps or when no label changes. With n <= k every vector is its
// own entry. `seconds` (if given) receives the time spent.
ShPalette fit_sh_palette(const float* vectors, int64_t n, int dims, int k, int iterations, double* seconds = nullptr);

}  // namespace arapgs
