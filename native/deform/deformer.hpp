// One edit of a Gaussian scene, end to end: region -> node subset -> graph ->
// per-Gaussian binding (precompute, once), then handles -> constraints ->
// ARAP solve (per drag; the factorisation is reused while the constrained
// nodes stay the same) -> interpolation of every Gaussian (apply).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/gaussian_scene.hpp"
#include "deform/arap_solver.hpp"
#include "deform/interpolation.hpp"
#include "deform/node_affine.hpp"
#include "deform/recipe.hpp"

namespace arapgs {

class KnnIndex;

// (stage, fraction in [0, 1]) -> true to cancel. Called from the calling thread only.
using ProgressCallback = std::function<bool(const std::string&, double)>;

class Deformer {
 public:
  // Precomputes everything that does not depend on the handles' transforms.
  Deformer(std::shared_ptr<const GaussianScene> rest, EditRecipe recipe, ProgressCallback progress = {});
  ~Deformer();

  // Solves with these handles (default: the recipe's). Returns the JSON report of the solve.
  // With `warm_start`, a solve for moved handles on the same constrained nodes starts from the
  // last solution (a live drag: fewer iterations to look settled), so its result depends on the
  // solves before it. Without, it starts as a fresh Deformer does (the recipe's start, identity
  // rotations for the iterative fit) and only the precompute and the factorisation are reused:
  // the result is bit for bit a fresh Deformer's, whatever was solved before (animation frames).
  std::string solve(const std::vector<Handle>& handles, bool warm_start = true);
  std::string solve() { return solve(recipe_.handles); }

  // Writes means, rotations, log_scales and f_rest of every Gaussian into `out`
  // (same count and SH degree as the rest scene; may be the rest scene itself,
  // for a one-shot edit): deformed inside the region, the rest values outside.
  // f_dc, opacity, normals and extras are not touched; `part` says what is written.
  void apply(GaussianScene& out, ApplyPart part = ApplyPart::All);

  // Moves n arbitrary points (n x 3 row-major, in the scene's frame) by the last solve, as a
  // Gaussian at each place moves: inside the recipe's region they follow their nearest nodes
  // (same k, weights and blend as apply), outside it they keep their place. Before any solve the
  // nodes are at rest, so every point stays. This is how a mesh or a camera follows a splat edit.
  void transform_points(const double* points, int64_t n, double* out) const;

  // Everything measured so far (parameters, timings, energies, counts, warnings), as JSON.
  std::string report() const;

  const GaussianScene& rest() const { return *rest_; }
  const EditRecipe& recipe() const { return recipe_; }
  const std::vector<int64_t>& node_indices() const { return node_ids_; }
  const Vec3List& node_rest() const { return solver_->rest(); }
  const Vec3List& node_positions() const { return solver_->positions(); }
  const std::vector<Eigen::Matrix3d>& node_rotations() const { return solver_->rotations(); }
  const std::vector<int64_t>& region_indices() const { return binding_.gaussians; }
  // |p' - p| per Gaussian after the last full apply (zeros before).
  const Array<float>& displacement() const { return displacement_; }

 private:
  struct Report;
  void check_progress(const std::string& stage, double fraction);
  std::vector<int64_t> select_region() const;
  void sample_nodes_from(const std::vector<int64_t>& region);
  void build_graph();
  void bind(std::vector<int64_t> region);
  void update_constraints(const std::vector<Handle>& handles);
  void update_motions();

  std::shared_ptr<const GaussianScene> rest_;
  EditRecipe recipe_;
  ProgressCallback progress_;
  std::vector<int64_t> node_ids_;
  std::unique_ptr<KnnIndex> node_index_;
  std::unique_ptr<ArapSolver> solver_;
  std::unique_ptr<NodeAffineFit> affine_fit_;
  GaussianBinding binding_;
  std::vector<Handle> handles_;
  ConstraintSet constraints_;
  std::vector<NodeMotion> motions_;
  Array<float> displacement_;
  double moved_threshold_ = 0;  // displacement that counts as moved: 1e-5 of the scene's diagonal
  std::unique_ptr<Report> report_;
};

}  // namespace arapgs
