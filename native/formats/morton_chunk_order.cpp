#include "formats/morton_chunk_order.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace arapgs {

namespace {

constexpr size_t kRefineAbove = 256;  // a run of equal codes longer than a chunk is sorted again

// Spreads the low 10 bits of x so that two zero bits separate each (F. Giesen's Part1By2).
uint32_t part_1_by_2(uint32_t x) {
  x &= 0x000003ff;
  x = (x ^ (x << 16)) & 0xff0000ff;
  x = (x ^ (x << 8)) & 0x0300f00f;
  x = (x ^ (x << 4)) & 0x030c30c3;
  x = (x ^ (x << 2)) & 0x09249249;
  return x;
}

struct Box {
  double lo[3], scale[3];
};

// The points' box as 1024 cells per axis; false when it is not finite or a single point.
bool cell_box(const float* points, const int64_t* idx, size_t n, Box& box) {
  double hi[3];
  for (int a = 0; a < 3; ++a) box.lo[a] = std::numeric_limits<double>::infinity(), hi[a] = -box.lo[a];
  for (size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      const double v = points[3 * idx[i] + a];
      if (v < box.lo[a]) box.lo[a] = v;
      if (v > hi[a]) hi[a] = v;
    }
  double len[3];
  for (int a = 0; a < 3; ++a) {
    len[a] = hi[a] - box.lo[a];
    if (!std::isfinite(len[a])) return false;
  }
  if (len[0] == 0 && len[1] == 0 && len[2] == 0) return false;
  for (int a = 0; a < 3; ++a) box.scale[a] = len[a] == 0 ? 0.0 : 1024.0 / len[a];
  return true;
}

uint32_t morton_code(const float* p, const Box& box) {
  uint32_t cell[3];
  for (int a = 0; a < 3; ++a)
    cell[a] = static_cast<uint32_t>(std::min(1023.0, (double(p[a]) - box.lo[a]) * box.scale[a]));
  return (part_1_by_2(cell[2]) << 2) + (part_1_by_2(cell[1]) << 1) + part_1_by_2(cell[0]);
}

void sort_span(const float* points, int64_t* idx, size_t n) {
  Box box;
  if (n == 0 || !cell_box(points, idx, n, box)) return;
  // (code, position) keys are unique, so a plain sort is the reference's stable sort by code.
  constexpr int kPositionBits = 34;
  std::vector<uint64_t> keys(n);
  for (size_t i = 0; i < n; ++i)
    keys[i] = uint64_t(morton_code(points + 3 * idx[i], box)) << kPositionBits | i;
  std::sort(keys.begin(), keys.end());
  const std::vector<int64_t> before(idx, idx + n);
  const uint64_t position_mask = (uint64_t(1) << kPositionBits) - 1;
  for (size_t i = 0; i < n; ++i) idx[i] = before[keys[i] & position_mask];
  for (size_t start = 0, end = 1; start < n; start = end) {
    while (end < n && (keys[end] >> kPositionBits) == (keys[start] >> kPositionBits)) ++end;
    if (end - start > kRefineAbove) sort_span(points, idx + start, end - start);
  }
}

}  // namespace

std::vector<int64_t> compressed_ply_morton_order(const float* points, int64_t n) {
  std::vector<int64_t> order(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) order[i] = i;
  sort_span(points, order.data(), order.size());
  return order;
}

}  // namespace arapgs
