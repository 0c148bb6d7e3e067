// The neighbourhood graph on the ARAP nodes: symmetric, weighted, in CSR form.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace arapgs {

using Vec3List = std::vector<Eigen::Vector3d>;

enum class EdgeWeights { Uniform, Gaussian };

struct NodeGraph {
  int node_count = 0;
  std::vector<int> offsets;      // node_count + 1; neighbours of i: [offsets[i], offsets[i+1])
  std::vector<int> neighbors;    // ascending per node; j in N(i) <=> i in N(j)
  std::vector<double> weights;   // w_ij, equal to w_ji
  double kernel_sigma = 0;       // sigma of the Gaussian weights (0 for uniform or explicit)

  int64_t directed_edge_count() const { return static_cast<int64_t>(neighbors.size()); }
  int64_t edge_count() const { return directed_edge_count() / 2; }
};

// k nearest neighbours of every node, symmetrised by union. Gaussian weights
// are exp(-d^2 / sigma^2) with sigma the mean distance to the k-th neighbour.
NodeGraph build_knn_graph(const Vec3List& positions, int k, EdgeWeights weights);

// A graph from an explicit undirected edge list (m x 2) and one weight per
// edge. Throws InputError for out-of-range indices, self loops, duplicate
// edges, or weights that are not finite and positive.
NodeGraph graph_from_edges(int node_count, const std::vector<std::array<int, 2>>& edges,
                           const std::vector<double>& weights);

// Each undirected edge of a graph once, as (i, j) with i < j in the order of the CSR rows, with its
// weight: what graph_from_edges would rebuild the graph from.
struct EdgeList {
  std::vector<std::array<int, 2>> edges;
  std::vector<double> weights;
};

EdgeList undirected_edges(const NodeGraph& graph);

struct GraphComponents {
  int count = 0;
  std::vector<int> label;  // per node, 0..count-1, numbered by first node
  std::vector<int> size;   // per component
};

GraphComponents connected_components(const NodeGraph& graph);

}  // namespace arapgs
