// The order in which the compressed PLY writer puts splats before cutting them
// into chunks of 256: splat-transform's Morton (Z-order) sort
// (data-table/morton-order.ts), reproduced exactly so that this engine's chunks
// are the reference's chunks. Spatially close splats share a chunk, which keeps
// the chunk boxes small and the quantisation fine.
#pragma once

#include <cstdint>
#include <vector>

namespace arapgs {

// Indices of the `n` points (x, y, z rows) in Morton order: 10 bits per axis over
// the points' bounding box, ties kept in index order, and any run of more than 256
// points sharing a code sorted again inside its own box. Points whose box is not
// finite, or a single point repeated, keep their order.
std::vector<int64_t> compressed_ply_morton_order(const float* points, int64_t n);

}  // namespace arapgs
