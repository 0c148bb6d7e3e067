#include "render/splat_source.hpp"

#include "core/errors.hpp"

namespace arapgs {

SplatSource splat_source(const GaussianScene& scene, const int64_t* index, int64_t count) {
  SplatSource s;
  s.rows = scene.count;
  s.count = index ? count : scene.count;
  s.index = index;
  s.sh_degree = scene.sh_degree;
  s.means = scene.means.data();
  s.log_scales = scene.log_scales.data();
  s.rotations = scene.rotations.data();
  s.opacity = scene.opacity.data();
  s.f_dc = scene.f_dc.data();
  s.f_rest = scene.sh_degree > 0 ? scene.f_rest.data() : nullptr;
  return s;
}

void check_splat_source(const SplatSource& s, const std::string& what) {
  if (s.count < 0) throw InputError(what + ": negative Gaussian count " + std::to_string(s.count));
  if (s.count >= (int64_t(1) << 31))
    throw InputError(what + ": at most 2^31 - 1 Gaussians per render, got " + std::to_string(s.count));
  if (s.sh_degree < 0 || s.sh_degree > 3)
    throw InputError(what + ": SH degree must be 0..3, got " + std::to_string(s.sh_degree));
  if (s.count == 0) return;
  if (!s.means || !s.log_scales || !s.rotations || !s.opacity || !s.f_dc || (s.sh_degree > 0 && !s.f_rest))
    throw InputError(what + ": an attribute array is missing");
  if (!s.index) {
    if (s.rows != s.count)
      throw InputError(what + ": " + std::to_string(s.count) + " Gaussians but arrays of " +
                       std::to_string(s.rows) + " rows");
    return;
  }
  for (int64_t r = 0; r < s.count; ++r)
    if (s.index[r] < 0 || s.index[r] >= s.rows)
      throw InputError(what + ": index[" + std::to_string(r) + "] = " + std::to_string(s.index[r]) +
                       " is outside 0.." + std::to_string(s.rows - 1));
}

}  // namespace arapgs
