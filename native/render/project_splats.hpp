// Forward preprocessing: every Gaussian of the render set to a ProjectedSplat and a tile count.
#pragma once

#include <cstdint>
#include <vector>

#include "render/projected_splat.hpp"
#include "render/projection.hpp"

namespace arapgs {

// The render set: the concatenation of the sources; row r of source s is render row offsets[s] + r.
struct RenderSet {
  std::vector<SplatSource> sources;
  std::vector<int64_t> offsets;  // (sources + 1,)
  int64_t size() const { return offsets.empty() ? 0 : offsets.back(); }
};

RenderSet make_render_set(const SplatSource* sources, int count);

// For every render row: `splats[row]` and `tiles_touched[row]` (the number of render tiles it is binned
// into; 0 when culled, in which case splats[row] is not written). `sh_degree_cap` limits the SH bands.
// Both outputs hold set.size() entries. Runs on `threads` OpenMP threads.
void project_splats(const RenderSet& set, const ProjectionCamera& cam, const TileGrid& grid, int sh_degree_cap,
                    int threads, ProjectedSplat* splats, uint32_t* tiles_touched);

// The standard 3DGS extent: ceil(3 sqrt(lambda_max)) of the dilated 2D covariance, with graphdeco's
// max(0.1, .) under the square root.
int splat_radius(const Eigen::Matrix2d& cov2d, double det);

}  // namespace arapgs
