#include "io/scene_columns.hpp"

#include <algorithm>
#include <string>

#include "core/errors.hpp"

namespace arapgs {

namespace {
// Gaussians per block: a block's rows (count x 1024 floats) and its slice of the attribute stay in
// cache while the block is transposed.
constexpr int64_t kBlock = 1024;
}  // namespace

void check_column_range(const GaussianScene& scene, Attribute a, int first, int count, const char* what) {
  const int width = attribute_width(scene, a);
  if (a == Attribute::Normals && !scene.has_normals)
    throw InputError(std::string(what) + ": the scene has no normals");
  if (first < 0 || count < 0 || first + count > width)
    throw InputError(std::string(what) + ": components " + std::to_string(first) + " .. " +
                     std::to_string(first + count - 1) + " of an attribute with " + std::to_string(width));
}

void scene_columns_to_rows(const GaussianScene& scene, Attribute a, int first, int count, float* rows) {
  check_column_range(scene, a, first, count, "scene_columns_to_rows");
  const int64_t n = scene.count;
  const int width = attribute_width(scene, a);
  const float* data = attribute_data(scene, a);
#pragma omp parallel for schedule(static)
  for (int64_t b = 0; b < (n + kBlock - 1) / kBlock; ++b) {
    const int64_t g0 = b * kBlock, g1 = std::min(n, g0 + kBlock);
    for (int r = 0; r < count; ++r) {
      float* row = rows + static_cast<size_t>(r) * n;
      for (int64_t g = g0; g < g1; ++g) row[g] = data[g * width + first + r];
    }
  }
}

void rows_to_scene_columns(const float* rows, Attribute a, int first, int count, GaussianScene& scene) {
  check_column_range(scene, a, first, count, "rows_to_scene_columns");
  const int64_t n = scene.count;
  const int width = attribute_width(scene, a);
  float* data = attribute_data(scene, a);
#pragma omp parallel for schedule(static)
  for (int64_t b = 0; b < (n + kBlock - 1) / kBlock; ++b) {
    const int64_t g0 = b * kBlock, g1 = std::min(n, g0 + kBlock);
    for (int r = 0; r < count; ++r) {
      const float* row = rows + static_cast<size_t>(r) * n;
      for (int64_t g = g0; g < g1; ++g) data[g * width + first + r] = row[g];
    }
  }
}

}  // namespace arapgs
