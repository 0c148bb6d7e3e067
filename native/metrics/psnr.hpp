// Peak signal-to-noise ratio for data range 1, as 3DGS computes it
// (utils/image_utils.py `psnr`): 10 log10(1 / MSE), MSE over every pixel and channel.
#pragma once

#include <cstddef>

#include "core/image.hpp"

namespace arapgs {

// Mean squared difference of two buffers of n floats (double accumulation).
double mean_squared_error(const float* a, const float* b, size_t n);
// 10 log10(1 / mse); +infinity for mse 0.
double psnr_from_mse(double mse);

// Mean squared difference (double accumulation). InputError when sizes differ.
double mean_squared_error(const Image& a, const Image& b);
// +infinity for identical images (MSE 0).
double psnr(const Image& a, const Image& b);

}  // namespace arapgs
