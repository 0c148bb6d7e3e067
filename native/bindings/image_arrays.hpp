// Conversions between numpy arrays and the engine's Image (row-major HWC float), for every module
// (_core, _image, _refine).
#pragma once

#include <cstring>
#include <string>

#include "bindings/numpy_views.hpp"
#include "core/image.hpp"

namespace arapgs::py_bind {

// The pixels of a C-contiguous float32 (H, W[, C]) array, copied into a new Image.
inline Image image_copy_of(const CArray<float>& a, int height, int width, int channels) {
  Image img(width, height, channels);
  std::memcpy(img.data.data(), a.data(), sizeof(float) * img.data.size());
  return img;
}

// (H, W) or (H, W, C) float array -> Image (a copy; values converted to float32).
inline Image image_from_array(const py::array& any, const char* name) {
  CArray<float> a = CArray<float>::ensure(any);
  if (!a || (a.ndim() != 2 && a.ndim() != 3))
    throw InputError(std::string(name) + ": expected an image array of shape (H, W) or (H, W, C), got " +
                     (a ? shape_string(a) : std::string("a non-numeric array")));
  const int h = int(a.shape(0)), w = int(a.shape(1)), c = a.ndim() == 3 ? int(a.shape(2)) : 1;
  if (h <= 0 || w <= 0 || c <= 0)
    throw InputError(std::string(name) + ": image is empty, shape " + shape_string(a));
  return image_copy_of(a, h, w, c);
}

// (H, W, C) float array -> Image (a copy), for inputs that must have a channel axis (the refinement's).
inline Image image_from_hwc_array(const py::array& any, const char* name) {
  CArray<float> a = CArray<float>::ensure(any);
  if (!a || a.ndim() != 3 || a.shape(0) < 1 || a.shape(1) < 1 || a.shape(2) < 1)
    throw InputError(std::string(name) + ": expected an (H, W, C) float image");
  return image_copy_of(a, int(a.shape(0)), int(a.shape(1)), int(a.shape(2)));
}

// Image -> (H, W, C) float32 array owning the pixels (no copy).
inline py::array_t<float> array_from_image(Image&& image) {
  auto* owned = new Image(std::move(image));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<Image*>(p); });
  return py::array_t<float>({py::ssize_t(owned->height), py::ssize_t(owned->width), py::ssize_t(owned->channels)},
                            owned->data.data(), free_when_done);
}

// Image -> a new (H, W, C) float32 array (a copy; `image` stays the caller's).
inline py::array_t<float> array_from_image(const Image& image) {
  py::array_t<float> a({py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(image.channels)});
  std::memcpy(a.mutable_data(), image.data.data(), sizeof(float) * image.data.size());
  return a;
}

}  // namespace arapgs::py_bind
