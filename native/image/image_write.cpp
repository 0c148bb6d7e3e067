#include <unistd.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/errors.hpp"
#include "image/image_io.hpp"

namespace arapgs {

namespace {

struct OutputFormat {
  const char* oiio_name;
  OIIO::TypeDesc type;
};

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

OutputFormat choose_format(const std::string& path, const Image& image, const ImageWriteOptions& o) {
  const std::string ext = lower_extension(path);
  const std::string bits = std::to_string(o.bits);
  if (ext == ".png") {
    if (o.bits != 0 && o.bits != 8 && o.bits != 16) throw InputError(path + ": PNG takes 8 or 16 bits, got " + bits);
    return {"png", o.bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8};
  }
  if (ext == ".jpg" || ext == ".jpeg") {
    if (o.bits != 0 && o.bits != 8) throw InputError(path + ": JPEG takes 8 bits only, got " + bits);
    if (image.channels == 4) throw InputError(path + ": JPEG cannot store alpha; write PNG or EXR, or pass RGB");
    if (o.jpeg_quality < 1 || o.jpeg_quality > 100)
      throw InputError(path + ": JPEG quality must be in 1..100, got " + std::to_string(o.jpeg_quality));
    return {"jpeg", OIIO::TypeDesc::UINT8};
  }
  if (ext == ".exr") {
    if (o.bits != 0 && o.bits != 16 && o.bits != 32)
      throw InputError(path + ": EXR takes 16 (half) or 32 (float) bits, got " + bits);
    return {"openexr", o.bits == 16 ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT};
  }
  throw InputError(path + ": unsupported image format '" + ext + "' (use .png, .jpg, .jpeg or .exr)");
}

void check_image(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0)
    throw InputError(path + ": image size must be positive, got " + std::to_string(image.width) + "x" +
                     std::to_string(image.height));
  if (image.channels != 1 && image.channels != 3 && image.channels != 4)
    throw InputError(path + ": images are written with 1, 3 or 4 channels, got " + std::to_string(image.channels));
  if (image.data.size() != size_t(image.width) * image.height * image.channels)
    throw InputError(path + ": image data size does not match its width, height and channels");
  for (float v : image.data)
    if (!std::isfinite(v)) throw InputError(path + ": image has non-finite values (NaN or Inf)");
}

// Nearest integer level after clamping to [0, 1]; done here so that the
// rounding is ours, not left to the library.
template <class T>
std::vector<T> quantise(const Image& image, double levels) {
  std::vector<T> q(image.data.size());
  for (size_t i = 0; i < q.size(); ++i)
    q[i] = T(std::floor(std::clamp(double(image.data[i]), 0.0, 1.0) * levels + 0.5));
  return q;
}

std::string temporary_name(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

void write_pixels(OIIO::ImageOutput& out, const Image& image, OIIO::TypeDesc type) {
  bool ok;
  if (type == OIIO::TypeDesc::UINT8) ok = out.write_image(type, quantise<uint8_t>(image, 255).data());
  else if (type == OIIO::TypeDesc::UINT16) ok = out.write_image(type, quantise<uint16_t>(image, 65535).data());
  else ok = out.write_image(OIIO::TypeDesc::FLOAT, image.data.data());  // HALF: the library rounds to nearest
  if (!ok) throw OutputError("write failed: " + out.geterror());
}

}  // namespace

void write_image(const Image& image, const std::string& path, const ImageWriteOptions& options) {
  check_image(image, path);
  const OutputFormat format = choose_format(path, image, options);
  OIIO::ImageSpec spec(image.width, image.height, image.channels, format.type);
  if (format.type == OIIO::TypeDesc::UINT8 || format.type == OIIO::TypeDesc::UINT16) {
    spec.attribute("oiio:UnassociatedAlpha", 1);  // our alpha is straight, as PNG stores it
    spec.attribute("oiio:ColorSpace", "sRGB");    // the values are display-encoded, as read
  }
  if (std::string(format.oiio_name) == "jpeg") spec.attribute("Compression", "jpeg:" + std::to_string(options.jpeg_quality));
  if (std::string(format.oiio_name) == "openexr") spec.attribute("compression", "zip");
  auto out = OIIO::ImageOutput::create(format.oiio_name);
  if (!out) throw OutputError(path + ": no " + format.oiio_name + " writer: " + OIIO::geterror());
  const std::string temp = temporary_name(path);
  try {
    if (!out->open(temp, spec)) throw OutputError("cannot create output file: " + out->geterror());
    write_pixels(*out, image, format.type);
    if (!out->close()) throw OutputError("close failed: " + out->geterror());
    std::error_code ec;
    std::filesystem::rename(temp, path, ec);
    if (ec) throw OutputError("cannot rename into place: " + ec.message());
  } catch (const OutputError& e) {
    out.reset();
    std::error_code ec;
    std::filesystem::remove(temp, ec);
    throw OutputError(path + ": " + e.what());
  }
}

}  // namespace arapgs
