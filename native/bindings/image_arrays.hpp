// Conversions between numpy arrays and the engine's Image (row-major HWC float).
#pragma once

#include <cstring>
#include <string>

#include "bindings/numpy_views.hpp"
#include "core/image.hpp"

namespace arapgs::py_bind {

// (H, W) or (H, W, C) float array -> Image (a copy; values converted to float32).
inline Image image_from_array(const py::array& any, const char* name) {
  CArray<float> a = CArray<float>::ensure(any);
  if (!a || (a.ndim() != 2 && a.ndim() != 3))
    throw InputError(std::string(name) + ": expected an image array of shape (H, W) or (H, W, C), got " +
                     (a ? shape_string(a) : std::string("a non-numeric array")));
  const int h = int(a.shape(0)), w = int(a.shape(1)), c = a.ndim() == 3 ? int(a.shape(2)) : 1;
  if (h <= 0 || w <= 0 || c <= 0)
    throw InputError(std::string(name) + ": image is empty, shape " + shape_string(a));
  Image img(w, h, c);
  std::memcpy(img.data.data(), a.data(), sizeof(float) * img.data.size());
  return img;
}

// Image -> (H, W, C) float32 array owning the pixels (no copy).
inline py::array_t<float> array_from_image(Image&& image) {
  auto* owned = new Image(std::move(image));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<Image*>(p); });
  return py::array_t<float>({py::ssize_t(owned->height), py::ssize_t(owned->width), py::ssize_t(owned->channels)},
                            owned->data.data(), free_when_done);
}

}  // namespace arapgs::py_bind
