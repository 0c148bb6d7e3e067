#include "render/tile_bins.hpp"

#include <algorithm>
#include <cstring>

#include "core/errors.hpp"

namespace arapgs {

namespace {

// entry_offset (prefix sums of tiles_touched), the visible rows in row order, and their depth keys.
void collect_visible(ProjectedSplat* splats, const uint32_t* tiles_touched, int64_t rows, TileBins& bins) {
  bins.entry_offset.resize(size_t(rows) + 1);
  bins.depth_order.resize(rows);
  bins.sort_keys.resize(rows);
  bins.sort_rects.resize(rows);
  uint64_t total = 0;
  int64_t visible = 0;
  for (int64_t r = 0; r < rows; ++r) {
    bins.entry_offset[r] = total;
    total += tiles_touched[r];
    if (!tiles_touched[r]) continue;
    splats[r].first_entry = uint32_t(total - tiles_touched[r]);  // checked below: total < 2^32
    uint32_t bits;
    std::memcpy(&bits, &splats[r].depth, sizeof bits);  // depth > 0: the bit pattern orders like the value
    bins.depth_order[visible] = uint32_t(r);
    bins.sort_keys[visible] = bits;
    std::memcpy(&bins.sort_rects[visible], &splats[r].tile_x0, sizeof(uint64_t));
    ++visible;
  }
  bins.entry_offset[rows] = total;
  if (total >= (uint64_t(1) << 32))
    throw InputError("render: " + std::to_string(total) +
                     " splat-tile pairs exceed the 2^32 limit; render a smaller rect or fewer Gaussians");
  bins.entries = total;
  bins.visible = visible;
}

// Stable LSD radix sort of depth_order by sort_keys (11 + 11 + 10 bits): ties keep row order.
void sort_by_depth(TileBins& bins) {
  const size_t n = size_t(bins.visible);
  bins.sort_keys_swap.resize(n);
  bins.sort_rows_swap.resize(n);
  bins.sort_rects_swap.resize(n);
  uint32_t *keys = bins.sort_keys.data(), *rows = bins.depth_order.data();
  uint32_t *keys2 = bins.sort_keys_swap.data(), *rows2 = bins.sort_rows_swap.data();
  uint64_t *rects = bins.sort_rects.data(), *rects2 = bins.sort_rects_swap.data();
  constexpr int kShift[3] = {0, 11, 22};
  for (int pass = 0; pass < 3; ++pass) {
    uint32_t count[2048] = {};
    const int shift = kShift[pass];
    for (size_t i = 0; i < n; ++i) ++count[(keys[i] >> shift) & 2047];
    uint32_t sum = 0;
    for (uint32_t& c : count) {
      const uint32_t here = c;
      c = sum;
      sum += here;
    }
    for (size_t i = 0; i < n; ++i) {
      const uint32_t pos = count[(keys[i] >> shift) & 2047]++;
      keys2[pos] = keys[i];
      rows2[pos] = rows[i];
      rects2[pos] = rects[i];
    }
    std::swap(keys, keys2);
    std::swap(rows, rows2);
    std::swap(rects, rects2);
  }
  // three passes: the results are in the swap buffers
  std::memcpy(bins.depth_order.data(), rows, n * sizeof(uint32_t));
  std::memcpy(bins.sort_rects.data(), rects, n * sizeof(uint64_t));
  bins.depth_rank.resize(bins.rows);
  for (size_t i = 0; i < n; ++i) bins.depth_rank[bins.depth_order[i]] = uint32_t(i);
}

// Calls visit(render-local tile) for the tiles of a packed rectangle (4 x int16: x0, y0, x1, y1).
template <class Visit>
void for_each_tile(uint64_t packed, const TileGrid& grid, Visit&& visit) {
  int16_t r[4];
  std::memcpy(r, &packed, sizeof r);
  for (int ty = r[1]; ty < r[3]; ++ty)
    for (int tx = r[0]; tx < r[2]; ++tx) visit(local_tile(grid, tx, ty));
}

// Splits depth_order into `chunks` contiguous pieces; piece c is [chunk_begin(c), chunk_begin(c + 1)).
int64_t chunk_begin(const TileBins& bins, int c, int chunks) { return bins.visible * c / chunks; }

// Counting sort by tile, keeping depth order: counts per (chunk, tile), then each chunk's write cursor.
void count_tiles(const TileGrid& grid, int chunks, int threads, TileBins& bins) {
  const int tiles = grid.count();
  bins.chunk_cursor.resize(size_t(chunks) * tiles);
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int c = 0; c < chunks; ++c) {
    uint32_t* count = bins.chunk_cursor.data() + size_t(c) * tiles;
    std::fill(count, count + tiles, 0u);
    for (int64_t i = chunk_begin(bins, c, chunks); i < chunk_begin(bins, c + 1, chunks); ++i)
      for_each_tile(bins.sort_rects[i], grid, [count](int t) { ++count[t]; });
  }
  bins.tile_start.resize(size_t(tiles) + 1);
  uint32_t start = 0;
  for (int t = 0; t < tiles; ++t) {
    bins.tile_start[t] = start;
    for (int c = 0; c < chunks; ++c) {
      uint32_t& n = bins.chunk_cursor[size_t(c) * tiles + t];
      const uint32_t here = n;
      n = start;  // becomes chunk c's write cursor in tile t
      start += here;
    }
  }
  bins.tile_start[tiles] = start;
}

void fill_tiles(const TileGrid& grid, int chunks, int threads, TileBins& bins) {
  const int tiles = grid.count();
  bins.tile_splats.resize(bins.entries);
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int c = 0; c < chunks; ++c) {
    uint32_t* cursor = bins.chunk_cursor.data() + size_t(c) * tiles;
    for (int64_t i = chunk_begin(bins, c, chunks); i < chunk_begin(bins, c + 1, chunks); ++i) {
      const uint32_t r = bins.depth_order[i];
      for_each_tile(bins.sort_rects[i], grid, [&](int t) { bins.tile_splats[cursor[t]++] = r; });
    }
  }
}

}  // namespace

void bin_splats(ProjectedSplat* splats, const uint32_t* tiles_touched, int64_t rows, const TileGrid& grid,
                int threads, TileBins& bins) {
  bins.rows = rows;
  collect_visible(splats, tiles_touched, rows, bins);
  sort_by_depth(bins);
  const int chunks = std::max(1, std::min<int>(threads, int(bins.visible / 4096) + 1));
  count_tiles(grid, chunks, threads, bins);
  fill_tiles(grid, chunks, threads, bins);
}

}  // namespace arapgs
