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

Image area_downsample(const Image& image, int s) {
  if (s == 1) return image;
  const int w = image.width / s, h = image.height / s, c = image.channels;
  Image out(w, h, c);
  const float norm = 1.f / float(s * s);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) {
        float sum = 0;
        for (int dy = 0; dy < s; ++dy)
          for (int dx = 0; dx < s; ++dx) sum += image.data[(size_t(y * s + dy) * image.width + x * s + dx) * c + k];
        out.data[(size_t(y) * w + x) * c + k] = sum * norm;
      }
  return out;
}

void update_supervision(const std::vector<int>& views, std::vector<RefineView>& all, const SplatSource* sources,
                        int source_count, const ImagePrior& prior, const RenderOptions& options, int context,
                        bool full_resolution, RenderWorkspace& ws) {
  const int s = prior.scale();
  const int render_scale = full_resolution ? 1 : s;  // view pixels per rendered pixel
  std::vector<Image> renders;
  std::vector<PixelRect> rects;
  for (int v : views) {
    const Camera camera = downscaled_camera(all[v].camera, render_scale);
    rects.push_back(low_rect(all[v].rect, camera, render_scale, context));
    renders.push_back(render_clamped(sources, source_count, camera, options, rects.back(), ws));
  }
  const std::vector<Image> enhanced = prior.enhance(renders);
  if (enhanced.size() != renders.size())
    throw InputError(prior.describe() + ": returned " + std::to_string(enhanced.size()) + " images for " +
                     std::to_string(renders.size()));
  for (size_t i = 0; i < views.size(); ++i) {
    check_enhanced(renders[i], enhanced[i], s, prior.describe());
    RefineView& view = all[views[i]];
    Image averaged;
    const Image* sr = &enhanced[i];
    if (render_scale != s) {
      averaged = area_downsample(enhanced[i], s);
      sr = &averaged;
    }
    merge_supervision(view.supervision, view.gt, view.mask, *sr, render_scale * rects[i].x0,
                      render_scale * rects[i].y0, view.rect);
  }
}

}  // namespace arapgs
