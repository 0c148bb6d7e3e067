#include "refine/refine_inputs.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "render/rasterizer.hpp"

namespace arapgs {

namespace {

std::string size_string(int w, int h, int c) {
  return std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(c);
}

void check_images(const std::vector<Camera>& cameras, const std::vector<Image>& images) {
  if (images.empty()) return;
  if (images.size() != cameras.size())
    throw InputError("images: " + std::to_string(images.size()) + " images for " + std::to_string(cameras.size()) +
                     " cameras");
  for (size_t v = 0; v < images.size(); ++v) {
    const Image& im = images[v];
    const Camera& c = cameras[v];
    const std::string what = "images[" + std::to_string(v) + "]" + (c.name.empty() ? "" : " ('" + c.name + "')");
    if (im.width != c.width || im.height != c.height || im.channels != 3)
      throw InputError(what + ": is " + size_string(im.width, im.height, im.channels) + ", its camera needs " +
                       size_string(c.width, c.height, 3));
    for (float x : im.data)
      if (!std::isfinite(x)) throw InputError(what + ": has NaN or infinite values");
  }
}

Eigen::Vector3d mean_of(const GaussianScene& s, int64_t i) {
  return {s.means[3 * i], s.means[3 * i + 1], s.means[3 * i + 2]};
}

}  // namespace

void check_refine_inputs(const GaussianScene& deformed, const GaussianScene& original,
                         const std::vector<Camera>& cameras, const std::vector<Image>& images) {
  deformed.check_consistent("deformed");
  original.check_consistent("original");
  if (deformed.count != original.count)
    throw InputError("original: has " + std::to_string(original.count) + " Gaussians, the deformed scene " +
                     std::to_string(deformed.count) + "; refinement needs the scene the deformation started from");
  if (deformed.sh_degree != original.sh_degree)
    throw InputError("original: SH degree " + std::to_string(original.sh_degree) + " differs from the deformed scene's " +
                     std::to_string(deformed.sh_degree));
  if (deformed.count == 0) throw InputError("deformed: the scene is empty");
  if (cameras.empty()) throw InputError("cameras: at least one camera is needed");
  for (size_t v = 0; v < cameras.size(); ++v) {
    try {
      check_render_camera(cameras[v]);
    } catch (const InputError& e) {
      throw InputError("cameras[" + std::to_string(v) + "]: " + e.what());
    }
  }
  check_images(cameras, images);
}

std::vector<int64_t> other_rows(const std::vector<int64_t>& rows, int64_t count) {
  std::vector<int64_t> out;
  out.reserve(size_t(count) - rows.size());
  size_t k = 0;
  for (int64_t i = 0; i < count; ++i) {
    if (k < rows.size() && rows[k] == i) {
      ++k;
      continue;
    }
    out.push_back(i);
  }
  return out;
}

double camera_extent(const std::vector<Camera>& cameras, double fallback) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int pinholes = 0;
  for (const auto& c : cameras)
    if (!c.orthographic) mean += c.center(), ++pinholes;
  if (pinholes == 0) return fallback;
  mean /= double(pinholes);
  double radius = 0;
  for (const auto& c : cameras)
    if (!c.orthographic) radius = std::max(radius, (c.center() - mean).norm());
  return radius * 1.1 > 1e-9 ? radius * 1.1 : fallback;
}

double rows_diagonal(const GaussianScene& scene, const std::vector<int64_t>& rows) {
  if (rows.empty()) return 0;
  Eigen::Vector3d lo = mean_of(scene, rows[0]), hi = lo;
  for (int64_t r : rows) {
    const Eigen::Vector3d p = mean_of(scene, r);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

}  // namespace arapgs
