// A TorchScript module as image prior (an exported Real-ESRGAN, StableSR, ...).
//
// Contract: forward(x) with x (1, 3, h, w) float32 RGB in [0, 1] returns a
// (1, 3, s*h, s*w) tensor (values clamped to [0, 1]) for one integer s >= 1 that
// does not depend on the input size; s is found at load time by running the
// module on a 16 x 16 image. libtorch stays behind a pimpl.
#pragma once

#include <memory>
#include <string>

#include "refine/priors/image_prior.hpp"

namespace arapgs {

class TorchScriptPrior : public ImagePrior {
 public:
  // Throws InputError naming the file when it cannot be loaded as TorchScript,
  // or when the probe run fails or breaks the contract above.
  explicit TorchScriptPrior(const std::string& path);
  ~TorchScriptPrior() override;

  std::string describe() const override { return "torchscript:" + path_; }
  int scale() const override { return scale_; }
  std::vector<Image> enhance(const std::vector<Image>& images) const override;

 private:
  struct Module;
  std::unique_ptr<Module> module_;
  std::string path_;
  int scale_ = 1;
};

}  // namespace arapgs
