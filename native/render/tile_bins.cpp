#include "render/tile_bins.hpp"

#include <algorithm>
#include <cstring>

#include "core/errors.hpp"

namespace arapgs {

namespace {

void count_entries(const uint32_t* tiles_touched, int64_t rows, TileBins& bins) {
  bins.entry_offset.resize(size_t(rows) + 1);
  uint64_t total = 0;
  for (int64_t r = 0; r < rows; ++r) {
    bins.entry_offset[r] = total;
    total += tiles_touched[r];
  }
  bins.entry_offset[rows] = total;
  if (total >= (uint64_t(1) << 32))
    throw InputError("render: " + std::to_string(total) +
                     " splat-tile pairs exceed the 2^32 limit; render a smaller rect or fewer Gaussians");
  bins.entries = total;
}

template <class Visit>
void for_each_tile(const ProjectedSplat& s, const TileGrid& grid, Visit&& visit) {
  int k = 0;
  for (int ty = s.tile_y0; ty < s.tile_y1; ++ty)
    for (int tx = s.tile_x0; tx < s.tile_x1; ++tx) visit(local_tile(grid, tx, ty), k++);
}

void count_per_tile(const ProjectedSplat* splats, const uint32_t* touched, int64_t rows, const TileGrid& grid,
                    int threads, TileBins& bins) {
  const int tiles = grid.count();
  bins.tile_cursor.resize(tiles);
  std::fill(bins.tile_cursor.begin(), bins.tile_cursor.end(), 0u);
  uint32_t* counts = bins.tile_cursor.data();
#pragma omp parallel for num_threads(threads) schedule(dynamic, 4096)
  for (int64_t r = 0; r < rows; ++r) {
    if (!touched[r]) continue;
    for_each_tile(splats[r], grid, [counts](int t, int) {
#pragma omp atomic
      counts[t] += 1;
    });
  }
  bins.tile_start.resize(size_t(tiles) + 1);
  uint32_t start = 0;
  for (int t = 0; t < tiles; ++t) {
    bins.tile_start[t] = start;
    start += counts[t];
    counts[t] = bins.tile_start[t];  // becomes the fill cursor
  }
  bins.tile_start[tiles] = start;
}

uint64_t depth_key(float depth, int64_t row) {
  uint32_t bits;
  std::memcpy(&bits, &depth, sizeof bits);  // depth > 0: the bit pattern orders like the value
  return (uint64_t(bits) << 32) | uint64_t(row);
}

void fill_keys(const ProjectedSplat* splats, const uint32_t* touched, int64_t rows, const TileGrid& grid,
               int threads, TileBins& bins) {
  bins.keys.resize(bins.entries);
  uint32_t* cursor = bins.tile_cursor.data();
  uint64_t* keys = bins.keys.data();
#pragma omp parallel for num_threads(threads) schedule(dynamic, 4096)
  for (int64_t r = 0; r < rows; ++r) {
    if (!touched[r]) continue;
    const uint64_t key = depth_key(splats[r].depth, r);
    for_each_tile(splats[r], grid, [cursor, keys, key](int t, int) {
      uint32_t pos;
#pragma omp atomic capture
      pos = cursor[t]++;
      keys[pos] = key;
    });
  }
}

// Sorts each tile's keys, then writes the sorted rows and the entry -> position map.
void sort_tiles(const ProjectedSplat* splats, const TileGrid& grid, int threads, TileBins& bins) {
  bins.tile_splats.resize(bins.entries);
  bins.entry_position.resize(bins.entries);
  const int tiles = grid.count();
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (int t = 0; t < tiles; ++t) {
    const uint32_t b = bins.begin(t), e = bins.end(t);
    std::sort(bins.keys.begin() + b, bins.keys.begin() + e);
    const int tx = grid.tx0 + t % grid.columns(), ty = grid.ty0 + t / grid.columns();
    for (uint32_t p = b; p < e; ++p) {
      const uint32_t r = uint32_t(bins.keys[p]);
      bins.tile_splats[p] = r;
      const ProjectedSplat& s = splats[r];
      const int k = (ty - s.tile_y0) * (s.tile_x1 - s.tile_x0) + (tx - s.tile_x0);
      bins.entry_position[bins.entry_offset[r] + k] = p;
    }
  }
}

}  // namespace

void bin_splats(const ProjectedSplat* splats, const uint32_t* tiles_touched, int64_t rows, const TileGrid& grid,
                int threads, TileBins& bins) {
  bins.rows = rows;
  count_entries(tiles_touched, rows, bins);
  count_per_tile(splats, tiles_touched, rows, grid, threads, bins);
  fill_keys(splats, tiles_touched, rows, grid, threads, bins);
  sort_tiles(splats, grid, threads, bins);
}

}  // namespace arapgs
