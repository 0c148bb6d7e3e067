// The optimised Gaussians of the refinement as libtorch tensors (leaf variables), gathered from
// rows of a scene and written back to exactly those rows. Include only from libtorch .cpp files.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "core/gaussian_scene.hpp"
#include "render/splat_source.hpp"

namespace arapgs {

struct TrainableGaussians {
  std::vector<int64_t> rows;  // (k,) scene rows, ascending
  int sh_degree = 0;
  // Attributes before activation, as the scene stores them (all float32, contiguous, requires_grad):
  torch::Tensor means;       // (k, 3)
  torch::Tensor log_scales;  // (k, 3)
  torch::Tensor rotations;   // (k, 4) w, x, y, z, un-normalised
  torch::Tensor opacity;     // (k,)   logit
  torch::Tensor f_dc;        // (k, 3)
  torch::Tensor f_rest;      // (k, 3M) channel-major; (k, 0) for SH degree 0

  static TrainableGaussians gather(const GaussianScene& scene, std::vector<int64_t> rows);

  // Writes every attribute back into `scene` at `rows`; no other row is touched.
  void scatter(GaussianScene& scene) const;

  // A renderer view of the tensors' current values (valid while they are not reallocated).
  SplatSource source() const;

  std::vector<torch::Tensor> tensors() const { return {means, log_scales, rotations, opacity, f_dc, f_rest}; }
};

}  // namespace arapgs
