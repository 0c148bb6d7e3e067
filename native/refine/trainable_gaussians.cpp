#include "refine/trainable_gaussians.hpp"

#include <cstring>

namespace arapgs {

namespace {

// (k, width) tensor of rows `rows` of a per-Gaussian array with `width` floats per row.
torch::Tensor gather_rows(const Array<float>& a, const std::vector<int64_t>& rows, int64_t width) {
  torch::Tensor t = torch::empty({int64_t(rows.size()), width}, torch::kFloat32);
  float* dst = t.data_ptr<float>();
  for (size_t r = 0; r < rows.size(); ++r) std::memcpy(dst + r * width, a.data() + rows[r] * width, sizeof(float) * width);
  return t.requires_grad_(true);
}

void scatter_rows(const torch::Tensor& t, Array<float>& a, const std::vector<int64_t>& rows, int64_t width) {
  const torch::Tensor c = t.detach().contiguous();
  const float* src = c.data_ptr<float>();
  for (size_t r = 0; r < rows.size(); ++r) std::memcpy(a.data() + rows[r] * width, src + r * width, sizeof(float) * width);
}

}  // namespace

TrainableGaussians TrainableGaussians::gather(const GaussianScene& s, std::vector<int64_t> rows) {
  TrainableGaussians g;
  g.rows = std::move(rows);
  g.sh_degree = s.sh_degree;
  const int64_t rest = 3 * s.sh_rest_per_channel();
  g.means = gather_rows(s.means, g.rows, 3);
  g.log_scales = gather_rows(s.log_scales, g.rows, 3);
  g.rotations = gather_rows(s.rotations, g.rows, 4);
  g.opacity = gather_rows(s.opacity, g.rows, 1).view({-1}).detach().requires_grad_(true);
  g.f_dc = gather_rows(s.f_dc, g.rows, 3);
  g.f_rest = gather_rows(s.f_rest, g.rows, rest);
  return g;
}

void TrainableGaussians::scatter(GaussianScene& s) const {
  const int64_t rest = 3 * s.sh_rest_per_channel();
  scatter_rows(means, s.means, rows, 3);
  scatter_rows(log_scales, s.log_scales, rows, 3);
  scatter_rows(rotations, s.rotations, rows, 4);
  scatter_rows(opacity, s.opacity, rows, 1);
  scatter_rows(f_dc, s.f_dc, rows, 3);
  if (rest > 0) scatter_rows(f_rest, s.f_rest, rows, rest);
}

SplatSource TrainableGaussians::source() const {
  SplatSource src;
  src.count = int64_t(rows.size());
  src.rows = src.count;
  src.sh_degree = sh_degree;
  src.means = means.data_ptr<float>();
  src.log_scales = log_scales.data_ptr<float>();
  src.rotations = rotations.data_ptr<float>();
  src.opacity = opacity.data_ptr<float>();
  src.f_dc = f_dc.data_ptr<float>();
  src.f_rest = sh_degree > 0 ? f_rest.data_ptr<float>() : nullptr;
  return src;
}

}  // namespace arapgs
