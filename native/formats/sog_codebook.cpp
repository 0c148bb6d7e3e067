#include "formats/sog_codebook.hpp"

#include <omp.h>

#define NANOFLANN_FIRST_MATCH  // deterministic ties: lower index first
#include <nanoflann.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <limits>
#include <random>
#include <unordered_set>

namespace arapgs {

namespace {

// ---------------------------------------------------------------- 1-D codebook

// Bin width (max − min) / 2^16: far below the gaps of a 256-entry codebook, and the
// histogram (768 KiB) stays in cache while 3N values are counted into it.
constexpr int kHistogramBins = 1 << 16;
constexpr int kLloydSteps = 100;

// The non-empty bins of a uniform histogram: how many values each holds and their mean, ascending.
struct Histogram {
  std::vector<double> mean;
  std::vector<double> count;
};

Histogram histogram_of(const float* values, int64_t n, double lo, double hi) {
  std::vector<uint32_t> count(kHistogramBins, 0);
  std::vector<double> sum(kHistogramBins, 0.0);
  const double per_unit = kHistogramBins / (hi - lo);
  for (int64_t i = 0; i < n; ++i) {
    const double v = values[i];
    const int bin = std::min(kHistogramBins - 1, int((v - lo) * per_unit));
    ++count[size_t(bin)];
    sum[size_t(bin)] += v;
  }
  Histogram h;
  for (int b = 0; b < kHistogramBins; ++b)
    if (count[size_t(b)]) {
      h.mean.push_back(sum[size_t(b)] / count[size_t(b)]);
      h.count.push_back(count[size_t(b)]);
    }
  return h;
}

// The optimal k-partition (least squared error) of the histogram's bins merged into
// runs of about equal counts (at most 2·kSeedGroups runs, none wider than 1/kSeedGroups of the range): the classic 1-D k-means dynamic
// programme, with divide-and-conquer over the monotone split points, so about
// k·G·log G range costs. Its run means seed Lloyd's refinement over the full bins,
// which Lloyd alone (from quantiles) reaches far too slowly in 1-D.
constexpr int kSeedGroups = 2048;

struct RangeCost {
  std::vector<double> w, wx, wxx;  // prefix sums over groups
  double cost(size_t a, size_t b) const {  // groups a..b-1
    const double n = w[b] - w[a];
    if (n <= 0) return 0;
    const double sx = wx[b] - wx[a];
    return std::max(0.0, (wxx[b] - wxx[a]) - sx * sx / n);
  }
  double mean(size_t a, size_t b) const { return (wx[b] - wx[a]) / (w[b] - w[a]); }
};

RangeCost grouped_prefix_sums(const Histogram& h, int groups) {
  double total = 0;
  for (double c : h.count) total += c;
  RangeCost r;
  r.w.push_back(0), r.wx.push_back(0), r.wxx.push_back(0);
  // A run also ends where it would span more than 1/groups of the range: sparse
  // tails then keep runs narrow enough for the optimum to give them entries.
  const double max_span = (h.mean.back() - h.mean.front()) / groups;
  double w = 0, wx = 0, wxx = 0, seen = 0, run_start = h.mean.front();
  size_t made = 0;
  for (size_t b = 0; b < h.mean.size(); ++b) {
    w += h.count[b], wx += h.count[b] * h.mean[b], wxx += h.count[b] * h.mean[b] * h.mean[b];
    seen += h.count[b];
    const bool last = b + 1 == h.mean.size();
    if (last || seen >= total * double(made + 1) / groups || h.mean[b + 1] - run_start > max_span) {
      run_start = last ? 0 : h.mean[b + 1];
      r.w.push_back(w), r.wx.push_back(wx), r.wxx.push_back(wxx);
      ++made;
    }
  }
  return r;
}

void best_splits(const RangeCost& r, const std::vector<double>& prev, std::vector<double>& cur, std::vector<int>& from,
                 size_t lo, size_t hi, size_t opt_lo, size_t opt_hi) {
  if (lo > hi) return;
  const size_t j = (lo + hi) / 2;
  double best = std::numeric_limits<double>::infinity();
  size_t best_s = opt_lo;
  for (size_t s = opt_lo; s <= std::min(j - 1, opt_hi); ++s) {  // the last run is groups s..j-1
    const double c = prev[s] + r.cost(s, j);
    if (c < best) best = c, best_s = s;
  }
  cur[j] = best;
  from[j] = int(best_s);
  if (j > lo) best_splits(r, prev, cur, from, lo, j - 1, opt_lo, best_s);
  best_splits(r, prev, cur, from, j + 1, hi, best_s, opt_hi);
}

std::vector<double> optimal_seeds(const Histogram& h, int k) {
  const RangeCost r = grouped_prefix_sums(h, std::min<int>(kSeedGroups, int(h.mean.size())));
  const size_t g = r.w.size() - 1;
  const size_t runs = std::min<size_t>(size_t(k), g);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> prev(g + 1, inf), cur(g + 1, inf);
  std::vector<std::vector<int>> from(runs + 1, std::vector<int>(g + 1, 0));
  for (size_t j = 1; j <= g; ++j) prev[j] = r.cost(0, j);
  for (size_t m = 2; m <= runs; ++m) {
    std::fill(cur.begin(), cur.end(), inf);
    best_splits(r, prev, cur, from[m], m, g, m - 1, g - 1);
    prev.swap(cur);
  }
  std::vector<double> seeds(runs);
  size_t end = g;
  for (size_t m = runs; m >= 1; --m) {
    const size_t start = m > 1 ? size_t(from[m][end]) : 0;
    seeds[m - 1] = r.mean(start, end);
    end = start;
  }
  while (seeds.size() < size_t(k)) seeds.push_back(seeds.back());
  return seeds;
}

// Lloyd's algorithm over the histogram's bins: each centroid's cluster is the run
// of bins between the midpoints to its neighbours, found by binary search; its
// new value the mean of that run, from prefix sums.
void lloyd_refine(const Histogram& h, std::vector<double>& centroids, double range) {
  const size_t bins = h.mean.size();
  std::vector<double> sum_w(bins + 1, 0.0), sum_wx(bins + 1, 0.0);
  for (size_t b = 0; b < bins; ++b) {
    sum_w[b + 1] = sum_w[b] + h.count[b];
    sum_wx[b + 1] = sum_wx[b] + h.count[b] * h.mean[b];
  }
  const size_t k = centroids.size();
  for (int step = 0; step < kLloydSteps; ++step) {
    double moved = 0;
    size_t start = 0;
    std::vector<double> next = centroids;
    for (size_t j = 0; j < k; ++j) {
      size_t end = bins;
      if (j + 1 < k) {
        const double boundary = 0.5 * (centroids[j] + centroids[j + 1]);
        end = size_t(std::upper_bound(h.mean.begin(), h.mean.end(), boundary) - h.mean.begin());
      }
      end = std::max(end, start);
      const double w = sum_w[end] - sum_w[start];
      if (w > 0) next[j] = (sum_wx[end] - sum_wx[start]) / w;  // an empty cluster stays where it is
      moved = std::max(moved, std::abs(next[j] - centroids[j]));
      start = end;
    }
    std::sort(next.begin(), next.end());
    centroids.swap(next);
    if (moved <= 1e-9 * range) break;
  }
}

// ---------------------------------------------------------------- SH palette

constexpr uint64_t kPaletteSeed = 0x5c0ffee50690002ull;

struct CentroidCloud {
  const float* data = nullptr;
  size_t count = 0;
  int dims = 0;
  size_t kdtree_get_point_count() const { return count; }
  float kdtree_get_pt(size_t i, size_t d) const { return data[i * size_t(dims) + d]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};
using Metric = nanoflann::L2_Adaptor<float, CentroidCloud, float, uint32_t>;
using CentroidTree = nanoflann::KDTreeSingleIndexAdaptor<Metric, CentroidCloud, -1, uint32_t>;
#if NANOFLANN_VERSION >= 0x150
using SearchParameters = nanoflann::SearchParameters;
#else
using SearchParameters = nanoflann::SearchParams;
#endif

// A one-nearest result that starts from a known candidate (the previous centroid),
// so the search prunes with its distance from the first node on.
class NearestFrom {
 public:
  // The result-set interface of nanoflann 1.4 (Debian 12) and 1.7 (Debian 13), which also
  // names the types and sorts what it found (one result: nothing to sort).
  using DistanceType = float;
  using IndexType = uint32_t;
  NearestFrom(float dist, uint32_t index) : dist_(dist), index_(index) {}
  size_t size() const { return 1; }
  void sort() {}
  bool full() const { return true; }
  bool addPoint(float dist, uint32_t index) {
    if (dist < dist_ || (dist == dist_ && index < index_)) {
      dist_ = dist;
      index_ = index;
    }
    return true;
  }
  // Slightly above the best, so that an exact tie with a lower index is still visited.
  float worstDist() const { return std::nextafter(dist_, std::numeric_limits<float>::infinity()); }
  uint32_t index() const { return index_; }

 private:
  float dist_;
  uint32_t index_;
};

// k distinct indices in [0, n) (Floyd's algorithm), ascending.
std::vector<int64_t> distinct_draws(int64_t n, int k, std::mt19937_64& rng) {
  std::unordered_set<int64_t> chosen;
  chosen.reserve(size_t(k) * 2);
  std::vector<int64_t> out;
  out.reserve(size_t(k));
  for (int64_t j = n - k; j < n; ++j) {
    const int64_t t = int64_t(rng() % uint64_t(j + 1));
    const int64_t pick = chosen.count(t) ? j : t;
    chosen.insert(pick);
    out.push_back(pick);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Assigns every vector its exact nearest centroid; returns how many labels changed.
int64_t assign_nearest(const float* vectors, int64_t n, int dims, const std::vector<float>& centroids, int64_t k,
                       std::vector<uint32_t>& labels, bool first) {
  CentroidCloud cloud{centroids.data(), size_t(k), dims};
  const CentroidTree tree(dims, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  const Metric metric(cloud);
  int64_t changed = 0;
#pragma omp parallel for schedule(dynamic, 512) reduction(+ : changed)
  for (int64_t i = 0; i < n; ++i) {
    const float* v = vectors + i * dims;
    const uint32_t previous = first ? 0u : labels[size_t(i)];
    NearestFrom result(metric.evalMetric(v, previous, size_t(dims)), previous);
    tree.findNeighbors(result, v, SearchParameters());
    if (first || result.index() != previous) ++changed;
    labels[size_t(i)] = result.index();
  }
  return changed;
}

// Moves every centroid to the mean of its members (summed in index order, so the
// result does not depend on the thread count); reseeds emptied ones.
void move_to_means(const float* vectors, int64_t n, int dims, std::vector<float>& centroids, int64_t k,
                   const std::vector<uint32_t>& labels, std::mt19937_64& rng) {
  std::vector<int64_t> start(size_t(k) + 1, 0);
  for (int64_t i = 0; i < n; ++i) ++start[labels[size_t(i)] + 1];
  for (int64_t c = 0; c < k; ++c) start[size_t(c) + 1] += start[size_t(c)];
  std::vector<int64_t> members(static_cast<size_t>(n));
  {
    std::vector<int64_t> fill(start.begin(), start.end() - 1);
    for (int64_t i = 0; i < n; ++i) members[size_t(fill[labels[size_t(i)]]++)] = i;
  }
#pragma omp parallel
  {
    std::vector<double> sum(static_cast<size_t>(dims));
#pragma omp for schedule(dynamic, 64)
    for (int64_t c = 0; c < k; ++c) {
      const int64_t begin = start[size_t(c)], end = start[size_t(c) + 1];
      if (begin == end) continue;
      std::fill(sum.begin(), sum.end(), 0.0);
      for (int64_t m = begin; m < end; ++m) {
        const float* v = vectors + members[size_t(m)] * dims;
        for (int d = 0; d < dims; ++d) sum[size_t(d)] += v[d];
      }
      for (int d = 0; d < dims; ++d) centroids[size_t(c * dims + d)] = float(sum[size_t(d)] / double(end - begin));
    }
  }
  for (int64_t c = 0; c < k; ++c)
    if (start[size_t(c)] == start[size_t(c) + 1]) {
      const int64_t pick = int64_t(rng() % uint64_t(n));
      std::copy(vectors + pick * dims, vectors + (pick + 1) * dims, centroids.begin() + c * dims);
    }
}


// ---------------------------------------------------------------- large palettes

// Up to this n·k the exact Lloyd above is affordable (the kd-tree prunes little in
// 9 to 45 dimensions, so its cost grows like n·k); beyond it the palette is built
// as a tree: split a node's vectors into b ≤ kBranching clusters, share its k entries
// among them by size, and split each again until a node needs at most kBranching
// entries, whose Lloyd steps are cheap by brute force. b is chosen so that the
// children need about kBranching² or kBranching entries (a node of 20 entries splits
// in two, not sixteen), which keeps the number of splits near k / kBranching.
// Cost about (depth + iterations)·n·16·dims, vectorised across the 16.
constexpr int64_t kExactWork = int64_t(1) << 26;
constexpr int kBranching = 16;
constexpr int kSamplePerBranch = 64;  // vectors per cluster a split's own k-means runs on
constexpr int kSplitIterations = 5;   // a split only needs a rough partition

// Up to kBranching centroids stored transposed (dims rows of kBranching), so that
// the distances to all of them are one vector operation per dimension.
struct SmallCentroids {
  int k = 0, dims = 0;
  std::vector<float> transposed;  // transposed[j * kBranching + c]
  SmallCentroids(const std::vector<float>& centroids, int k_, int dims_) : k(k_), dims(dims_) {
    transposed.assign(size_t(dims) * kBranching, 0.0f);
    for (int c = 0; c < k; ++c)
      for (int j = 0; j < dims; ++j) transposed[size_t(j * kBranching + c)] = centroids[size_t(c * dims + j)];
  }
  // Two 8-wide lanes of distances, written with the compiler's vector types: the plain
  // loop over 16 centroids ran 4.5x slower at -O3 than at -O2 (GCC 12 vectorised it
  // across the dimensions instead), and this is the palette's inner loop.
  typedef float Lanes __attribute__((vector_size(32)));
  uint32_t nearest(const float* v) const {
    static_assert(kBranching == 16, "two lanes of 8");
    // Four sums (even and odd dimensions apart) so that the adds do not wait on each other.
    Lanes d0 = {0}, d1 = {0}, d2 = {0}, d3 = {0};
    const float* row = transposed.data();
    int j = 0;
    for (; j + 1 < dims; j += 2, row += 2 * kBranching) {
      const Lanes e0 = v[j] - load(row), e1 = v[j] - load(row + 8);
      const Lanes e2 = v[j + 1] - load(row + 16), e3 = v[j + 1] - load(row + 24);
      d0 += e0 * e0, d1 += e1 * e1, d2 += e2 * e2, d3 += e3 * e3;
    }
    if (j < dims) {
      const Lanes e0 = v[j] - load(row), e1 = v[j] - load(row + 8);
      d0 += e0 * e0, d1 += e1 * e1;
    }
    d0 += d2, d1 += d3;
    float d[kBranching];
    std::memcpy(d, &d0, sizeof(Lanes));
    std::memcpy(d + 8, &d1, sizeof(Lanes));
    uint32_t best = 0;  // without branches: which centroid wins is as good as random
    float best_d = d[0];
    for (int c = 1; c < k; ++c) {
      const bool nearer = d[c] < best_d;
      best_d = nearer ? d[c] : best_d;
      best = nearer ? uint32_t(c) : best;
    }
    return best;
  }

 private:
  static Lanes load(const float* p) {
    Lanes x;
    std::memcpy(&x, p, sizeof(Lanes));
    return x;
  }
};

// Lloyd's algorithm over `n` vectors side by side at `rows`, with k (≤ kBranching, ≤ n)
// centroids seeded at k distinct vectors; `labels` receives each vector's centroid.
std::vector<float> small_kmeans(const float* rows, int64_t n, int dims, int k, int iterations, uint64_t seed,
                                std::vector<uint32_t>& labels) {
  std::mt19937_64 rng(seed);
  std::vector<float> centroids(size_t(k) * size_t(dims));
  const std::vector<int64_t> seeds = distinct_draws(n, k, rng);
  for (int c = 0; c < k; ++c)
    std::copy(rows + seeds[size_t(c)] * dims, rows + (seeds[size_t(c)] + 1) * dims, centroids.begin() + int64_t(c) * dims);
  labels.assign(size_t(n), 0);
  std::vector<double> sum(size_t(k) * size_t(dims));
  std::vector<int64_t> count(static_cast<size_t>(k));
  for (int step = 0; step <= iterations; ++step) {
    bool changed = false;
    const SmallCentroids nearest(centroids, k, dims);
    for (int64_t i = 0; i < n; ++i) {
      const uint32_t l = nearest.nearest(rows + i * dims);
      changed |= l != labels[size_t(i)] || step == 0;
      labels[size_t(i)] = l;
    }
    if (step == iterations || !changed) break;  // labels are those of the final centroids
    std::fill(sum.begin(), sum.end(), 0.0);
    std::fill(count.begin(), count.end(), 0);
    for (int64_t i = 0; i < n; ++i) {
      const float* v = rows + i * dims;
      double* s = sum.data() + size_t(labels[size_t(i)]) * size_t(dims);
      for (int j = 0; j < dims; ++j) s[j] += v[j];
      ++count[labels[size_t(i)]];
    }
    for (int c = 0; c < k; ++c) {
      const float* from = nullptr;
      if (count[size_t(c)] == 0) from = rows + int64_t(rng() % uint64_t(n)) * dims;  // reseed
      for (int j = 0; j < dims; ++j)
        centroids[size_t(c * dims + j)] =
            from ? from[j] : float(sum[size_t(c * dims + j)] / double(count[size_t(c)]));
    }
  }
  return centroids;
}

// Shares k entries among clusters of `sizes` members in proportion, each non-empty
// cluster at least 1 and at most its size (sum of sizes > k).
std::vector<int> share_entries(const std::vector<int64_t>& sizes, int k) {
  int64_t n = 0;
  for (int64_t s : sizes) n += s;
  std::vector<int> share(sizes.size(), 0);
  int given = 0;
  for (size_t c = 0; c < sizes.size(); ++c) {
    if (!sizes[c]) continue;
    share[c] = int(std::min<int64_t>(sizes[c], std::max<int64_t>(1, k * sizes[c] / n)));
    given += share[c];
  }
  for (size_t c = 0; given < k; c = (c + 1) % sizes.size())  // round-robin the rest where room is left
    if (share[c] < sizes[c]) ++share[c], ++given;
  for (size_t c = 0; given > k; c = (c + 1) % sizes.size())
    if (share[c] > 1) --share[c], --given;
  return share;
}

// The vectors of the tree's nodes, each node's side by side. The root reads the caller's
// vectors where they are; its split writes them into `rows` grouped by cluster, and every
// node below holds rows [begin, end) of it (original row numbers in `index`) and regroups
// its range the same way through its thread's scratch. Every step then streams memory in
// order instead of gathering rows from all over the input, and the only copy of the input
// is `rows` (fresh pages cost this machine's kernel as much as the k-means steps).
struct PaletteRows {
  int dims = 0;
  const float* source = nullptr;  // the caller's n vectors: the root's rows
  std::unique_ptr<float[]> rows;  // n vectors, grouped by the splits
  std::vector<int64_t> index;     // original row of each of `rows`
  struct Scratch {
    std::vector<float> rows;
    std::vector<int64_t> index;
  };
  std::vector<Scratch> scratch;  // one per thread of the root's team

  const float* row(bool root, int64_t i) const { return (root ? source : rows.get()) + i * dims; }
  int64_t original(bool root, int64_t i) const { return root ? i : index[size_t(i)]; }
};

// The number of clusters a node of k entries splits into.
int branches_for(int k) {
  return std::max(2, std::min(kBranching, (k + kBranching - 1) / kBranching));
}

// Builds k palette entries for the node's rows [begin, end) (more than k of them) at
// palette row `offset`; labels are set for the rows' original indices. The root
// (`root`: all rows, read from the source) runs its steps in parallel.
void tree_kmeans(PaletteRows& w, int64_t begin, int64_t end, int k, int iterations, uint64_t seed, int64_t offset,
                 std::vector<float>& centroids, std::vector<uint32_t>& labels, bool root,
                 PaletteRows::Scratch* scratch = nullptr) {
  const int dims = w.dims;
  const int64_t n = end - begin;
  const auto serve_with_small_kmeans = [&](int used) {  // the node's first `used` entries by one k-means
    std::vector<uint32_t> local;
    const std::vector<float> c = small_kmeans(w.row(root, begin), n, dims, used, iterations, seed, local);
    for (int e = 0; e < k; ++e)  // entries past `used` repeat the first (unused; the palette keeps its size)
      std::copy(c.begin() + int64_t(e < used ? e : 0) * dims, c.begin() + int64_t(e < used ? e + 1 : 1) * dims,
                centroids.begin() + (offset + e) * dims);
    for (int64_t i = 0; i < n; ++i) labels[size_t(w.original(root, begin + i))] = uint32_t(offset + local[size_t(i)]);
  };
  if (k <= kBranching) return serve_with_small_kmeans(k);

  // Split: k-means with b centroids on an even sample, then every row to its nearest.
  const int b = branches_for(k);
  const int64_t s = std::min<int64_t>(n, int64_t(kSamplePerBranch) * b);
  std::vector<float> sample(size_t(s) * size_t(dims));
  for (int64_t i = 0; i < s; ++i) {
    const float* from = w.row(root, begin + i * n / s);
    std::copy(from, from + dims, sample.begin() + i * dims);
  }
  std::vector<uint32_t> unused;
  const std::vector<float> coarse = small_kmeans(sample.data(), s, dims, b, kSplitIterations, seed, unused);
  std::vector<uint8_t> cell(static_cast<size_t>(n));
  const SmallCentroids split(coarse, b, dims);
#pragma omp parallel for schedule(static) if (root)
  for (int64_t i = 0; i < n; ++i) cell[size_t(i)] = uint8_t(split.nearest(w.row(root, begin + i)));
  std::vector<int64_t> sizes(size_t(b), 0);
  for (int64_t i = 0; i < n; ++i) ++sizes[cell[size_t(i)]];
  if (*std::max_element(sizes.begin(), sizes.end()) == n) {
    // The split cannot separate these rows (identical vectors: a scene tiled from copies,
    // flat SH): splitting again would never end. One k-means with at most kBranching entries serves them.
    return serve_with_small_kmeans(std::min(k, kBranching));
  }
  std::vector<int64_t> start(size_t(b) + 1, begin);
  for (int c = 0; c < b; ++c) start[size_t(c) + 1] = start[size_t(c)] + sizes[size_t(c)];
  {  // group the range by cluster, keeping the order within each
    std::vector<int64_t> fill(start.begin(), start.end() - 1);
    if (root) {  // a counting sort in parallel: each block of rows fills its share of every cluster in order
      w.rows.reset(new float[size_t(n) * size_t(dims)]);
      w.index.resize(size_t(n));
      const int blocks = 64;
      std::vector<int64_t> at(size_t(blocks) * size_t(b), 0);  // at[block * b + c]: where the block's rows of c go
      for (int blk = 0; blk < blocks; ++blk)
        for (int64_t i = n * blk / blocks; i < n * (blk + 1) / blocks; ++i) ++at[size_t(blk * b + cell[size_t(i)])];
      for (int c = 0; c < b; ++c)
        for (int blk = 0; blk < blocks; ++blk) {
          const int64_t count = at[size_t(blk * b + c)];
          at[size_t(blk * b + c)] = fill[size_t(c)];
          fill[size_t(c)] += count;
        }
#pragma omp parallel for schedule(static)
      for (int blk = 0; blk < blocks; ++blk)
        for (int64_t i = n * blk / blocks; i < n * (blk + 1) / blocks; ++i) {
          const int64_t to = at[size_t(blk * b + cell[size_t(i)])]++;
          std::copy(w.row(true, i), w.row(true, i) + dims, w.rows.get() + to * dims);
          w.index[size_t(to)] = i;
        }
    } else {
      PaletteRows::Scratch& tmp = *scratch;
      if (tmp.index.size() < size_t(n)) tmp.rows.resize(size_t(n) * size_t(dims)), tmp.index.resize(size_t(n));
      for (int64_t i = 0; i < n; ++i) {
        const int64_t to = fill[cell[size_t(i)]]++ - begin;
        std::copy(w.row(false, begin + i), w.row(false, begin + i) + dims, tmp.rows.begin() + to * dims);
        tmp.index[size_t(to)] = w.index[size_t(begin + i)];
      }
      std::copy(tmp.rows.begin(), tmp.rows.begin() + n * dims, w.rows.get() + begin * dims);
      std::copy(tmp.index.begin(), tmp.index.begin() + n, w.index.begin() + begin);
    }
  }
  const std::vector<int> share = share_entries(sizes, k);
  std::vector<int64_t> first_entry(size_t(b), offset);
  for (int c = 1; c < b; ++c) first_entry[size_t(c)] = first_entry[size_t(c - 1)] + share[size_t(c - 1)];
  // Children by size, largest first (the order of work only: each child's result is its own),
  // so that the root's threads finish together.
  std::vector<int> by_size(static_cast<size_t>(b));
  for (int c = 0; c < b; ++c) by_size[size_t(c)] = c;
  std::stable_sort(by_size.begin(), by_size.end(), [&](int x, int y) { return sizes[size_t(x)] > sizes[size_t(y)]; });
#pragma omp parallel for schedule(dynamic, 1) if (root)
  for (int rank = 0; rank < b; ++rank) {
    const int c = by_size[size_t(rank)];
    if (!share[size_t(c)]) continue;
    const uint64_t child_seed = seed * 0x9e3779b97f4a7c15ull + uint64_t(c) + 1;
    const int64_t from = start[size_t(c)], to = start[size_t(c) + 1];
    if (share[size_t(c)] == int(to - from)) {  // every row keeps its own entry
      for (int64_t i = from; i < to; ++i) {
        const int64_t entry = first_entry[size_t(c)] + (i - from);
        std::copy(w.row(false, i), w.row(false, i) + dims, centroids.begin() + entry * dims);
        labels[size_t(w.index[size_t(i)])] = uint32_t(entry);
      }
    } else {
      // Below the root, a node runs on one thread (nested regions are inactive): the root's
      // thread number picks the scratch its subtree regroups through.
      tree_kmeans(w, from, to, share[size_t(c)], iterations, child_seed, first_entry[size_t(c)], centroids, labels,
                  false, root ? &w.scratch[size_t(omp_get_thread_num())] : scratch);
    }
  }
}

}  // namespace

Codebook1D fit_codebook_1d(const float* values, int64_t n) {
  Codebook1D book;
  book.fill(0.0f);
  if (n <= 0) return book;
  float lo = values[0], hi = values[0];
  for (int64_t i = 1; i < n; ++i) {
    lo = std::min(lo, values[i]);
    hi = std::max(hi, values[i]);
  }
  if (!(hi > lo)) {
    book.fill(lo);
    return book;
  }
  const Histogram h = histogram_of(values, n, lo, hi);
  std::vector<double> centroids;
  if (h.mean.size() <= size_t(sog::kCodebookSize)) {
    centroids = h.mean;  // every bin (about every distinct value) keeps an entry
  } else {
    centroids = optimal_seeds(h, sog::kCodebookSize);
    lloyd_refine(h, centroids, double(hi) - double(lo));
  }
  for (size_t j = 0; j < book.size(); ++j) book[j] = float(centroids[std::min(j, centroids.size() - 1)]);
  std::sort(book.begin(), book.end());
  return book;
}

namespace {

// The midpoints between neighbouring entries, where a value's nearest entry changes
// (in double, as the entries' mean is exact there), padded with +inf to 256.
using Midpoints = std::array<double, sog::kCodebookSize>;

Midpoints midpoints_of(const Codebook1D& codebook) {
  Midpoints mid;
  for (int j = 0; j + 1 < sog::kCodebookSize; ++j)
    mid[size_t(j)] = 0.5 * (double(codebook[size_t(j)]) + double(codebook[size_t(j) + 1]));
  mid[sog::kCodebookSize - 1] = std::numeric_limits<double>::infinity();
  return mid;
}

// How many midpoints lie below v: the first entry whose midpoint with the next lies at or
// above v. A binary search of fixed depth without branches (which way a value goes is as
// good as random, and a mispredicted branch per step cost more than the search).
uint8_t entry_from_midpoints(const Midpoints& mid, float v) {
  static_assert(sog::kCodebookSize == 256, "eight steps");
  const double x = v;
  int lo = 0;
  for (int step = 128; step > 0; step >>= 1) lo += mid[size_t(lo + step - 1)] < x ? step : 0;
  return uint8_t(lo);
}

}  // namespace

uint8_t nearest_entry(const Codebook1D& codebook, float v) { return entry_from_midpoints(midpoints_of(codebook), v); }

// label_values' shortcut to the search: the range between the first and last entry cut
// into kLabelBins bins, each holding the entry of the bin before's lower edge. A value
// starts there and steps up past the midpoints below it (about none or one): the same
// answer as the search, as the start never lies above it, in a few cycles.
constexpr int kLabelBins = 1 << 16;

void label_values(const Codebook1D& codebook, const float* values, int64_t n, uint8_t* labels) {
  const Midpoints mid = midpoints_of(codebook);
  const double lo = codebook.front(), width = (double(codebook.back()) - lo) / kLabelBins;
  if (!(width > 0)) {  // one value: every label is the first entry at or above it
#pragma omp parallel for schedule(static)
    for (int64_t i = 0; i < n; ++i) labels[i] = entry_from_midpoints(mid, values[i]);
    return;
  }
  std::vector<uint8_t> start(kLabelBins);
  for (int b = 0; b < kLabelBins; ++b) start[size_t(b)] = entry_from_midpoints(mid, float(lo + (b - 1) * width));
  const double per_width = 1.0 / width;
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) {
    const double x = values[i];
    const double at = (x - lo) * per_width;
    const int b = at >= 0 ? int(std::min(at, double(kLabelBins - 1))) : 0;  // NaN: bin 0
    int e = start[size_t(b)];
    while (mid[size_t(e)] < x) ++e;
    labels[i] = uint8_t(e);
  }
}

ShPalette fit_sh_palette(const float* vectors, int64_t n, int dims, int k, int iterations, double* seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  ShPalette p;
  p.dims = dims;
  p.labels.resize(size_t(n));
  if (n <= k) {  // every vector keeps its own entry
    p.entries = n;
    p.centroids.assign(vectors, vectors + n * dims);
    for (int64_t i = 0; i < n; ++i) p.labels[size_t(i)] = uint32_t(i);
  } else if (n * int64_t(k) > kExactWork) {
    p.entries = k;
    p.centroids.resize(size_t(k) * size_t(dims));
    PaletteRows w;
    w.dims = dims;
    w.source = vectors;
    w.scratch.resize(size_t(omp_get_max_threads()));
    tree_kmeans(w, 0, n, k, iterations, kPaletteSeed, 0, p.centroids, p.labels, true);
  } else {
    std::mt19937_64 rng(kPaletteSeed);
    p.entries = k;
    p.centroids.resize(size_t(k) * size_t(dims));
    const std::vector<int64_t> seeds = distinct_draws(n, k, rng);
    for (int c = 0; c < k; ++c)
      std::copy(vectors + seeds[size_t(c)] * dims, vectors + (seeds[size_t(c)] + 1) * dims,
                p.centroids.begin() + int64_t(c) * dims);
    for (int step = 0; step < iterations; ++step) {
      const int64_t changed = assign_nearest(vectors, n, dims, p.centroids, k, p.labels, step == 0);
      if (step > 0 && changed == 0) break;
      move_to_means(vectors, n, dims, p.centroids, k, p.labels, rng);
    }
    assign_nearest(vectors, n, dims, p.centroids, k, p.labels, false);  // labels for the final centroids
  }
  if (seconds) *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return p;
}

}  // namespace arapgs
