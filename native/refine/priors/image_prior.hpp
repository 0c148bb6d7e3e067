// A 2D image prior: a model that turns renders into better images, used as
// supervision by the refinement's iterative dataset update (paper, sec. 3.3).
//
// Priors are chosen by a spec string (see make_prior.hpp): "esrgan[:SIZE|:PATH]",
// "torchscript:PATH", "command:TEMPLATE" or "none". This header does not include
// libtorch, so code that only passes priors around stays cheap to compile.
#pragma once

#include <string>
#include <vector>

#include "core/image.hpp"

namespace arapgs {

class ImagePrior {
 public:
  virtual ~ImagePrior() = default;

  // What this prior is, for reports ("esrgan:slim (.../model.json)").
  virtual std::string describe() const = 0;

  // Output size / input size (1 for priors that keep the size, 2 for ESRGAN x2).
  // Refinement renders at 1/scale of the supervision resolution.
  virtual int scale() const = 0;

  // Enhances each image: h x w x 3 RGB in [0, 1] -> (scale*h) x (scale*w) x 3 in [0, 1].
  // Throws InputError naming the prior when the model fails or returns an image
  // of the wrong size or with non-finite values.
  virtual std::vector<Image> enhance(const std::vector<Image>& images) const = 0;
};

// Checks an enhanced image against the size the prior promised; throws InputError
// naming `prior` (wrong size, channel count, or non-finite values).
void check_enhanced(const Image& in, const Image& out, int scale, const std::string& prior);

}  // namespace arapgs
