#include "formats/sog_codebook.hpp"

#define NANOFLANN_FIRST_MATCH  // deterministic ties: lower index first
#include <nanoflann.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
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
// as a tree: split into kBranching clusters, share the k entries among them by
// size, and split each again until a node needs at most kBranching entries, whose
// Lloyd steps are cheap by brute force. Cost about (depth + iterations)·n·16·dims, vectorised across the 16.
constexpr int64_t kExactWork = int64_t(1) << 26;
constexpr int kBranching = 16;
constexpr int kCoarseSample = 64 * kBranching;  // vectors a split's own k-means runs on
constexpr int kSplitIterations = 5;             // a split only needs a rough partition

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
  uint32_t nearest(const float* v) const {
    float d[kBranching] = {0};
    for (int j = 0; j < dims; ++j) {
      const float x = v[j];
      const float* row = transposed.data() + size_t(j) * kBranching;
      for (int c = 0; c < kBranching; ++c) d[c] += (x - row[c]) * (x - row[c]);
    }
    uint32_t best = 0;
    for (int c = 1; c < k; ++c)
      if (d[c] < d[best]) best = uint32_t(c);
    return best;
  }
};

// Lloyd's algorithm over the vectors `members` names, with k (≤ kBranching, ≤ members) centroids.
std::vector<float> small_kmeans(const float* vectors, const std::vector<int64_t>& members, int dims, int k,
                                int iterations, uint64_t seed, std::vector<uint32_t>& labels) {
  const int64_t n = int64_t(members.size());
  std::vector<float> local(size_t(n) * size_t(dims));  // the members side by side: each step streams them
  for (int64_t i = 0; i < n; ++i)
    std::copy(vectors + members[size_t(i)] * dims, vectors + (members[size_t(i)] + 1) * dims, local.begin() + i * dims);
  std::mt19937_64 rng(seed);
  std::vector<float> centroids(size_t(k) * size_t(dims));
  const std::vector<int64_t> seeds = distinct_draws(n, k, rng);
  for (int c = 0; c < k; ++c)
    std::copy(local.begin() + seeds[size_t(c)] * dims, local.begin() + (seeds[size_t(c)] + 1) * dims,
              centroids.begin() + int64_t(c) * dims);
  labels.assign(size_t(n), 0);
  std::vector<double> sum(size_t(k) * size_t(dims));
  std::vector<int64_t> count(static_cast<size_t>(k));
  for (int step = 0; step <= iterations; ++step) {
    bool changed = false;
    const SmallCentroids nearest(centroids, k, dims);
    for (int64_t i = 0; i < n; ++i) {
      const uint32_t l = nearest.nearest(local.data() + i * dims);
      changed |= l != labels[size_t(i)] || step == 0;
      labels[size_t(i)] = l;
    }
    if (step == iterations || !changed) break;  // labels are those of the final centroids
    std::fill(sum.begin(), sum.end(), 0.0);
    std::fill(count.begin(), count.end(), 0);
    for (int64_t i = 0; i < n; ++i) {
      const float* v = local.data() + i * dims;
      double* s = sum.data() + size_t(labels[size_t(i)]) * size_t(dims);
      for (int j = 0; j < dims; ++j) s[j] += v[j];
      ++count[labels[size_t(i)]];
    }
    for (int c = 0; c < k; ++c) {
      const float* from = nullptr;
      if (count[size_t(c)] == 0) from = local.data() + int64_t(rng() % uint64_t(n)) * dims;  // reseed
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

// Builds k palette entries for `members` (more than k of them) at `offset`, labels global.
void tree_kmeans(const float* vectors, int dims, const std::vector<int64_t>& members, int k, int iterations,
                 uint64_t seed, int64_t offset, std::vector<float>& centroids, std::vector<uint32_t>& labels,
                 bool top) {
  const int64_t n = int64_t(members.size());
  if (k <= kBranching) {
    std::vector<uint32_t> local;
    const std::vector<float> c = small_kmeans(vectors, members, dims, k, iterations, seed, local);
    std::copy(c.begin(), c.end(), centroids.begin() + offset * dims);
    for (int64_t i = 0; i < n; ++i) labels[size_t(members[size_t(i)])] = uint32_t(offset + local[size_t(i)]);
    return;
  }
  // Split: k-means with kBranching centroids on an even sample, then every member to its nearest.
  std::vector<int64_t> sample;
  const int64_t s = std::min<int64_t>(n, kCoarseSample);
  for (int64_t i = 0; i < s; ++i) sample.push_back(members[size_t(i * n / s)]);
  std::vector<uint32_t> unused;
  const std::vector<float> coarse = small_kmeans(vectors, sample, dims, kBranching, kSplitIterations, seed, unused);
  std::vector<uint32_t> cell(static_cast<size_t>(n));
  const SmallCentroids split(coarse, kBranching, dims);
#pragma omp parallel for schedule(static) if (top)
  for (int64_t i = 0; i < n; ++i) cell[size_t(i)] = split.nearest(vectors + members[size_t(i)] * dims);
  std::vector<std::vector<int64_t>> child(kBranching);
  for (int64_t i = 0; i < n; ++i) child[cell[size_t(i)]].push_back(members[size_t(i)]);
  std::vector<int64_t> sizes;
  for (const auto& c : child) sizes.push_back(int64_t(c.size()));
  if (*std::max_element(sizes.begin(), sizes.end()) == n) {
    // The split cannot separate these members (identical vectors: a scene tiled from copies,
    // flat SH): splitting again would never end. One k-means with at most kBranching entries
    // serves them; the node's other entries repeat its first (unused, the palette keeps its size).
    const int used = std::min(k, kBranching);
    std::vector<uint32_t> local;
    const std::vector<float> c = small_kmeans(vectors, members, dims, used, iterations, seed, local);
    for (int e = 0; e < k; ++e)
      std::copy(c.begin() + int64_t(e < used ? e : 0) * dims, c.begin() + int64_t(e < used ? e + 1 : 1) * dims,
                centroids.begin() + (offset + e) * dims);
    for (int64_t i = 0; i < n; ++i) labels[size_t(members[size_t(i)])] = uint32_t(offset + local[size_t(i)]);
    return;
  }
  const std::vector<int> share = share_entries(sizes, k);
  std::vector<int64_t> start(kBranching, offset);
  for (int c = 1; c < kBranching; ++c) start[size_t(c)] = start[size_t(c - 1)] + share[size_t(c - 1)];
#pragma omp parallel for schedule(dynamic, 1) if (top)
  for (int c = 0; c < kBranching; ++c) {
    if (!share[size_t(c)]) continue;
    const uint64_t child_seed = seed * 0x9e3779b97f4a7c15ull + uint64_t(c) + 1;
    if (share[size_t(c)] == int(child[size_t(c)].size())) {  // every member keeps its own entry
      for (size_t i = 0; i < child[size_t(c)].size(); ++i) {
        const int64_t v = child[size_t(c)][i];
        std::copy(vectors + v * dims, vectors + (v + 1) * dims, centroids.begin() + (start[size_t(c)] + int64_t(i)) * dims);
        labels[size_t(v)] = uint32_t(start[size_t(c)] + int64_t(i));
      }
    } else {
      tree_kmeans(vectors, dims, child[size_t(c)], share[size_t(c)], iterations, child_seed, start[size_t(c)],
                  centroids, labels, false);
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

uint8_t nearest_entry(const Codebook1D& codebook, float v) {
  int lo = 0, hi = sog::kCodebookSize - 1;
  while (lo < hi) {  // the first entry whose midpoint with the next lies at or above v
    const int mid = (lo + hi) / 2;
    if (double(v) <= 0.5 * (double(codebook[size_t(mid)]) + double(codebook[size_t(mid) + 1])))
      hi = mid;
    else
      lo = mid + 1;
  }
  return uint8_t(lo);
}

void label_values(const Codebook1D& codebook, const float* values, int64_t n, uint8_t* labels) {
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) labels[i] = nearest_entry(codebook, values[i]);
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
    std::vector<int64_t> all(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) all[size_t(i)] = i;
    tree_kmeans(vectors, dims, all, k, iterations, kPaletteSeed, 0, p.centroids, p.labels, true);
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
