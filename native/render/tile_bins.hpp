// Binning of projected splats into 16x16 tiles, each tile's list front to back by camera z.
//
// The visible splats are sorted once by (float depth, render row) (a stable radix sort); a counting
// sort by tile that keeps that order then gives every tile its list already sorted. The lists depend
// on nothing but the input (not on the thread count).
//
// Every (splat, tile) pair is an entry. Row r's entries are numbered entry_offset[r] + k, k = 0.. in
// row-major order of its tile rectangle (entry_slot): the backward pass stores each pair's gradient
// there, so a splat's gradients lie together and are summed in a fixed order.
#pragma once

#include <cstdint>

#include "core/array.hpp"
#include "render/projected_splat.hpp"
#include "render/projection.hpp"

namespace arapgs {

struct TileBins {
  int64_t rows = 0;               // render rows binned
  int64_t visible = 0;            // rows with at least one entry
  uint64_t entries = 0;           // splat-tile pairs
  Array<uint64_t> entry_offset;   // (rows + 1,) row r's entries are entry_offset[r] .. entry_offset[r + 1]
  Array<uint32_t> tile_start;     // (tiles + 1,) tile t's list is tile_splats[tile_start[t] .. tile_start[t + 1]]
  Array<uint32_t> tile_splats;    // (entries,) render rows, front to back within each tile
  Array<uint32_t> depth_order;    // (visible,) visible rows sorted by (depth, row)
  Array<uint32_t> depth_rank;     // (rows,) position of a visible row in depth_order (tile lists follow it)

  // Scratch: the visible splats' depth keys and tile rectangles, sorted along with depth_order so
  // that the counting passes read them in order instead of gathering 64-byte records.
  Array<uint32_t> sort_keys, sort_keys_swap, sort_rows_swap;
  Array<uint64_t> sort_rects, sort_rects_swap;  // tile_x0, tile_y0, tile_x1, tile_y1 as 4 x int16
  Array<uint32_t> chunk_cursor;   // (chunks * tiles,)

  // Tile t (render-local, row-major over grid.columns()) as tile_splats positions.
  uint32_t begin(int t) const { return tile_start[t]; }
  uint32_t end(int t) const { return tile_start[t + 1]; }
};

// Builds the tile lists of the `rows` projected splats (tiles_touched[r] == 0: culled). The order within
// every tile equals a global stable sort by (float depth, render row).
// Also sets each binned splat's first_entry.
void bin_splats(ProjectedSplat* splats, const uint32_t* tiles_touched, int64_t rows, const TileGrid& grid,
                int threads, TileBins& bins);

// The entry number of splat `s` in image tile (tx, ty).
inline uint32_t entry_slot(const ProjectedSplat& s, int tx, int ty) {
  return s.first_entry + uint32_t((ty - s.tile_y0) * (s.tile_x1 - s.tile_x0) + (tx - s.tile_x0));
}

// Render-local index of tile (tx, ty) of the image grid.
inline int local_tile(const TileGrid& grid, int tx, int ty) { return (ty - grid.ty0) * grid.columns() + (tx - grid.tx0); }

}  // namespace arapgs
