#include "camera/colmap_camera_model.hpp"

#include <algorithm>
#include <cmath>

namespace arapgs {

namespace {

// Ids, names and parameter counts as COLMAP defines them (src/colmap/sensor/models.h).
const ColmapCameraModel kModels[] = {
    {0, "SIMPLE_PINHOLE", 3, true, false, "f, cx, cy"},
    {1, "PINHOLE", 4, false, false, "fx, fy, cx, cy"},
    {2, "SIMPLE_RADIAL", 4, true, false, "f, cx, cy, k"},
    {3, "RADIAL", 5, true, false, "f, cx, cy, k1, k2"},
    {4, "OPENCV", 8, false, false, "fx, fy, cx, cy, k1, k2, p1, p2"},
    {5, "OPENCV_FISHEYE", 8, false, true, "fx, fy, cx, cy, k1, k2, k3, k4"},
    {6, "FULL_OPENCV", 12, false, false, "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6"},
    {7, "FOV", 5, false, true, "fx, fy, cx, cy, omega"},
    {8, "SIMPLE_RADIAL_FISHEYE", 4, true, true, "f, cx, cy, k"},
    {9, "RADIAL_FISHEYE", 5, true, true, "f, cx, cy, k1, k2"},
    {10, "THIN_PRISM_FISHEYE", 12, false, true, "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1"},
    {11, "RAD_TAN_THIN_PRISM_FISHEYE", 16, false, true,
     "fx, fy, cx, cy, k0, k1, k2, k3, k4, k5, p0, p1, s0, s1, s2, s3"},
};

// Applies the perspective distortion of SIMPLE_RADIAL / RADIAL / OPENCV / FULL_OPENCV
// to normalised image coordinates (x, y); false for other models.
bool distort_normalized(const ColmapCameraModel& m, const std::vector<double>& p, double& x, double& y) {
  const double r2 = x * x + y * y;
  double radial = 1, dx = 0, dy = 0;
  switch (m.id) {
    case 2: radial = 1 + p[3] * r2; break;
    case 3: radial = 1 + p[3] * r2 + p[4] * r2 * r2; break;
    case 4:
    case 6: {
      const double k1 = p[4], k2 = p[5], p1 = p[6], p2 = p[7];
      radial = 1 + k1 * r2 + k2 * r2 * r2;
      if (m.id == 6) {
        const double r6 = r2 * r2 * r2;
        radial = (1 + k1 * r2 + k2 * r2 * r2 + p[8] * r6) / (1 + p[9] * r2 + p[10] * r2 * r2 + p[11] * r6);
      }
      dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
      dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
      break;
    }
    default: return false;
  }
  const double xd = x * radial + dx, yd = y * radial + dy;
  x = xd;
  y = yd;
  return true;
}

}  // namespace

const ColmapCameraModel* find_colmap_model(const std::string& name) {
  for (const auto& m : kModels)
    if (name == m.name) return &m;
  return nullptr;
}

const ColmapCameraModel* find_colmap_model(int id) {
  for (const auto& m : kModels)
    if (id == m.id) return &m;
  return nullptr;
}

std::string known_colmap_models() {
  std::string s;
  for (const auto& m : kModels) s += (s.empty() ? "" : ", ") + std::string(m.name);
  return s;
}

PinholeIntrinsics pinhole_part(const ColmapCameraModel& m, const std::vector<double>& p) {
  if (m.one_focal) return {p[0], p[0], p[1], p[2]};
  return {p[0], p[1], p[2], p[3]};
}

bool has_distortion(const ColmapCameraModel& m, const std::vector<double>& p) {
  const size_t first = m.one_focal ? 3 : 4;
  return std::any_of(p.begin() + first, p.end(), [](double v) { return v != 0.0; });
}

double corner_distortion_pixels(const ColmapCameraModel& m, const std::vector<double>& p, int width,
                                int height) {
  const PinholeIntrinsics k = pinhole_part(m, p);
  double worst = 0;
  for (double u : {0.0, double(width)})
    for (double v : {0.0, double(height)}) {
      double x = (u - k.cx) / k.fx, y = (v - k.cy) / k.fy;
      const double x0 = x, y0 = y;
      if (!distort_normalized(m, p, x, y)) return -1;
      worst = std::max(worst, std::hypot((x - x0) * k.fx, (y - y0) * k.fy));
    }
  return worst;
}

}  // namespace arapgs
