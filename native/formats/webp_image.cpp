#include "formats/webp_image.hpp"

#include <webp/decode.h>
#include <webp/encode.h>

#include <cstring>

#include "core/errors.hpp"

namespace arapgs {

void webp_image_size(const uint8_t* data, size_t size, const std::string& what, int& width, int& height) {
  width = height = 0;
  if (!WebPGetInfo(data, size, &width, &height) || width <= 0 || height <= 0)
    throw InputError(what + ": not a WebP image (or its header is corrupt)");
}

RgbaImage decode_webp_rgba(const uint8_t* data, size_t size, const std::string& what) {
  RgbaImage image;
  webp_image_size(data, size, what, image.width, image.height);
  image.rgba.resize(size_t(image.width) * size_t(image.height) * 4);
  const int stride = image.width * 4;
  if (!WebPDecodeRGBAInto(data, size, image.rgba.data(), image.rgba.size(), stride))
    throw InputError(what + ": WebP image is truncated or corrupt");
  return image;
}

namespace {
// Collects libwebp's output.
int append_output(const uint8_t* data, size_t size, const WebPPicture* picture) {
  auto* out = static_cast<std::vector<uint8_t>*>(picture->custom_ptr);
  out->insert(out->end(), data, data + size);
  return 1;
}
}  // namespace

std::vector<uint8_t> encode_webp_lossless(const RgbaImage& image, int effort, const std::string& what) {
  WebPConfig config;
  if (!WebPConfigInit(&config) || !WebPConfigLosslessPreset(&config, effort))
    throw OutputError(what + ": cannot set up the WebP encoder");
  config.exact = 1;  // the simple API would drop RGB under alpha 0: SOG's opacity lives in alpha
  WebPPicture picture;
  if (!WebPPictureInit(&picture)) throw OutputError(what + ": cannot set up the WebP encoder");
  picture.use_argb = 1;
  picture.width = image.width;
  picture.height = image.height;
  std::vector<uint8_t> out;
  picture.writer = append_output;
  picture.custom_ptr = &out;
  if (!WebPPictureImportRGBA(&picture, image.rgba.data(), image.width * 4)) {
    WebPPictureFree(&picture);
    throw OutputError(what + ": out of memory importing a " + std::to_string(image.width) + "x" +
                      std::to_string(image.height) + " image into the WebP encoder");
  }
  const int ok = WebPEncode(&config, &picture);
  const int error = picture.error_code;
  WebPPictureFree(&picture);
  if (!ok) throw OutputError(what + ": WebP encoding failed (libwebp error " + std::to_string(error) + ")");
  return out;
}

}  // namespace arapgs
