// Binning of projected splats into 16x16 tiles, each tile's list sorted front to back by camera z.
//
// Every (splat, tile) pair is an entry. A splat's entries are numbered k = 0.. in row-major order of
// its tile rectangle; entry_position maps them to where they sit in the sorted tile lists, so the
// backward pass can sum a splat's per-tile gradients in a fixed order (deterministic for any
// thread count).
#pragma once

#include <cstdint>

#include "core/array.hpp"
#include "render/projected_splat.hpp"
#include "render/projection.hpp"

namespace arapgs {

struct TileBins {
  int64_t rows = 0;               // render rows binned
  uint64_t entries = 0;           // splat-tile pairs
  Array<uint64_t> entry_offset;   // (rows + 1,) row r's entries are entry_offset[r] .. entry_offset[r + 1]
  Array<uint32_t> tile_start;     // (tiles + 1,) tile t's list is tile_splats[tile_start[t] .. tile_start[t + 1]]
  Array<uint32_t> tile_cursor;    // (tiles,) scratch
  Array<uint64_t> keys;           // (entries,) scratch: float depth bits << 32 | render row
  Array<uint32_t> tile_splats;    // (entries,) render rows, front to back within each tile
  Array<uint32_t> entry_position; // (entries,) position in tile_splats of entry entry_offset[r] + k

  // Tile t (render-local, row-major over grid.columns()) as tile_splats positions.
  uint32_t begin(int t) const { return tile_start[t]; }
  uint32_t end(int t) const { return tile_start[t + 1]; }
};

// Builds the tile lists of the `rows` projected splats (tiles_touched[r] == 0: culled). Ties in depth are
// broken by render row, so the order equals a global stable sort by (float depth, row).
void bin_splats(const ProjectedSplat* splats, const uint32_t* tiles_touched, int64_t rows, const TileGrid& grid,
                int threads, TileBins& bins);

// Render-local index of tile (tx, ty) of the image grid.
inline int local_tile(const TileGrid& grid, int tx, int ty) { return (ty - grid.ty0) * grid.columns() + (tx - grid.tx0); }

}  // namespace arapgs
