// The ESRGAN super-resolution prior: an UpscalerJS model (TensorFlow.js
// layers-model, e.g. @upscalerjs/esrgan-slim models/x2/model.json) run in libtorch
// with UpscalerJS's own pre- and post-processing. libtorch stays behind a pimpl.
#pragma once

#include <memory>
#include <string>

#include "refine/priors/image_prior.hpp"

namespace arapgs {

class EsrganPrior : public ImagePrior {
 public:
  // model_json: path of model.json (its weight shards beside it).
  // value_top: the top of the value range the network works in: 255 for
  //   UpscalerJS's "rdn" models (slim, medium), 1 for "rrdn" (thick); 0 infers
  //   it the way UpscalerJS's model definitions assign it: rrdn models are the
  //   ones with MultiplyBeta layers.
  // label: how describe() names it ("esrgan:slim").
  // Throws InputError naming the file when the model cannot be read or run.
  EsrganPrior(const std::string& model_json, float value_top, const std::string& label);
  ~EsrganPrior() override;

  std::string describe() const override;
  int scale() const override { return scale_; }
  float value_top() const { return value_top_; }
  std::vector<Image> enhance(const std::vector<Image>& images) const override;

  // UpscalerJS's pipeline on h x w x 3 pixels in 0..255: scale the input into
  // the model's range, predict, then (unless `raw`) clip to the range and map
  // back to 0..255. With `raw` returns the prediction in the model's own range.
  Image upscale_255(const Image& pixels, bool raw) const;

 private:
  struct Network;
  std::unique_ptr<Network> network_;
  std::string model_json_;
  std::string label_;
  float value_top_ = 255.f;
  int scale_ = 1;
};

}  // namespace arapgs
