// Reading and writing PNG, JPEG and EXR images (OpenImageIO inside the .cpp files).
//
// Values are passed through as they are stored, as 3DGS does with its training
// images: 8- and 16-bit files become v / 255 and v / 65535 (sRGB-encoded values
// stay sRGB-encoded; nothing is linearised), float files (EXR) are returned
// exactly. Alpha is kept un-premultiplied, as PNG stores it. Writing quantises
// to the nearest 8/16-bit level after clamping to [0, 1]; EXR stores the floats.
#pragma once

#include <string>

#include "core/image.hpp"

namespace arapgs {

struct ImageFileInfo {
  int width = 0, height = 0;
  int channels = 0;         // channels in the file (1 grey, 2 grey+alpha, 3 RGB, 4 RGBA)
  int bits_per_sample = 0;  // 8, 16, 32 (float) or 16 for half
  bool is_float = false;
  bool has_alpha = false;
  std::string format;       // OpenImageIO's format name: "png", "jpeg", "openexr", ...
};

// Header only; throws InputError naming the file when it is missing or unreadable.
ImageFileInfo read_image_info(const std::string& path);

// The image as float (H, W, 3), or (H, W, 4) when `keep_alpha` (an opaque alpha
// of 1 is added to files without one). Grey files are replicated to RGB.
// Throws InputError naming the file for a missing, corrupt or unsupported file.
Image read_image(const std::string& path, bool keep_alpha = false, ImageFileInfo* info = nullptr);

struct ImageWriteOptions {
  int bits = 0;          // PNG: 8 (default) or 16; EXR: 32 (default, float) or 16 (half); JPEG: 8
  int jpeg_quality = 95;  // 1..100
};

// Writes `image` (1, 3 or 4 channels, finite values) to `path`, whose extension
// (.png, .jpg/.jpeg, .exr) selects the format, through a temporary file in the
// same folder renamed into place. JPEG takes no alpha. Throws InputError for a
// bad image or option, OutputError when the file cannot be written.
void write_image(const Image& image, const std::string& path, const ImageWriteOptions& options = {});

}  // namespace arapgs
