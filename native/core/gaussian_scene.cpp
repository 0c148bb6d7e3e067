#include "core/gaussian_scene.hpp"

#include <cstring>

#include "core/errors.hpp"

namespace arapgs {

void GaussianScene::allocate(int64_t n, int degree, bool normals_present) {
  if (n < 0) throw InputError("Gaussian count must be >= 0, got " + std::to_string(n));
  if (degree < 0 || degree > 3)
    throw InputError("SH degree must be 0..3, got " + std::to_string(degree));
  count = n;
  sh_degree = degree;
  has_normals = normals_present;
  const size_t un = static_cast<size_t>(n);
  means.resize(un * 3);
  normals.resize(normals_present ? un * 3 : 0);
  f_dc.resize(un * 3);
  f_rest.resize(un * 3 * static_cast<size_t>(sh_rest_per_channel()));
  opacity.resize(un);
  log_scales.resize(un * 3);
  rotations.resize(un * 4);
}

size_t GaussianScene::memory_bytes() const {
  size_t bytes = sizeof(float) * (means.size() + normals.size() + f_dc.size() + f_rest.size() +
                                  opacity.size() + log_scales.size() + rotations.size());
  for (const auto& e : extras) bytes += e.data.size();
  return bytes;
}

namespace {
template <class Vec>
void keep_rows_of(Vec& v, const std::vector<uint8_t>& keep, size_t row_elems) {
  if (row_elems == 0) return;
  size_t out = 0;
  for (size_t i = 0; i < keep.size(); ++i) {
    if (!keep[i]) continue;
    if (out != i)
      std::memmove(v.data() + out * row_elems, v.data() + i * row_elems,
                   row_elems * sizeof(v[0]));
    ++out;
  }
  v.resize(out * row_elems);
}
}  // namespace

void GaussianScene::keep_rows(const std::vector<uint8_t>& keep) {
  if (keep.size() != static_cast<size_t>(count))
    throw InputError("keep_rows: mask has " + std::to_string(keep.size()) + " entries, scene has " +
                     std::to_string(count));
  const size_t m = 3 * static_cast<size_t>(sh_rest_per_channel());
  keep_rows_of(means, keep, 3);
  if (has_normals) keep_rows_of(normals, keep, 3);
  keep_rows_of(f_dc, keep, 3);
  keep_rows_of(f_rest, keep, m);
  keep_rows_of(opacity, keep, 1);
  keep_rows_of(log_scales, keep, 3);
  keep_rows_of(rotations, keep, 4);
  for (auto& e : extras) keep_rows_of(e.data, keep, scalar_size(e.type));
  int64_t kept = 0;
  for (uint8_t k : keep) kept += k ? 1 : 0;
  count = kept;
}

void GaussianScene::check_consistent(const std::string& what) const {
  const size_t n = static_cast<size_t>(count);
  auto expect = [&](const char* name, size_t got, size_t want) {
    if (got != want)
      throw InputError(what + ": array '" + name + "' has " + std::to_string(got) +
                       " values, expected " + std::to_string(want));
  };
  expect("means", means.size(), n * 3);
  expect("normals", normals.size(), has_normals ? n * 3 : 0);
  expect("f_dc", f_dc.size(), n * 3);
  expect("f_rest", f_rest.size(), n * 3 * static_cast<size_t>(sh_rest_per_channel()));
  expect("opacity", opacity.size(), n);
  expect("log_scales", log_scales.size(), n * 3);
  expect("rotations", rotations.size(), n * 4);
  for (const auto& e : extras) expect(e.name.c_str(), e.data.size(), n * scalar_size(e.type));
}

GaussianScene with_sh_degree(const GaussianScene& scene, int degree) {
  GaussianScene out;
  out.allocate(scene.count, degree, scene.has_normals);
  const size_t n = static_cast<size_t>(scene.count);
  std::memcpy(out.means.data(), scene.means.data(), n * 3 * sizeof(float));
  if (scene.has_normals) std::memcpy(out.normals.data(), scene.normals.data(), n * 3 * sizeof(float));
  std::memcpy(out.f_dc.data(), scene.f_dc.data(), n * 3 * sizeof(float));
  std::memcpy(out.opacity.data(), scene.opacity.data(), n * sizeof(float));
  std::memcpy(out.log_scales.data(), scene.log_scales.data(), n * 3 * sizeof(float));
  std::memcpy(out.rotations.data(), scene.rotations.data(), n * 4 * sizeof(float));
  const size_t m_in = size_t(scene.sh_rest_per_channel()), m_out = size_t(out.sh_rest_per_channel());
  for (size_t i = 0; i < n; ++i)
    for (size_t c = 0; c < 3; ++c)
      for (size_t k = 0; k < m_out; ++k)
        out.f_rest[(i * 3 + c) * m_out + k] = k < m_in ? scene.f_rest[(i * 3 + c) * m_in + k] : 0.0f;
  out.extras = scene.extras;
  return out;
}

}  // namespace arapgs
