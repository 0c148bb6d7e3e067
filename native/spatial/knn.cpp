#include "spatial/knn.hpp"

#define NANOFLANN_FIRST_MATCH  // deterministic ties: lower index first
#include <nanoflann.hpp>

#include <string>
#include <vector>

#include "core/array.hpp"
#include "core/errors.hpp"
#include "spatial/morton.hpp"

namespace arapgs {

namespace {
struct PointCloud {
  Array<float> xyz;
  size_t kdtree_get_point_count() const { return xyz.size() / 3; }
  float kdtree_get_pt(size_t i, size_t d) const { return xyz[3 * i + d]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};
// nanoflann 1.5 renamed SearchParams (Debian 12 ships 1.4.2, Debian 13 ships 1.7.1).
#if NANOFLANN_VERSION >= 0x150
using SearchParameters = nanoflann::SearchParameters;
#else
using SearchParameters = nanoflann::SearchParams;
#endif
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointCloud>, PointCloud, 3,
                                                 uint32_t>;
}  // namespace

struct KnnIndex::Impl {
  PointCloud cloud;
  std::unique_ptr<Tree> tree;
};

KnnIndex::KnnIndex(const float* points, int64_t n) : impl_(std::make_unique<Impl>()) {
  if (n <= 0) throw InputError("kNN index: needs at least one point, got " + std::to_string(n));
  if (n > int64_t(INT32_MAX)) throw InputError("kNN index: too many points (" + std::to_string(n) + ")");
  impl_->cloud.xyz.assign(points, points + 3 * n);
  impl_->tree = std::make_unique<Tree>(3, impl_->cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
}

KnnIndex::~KnnIndex() = default;

int64_t KnnIndex::size() const { return static_cast<int64_t>(impl_->cloud.kdtree_get_point_count()); }

void KnnIndex::query(const float* queries, int64_t m, int k, int32_t* indices, float* dist2) const {
  if (k < 1 || k > size())
    throw InputError("kNN query: k must be in 1.." + std::to_string(size()) + ", got " + std::to_string(k));
  const std::vector<int64_t> order = morton_order(queries, m);
  const Tree& tree = *impl_->tree;
#pragma omp parallel
  {
    std::vector<uint32_t> idx(static_cast<size_t>(k));
    std::vector<float> d2(static_cast<size_t>(k));
#pragma omp for schedule(dynamic, 1024)
    for (int64_t o = 0; o < m; ++o) {
      const int64_t q = order[o];
      nanoflann::KNNResultSet<float, uint32_t> result(static_cast<size_t>(k));
      result.init(idx.data(), d2.data());
      tree.findNeighbors(result, queries + 3 * q, SearchParameters());
      for (int j = 0; j < k; ++j) {
        indices[q * k + j] = static_cast<int32_t>(idx[j]);
        dist2[q * k + j] = d2[j];
      }
    }
  }
}

}  // namespace arapgs
