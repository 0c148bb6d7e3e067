#include "metrics/dai.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"

namespace arapgs {

namespace {

struct Pixel {
  int x, y;
};

// Squared patch difference and the pixel count it is normalised by.
struct PatchSum {
  double sum = 0;
  double normaliser = 1;
};

int reflect_index(int i, int n) {
  if (n == 1) return 0;
  const int period = 2 * (n - 1);
  i %= period;
  if (i < 0) i += period;
  return i < n ? i : period - i;
}

int wrap_index(int i, int n) {
  i %= n;
  return i < 0 ? i + n : i;
}

double pixel_difference(const Image& a, Pixel pa, const Image& b, Pixel pb) {
  double s = 0;
  for (int c = 0; c < a.channels; ++c) {
    const double d = double(a.at(pa.x, pa.y, c)) - double(b.at(pb.x, pb.y, c));
    s += d * d;
  }
  return s;
}

PatchSum clipped_patch(const Image& o, Pixel p, const Image& e, Pixel q, int g) {
  const int x0 = std::max({-g, -p.x, -q.x}), x1 = std::min({g, o.width - 1 - p.x, e.width - 1 - q.x});
  const int y0 = std::max({-g, -p.y, -q.y}), y1 = std::min({g, o.height - 1 - p.y, e.height - 1 - q.y});
  PatchSum r;
  for (int dy = y0; dy <= y1; ++dy)
    for (int dx = x0; dx <= x1; ++dx) r.sum += pixel_difference(o, {p.x + dx, p.y + dy}, e, {q.x + dx, q.y + dy});
  r.normaliser = double(x1 - x0 + 1) * (y1 - y0 + 1);
  return r;
}

template <class IndexMap>
PatchSum mapped_patch(const Image& o, Pixel p, const Image& e, Pixel q, int g, IndexMap map) {
  PatchSum r;
  for (int dy = -g; dy <= g; ++dy)
    for (int dx = -g; dx <= g; ++dx)
      r.sum += pixel_difference(o, {map(p.x + dx, o.width), map(p.y + dy, o.height)}, e,
                                {map(q.x + dx, e.width), map(q.y + dy, e.height)});
  r.normaliser = double(2 * g + 1) * (2 * g + 1);
  return r;
}

// NumPy's a[start:stop] on an axis of length n, for 0 <= centre < n.
struct Slice {
  int start, length;
};
Slice numpy_slice(int centre, int g, int n) {
  auto clamp_index = [n](int i) {
    if (i < 0) i += n;
    return std::clamp(i, 0, n);
  };
  const int start = clamp_index(centre - g), stop = clamp_index(centre + g + 1);
  return {start, std::max(0, stop - start)};
}

// NumPy broadcasting of two axis lengths; -1 when they do not broadcast.
int broadcast_length(int a, int b) {
  if (a == b) return a;
  if (a == 1) return b;
  if (b == 1) return a;
  return -1;
}

PatchSum reference_patch(const Image& o, Pixel p, const Image& e, Pixel q, int g, int view, int handle) {
  const Slice ry = numpy_slice(p.y, g, o.height), rx = numpy_slice(p.x, g, o.width);
  const Slice ey = numpy_slice(q.y, g, e.height), ex = numpy_slice(q.x, g, e.width);
  const int ny = broadcast_length(ry.length, ey.length), nx = broadcast_length(rx.length, ex.length);
  if (ny < 0 || nx < 0)
    throw InputError("dai (border='reference'): view " + std::to_string(view) + " handle " + std::to_string(handle) +
                     ", gamma " + std::to_string(g) + ": patches of shapes (" + std::to_string(ry.length) + ", " +
                     std::to_string(rx.length) + ") and (" + std::to_string(ey.length) + ", " +
                     std::to_string(ex.length) + ") cannot be broadcast together, as in the reference "
                     "implementation; use border='clip', 'reflect' or 'wrap'");
  PatchSum r;
  for (int i = 0; i < ny; ++i)
    for (int j = 0; j < nx; ++j) {
      const Pixel a{rx.start + (rx.length == 1 ? 0 : j), ry.start + (ry.length == 1 ? 0 : i)};
      const Pixel b{ex.start + (ex.length == 1 ? 0 : j), ey.start + (ey.length == 1 ? 0 : i)};
      r.sum += pixel_difference(o, a, e, b);
    }
  r.normaliser = double(2 * g + 1) * (2 * g + 1);
  return r;
}

PatchSum patch_difference(const DaiView& v, Pixel p, Pixel q, int g, DaiBorder border, int view, int handle) {
  switch (border) {
    case DaiBorder::Clip: return clipped_patch(*v.original, p, *v.edited, q, g);
    case DaiBorder::Reflect: return mapped_patch(*v.original, p, *v.edited, q, g, reflect_index);
    case DaiBorder::Wrap: return mapped_patch(*v.original, p, *v.edited, q, g, wrap_index);
    case DaiBorder::Reference: return reference_patch(*v.original, p, *v.edited, q, g, view, handle);
  }
  return {};
}

// The pixel holding `uv` in `image`, or a reason why there is none.
bool pixel_of(const Eigen::Vector2d& uv, const Image& image, Pixel& px, std::string& reason) {
  if (!uv.allFinite()) {
    reason = "not in front of the camera (or not finite)";
    return false;
  }
  const double x = std::floor(uv.x()), y = std::floor(uv.y());
  if (x < 0 || y < 0 || x >= image.width || y >= image.height) {
    reason = "at (" + std::to_string(uv.x()) + ", " + std::to_string(uv.y()) + "), outside the " +
             std::to_string(image.width) + "x" + std::to_string(image.height) + " image";
    return false;
  }
  px = {int(x), int(y)};
  return true;
}

void check_inputs(const std::vector<DaiView>& views, const DaiOptions& o) {
  if (views.empty()) throw InputError("dai: no views given");
  if (o.gammas.empty()) throw InputError("dai: no gammas given");
  for (int g : o.gammas)
    if (g < 0) throw InputError("dai: gammas must be >= 0, got " + std::to_string(g));
  for (size_t v = 0; v < views.size(); ++v) {
    const DaiView& view = views[v];
    const std::string where = "dai: view " + std::to_string(v);
    if (!view.original || !view.edited) throw InputError(where + ": missing image");
    const Image &a = *view.original, &b = *view.edited;
    if (a.width != b.width || a.height != b.height || a.channels != b.channels)
      throw InputError(where + ": original and edited renders differ in size (" + std::to_string(a.width) + "x" +
                       std::to_string(a.height) + "x" + std::to_string(a.channels) + " vs " +
                       std::to_string(b.width) + "x" + std::to_string(b.height) + "x" +
                       std::to_string(b.channels) + ")");
    if (a.width <= 0 || a.height <= 0) throw InputError(where + ": empty image");
    if (view.handles.size() != view.targets.size())
      throw InputError(where + ": " + std::to_string(view.handles.size()) + " handles but " +
                       std::to_string(view.targets.size()) + " targets");
    if (view.handles.empty()) throw InputError(where + ": no handles");
  }
}

// The handle's pixel in the original and its target's in the edited render,
// or the reason there is none.
bool handle_pixels(const DaiView& v, size_t h, Pixel& p, Pixel& q, std::string& reason) {
  std::string why;
  if (!pixel_of(v.handles[h], *v.original, p, why)) return reason = "handle " + why, false;
  if (!pixel_of(v.targets[h], *v.edited, q, why)) return reason = "target " + why, false;
  return true;
}

// The usable (p, q) pairs of view v; the others raise or are recorded as skipped.
std::vector<std::pair<Pixel, Pixel>> usable_pairs(const DaiView& view, int v, const DaiOptions& o, DaiResult& r) {
  std::vector<std::pair<Pixel, Pixel>> pairs;
  for (size_t h = 0; h < view.handles.size(); ++h) {
    Pixel p, q;
    std::string reason;
    if (handle_pixels(view, h, p, q, reason)) {
      pairs.push_back({p, q});
    } else if (o.outside == DaiOutside::Error) {
      throw InputError("dai: view " + std::to_string(v) + " handle " + std::to_string(h) + ": " + reason +
                       " (pass outside='skip' to leave it out)");
    } else {
      r.skipped.push_back({v, int(h), reason});
    }
  }
  return pairs;
}

// sum_h |patch difference|^2 / normaliser for one view and gamma, normalised as asked.
double view_term(const DaiView& view, const std::vector<std::pair<Pixel, Pixel>>& pairs, int g,
                 const DaiOptions& o, int v) {
  double term = 0;
  for (size_t h = 0; h < pairs.size(); ++h) {
    const PatchSum s = patch_difference(view, pairs[h].first, pairs[h].second, g, o.border, v, int(h));
    term += s.sum / s.normaliser;
  }
  if (o.normalisation == DaiNormalisation::Reference) term /= double(pairs.size()) * double(pairs.size());
  return term;
}

}  // namespace

DaiResult dai(const std::vector<DaiView>& views, const DaiOptions& o) {
  check_inputs(views, o);
  DaiResult r;
  r.per_gamma.assign(o.gammas.size(), 0.0);
  r.per_view.assign(o.gammas.size(), std::vector<double>(views.size(), 0.0));
  r.handles_used.assign(views.size(), 0);
  for (size_t v = 0; v < views.size(); ++v) {
    const auto pairs = usable_pairs(views[v], int(v), o, r);
    r.handles_used[v] = int(pairs.size());
    if (pairs.empty()) continue;
    ++r.views_used;
    for (size_t gi = 0; gi < o.gammas.size(); ++gi)
      r.per_view[gi][v] = view_term(views[v], pairs, o.gammas[gi], o, int(v));
  }
  if (r.views_used == 0) throw InputError("dai: every handle was skipped; nothing to measure");
  for (size_t gi = 0; gi < o.gammas.size(); ++gi) {
    for (double t : r.per_view[gi]) r.per_gamma[gi] += t;
    r.per_gamma[gi] /= r.views_used;
    r.dai += r.per_gamma[gi];
  }
  r.dai /= double(o.gammas.size());
  return r;
}

std::vector<DaiView> project_dai_views(const std::vector<Camera>& cameras, const std::vector<Image>& originals,
                                       const std::vector<Image>& edited,
                                       const std::vector<Eigen::Vector3d>& handles_world,
                                       const std::vector<Eigen::Vector3d>& targets_world) {
  if (cameras.size() != originals.size())
    throw InputError("dai: " + std::to_string(cameras.size()) + " cameras for " + std::to_string(originals.size()) +
                     " views");
  if (edited.size() != originals.size())
    throw InputError("dai: " + std::to_string(originals.size()) + " original and " + std::to_string(edited.size()) +
                     " edited renders: give one of each per view");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Behind the camera (z <= 0): reported as outside, for an orthographic camera too (it is placed
  // behind what it sees, as for rendering).
  auto project = [nan](const Camera& c, const Eigen::Vector3d& X) -> Eigen::Vector2d {
    const Eigen::Vector3d pc = c.to_camera(X);
    if (!(pc.z() > 0)) return {nan, nan};
    return c.pixel_of(pc);
  };
  std::vector<DaiView> views(cameras.size());
  for (size_t v = 0; v < cameras.size(); ++v) {
    views[v].original = &originals[v];
    views[v].edited = &edited[v];
    for (const auto& X : handles_world) views[v].handles.push_back(project(cameras[v], X));
    for (const auto& X : targets_world) views[v].targets.push_back(project(cameras[v], X));
  }
  return views;
}

}  // namespace arapgs
