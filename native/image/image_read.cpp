#include <OpenImageIO/imageio.h>

#include <filesystem>
#include <vector>

#include "core/errors.hpp"
#include "image/image_io.hpp"

namespace arapgs {

namespace {

// OpenImageIO messages may span several lines; keep them on one.
std::string one_line(std::string message) {
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  for (size_t i; (i = message.find('\n')) != std::string::npos;) message.replace(i, 1, "; ");
  return message;
}

// Opens `path` so that alpha stays un-premultiplied (OpenImageIO premultiplies
// PNG on read unless told not to).
std::unique_ptr<OIIO::ImageInput> open_input(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": file not found");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a folder, not an image");
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) throw InputError(path + ": cannot read image: " + one_line(OIIO::geterror()));
  return in;
}

ImageFileInfo info_of(const OIIO::ImageInput& in) {
  const OIIO::ImageSpec& s = in.spec();
  ImageFileInfo info;
  info.width = s.width;
  info.height = s.height;
  info.channels = s.nchannels;
  info.is_float = s.format.is_floating_point();
  info.bits_per_sample = int(s.format.size()) * 8;
  info.has_alpha = s.alpha_channel >= 0 || s.nchannels == 2 || s.nchannels == 4;
  info.format = in.format_name();
  return info;
}

void check_supported(const OIIO::ImageInput& in, const std::string& path) {
  const OIIO::ImageSpec& s = in.spec();
  if (s.depth > 1) throw InputError(path + ": volume images are not supported");
  if (s.deep) throw InputError(path + ": deep images are not supported");
  if (s.width <= 0 || s.height <= 0) throw InputError(path + ": image has no pixels");
}

[[noreturn]] void fail_read(OIIO::ImageInput& in, const std::string& path) {
  throw InputError(path + ": cannot read image (corrupt or truncated?): " + one_line(in.geterror()));
}

// Reads channels [begin, end) of the file straight into `out` at channel
// `offset` of each pixel (strided, no intermediate buffer: fresh memory is
// costly to touch).
void read_channels(OIIO::ImageInput& in, const std::string& path, int begin, int end, Image& out, int offset) {
  const OIIO::stride_t pixel = OIIO::stride_t(sizeof(float)) * out.channels;
  if (!in.read_image(0, 0, begin, end, OIIO::TypeDesc::FLOAT, out.data.data() + offset, pixel) || in.has_error())
    fail_read(in, path);
}

// Files whose channels are not grey, RGB or RGBA in order (grey + alpha, alpha
// elsewhere): read everything, then pick.
void read_via_buffer(OIIO::ImageInput& in, const std::string& path, Image& out) {
  const OIIO::ImageSpec& s = in.spec();
  const int nch = s.nchannels;
  std::vector<float> raw(size_t(s.width) * s.height * nch);
  if (!in.read_image(0, 0, 0, nch, OIIO::TypeDesc::FLOAT, raw.data()) || in.has_error()) fail_read(in, path);
  const int colour[3] = {0, nch >= 3 ? 1 : 0, nch >= 3 ? 2 : 0};
  const int alpha = s.alpha_channel >= 0 ? s.alpha_channel : (nch == 2 ? 1 : nch >= 4 ? 3 : -1);
  const size_t pixels = size_t(s.width) * s.height;
  for (size_t p = 0; p < pixels; ++p) {
    const float* src = raw.data() + p * nch;
    float* dst = out.data.data() + p * out.channels;
    for (int c = 0; c < 3; ++c) dst[c] = src[colour[c]];
    if (out.channels == 4) dst[3] = alpha >= 0 ? src[alpha] : 1.f;
  }
}

void fill_channel(Image& out, int c, float value) {
  const size_t pixels = size_t(out.width) * out.height;
  for (size_t p = 0; p < pixels; ++p) out.data[p * out.channels + c] = value;
}

}  // namespace

ImageFileInfo read_image_info(const std::string& path) {
  auto in = open_input(path);
  check_supported(*in, path);
  return info_of(*in);
}

Image read_image(const std::string& path, bool keep_alpha, ImageFileInfo* info) {
  auto in = open_input(path);
  check_supported(*in, path);
  const OIIO::ImageSpec& s = in->spec();
  Image out(s.width, s.height, keep_alpha ? 4 : 3);
  const bool alpha_last = s.alpha_channel < 0 || s.alpha_channel == 3;
  if (s.nchannels == 1) {
    read_channels(*in, path, 0, 1, out, 0);
    const size_t pixels = size_t(out.width) * out.height;
    for (size_t p = 0; p < pixels; ++p) {
      float* px = out.data.data() + p * out.channels;
      px[1] = px[2] = px[0];
    }
    if (keep_alpha) fill_channel(out, 3, 1.f);
  } else if (s.nchannels >= 4 && keep_alpha && alpha_last) {
    read_channels(*in, path, 0, 4, out, 0);
  } else if (s.nchannels >= 3 && (!keep_alpha || s.nchannels == 3) && alpha_last) {
    read_channels(*in, path, 0, 3, out, 0);
    if (keep_alpha) fill_channel(out, 3, 1.f);
  } else {
    read_via_buffer(*in, path, out);
  }
  if (info) *info = info_of(*in);
  in->close();
  return out;
}

}  // namespace arapgs
