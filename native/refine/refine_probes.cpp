#include "refine/refine_probes.hpp"

#include <algorithm>
#include <cstring>

#include "core/errors.hpp"
#include "refine/image_tensor.hpp"
#include "refine/photometric_loss.hpp"
#include "refine/rasterize_function.hpp"
#include "refine/refine_inputs.hpp"
#include "refine/trainable_gaussians.hpp"
#include "render/rasterizer.hpp"

namespace arapgs {

namespace {

// (h, w, 3) tensor copy of an image.
torch::Tensor hwc_tensor(const Image& img) {
  return torch::from_blob(const_cast<float*>(img.data.data()), {img.height, img.width, img.channels}, torch::kFloat32)
      .clone();
}

std::vector<float> to_vector(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

void check_same_rgb(const Image& a, const Image& b, const char* what) {
  if (a.channels != 3 || b.channels != 3 || a.width != b.width || a.height != b.height)
    throw InputError(std::string(what) + ": expected two RGB images of the same size");
}

}  // namespace

double ssim_value(const Image& a, const Image& b) {
  check_same_rgb(a, b, "ssim");
  torch::NoGradGuard no_grad;
  return ssim(hwc_tensor(a), hwc_tensor(b)).item<double>();
}

double photometric_loss_value(const Image& render, const Image& target, double lambda_dssim, Image* gradient) {
  check_same_rgb(render, target, "photometric_loss");
  torch::Tensor x = hwc_tensor(render).requires_grad_(gradient != nullptr);
  torch::Tensor loss = photometric_loss(x, hwc_tensor(target), lambda_dssim);
  if (gradient) {
    loss.backward();
    *gradient = Image(render.width, render.height, 3);
    std::memcpy(gradient->data.data(), x.grad().contiguous().data_ptr<float>(), sizeof(float) * gradient->data.size());
  }
  return loss.item<double>();
}

double refinement_loss_gradients(const GaussianScene& scene, const std::vector<int64_t>& rows, const Camera& camera,
                                 const RenderOptions& options, const Image& target, double lambda_dssim,
                                 AttributeGradients* gradients) {
  for (int64_t r : rows)
    if (r < 0 || r >= scene.count) throw InputError("rows: " + std::to_string(r) + " is outside the scene");
  TrainableGaussians g = TrainableGaussians::gather(scene, rows);
  std::vector<int64_t> sorted = rows;
  std::sort(sorted.begin(), sorted.end());
  const std::vector<int64_t> fixed = other_rows(sorted, scene.count);
  RenderWorkspace ws;
  RasterizeCall call{splat_source(scene, fixed.data(), int64_t(fixed.size())), camera, options, &ws};
  const PixelRect r = render_rect(camera, options);
  if (target.width != r.width() || target.height != r.height() || target.channels != 3)
    throw InputError("target: expected a " + std::to_string(r.width()) + "x" + std::to_string(r.height()) +
                     "x3 image (the render rect)");
  torch::Tensor loss = photometric_loss(rasterize(g, call), hwc_tensor(target), lambda_dssim);
  loss.backward();
  if (gradients) {
    gradients->means = to_vector(g.means.grad());
    gradients->log_scales = to_vector(g.log_scales.grad());
    gradients->rotations = to_vector(g.rotations.grad());
    gradients->opacity = to_vector(g.opacity.grad());
    gradients->f_dc = to_vector(g.f_dc.grad());
    gradients->f_rest = g.sh_degree > 0 ? to_vector(g.f_rest.grad()) : std::vector<float>{};
  }
  return loss.item<double>();
}

}  // namespace arapgs
