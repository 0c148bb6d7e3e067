#include "io/blender_splats.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <string>

#include "core/errors.hpp"

namespace arapgs {

namespace {

double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

double logit_of_alpha(double a) {
  a = std::clamp(a, kAlphaFloor, 1.0 - kAlphaFloor);
  return std::log(a / (1.0 - a));
}

// The unit quaternion Blender stores for a quaternion of any norm (a zero one: identity).
void unit_quaternion(const float* q, float* out) {
  const double n = std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2] + double(q[3]) * q[3]);
  if (!(n > 0) || !std::isfinite(n)) {
    out[0] = 1.0f;
    out[1] = out[2] = out[3] = 0.0f;
    return;
  }
  for (int c = 0; c < 4; ++c) out[c] = static_cast<float>(q[c] / n);
}

bool rotation_agrees(const float* exact, const float* builtin) {
  float unit[4];
  unit_quaternion(exact, unit);
  double same = 0, flipped = 0;  // q and -q are the same rotation
  for (int c = 0; c < 4; ++c) {
    same = std::max(same, std::abs(double(unit[c]) - builtin[c]));
    flipped = std::max(flipped, std::abs(double(unit[c]) + builtin[c]));
  }
  return std::min(same, flipped) <= kExactAgreement;
}

bool scale_agrees(float log_scale, float scale) {
  const double expected = std::exp(double(log_scale));
  return std::abs(expected - scale) <= kExactAgreement * std::max(expected, double(FLT_MIN));
}

bool opacity_agrees(float logit, float alpha) { return std::abs(sigmoid(logit) - alpha) <= kExactAgreement; }

void check_arrays(const BlenderSplatArrays& a, const GaussianScene& scene, const char* what) {
  if (a.count != scene.count)
    throw InputError(std::string(what) + ": " + std::to_string(a.count) + " splat attributes for a scene of " +
                     std::to_string(scene.count) + " Gaussians");
  if (a.sh && a.sh_coefficients != scene.sh_rest_per_channel())
    throw InputError(std::string(what) + ": " + std::to_string(a.sh_coefficients) +
                     " SH coefficients per channel for a scene of SH degree " + std::to_string(scene.sh_degree));
  const int planes = a.sh_planes < 0 ? a.sh_coefficients - a.sh_first : a.sh_planes;
  if (a.sh && (a.sh_first < 0 || planes < 0 || a.sh_first + planes > a.sh_coefficients))
    throw InputError(std::string(what) + ": SH planes " + std::to_string(a.sh_first) + " .. " +
                     std::to_string(a.sh_first + planes - 1) + " for a scene of " +
                     std::to_string(a.sh_coefficients) + " coefficients per channel");
}

// The planes [first, end) an array set's `sh` buffer holds.
struct PlaneRange {
  int first, end;
};
PlaneRange plane_range(const BlenderSplatArrays& a) {
  return {a.sh_first, a.sh_planes < 0 ? a.sh_coefficients : a.sh_first + a.sh_planes};
}

}  // namespace

void scene_to_blender_splats(const GaussianScene& scene, const BlenderSplatArrays& out,
                             const ExactSplatColumns& exact) {
  check_arrays(out, scene, "scene_to_blender_splats");
  scene.check_consistent("scene_to_blender_splats: scene");
  const int64_t n = scene.count;
  const int m = scene.sh_rest_per_channel();
  const PlaneRange planes = plane_range(out);
  if (out.position) std::memcpy(out.position, scene.means.data(), sizeof(float) * 3 * n);
  if (exact.rotation) std::memcpy(exact.rotation, scene.rotations.data(), sizeof(float) * 4 * n);
  if (exact.log_scale) std::memcpy(exact.log_scale, scene.log_scales.data(), sizeof(float) * 3 * n);
  if (exact.opacity) std::memcpy(exact.opacity, scene.opacity.data(), sizeof(float) * n);
#pragma omp parallel for schedule(static)
  for (int64_t g = 0; g < n; ++g) {
    if (out.rotation) unit_quaternion(&scene.rotations[4 * g], &out.rotation[4 * g]);
    if (out.scale)
      for (int c = 0; c < 3; ++c) out.scale[3 * g + c] = static_cast<float>(std::exp(double(scene.log_scales[3 * g + c])));
    if (out.base) {
      for (int c = 0; c < 3; ++c) out.base[4 * g + c] = scene.f_dc[3 * g + c];
      out.base[4 * g + 3] = static_cast<float>(sigmoid(scene.opacity[g]));
    }
    if (out.sh) {
      const float* rest = &scene.f_rest[static_cast<size_t>(g) * 3 * m];
      for (int k = planes.first; k < planes.end; ++k) {
        float* plane = &out.sh[(static_cast<size_t>(k - planes.first) * n + g) * 3];
        for (int c = 0; c < 3; ++c) plane[c] = rest[c * m + k];
      }
    }
  }
}

ExactColumnsIgnored blender_splats_to_scene(const BlenderSplatArrays& in, const ExactSplatColumns& exact,
                                            GaussianScene& scene) {
  check_arrays(in, scene, "blender_splats_to_scene");
  if ((exact.rotation && !in.rotation) || (exact.log_scale && !in.scale) || (exact.opacity && !in.base))
    throw InputError("blender_splats_to_scene: an exact column needs its built-in attribute to be checked against");
  const int64_t n = scene.count;
  const int m = scene.sh_rest_per_channel();
  const PlaneRange planes = plane_range(in);
  if (in.position) std::memcpy(scene.means.data(), in.position, sizeof(float) * 3 * n);
  int64_t stale_rotation = 0, stale_scale = 0, stale_opacity = 0;
#pragma omp parallel for schedule(static) reduction(+ : stale_rotation, stale_scale, stale_opacity)
  for (int64_t g = 0; g < n; ++g) {
    if (in.rotation) {
      const float* builtin = &in.rotation[4 * g];
      const bool keep = exact.rotation && rotation_agrees(&exact.rotation[4 * g], builtin);
      std::memcpy(&scene.rotations[4 * g], keep ? &exact.rotation[4 * g] : builtin, 4 * sizeof(float));
      stale_rotation += exact.rotation && !keep;
    }
    if (in.scale) {
      bool stale = false;
      for (int c = 0; c < 3; ++c) {
        const float s = in.scale[3 * g + c];
        const bool keep = exact.log_scale && scale_agrees(exact.log_scale[3 * g + c], s);
        stale |= exact.log_scale && !keep;
        scene.log_scales[3 * g + c] =
            keep ? exact.log_scale[3 * g + c] : static_cast<float>(std::log(std::max(double(s), double(FLT_MIN))));
      }
      stale_scale += stale;
    }
    if (in.base) {
      for (int c = 0; c < 3; ++c) scene.f_dc[3 * g + c] = in.base[4 * g + c];
      const float alpha = in.base[4 * g + 3];
      const bool keep = exact.opacity && opacity_agrees(exact.opacity[g], alpha);
      scene.opacity[g] = keep ? exact.opacity[g] : static_cast<float>(logit_of_alpha(alpha));
      stale_opacity += exact.opacity && !keep;
    }
    if (in.sh) {
      float* rest = &scene.f_rest[static_cast<size_t>(g) * 3 * m];
      for (int k = planes.first; k < planes.end; ++k) {
        const float* plane = &in.sh[(static_cast<size_t>(k - planes.first) * n + g) * 3];
        for (int c = 0; c < 3; ++c) rest[c * m + k] = plane[c];
      }
    }
  }
  return {stale_rotation, stale_scale, stale_opacity};
}

}  // namespace arapgs
