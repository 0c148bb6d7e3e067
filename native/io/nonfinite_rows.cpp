#include "io/nonfinite_rows.hpp"

#include <cmath>
#include <vector>

#include "core/errors.hpp"
#include "io/ply_schema.hpp"

namespace arapgs {

int64_t handle_nonfinite_rows(GaussianScene& s, bool drop, const std::string& path) {
  const Attribute attrs[] = {Attribute::Means, Attribute::Normals, Attribute::FDc, Attribute::FRest,
                             Attribute::Opacity, Attribute::LogScales, Attribute::Rotations};
  const char* names[] = {"positions", "normals", "f_dc", "f_rest", "opacity", "scales", "rotations"};
  std::vector<uint8_t> bad(static_cast<size_t>(s.count), 0);
  int64_t bad_by_attr[7] = {0};
  for (int a = 0; a < 7; ++a) {
    const int w = attribute_width(s, attrs[a]);
    if (w == 0 || (attrs[a] == Attribute::Normals && !s.has_normals)) continue;
    const float* d = attribute_data(s, attrs[a]);
    int64_t n_bad = 0;
#pragma omp parallel for schedule(static) reduction(+ : n_bad)
    for (int64_t i = 0; i < s.count; ++i) {
      bool ok = true;
      for (int k = 0; k < w; ++k) ok &= std::isfinite(d[i * w + k]);
      if (!ok) { bad[i] = 1; ++n_bad; }
    }
    bad_by_attr[a] = n_bad;
  }
  int64_t total = 0;
  for (uint8_t b : bad) total += b;
  if (total == 0) return 0;
  if (!drop) {
    std::string where;
    for (int a = 0; a < 7; ++a)
      if (bad_by_attr[a]) where += (where.empty() ? "" : ", ") + std::string(names[a]);
    throw InputError(path + ": " + std::to_string(total) + " of " + std::to_string(s.count) +
                     " Gaussians have non-finite values (NaN or Inf) in " + where +
                     "; load with drop_nonfinite=True (CLI: --drop-nonfinite) to drop them");
  }
  for (auto& b : bad) b = !b;
  s.keep_rows(bad);
  return total;
}

}  // namespace arapgs
