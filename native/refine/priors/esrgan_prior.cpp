// ESRGAN prior: KerasNetwork plus UpscalerJS's value scaling.
#include "refine/priors/esrgan_prior.hpp"

#include "core/errors.hpp"
#include "refine/image_tensor.hpp"
#include "refine/priors/keras_network.hpp"

namespace arapgs {

struct EsrganPrior::Network {
  explicit Network(const KerasModel& m) : net(m) {}
  KerasNetwork net;
};

namespace {

// Output size / input size, found by running the network on a small image.
int probe_scale(const KerasNetwork& net, const std::string& path) {
  const int64_t side = 8;
  auto y = net.forward(torch::full({1, net.input_channels(), side, side}, 0.5f));
  if (y.dim() != 4 || y.size(1) != 3 || y.size(2) % side != 0 || y.size(2) != y.size(3))
    throw InputError(path + ": the network does not map an RGB image to an RGB image scaled by an integer factor");
  return int(y.size(2) / side);
}

bool is_rrdn(const KerasModel& m) {
  for (const auto& l : m.layers)
    if (l.class_name == "MultiplyBeta") return true;
  return false;
}

}  // namespace

EsrganPrior::EsrganPrior(const std::string& model_json, float value_top, const std::string& label)
    : model_json_(model_json), label_(label), value_top_(value_top) {
  if (value_top != 0.f && value_top != 1.f && value_top != 255.f)
    throw InputError("esrgan: value range top must be 0 (infer), 1 or 255, got " + std::to_string(value_top));
  const KerasModel model = read_keras_model(model_json);
  if (value_top_ == 0.f) value_top_ = is_rrdn(model) ? 1.f : 255.f;
  network_ = std::make_unique<Network>(model);
  if (network_->net.input_channels() != 3) throw InputError(model_json + ": the model does not take RGB input");
  scale_ = probe_scale(network_->net, model_json);
}

EsrganPrior::~EsrganPrior() = default;

std::string EsrganPrior::describe() const { return label_ + " (" + model_json_ + ")"; }

Image EsrganPrior::upscale_255(const Image& pixels, bool raw) const {
  if (pixels.channels != 3 || pixels.width < 1 || pixels.height < 1)
    throw InputError(label_ + ": expected an RGB image");
  torch::Tensor x = image_to_tensor(pixels);
  if (value_top_ == 1.f) x = x * (1.0f / 255.0f);  // UpscalerJS scaleIncomingPixels: tf.mul(x, 1/255)
  torch::Tensor y = network_->net.forward(x);
  if (!raw) {  // UpscalerJS scaleOutput: clipByValue(0, top), then * 255 when top is 1
    y = y.clamp(0.f, value_top_);
    if (value_top_ == 1.f) y = y * 255.f;
  }
  return tensor_to_image(y);
}

std::vector<Image> EsrganPrior::enhance(const std::vector<Image>& images) const {
  std::vector<Image> out;
  for (const Image& img : images) {
    Image pixels(img.width, img.height, 3);
    for (size_t i = 0; i < pixels.data.size(); ++i) pixels.data[i] = img.data[i] * 255.f;
    Image up = upscale_255(pixels, false);
    for (float& v : up.data) v *= 1.f / 255.f;
    check_enhanced(img, up, scale_, label_);
    out.push_back(std::move(up));
  }
  return out;
}

}  // namespace arapgs
