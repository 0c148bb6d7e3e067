#include "refine/dataset_update.hpp"

#include <algorithm>

#include "core/errors.hpp"
#include "refine/supervision_merge.hpp"
#include "render/rasterizer.hpp"

namespace arapgs {

ViewCycle::ViewCycle(std::vector<int> views, uint64_t seed) : views_(std::move(views)), rng_(seed) {}

std::vector<int> ViewCycle::next(int n) {
  std::vector<int> out;
  if (views_.empty()) return out;
  n = std::min<int>(n, int(views_.size()));
  auto taken = [&out](int v) { return std::find(out.begin(), out.end(), v) != out.end(); };
  while (int(out.size()) < n) {
    if (position_ == order_.size()) {
      order_ = views_;
      std::shuffle(order_.begin(), order_.end(), rng_);
      position_ = 0;
    }
    // A new pass may start with a view this draw already has: take the pass's next free view
    // instead and leave that one for later in the pass, so no view loses its turn.
    size_t pick = position_;
    while (taken(order_[pick])) ++pick;
    std::swap(order_[position_], order_[pick]);
    out.push_back(order_[position_++]);
  }
  return out;
}

Camera downscaled_camera(const Camera& c, int s) {
  Camera low = c;
  low.width = (c.width + s - 1) / s;
  low.height = (c.height + s - 1) / s;
  low.fx = c.fx / s, low.fy = c.fy / s, low.cx = c.cx / s, low.cy = c.cy / s;
  return low;
}

namespace {

// The low-resolution rect whose enhancement covers `rect`, grown by `context`.
PixelRect low_rect(const PixelRect& rect, const Camera& low, int s, int context) {
  return PixelRect{std::max(0, rect.x0 / s - context), std::max(0, rect.y0 / s - context),
                   std::min(low.width, (rect.x1 + s - 1) / s + context),
                   std::min(low.height, (rect.y1 + s - 1) / s + context)};
}

Image render_clamped(const SplatSource* sources, int count, const Camera& camera, RenderOptions options,
                     const PixelRect& rect, RenderWorkspace& ws) {
  options.use_rect = true;
  options.rect = rect;
  options.depth = false;
  Image rgb(rect.width(), rect.height(), 3);
  render_forward(sources, count, camera, options, ws, {rgb.data.data(), nullptr, nullptr});
  for (float& v : rgb.data) v = std::min(1.f, std::max(0.f, v));
  return rgb;
}

}  // namespace

void update_supervision(const std::vector<int>& views, std::vector<RefineView>& all, const SplatSource* sources,
                        int source_count, const ImagePrior& prior, const RenderOptions& options, int context,
                        RenderWorkspace& ws) {
  const int s = prior.scale();
  std::vector<Image> renders;
  std::vector<PixelRect> rects;
  for (int v : views) {
    const Camera low = downscaled_camera(all[v].camera, s);
    rects.push_back(low_rect(all[v].rect, low, s, context));
    renders.push_back(render_clamped(sources, source_count, low, options, rects.back(), ws));
  }
  const std::vector<Image> enhanced = prior.enhance(renders);
  if (enhanced.size() != renders.size())
    throw InputError(prior.describe() + ": returned " + std::to_string(enhanced.size()) + " images for " +
                     std::to_string(renders.size()));
  for (size_t i = 0; i < views.size(); ++i) {
    check_enhanced(renders[i], enhanced[i], s, prior.describe());
    RefineView& view = all[views[i]];
    merge_supervision(view.supervision, view.gt, view.mask, enhanced[i], s * rects[i].x0, s * rects[i].y0, view.rect);
  }
}

}  // namespace arapgs
