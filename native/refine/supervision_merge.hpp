// The paper's mask-guided merge, I_merge = M . I_sr + (1 - M) . I_gt, and the masked / unmasked
// errors the refinement reports against the supervision.
#pragma once

#include <cstdint>

#include "core/image.hpp"
#include "refine/view_mask.hpp"
#include "render/render_options.hpp"

namespace arapgs {

// Writes I_merge into `supervision` over `rect` (every image full-size, h x w x 3, except `sr`):
// where mask is set the enhanced pixel, elsewhere the I_gt pixel. Pixel (x, y) of the image is
// pixel (x - sr_x0, y - sr_y0) of `sr`, which must cover `rect`.
void merge_supervision(Image& supervision, const Image& gt, const Mask& mask, const Image& sr, int sr_x0, int sr_y0,
                       const PixelRect& rect);

// Sums of squared differences inside and outside the mask, over the three channels.
struct MaskedSquaredError {
  double masked_sum = 0, unmasked_sum = 0;
  int64_t masked_values = 0, unmasked_values = 0;

  void add(const Image& render, const Image& supervision, const Mask& mask);
  // PSNR for values in [0, 1]: 10 log10(1 / MSE); +inf for a perfect match, NaN without pixels.
  double psnr_masked() const;
  double psnr_unmasked() const;
};

}  // namespace arapgs
