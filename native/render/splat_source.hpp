// Non-owning views of Gaussians to render, and of where their gradients go.
//
// A render takes one or more sources; the splats it draws are their concatenation. A source is a set of
// per-Gaussian float32 arrays laid out as in GaussianScene (attributes before activation):
//   means       (n, 3)   world position
//   log_scales  (n, 3)   log standard deviations along the local axes
//   rotations   (n, 4)   quaternion w, x, y, z, as stored (normalised inside the renderer)
//   opacity     (n,)     logit of opacity
//   f_dc        (n, 3)   SH band 0, RGB
//   f_rest      (n, 3M)  SH bands 1..sh_degree, channel-major [c*M + k], M = (sh_degree+1)^2 - 1;
//                        may be null when sh_degree == 0
// With `index`, the source is the rows index[0..count) of those arrays (which then hold `rows` rows);
// without, it is rows 0..count.
//
// Gradients (SplatGradients) are row-aligned with the source: row r of every gradient array belongs to
// the source's r-th Gaussian (index[r] of the arrays when `index` is given), so a subset yields compact
// gradient arrays. Any gradient pointer may be null (not wanted).
#pragma once

#include <cstdint>
#include <string>

#include "core/gaussian_scene.hpp"

namespace arapgs {

struct SplatSource {
  int64_t count = 0;
  int sh_degree = 0;
  const float* means = nullptr;
  const float* log_scales = nullptr;
  const float* rotations = nullptr;
  const float* opacity = nullptr;
  const float* f_dc = nullptr;
  const float* f_rest = nullptr;
  const int64_t* index = nullptr;  // optional: (count,) rows into the arrays
  int64_t rows = 0;                // rows the arrays hold (checked against index); = count without index

  int64_t row(int64_t r) const { return index ? index[r] : r; }
  int rest_per_channel() const { return (sh_degree + 1) * (sh_degree + 1) - 1; }
};

struct SplatGradients {
  float* v_means = nullptr;       // (count, 3)
  float* v_log_scales = nullptr;  // (count, 3)
  float* v_rotations = nullptr;   // (count, 4)  with respect to the stored (un-normalised) quaternion
  float* v_opacity = nullptr;     // (count,)    with respect to the logit
  float* v_f_dc = nullptr;        // (count, 3)
  float* v_f_rest = nullptr;      // (count, 3M) channel-major, like f_rest

  bool any() const { return v_means || v_log_scales || v_rotations || v_opacity || v_f_dc || v_f_rest; }
};

// A view of every Gaussian of `scene` (or of the rows `index[0..count)` when index is given).
SplatSource splat_source(const GaussianScene& scene, const int64_t* index = nullptr, int64_t count = -1);

// Throws InputError naming `what` when pointers are missing, the degree is out of range or an index
// lies outside the arrays.
void check_splat_source(const SplatSource& source, const std::string& what);

}  // namespace arapgs
