// A float image, row-major, interleaved channels: value(x, y, c) = data[(y * width + x) * channels + c].
// Colours are floats, nominally in [0, 1], in the encoding of their source: renders and
// PNG/JPEG files hold display (sRGB-encoded) values, as 3DGS trains on them; nothing is
// linearised. Row 0 is the top of the image.
#pragma once

#include <cstdint>

#include "core/array.hpp"

namespace arapgs {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  Array<float> data;

  Image() = default;
  Image(int w, int h, int c) : width(w), height(h), channels(c), data(size_t(w) * h * c) {}

  float& at(int x, int y, int c) { return data[(size_t(y) * width + x) * channels + c]; }
  float at(int x, int y, int c) const { return data[(size_t(y) * width + x) * channels + c]; }
};

}  // namespace arapgs
