// The mask M of one view (paper, sec. 3.3): the pixels the moved Gaussians cover, where they are
// now (deformed scene) or where they were (original scene), dilated; and the tile-aligned rect
// the refinement renders for that view.
//
// Both the old and the new footprint belong to M: where the object was, the original render
// (I_gt) shows it, and supervising the edited scene there with I_gt would paint it back in.
#pragma once

#include <cstdint>
#include <vector>

#include "camera/camera.hpp"
#include "core/array.hpp"
#include "core/gaussian_scene.hpp"
#include "render/render_options.hpp"
#include "render/render_workspace.hpp"

namespace arapgs {

// A binary image, row-major: value(x, y) = data[y * width + x] (0 or 1).
struct Mask {
  int width = 0, height = 0;
  Array<uint8_t> data;
  int64_t count() const;  // pixels set
};

// Pixels where the Gaussians `rows` of `scene`, rendered alone, reach alpha > alpha_min.
Mask footprint_mask(const GaussianScene& scene, const std::vector<int64_t>& rows, const Camera& camera,
                    float alpha_min, int threads, RenderWorkspace& ws);

// a |= b (same size).
void mask_union(Mask& a, const Mask& b);

// Square dilation by `radius` pixels (a pixel is set when any pixel within Chebyshev distance
// `radius` is), in two separable passes.
void dilate_mask(Mask& mask, int radius);

// The bounding box of the set pixels grown by `margin` and widened to whole raster tiles, clipped
// to the image; an empty rect (width 0) when no pixel is set.
PixelRect mask_rect(const Mask& mask, int margin);

}  // namespace arapgs
