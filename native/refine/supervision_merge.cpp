#include "refine/supervision_merge.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace arapgs {

void merge_supervision(Image& supervision, const Image& gt, const Mask& mask, const Image& sr, int sr_x0, int sr_y0,
                       const PixelRect& rect) {
  if (rect.x0 < sr_x0 || rect.y0 < sr_y0 || rect.x1 > sr_x0 + sr.width || rect.y1 > sr_y0 + sr.height)
    throw std::logic_error("merge_supervision: the enhanced image does not cover the rect");
  for (int y = rect.y0; y < rect.y1; ++y)
    for (int x = rect.x0; x < rect.x1; ++x) {
      const bool in_mask = mask.data[size_t(y) * mask.width + x];
      for (int c = 0; c < 3; ++c)
        supervision.at(x, y, c) = in_mask ? sr.at(x - sr_x0, y - sr_y0, c) : gt.at(x, y, c);
    }
}

void MaskedSquaredError::add(const Image& render, const Image& supervision, const Mask& mask) {
  const size_t pixels = size_t(mask.width) * mask.height;
  for (size_t p = 0; p < pixels; ++p) {
    double e = 0;
    for (int c = 0; c < 3; ++c) {
      const double d = double(render.data[3 * p + c]) - supervision.data[3 * p + c];
      e += d * d;
    }
    if (mask.data[p]) {
      masked_sum += e, masked_values += 3;
    } else {
      unmasked_sum += e, unmasked_values += 3;
    }
  }
}

namespace {
double psnr(double sum, int64_t values) {
  if (values == 0) return std::numeric_limits<double>::quiet_NaN();
  if (sum == 0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(double(values) / sum);
}
}  // namespace

double MaskedSquaredError::psnr_masked() const { return psnr(masked_sum, masked_values); }
double MaskedSquaredError::psnr_unmasked() const { return psnr(unmasked_sum, unmasked_values); }

}  // namespace arapgs
