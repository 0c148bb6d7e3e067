// The engine's OpenMP paths on inputs large enough to use every thread: kNN queries,
// the ARAP solve, a whole edit (node sampling, graph, binding, solve and the skinning
// of every Gaussian) and the rasterizer's forward and backward passes. Each must give the
// same result for one thread and for several (the engine promises thread-count
// independent results), which is also what scripts/sanitize.sh thread runs under
// ThreadSanitizer to look for data races in them.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/gaussian_scene.hpp"
#include "deform/arap_solver.hpp"
#include "deform/deformer.hpp"
#include "deform/node_graph.hpp"
#include "render/rasterizer.hpp"
#include "spatial/knn.hpp"

namespace {

constexpr int kThreads = 4;  // more than one even on a two-core machine

std::vector<float> random_points(int64_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> p(size_t(n) * 3);
  for (float& v : p) v = u(rng);
  return p;
}

TEST(ParallelPaths, KnnOf20kPointsMatchesBruteForceForAnyThreadCount) {
  const int64_t n = 20000;
  const int k = 8;
  const std::vector<float> pts = random_points(n, 1);
  const arapgs::KnnIndex index(pts.data(), n);
  std::vector<int32_t> idx1(size_t(n) * k), idxN(size_t(n) * k);
  std::vector<float> d1(size_t(n) * k), dN(size_t(n) * k);
  omp_set_num_threads(1);
  index.query(pts.data(), n, k, idx1.data(), d1.data());
  omp_set_num_threads(kThreads);
  index.query(pts.data(), n, k, idxN.data(), dN.data());
  EXPECT_EQ(idx1, idxN);
  EXPECT_EQ(d1, dN);
  for (int64_t q = 0; q < n; q += 997) {  // brute force on a sample of the queries
    std::vector<float> all(n);
    for (int64_t j = 0; j < n; ++j) {
      float s = 0;
      for (int c = 0; c < 3; ++c) s += (pts[3 * q + c] - pts[3 * j + c]) * (pts[3 * q + c] - pts[3 * j + c]);
      all[j] = s;
    }
    std::nth_element(all.begin(), all.begin() + (k - 1), all.end());
    EXPECT_FLOAT_EQ(dN[q * k + k - 1], all[k - 1]) << "query " << q;
    EXPECT_EQ(idxN[q * k], q);  // every point is its own nearest neighbour
  }
}

TEST(ParallelPaths, ArapSolveOn3kNodesIsThreadCountIndependent) {
  const int n = 3000;
  const std::vector<float> pts = random_points(n, 2);
  arapgs::Vec3List rest(n);
  for (int i = 0; i < n; ++i) rest[i] = Eigen::Vector3d(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
  std::vector<int> fixed;
  arapgs::Vec3List targets;
  for (int i = 0; i < n; ++i)
    if (std::abs(rest[i].x()) > 0.9) {
      fixed.push_back(i);
      targets.push_back(rest[i] + Eigen::Vector3d(0, rest[i].x() > 0 ? 0.3 : 0.0, 0));
    }
  auto solve = [&](int threads) {
    omp_set_num_threads(threads);
    arapgs::ArapSolver solver(rest, arapgs::build_knn_graph(rest, 12, arapgs::EdgeWeights::Gaussian));
    solver.set_fixed(fixed);
    arapgs::ArapOptions options;
    options.max_iterations = 4;
    solver.solve(targets, options, arapgs::ArapStart::Harmonic);
    return solver.positions();
  };
  const arapgs::Vec3List one = solve(1), many = solve(kThreads);
  ASSERT_EQ(one.size(), many.size());
  for (size_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], many[i]) << "node " << i;
}

TEST(ParallelPaths, DeformAndSkinningOf20kGaussiansAreThreadCountIndependent) {
  const int64_t n = 20000;
  const std::vector<float> pts = random_points(n, 5);
  auto rest = std::make_shared<arapgs::GaussianScene>();
  rest->allocate(n, 1, false);
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (int64_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      rest->means[3 * i + c] = pts[3 * i + c];
      rest->log_scales[3 * i + c] = -4.f + 0.5f * u(rng);
    }
    for (int c = 0; c < 4; ++c) rest->rotations[4 * i + c] = u(rng) + (c == 0 ? 2.f : 0.f);
    for (int k = 0; k < 9; ++k) rest->f_rest[9 * i + k] = 0.2f * u(rng);
  }
  arapgs::EditRecipe recipe;
  recipe.nodes = 1500;
  recipe.k = 12;
  recipe.iterations = 4;
  arapgs::Handle anchor, drag;
  anchor.kind = arapgs::Handle::Kind::Anchor;
  anchor.center = Eigen::Vector3d(-0.8, 0, 0);
  anchor.radius = drag.radius = 0.3;
  drag.center = Eigen::Vector3d(0.8, 0, 0);
  drag.translate = Eigen::Vector3d(0, 0.3, 0.1);
  drag.quaternion = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  drag.rotation = drag.quaternion.toRotationMatrix();
  recipe.handles = {anchor, drag};
  auto edit = [&](int threads) {
    omp_set_num_threads(threads);
    arapgs::Deformer deformer(rest, recipe);
    deformer.solve();
    arapgs::GaussianScene out = *rest;
    deformer.apply(out);
    return out;
  };
  const arapgs::GaussianScene one = edit(1), many = edit(kThreads);
  EXPECT_TRUE(std::equal(one.means.begin(), one.means.end(), many.means.begin()));
  EXPECT_TRUE(std::equal(one.rotations.begin(), one.rotations.end(), many.rotations.begin()));
  EXPECT_TRUE(std::equal(one.log_scales.begin(), one.log_scales.end(), many.log_scales.begin()));
  EXPECT_TRUE(std::equal(one.f_rest.begin(), one.f_rest.end(), many.f_rest.begin()));
  double moved = 0;
  for (int64_t i = 0; i < 3 * n; ++i) moved = std::max(moved, double(std::abs(one.means[i] - rest->means[i])));
  EXPECT_GT(moved, 0.2);  // the drag moved its side
}

TEST(ParallelPaths, RenderForwardAndBackwardAreThreadCountIndependent) {
  const int64_t n = 4000;
  const std::vector<float> pts = random_points(n, 3);
  arapgs::GaussianScene scene;
  scene.allocate(n, 1, false);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (int64_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      scene.means[3 * i + c] = pts[3 * i + c];
      scene.log_scales[3 * i + c] = -3.5f + 0.5f * u(rng);
      scene.f_dc[3 * i + c] = u(rng);
    }
    for (int c = 0; c < 4; ++c) scene.rotations[4 * i + c] = u(rng) + (c == 0 ? 2.f : 0.f);
    scene.opacity[i] = 2 * u(rng);
    for (int k = 0; k < 9; ++k) scene.f_rest[9 * i + k] = 0.2f * u(rng);
  }
  arapgs::Camera camera;
  camera.width = 96;
  camera.height = 80;
  camera.fx = camera.fy = 90;
  camera.cx = 48;
  camera.cy = 40;
  camera.t_wc = Eigen::Vector3d(0, 0, 3);
  auto render = [&](int threads, std::vector<float>& rgb, std::vector<float>& v_means) {
    arapgs::RenderOptions options;
    options.threads = threads;
    arapgs::RenderWorkspace ws;
    const arapgs::RenderImages images = arapgs::render_forward(scene, camera, options, ws);
    rgb.assign(images.rgb.data.begin(), images.rgb.data.end());
    std::vector<float> v_rgb(rgb.size());
    for (size_t i = 0; i < v_rgb.size(); ++i) v_rgb[i] = rgb[i] - 0.5f;
    v_means.assign(size_t(n) * 3, 0.f);
    arapgs::SplatGradients grads;
    grads.v_means = v_means.data();
    arapgs::render_backward(ws, v_rgb.data(), nullptr, &grads, 1);
  };
  std::vector<float> rgb1, rgbN, g1, gN;
  render(1, rgb1, g1);
  render(kThreads, rgbN, gN);
  EXPECT_EQ(rgb1, rgbN);
  EXPECT_EQ(g1, gN);
  EXPECT_GT(*std::max_element(rgb1.begin(), rgb1.end()), 0.f);  // the scene is in view
}

}  // namespace
