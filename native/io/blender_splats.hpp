// Blender 5.3's built-in Gaussian splat attributes (point domain of a point cloud whose
// type is GAUSSIAN_SPLAT) and their conversion from and to the engine's scene:
//
//   position       N x 3  means
//   rotation       N x 4  the quaternion w, x, y, z normalised (its stored norm is lost)
//   scale          N x 3  exp(log_scales), linear standard deviations
//   radiance:base  N x 4  f_dc (raw SH band 0), sigmoid(opacity)
//   radiance:sh_k  N x 3  (f_rest[k], f_rest[M + k], f_rest[2M + k]) for k < M, one array
//                         per coefficient (here one M x N x 3 block of planes)
//
// Positions and SH map exactly. Rotation, scale and opacity pass through lossy float32
// conversions (normalisation, exp, sigmoid), so an object the add-on creates also keeps the
// stored values ("exact columns") beside the built-ins. Reading takes an exact value only
// where it still agrees with its built-in (so an edit made to the built-ins by Blender
// itself, such as a Geometry Nodes transform, is never overwritten by a stale copy) and
// derives the value from the built-in elsewhere.
#pragma once

#include <cstdint>

#include "core/gaussian_scene.hpp"

namespace arapgs {

// Caller-owned arrays of the built-in attributes; a null pointer is an attribute not used.
struct BlenderSplatArrays {
  int64_t count = 0;
  int sh_coefficients = 0;  // M, per channel: 0, 3, 8 or 15
  float* position = nullptr;
  float* rotation = nullptr;
  float* scale = nullptr;
  float* base = nullptr;
  float* sh = nullptr;  // sh_planes x N x 3: the planes sh_first .. sh_first + sh_planes - 1
  int sh_first = 0;     // the first plane `sh` holds (one plane at a time keeps buffers small)
  int sh_planes = -1;   // how many planes `sh` holds; -1: all M from sh_first
};

// The stored values an add-on object keeps beside the built-ins; null = not kept.
struct ExactSplatColumns {
  float* rotation = nullptr;   // N x 4, any norm
  float* log_scale = nullptr;  // N x 3
  float* opacity = nullptr;    // N, logit
};

// Largest disagreement between an exact column and its built-in that still counts as the
// same value: the built-ins are float32 roundings of functions of the exact values
// (errors ~1e-7), while any real edit changes them by far more.
constexpr double kExactAgreement = 2e-6;

// Opacity is stored after the sigmoid, which float32 saturates beyond |logit| ~ 17: the
// inverse clamps alpha into [kAlphaFloor, 1 - kAlphaFloor]. Scales are clamped to the
// smallest normal float before the log.
constexpr double kAlphaFloor = 1e-7;

// Writes every attribute of `out` (and of `exact`) whose pointer is set from `scene`.
void scene_to_blender_splats(const GaussianScene& scene, const BlenderSplatArrays& out,
                             const ExactSplatColumns& exact);

// How many Gaussians had an exact column that no longer agreed with its built-in (their
// values were derived from the built-in instead).
struct ExactColumnsIgnored {
  int64_t rotation = 0, log_scale = 0, opacity = 0;
};

// Fills the fields of `scene` (allocated for in.count Gaussians and SH degree matching
// in.sh_coefficients) whose built-in array is set: means, rotations, log_scales,
// f_dc + opacity (from base), f_rest (from sh).
ExactColumnsIgnored blender_splats_to_scene(const BlenderSplatArrays& in, const ExactSplatColumns& exact,
                                            GaussianScene& scene);

}  // namespace arapgs
