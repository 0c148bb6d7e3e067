// Lossless WebP images as RGBA texels, for SOG (the only place libwebp is used):
// the size first, so a caller can refuse an image before decoding it, then the
// texels. Errors name `what` (the file, or the zip and its entry).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace arapgs {

struct RgbaImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4, row-major
};

// The declared width and height; throws InputError naming `what` if `data` is not a WebP image.
void webp_image_size(const uint8_t* data, size_t size, const std::string& what, int& width, int& height);

// Decodes to RGBA; throws InputError naming `what` if the data is truncated or corrupt.
RgbaImage decode_webp_rgba(const uint8_t* data, size_t size, const std::string& what);

// Encodes RGBA losslessly, keeping RGB under transparent texels exact (SOG
// stores data there). `effort` 0..9 trades speed for size (libwebp's lossless
// presets). Throws OutputError naming `what` on failure.
std::vector<uint8_t> encode_webp_lossless(const RgbaImage& image, int effort, const std::string& what);

}  // namespace arapgs
