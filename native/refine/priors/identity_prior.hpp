// The "none" prior: no enhancement, each render is its own I_sr (the paper's ablation).
#pragma once

#include <string>
#include <vector>

#include "refine/priors/image_prior.hpp"

namespace arapgs {

// Returns copies of its inputs.
class IdentityPrior : public ImagePrior {
 public:
  std::string describe() const override { return "none"; }
  int scale() const override { return 1; }
  std::vector<Image> enhance(const std::vector<Image>& images) const override { return images; }
};

}  // namespace arapgs
