#include "deform/node_graph.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "core/errors.hpp"
#include "spatial/knn.hpp"

namespace arapgs {

namespace {

// Builds CSR from directed pairs (both directions present), dropping repeats.
NodeGraph csr_from_pairs(int n, std::vector<std::pair<int, int>>& pairs) {
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  NodeGraph g;
  g.node_count = n;
  g.offsets.assign(static_cast<size_t>(n) + 1, 0);
  for (const auto& p : pairs) ++g.offsets[p.first + 1];
  for (int i = 0; i < n; ++i) g.offsets[i + 1] += g.offsets[i];
  g.neighbors.resize(pairs.size());
  for (size_t e = 0; e < pairs.size(); ++e) g.neighbors[e] = pairs[e].second;
  g.weights.assign(pairs.size(), 1.0);
  return g;
}

}  // namespace

NodeGraph build_knn_graph(const Vec3List& positions, int k, EdgeWeights weights) {
  const int n = static_cast<int>(positions.size());
  if (n < 2) throw InputError("graph: needs at least 2 nodes, got " + std::to_string(n));
  if (k < 1) throw InputError("graph: k must be >= 1, got " + std::to_string(k));
  const int kk = std::min(k, n - 1);
  std::vector<float> xyz(3 * static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) xyz[3 * i + a] = static_cast<float>(positions[i][a]);
  KnnIndex index(xyz.data(), n);
  std::vector<int32_t> idx(static_cast<size_t>(n) * (kk + 1));
  std::vector<float> d2(idx.size());
  index.query(xyz.data(), n, kk + 1, idx.data(), d2.data());

  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(static_cast<size_t>(n) * kk * 2);
  double kth_sum = 0;
  for (int i = 0; i < n; ++i) {
    int taken = 0;
    for (int j = 0; j <= kk && taken < kk; ++j) {
      const int nb = idx[static_cast<size_t>(i) * (kk + 1) + j];
      if (nb == i) continue;  // self (not always first when points coincide)
      pairs.emplace_back(i, nb);
      pairs.emplace_back(nb, i);
      if (++taken == kk) kth_sum += (positions[nb] - positions[i]).norm();
    }
  }
  NodeGraph g = csr_from_pairs(n, pairs);
  if (weights == EdgeWeights::Gaussian) {
    const double sigma = kth_sum / n;
    g.kernel_sigma = sigma;
    const double inv = sigma > 0 ? 1.0 / (sigma * sigma) : 0.0;
    for (int i = 0; i < n; ++i)
      for (int e = g.offsets[i]; e < g.offsets[i + 1]; ++e)
        g.weights[e] = std::exp(-(positions[g.neighbors[e]] - positions[i]).squaredNorm() * inv);
  }
  return g;
}

NodeGraph graph_from_edges(int n, const std::vector<std::array<int, 2>>& edges,
                           const std::vector<double>& weights) {
  if (n < 1) throw InputError("graph: node count must be >= 1, got " + std::to_string(n));
  if (weights.size() != edges.size())
    throw InputError("graph: " + std::to_string(edges.size()) + " edges but " + std::to_string(weights.size()) +
                     " weights");
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(edges.size() * 2);
  for (size_t e = 0; e < edges.size(); ++e) {
    const int a = edges[e][0], b = edges[e][1];
    if (a < 0 || a >= n || b < 0 || b >= n)
      throw InputError("graph: edge " + std::to_string(e) + " = (" + std::to_string(a) + ", " + std::to_string(b) +
                       ") has a node index outside 0.." + std::to_string(n - 1));
    if (a == b) throw InputError("graph: edge " + std::to_string(e) + " is a self loop on node " + std::to_string(a));
    if (!(std::isfinite(weights[e]) && weights[e] > 0))
      throw InputError("graph: weight of edge " + std::to_string(e) + " must be finite and > 0, got " +
                       std::to_string(weights[e]));
    pairs.emplace_back(a, b);
    pairs.emplace_back(b, a);
  }
  const size_t before = pairs.size();
  NodeGraph g = csr_from_pairs(n, pairs);
  if (g.neighbors.size() != before) throw InputError("graph: the edge list contains duplicate edges");
  // Weights by binary search of each edge's slot in both rows.
  auto slot = [&](int i, int j) {
    auto b = g.neighbors.begin() + g.offsets[i], e = g.neighbors.begin() + g.offsets[i + 1];
    return static_cast<size_t>(std::lower_bound(b, e, j) - g.neighbors.begin());
  };
  for (size_t e = 0; e < edges.size(); ++e) {
    g.weights[slot(edges[e][0], edges[e][1])] = weights[e];
    g.weights[slot(edges[e][1], edges[e][0])] = weights[e];
  }
  return g;
}

EdgeList undirected_edges(const NodeGraph& g) {
  EdgeList list;
  for (int i = 0; i < g.node_count; ++i)
    for (int k = g.offsets[i]; k < g.offsets[i + 1]; ++k)
      if (g.neighbors[k] > i) {
        list.edges.push_back({i, g.neighbors[k]});
        list.weights.push_back(g.weights[k]);
      }
  return list;
}

GraphComponents connected_components(const NodeGraph& g) {
  GraphComponents c;
  c.label.assign(static_cast<size_t>(g.node_count), -1);
  std::vector<int> stack;
  for (int s = 0; s < g.node_count; ++s) {
    if (c.label[s] >= 0) continue;
    const int id = c.count++;
    c.size.push_back(0);
    c.label[s] = id;
    stack.push_back(s);
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      ++c.size[id];
      for (int e = g.offsets[i]; e < g.offsets[i + 1]; ++e) {
        const int j = g.neighbors[e];
        if (c.label[j] < 0) {
          c.label[j] = id;
          stack.push_back(j);
        }
      }
    }
  }
  return c;
}

}  // namespace arapgs
