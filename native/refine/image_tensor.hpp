// Conversions between Image (h x w x c, row-major) and torch tensors (1 x c x h x w).
// Include only from .cpp files that already include libtorch.
#pragma once

#include <torch/torch.h>

#include <cstring>

#include "core/image.hpp"

namespace arapgs {

// (1, c, h, w) float32 copy of `img`.
inline torch::Tensor image_to_tensor(const Image& img) {
  auto hwc = torch::from_blob(const_cast<float*>(img.data.data()), {img.height, img.width, img.channels},
                              torch::kFloat32);
  return hwc.permute({2, 0, 1}).unsqueeze(0).contiguous();
}

// Image copy of a (1, c, h, w) or (c, h, w) tensor.
inline Image tensor_to_image(const torch::Tensor& t) {
  auto chw = (t.dim() == 4 ? t[0] : t).detach().to(torch::kFloat32);
  auto hwc = chw.permute({1, 2, 0}).contiguous();
  Image img(int(hwc.size(1)), int(hwc.size(0)), int(hwc.size(2)));
  std::memcpy(img.data.data(), hwc.data_ptr<float>(), sizeof(float) * img.data.size());
  return img;
}

}  // namespace arapgs
