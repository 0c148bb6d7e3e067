#include "refine/rasterize_function.hpp"

#include "render/rasterizer.hpp"

namespace arapgs {

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

SplatSource tensor_source(const variable_list& p, int sh_degree) {
  SplatSource s;
  s.count = s.rows = p[0].size(0);
  s.sh_degree = sh_degree;
  s.means = p[0].data_ptr<float>();
  s.log_scales = p[1].data_ptr<float>();
  s.rotations = p[2].data_ptr<float>();
  s.opacity = p[3].data_ptr<float>();
  s.f_dc = p[4].data_ptr<float>();
  s.f_rest = sh_degree > 0 ? p[5].data_ptr<float>() : nullptr;
  return s;
}

struct RasterizeFunction : torch::autograd::Function<RasterizeFunction> {
  // params: means, log_scales, rotations, opacity, f_dc, f_rest (contiguous float32).
  static variable_list forward(AutogradContext* ctx, torch::Tensor means, torch::Tensor log_scales,
                               torch::Tensor rotations, torch::Tensor opacity, torch::Tensor f_dc,
                               torch::Tensor f_rest, int64_t call_address, int64_t sh_degree) {
    auto* call = reinterpret_cast<RasterizeCall*>(call_address);
    const variable_list params{means, log_scales, rotations, opacity, f_dc, f_rest};
    const SplatSource sources[2] = {call->fixed, tensor_source(params, int(sh_degree))};
    const PixelRect r = render_rect(call->camera, call->options);
    torch::Tensor rgb = torch::empty({r.height(), r.width(), 3}, torch::kFloat32);
    render_forward(sources, 2, call->camera, call->options, *call->workspace, {rgb.data_ptr<float>(), nullptr, nullptr});
    ctx->saved_data["call"] = call_address;
    ctx->saved_data["sh_degree"] = sh_degree;
    ctx->save_for_backward(params);
    return {rgb};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grad_outputs) {
    auto* call = reinterpret_cast<RasterizeCall*>(ctx->saved_data["call"].toInt());
    const bool has_rest = ctx->saved_data["sh_degree"].toInt() > 0;
    const variable_list params = ctx->get_saved_variables();
    variable_list grads;
    for (const auto& p : params) grads.push_back(torch::zeros_like(p));
    const torch::Tensor v_rgb = grad_outputs[0].to(torch::kFloat32).contiguous();
    SplatGradients g[2];
    g[1].v_means = grads[0].data_ptr<float>();
    g[1].v_log_scales = grads[1].data_ptr<float>();
    g[1].v_rotations = grads[2].data_ptr<float>();
    g[1].v_opacity = grads[3].data_ptr<float>();
    g[1].v_f_dc = grads[4].data_ptr<float>();
    g[1].v_f_rest = has_rest ? grads[5].data_ptr<float>() : nullptr;
    render_backward(*call->workspace, v_rgb.data_ptr<float>(), nullptr, g, 2);
    grads.push_back(torch::Tensor());  // call_address
    grads.push_back(torch::Tensor());  // sh_degree
    return grads;
  }
};

}  // namespace

torch::Tensor rasterize(const TrainableGaussians& g, RasterizeCall& call) {
  return RasterizeFunction::apply(g.means, g.log_scales, g.rotations, g.opacity, g.f_dc, g.f_rest,
                                  reinterpret_cast<int64_t>(&call), int64_t(g.sh_degree))[0];
}

}  // namespace arapgs
