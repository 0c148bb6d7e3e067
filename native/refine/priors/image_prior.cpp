// Checks shared by every image prior.
#include "refine/priors/image_prior.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace arapgs {

void check_enhanced(const Image& in, const Image& out, int scale, const std::string& prior) {
  const int want_w = in.width * scale, want_h = in.height * scale;
  if (out.width != want_w || out.height != want_h || out.channels != 3)
    throw InputError(prior + ": returned a " + std::to_string(out.width) + "x" + std::to_string(out.height) + "x" +
                     std::to_string(out.channels) + " image for a " + std::to_string(in.width) + "x" +
                     std::to_string(in.height) + " input; expected " + std::to_string(want_w) + "x" +
                     std::to_string(want_h) + "x3");
  for (float v : out.data)
    if (!std::isfinite(v)) throw InputError(prior + ": returned an image with NaN or infinite values");
}

}  // namespace arapgs
