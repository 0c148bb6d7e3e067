#include "deform/interpolation.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/errors.hpp"
#include "deform/gaussian_transform.hpp"
#include "spatial/knn.hpp"
#include "spatial/morton.hpp"

namespace arapgs {

namespace {

// Weights from the distances (ascending) to the k+1 nearest nodes (or fewer).
void node_weights(const float* dist2, int available, int k, InterpolationMode mode, double temperature, float* w) {
  double sum = 0;
  double tmp[64];
  if (mode == InterpolationMode::Paper) {
    const double d0 = std::sqrt(double(dist2[0]));
    for (int j = 0; j < k; ++j) sum += tmp[j] = std::exp(-(std::sqrt(double(dist2[j])) - d0) / temperature);
  } else {
    // d_max: the (k+1)-th neighbour, or just beyond the farthest when there are no more nodes.
    const double dmax = available > k ? std::sqrt(double(dist2[k])) : 1.0001 * std::sqrt(double(dist2[k - 1])) + 1e-30;
    for (int j = 0; j < k; ++j) {
      const double t = std::max(0.0, 1.0 - std::sqrt(double(dist2[j])) / dmax);
      sum += tmp[j] = t * t;
    }
  }
  for (int j = 0; j < k; ++j) w[j] = static_cast<float>(sum > 0 ? tmp[j] / sum : 1.0 / k);
}

Eigen::Vector3d load3(const float* p) { return Eigen::Vector3d(p[0], p[1], p[2]); }

// Sign-aligned, normalised blend of node quaternions (aligned to the heaviest node).
Eigen::Quaterniond blend_quaternions(const std::vector<NodeMotion>& nodes, const int32_t* idx, const float* w, int k) {
  int ref = 0;
  for (int j = 1; j < k; ++j)
    if (w[j] > w[ref]) ref = j;
  const Eigen::Vector4d qref = nodes[idx[ref]].quaternion.coeffs();
  Eigen::Vector4d acc = Eigen::Vector4d::Zero();
  for (int j = 0; j < k; ++j) {
    const Eigen::Vector4d q = nodes[idx[j]].quaternion.coeffs();
    acc += (q.dot(qref) < 0 ? -double(w[j]) : double(w[j])) * q;
  }
  Eigen::Quaterniond out;
  out.coeffs() = acc;
  const double n = acc.norm();
  if (!(n > 1e-12)) return nodes[idx[ref]].quaternion;
  out.coeffs() /= n;
  return out;
}

// Where a point at rest position p goes under its nodes idx[0..k) with weights w (the blend of `mode`).
Eigen::Vector3d blend_position(const std::vector<NodeMotion>& nodes, const int32_t* idx, const float* w, int k,
                               InterpolationMode mode, const Eigen::Vector3d& p) {
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  for (int j = 0; j < k; ++j) {
    const NodeMotion& nd = nodes[idx[j]];
    switch (mode) {
      case InterpolationMode::Paper: q += double(w[j]) * (nd.position - nd.rest); break;
      case InterpolationMode::Rigid: q += double(w[j]) * (nd.rotation * (p - nd.rest) + nd.position); break;
      case InterpolationMode::Affine:
      case InterpolationMode::Adaptive: q += double(w[j]) * (nd.linear * (p - nd.rest) + nd.position); break;
    }
  }
  return mode == InterpolationMode::Paper ? Eigen::Vector3d(q + p) : q;
}

// Adaptive mode: F = sum_i w_i S~_i over the Gaussian's nodes; false (F untouched) when none of
// them stretches, so that the Gaussian moves exactly as in the rigid mode.
bool blended_stretch(const std::vector<NodeMotion>& nodes, const int32_t* idx, const float* w, int k,
                     Eigen::Matrix3d& F) {
  bool any = false;
  for (int j = 0; j < k; ++j) any |= nodes[idx[j]].stretched && w[j] > 0;
  if (!any) return false;
  F.setZero();
  for (int j = 0; j < k; ++j) F += double(w[j]) * nodes[idx[j]].stretch;
  return true;
}

// Positions in `gaussians` (indices into the scene) in the Morton order of their means.
std::vector<int64_t> region_morton_order(const GaussianScene& scene, const std::vector<int64_t>& gaussians) {
  const int64_t m = static_cast<int64_t>(gaussians.size());
  if (m == scene.count) return morton_order(scene.means.data(), m);  // the whole scene: 0..N-1 in order
  Array<float> xyz(static_cast<size_t>(m) * 3);
#pragma omp parallel for schedule(static)
  for (int64_t l = 0; l < m; ++l) std::memcpy(&xyz[3 * l], &scene.means[3 * gaussians[l]], 3 * sizeof(float));
  return morton_order(xyz.data(), m);
}

}  // namespace

GaussianBinding bind_gaussians(const GaussianScene& scene, std::vector<int64_t> gaussians, const KnnIndex& node_index,
                               const Vec3List& node_rest, int k, InterpolationMode mode, double temperature) {
  const int n_nodes = static_cast<int>(node_rest.size());
  if (k < 1 || k > 64) throw InputError("k_interp must be in 1..64, got " + std::to_string(k));
  if (mode == InterpolationMode::Paper && !(temperature > 0))
    throw InputError("temperature must be > 0, got " + std::to_string(temperature));
  GaussianBinding b;
  b.k = std::min(k, n_nodes);
  b.gaussians = std::move(gaussians);
  const int64_t m = static_cast<int64_t>(b.gaussians.size());
  const int q = std::min(b.k + 1, n_nodes);
  b.nodes.resize(static_cast<size_t>(m) * b.k);
  b.weights.resize(b.nodes.size());
  // Queried in chunks so that the query buffers stay small next to the scene (peak memory), the
  // chunks taken along the Morton order of the whole region: consecutive queries then fall in the
  // same leaves of the node tree (a chunk of file-order Gaussians spreads over the whole scene;
  // sorting only inside it took twice as long at 3M). Each Gaussian's nodes and weights do not
  // depend on the order it is queried in.
  const std::vector<int64_t> order = region_morton_order(scene, b.gaussians);
  // 2^18 queries a chunk (22 MB of buffers): few enough chunks that the parallel regions' start-up
  // stays small on a busy machine (2^16 took 1.36x as long at 3M under load 14).
  const int64_t chunk = std::min<int64_t>(m, 1 << 18);
  Array<float> xyz(static_cast<size_t>(chunk) * 3);
  Array<int32_t> idx(static_cast<size_t>(chunk) * q);
  Array<float> d2(idx.size());
  for (int64_t c0 = 0; c0 < m; c0 += chunk) {
    const int64_t n = std::min(chunk, m - c0);
#pragma omp parallel for schedule(static)
    for (int64_t l = 0; l < n; ++l)
      std::memcpy(&xyz[3 * l], &scene.means[3 * b.gaussians[order[c0 + l]]], 3 * sizeof(float));
    node_index.query(xyz.data(), n, q, idx.data(), d2.data());
#pragma omp parallel for schedule(static)
    for (int64_t l = 0; l < n; ++l) {
      const int64_t g = order[c0 + l];
      for (int j = 0; j < b.k; ++j) b.nodes[g * b.k + j] = idx[l * q + j];
      node_weights(&d2[l * q], q, b.k, mode, temperature, &b.weights[g * b.k]);
    }
  }
  return b;
}

void interpolate_gaussians(const GaussianBinding& b, const std::vector<NodeMotion>& nodes, InterpolationMode mode,
                           const GaussianScene& rest, GaussianScene& out, ApplyPart part, float* displacement) {
  const int k = b.k;
  const int per_channel = part == ApplyPart::All ? rest.sh_rest_per_channel() : 0;  // Pose: SH untouched
  const int64_t m = static_cast<int64_t>(b.gaussians.size());
#pragma omp parallel for schedule(static)
  for (int64_t l = 0; l < m; ++l) {
    const int64_t g = b.gaussians[l];
    const int32_t* idx = &b.nodes[l * k];
    const float* w = &b.weights[l * k];
    const Eigen::Vector3d p = load3(&rest.means[3 * g]);
    const Eigen::Vector3d p_new = blend_position(nodes, idx, w, k, mode, p);
    Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
    if (mode == InterpolationMode::Affine)
      for (int j = 0; j < k; ++j) F += double(w[j]) * nodes[idx[j]].linear;
    if (displacement) displacement[g] = static_cast<float>((p_new - p).norm());
    float* mo = &out.means[3 * g];
    mo[0] = static_cast<float>(p_new.x());
    mo[1] = static_cast<float>(p_new.y());
    mo[2] = static_cast<float>(p_new.z());
    if (part == ApplyPart::Positions) continue;

    const Eigen::Quaterniond q_blend = blend_quaternions(nodes, idx, w, k);
    float q_in[4], ls_in[3];
    std::memcpy(q_in, &rest.rotations[4 * g], sizeof q_in);
    std::memcpy(ls_in, &rest.log_scales[3 * g], sizeof ls_in);
    float* sh = per_channel ? &out.f_rest[static_cast<size_t>(g) * 3 * per_channel] : nullptr;
    if (&out != &rest && per_channel)
      std::memcpy(sh, &rest.f_rest[static_cast<size_t>(g) * 3 * per_channel], 3 * per_channel * sizeof(float));
    const bool stretched = mode == InterpolationMode::Adaptive && blended_stretch(nodes, idx, w, k, F);
    if (mode == InterpolationMode::Affine) {
      const Eigen::Matrix3d R_F = rotation_part(F, q_blend).toRotationMatrix();
      transform_gaussian_linear(F, R_F, q_in, ls_in, &out.rotations[4 * g], &out.log_scales[3 * g], sh, per_channel);
    } else if (stretched) {
      const Eigen::Matrix3d R = q_blend.toRotationMatrix();
      transform_gaussian_linear(R * F, R, q_in, ls_in, &out.rotations[4 * g], &out.log_scales[3 * g], sh, per_channel);
    } else {
      rotate_gaussian(q_blend, q_blend.toRotationMatrix(), q_in, &out.rotations[4 * g], sh, per_channel);
      if (&out != &rest) std::memcpy(&out.log_scales[3 * g], ls_in, sizeof ls_in);
    }
  }
}

}  // namespace arapgs

namespace arapgs {

void interpolate_points(const double* points, int64_t n, const uint8_t* follows, const KnnIndex& node_index,
                        const std::vector<NodeMotion>& nodes, int k, InterpolationMode mode, double temperature,
                        double* out) {
  const int n_nodes = static_cast<int>(nodes.size());
  k = std::min(k, n_nodes);
  const int q = std::min(k + 1, n_nodes);
  // In chunks, as bind_gaussians queries, so the query buffers stay small for a large mesh.
  const int64_t chunk = std::min<int64_t>(std::max<int64_t>(n, 1), 1 << 16);
  Array<float> xyz(static_cast<size_t>(chunk) * 3);
  Array<int32_t> idx(static_cast<size_t>(chunk) * q);
  Array<float> d2(idx.size());
  for (int64_t c0 = 0; c0 < n; c0 += chunk) {
    const int64_t m = std::min(chunk, n - c0);
    for (int64_t l = 0; l < m * 3; ++l) xyz[l] = static_cast<float>(points[3 * c0 + l]);
    node_index.query(xyz.data(), m, q, idx.data(), d2.data());
#pragma omp parallel for schedule(static)
    for (int64_t l = 0; l < m; ++l) {
      const int64_t i = c0 + l;
      const Eigen::Vector3d p(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
      Eigen::Vector3d r = p;
      if (!follows || follows[i]) {
        float w[64];
        node_weights(&d2[l * q], q, k, mode, temperature, w);
        r = blend_position(nodes, &idx[l * q], w, k, mode, p);
      }
      for (int a = 0; a < 3; ++a) out[3 * i + a] = r[a];
    }
  }
}

}  // namespace arapgs
