// Choosing an image prior by name.
//
//   esrgan                 = esrgan:slim
//   esrgan:slim|medium|thick   UpscalerJS ESRGAN x2 from the model cache
//                          (<model_cache>/esrgan-<size>/models/x2/model.json)
//   esrgan:PATH            a layers-model model.json of the same family
//   torchscript:PATH       a TorchScript module image -> image (torchscript_prior.hpp)
//   command:TEMPLATE       an external program enhancing a folder (command_prior.hpp)
//   none                   no enhancement: the current render is its own I_sr
#pragma once

#include <memory>
#include <string>

#include "refine/image_prior.hpp"

namespace arapgs {

struct PriorOptions {
  std::string model_cache;  // folder the set-up fetched the models into
  int command_scale = 1;    // command priors: output size / input size
};

// Throws InputError naming the spec for an unknown kind, a missing model (saying
// how to fetch it), or a model that cannot be loaded or run.
std::unique_ptr<ImagePrior> make_prior(const std::string& spec, const PriorOptions& options);

// No enhancement: returns copies of its inputs (the paper's ablation).
class IdentityPrior : public ImagePrior {
 public:
  std::string describe() const override { return "none"; }
  int scale() const override { return 1; }
  std::vector<Image> enhance(const std::vector<Image>& images) const override { return images; }
};

}  // namespace arapgs
