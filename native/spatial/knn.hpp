// k-nearest-neighbour search over a fixed set of 3D points (a k-d tree).
#pragma once

#include <cstdint>
#include <memory>

namespace arapgs {

class KnnIndex {
 public:
  // Indexes `n` points given as n x 3 row-major floats (copied).
  KnnIndex(const float* points, int64_t n);
  ~KnnIndex();
  KnnIndex(const KnnIndex&) = delete;
  KnnIndex& operator=(const KnnIndex&) = delete;

  int64_t size() const;

  // For each of the `m` queries (m x 3 row-major), the `k` nearest indexed
  // points in ascending distance (equal distances: lower index first; which
  // of several points tied at the k-th distance is kept is decided by the tree,
  // deterministically):
  // indices (m x k) and squared Euclidean distances (m x k). Requires
  // 1 <= k <= size(). Queries are processed in Morton order for cache
  // locality, in parallel; the result does not depend on the thread count.
  void query(const float* queries, int64_t m, int k, int32_t* indices, float* dist2) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arapgs
