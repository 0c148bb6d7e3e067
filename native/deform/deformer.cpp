#include "deform/deformer.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "deform/node_sampling.hpp"
#include "deform/stretch_blend.hpp"
#include "spatial/knn.hpp"
#include "spatial/morton.hpp"

namespace arapgs {

using nlohmann::json;

struct Deformer::Report {
  json data = json::object();
};

namespace {
class Stopwatch {
 public:
  Stopwatch() : t0_(std::chrono::steady_clock::now()) {}
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

 private:
  std::chrono::steady_clock::time_point t0_;
};
double scene_diagonal(const GaussianScene& s) {
  if (s.count == 0) return 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (int64_t i = 0; i < s.count; ++i) {
    const Eigen::Vector3d p(s.means[3 * i], s.means[3 * i + 1], s.means[3 * i + 2]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}
}  // namespace

Deformer::Deformer(std::shared_ptr<const GaussianScene> rest, EditRecipe recipe, ProgressCallback progress)
    : rest_(std::move(rest)), recipe_(std::move(recipe)), progress_(std::move(progress)),
      report_(std::make_unique<Report>()) {
  if (!rest_) throw InputError("deform: no scene");
  rest_->check_consistent("deform: scene");
  json& r = report_->data;
  r["parameters"] = json::parse(recipe_to_json(recipe_));
  r["scene"] = {{"count", rest_->count}, {"sh_degree", rest_->sh_degree}};
  r["timings_s"] = json::object();
  r["warnings"] = json::array();

  Stopwatch t;
  check_progress("region", 0);
  std::vector<int64_t> region = select_region();
  r["timings_s"]["region"] = t.seconds();
  r["region"] = {{"gaussians", region.size()}, {"bounded", recipe_.has_region}};

  Stopwatch ts;
  check_progress("sampling", 0);
  sample_nodes_from(region);
  r["timings_s"]["sampling"] = ts.seconds();

  Stopwatch tg;
  check_progress("graph", 0);
  build_graph();
  r["timings_s"]["graph"] = tg.seconds();

  Stopwatch tb;
  check_progress("binding", 0);
  bind(std::move(region));
  r["timings_s"]["binding"] = tb.seconds();
  displacement_.assign(static_cast<size_t>(rest_->count), 0.f);
  moved_threshold_ = 1e-5 * scene_diagonal(*rest_);
  r["timings_s"]["precompute_total"] = t.seconds();
}

Deformer::~Deformer() = default;

void Deformer::check_progress(const std::string& stage, double fraction) {
  if (progress_ && progress_(stage, fraction)) throw Cancelled();
}

std::vector<int64_t> Deformer::select_region() const {
  const GaussianScene& s = *rest_;
  std::vector<int64_t> ids;
  ids.reserve(static_cast<size_t>(s.count));
  for (int64_t i = 0; i < s.count; ++i) {
    if (recipe_.has_region) {
      const float* p = &s.means[3 * i];
      bool inside = true;
      for (int a = 0; a < 3; ++a) inside &= p[a] >= recipe_.box_min[a] && p[a] <= recipe_.box_max[a];
      if (!inside) continue;
    }
    ids.push_back(i);
  }
  int64_t nonfinite = 0;
  for (int64_t i : ids)
    for (int a = 0; a < 3; ++a) nonfinite += !std::isfinite(s.means[3 * i + a]) ? 1 : 0;
  if (nonfinite)
    throw InputError("deform: " + std::to_string(nonfinite) + " position values in the edit region are NaN or Inf; "
                     "load the scene with drop_nonfinite=True");
  if (ids.size() < 2)
    throw InputError("deform: the edit region contains " + std::to_string(ids.size()) +
                     " Gaussians; it needs at least 2 (check region.box_min / box_max against the scene bounds)");
  return ids;
}

void Deformer::sample_nodes_from(const std::vector<int64_t>& region) {
  std::vector<int64_t> chosen = sample_nodes(region, recipe_.nodes, recipe_.seed);
  // Morton order of the nodes keeps graph neighbours close in memory.
  std::vector<double> xyz(chosen.size() * 3);
  for (size_t i = 0; i < chosen.size(); ++i)
    for (int a = 0; a < 3; ++a) xyz[3 * i + a] = rest_->means[3 * chosen[i] + a];
  const std::vector<int64_t> order = morton_order(xyz.data(), static_cast<int64_t>(chosen.size()));
  node_ids_.resize(chosen.size());
  for (size_t i = 0; i < chosen.size(); ++i) node_ids_[i] = chosen[order[i]];
}

void Deformer::build_graph() {
  Vec3List rest(node_ids_.size());
  std::vector<float> xyz(node_ids_.size() * 3);
  for (size_t i = 0; i < node_ids_.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      xyz[3 * i + a] = rest_->means[3 * node_ids_[i] + a];
      rest[i][a] = xyz[3 * i + a];
    }
  NodeGraph graph = build_knn_graph(rest, recipe_.k, recipe_.weights);
  const GraphComponents pieces = connected_components(graph);
  json& r = report_->data;
  r["nodes"] = node_ids_.size();
  r["edges"] = graph.edge_count();
  r["graph"] = {{"k", recipe_.k}, {"weights", recipe_.weights == EdgeWeights::Uniform ? "uniform" : "gaussian"},
                {"kernel_sigma", graph.kernel_sigma}, {"pieces", pieces.count},
                {"largest_piece", *std::max_element(pieces.size.begin(), pieces.size.end())}};
  node_index_ = std::make_unique<KnnIndex>(xyz.data(), static_cast<int64_t>(node_ids_.size()));
  solver_ = std::make_unique<ArapSolver>(std::move(rest), std::move(graph));
  if (recipe_.interpolation == InterpolationMode::Affine || recipe_.interpolation == InterpolationMode::Adaptive)
    affine_fit_ = std::make_unique<NodeAffineFit>(*solver_);
  motions_.resize(node_ids_.size());
  for (size_t i = 0; i < motions_.size(); ++i) motions_[i].rest = motions_[i].position = solver_->rest()[i];
}

void Deformer::bind(std::vector<int64_t> region) {
  binding_ = bind_gaussians(*rest_, std::move(region), *node_index_, solver_->rest(), recipe_.k_interp,
                            recipe_.interpolation, recipe_.temperature);
}

void Deformer::update_constraints(const std::vector<Handle>& handles) {
  const bool same_support = handles.size() == handles_.size() && !constraints_.nodes.empty() &&
                            std::equal(handles.begin(), handles.end(), handles_.begin(),
                                       [](const Handle& a, const Handle& b) { return a.same_support(b); });
  handles_ = handles;
  if (same_support) return;
  constraints_ = assign_constraints(solver_->rest(), solver_->graph(), handles_, recipe_.free_pieces);
}

void Deformer::update_motions() {
  const Vec3List& p = solver_->positions();
  const auto& R = solver_->rotations();
  for (size_t i = 0; i < motions_.size(); ++i) {
    motions_[i].position = p[i];
    motions_[i].rotation = R[i];
    motions_[i].quaternion = Eigen::Quaterniond(R[i]);
    motions_[i].linear = R[i];
  }
  if (affine_fit_) affine_fit_->fit(*solver_, motions_);
  if (recipe_.interpolation == InterpolationMode::Adaptive) adapt_node_stretch(motions_, solver_->graph(), StretchRange{});
}

std::string Deformer::solve(const std::vector<Handle>& handles, bool warm_start) {
  Stopwatch t;
  json& r = report_->data;
  const bool warm = warm_start && !constraints_.nodes.empty();
  update_constraints(handles);
  check_progress("factorisation", 0);
  const bool refactored = solver_->set_fixed(constraints_.nodes);
  if (refactored) {
    r["factorisations"] = r.value("factorisations", 0) + 1;
    r["timings_s"]["factorisation"] = solver_->factor_seconds();
    r["factor_nonzeros"] = solver_->factor_nonzeros();
  }
  ArapOptions opt;
  opt.max_iterations = recipe_.iterations;
  opt.tolerance = recipe_.tolerance;
  opt.rotation_fit = recipe_.rotation_fit;
  opt.on_iteration = [this](int it, double) {
    return progress_ && progress_("solve", double(it) / std::max(1, recipe_.iterations));
  };
  // A re-solve for moved targets on the same nodes starts from the last solution.
  const ArapStart start = warm && !refactored ? ArapStart::Current : recipe_.start;
  const ArapSolveStats stats = solver_->solve(constraint_targets(constraints_, solver_->rest(), handles_), opt, start);
  update_motions();

  json solve_report;
  solve_report["refactorised"] = refactored;
  solve_report["start"] = start == ArapStart::Current ? "previous" : start == ArapStart::Rest ? "rest" : "harmonic";
  solve_report["initial_energy"] = stats.initial_energy;
  solve_report["energy"] = stats.energy;
  solve_report["iterations"] = stats.iterations;
  solve_report["converged"] = stats.converged;
  solve_report["constrained_nodes"] = constraints_.nodes.size();
  json hs = json::array();
  for (size_t h = 0; h < handles_.size(); ++h)
    hs.push_back({{"kind", handles_[h].kind == Handle::Kind::Drag ? "drag" : "anchor"},
                  {"nodes", constraints_.nodes_per_handle[h]}});
  solve_report["handles"] = hs;
  solve_report["pieces"] = {{"pinned", constraints_.pinned_pieces}, {"pinned_nodes", constraints_.pinned_nodes},
                            {"following", constraints_.following_pieces}};
  solve_report["warnings"] = constraints_.warnings;
  solve_report["seconds"] = t.seconds();
  for (auto it = solve_report.begin(); it != solve_report.end(); ++it) r[it.key()] = it.value();
  r["timings_s"]["solve"] = stats.seconds;
  r["warnings"] = constraints_.warnings;
  return solve_report.dump();
}

void Deformer::apply(GaussianScene& out, ApplyPart part) {
  if (out.count != rest_->count || out.sh_degree != rest_->sh_degree)
    throw InputError("apply: output scene has " + std::to_string(out.count) + " Gaussians of SH degree " +
                     std::to_string(out.sh_degree) + ", the rest scene " + std::to_string(rest_->count) +
                     " of degree " + std::to_string(rest_->sh_degree));
  out.check_consistent("apply: output scene");
  Stopwatch t;
  check_progress("interpolation", 0);
  if (&out != rest_.get()) {
    // Outside the region the geometry is the rest geometry, bit for bit.
    std::vector<uint8_t> in_region(static_cast<size_t>(rest_->count), 0);
    for (int64_t g : binding_.gaussians) in_region[g] = 1;
    const int m = 3 * rest_->sh_rest_per_channel();
#pragma omp parallel for schedule(static)
    for (int64_t g = 0; g < rest_->count; ++g) {
      if (in_region[g]) continue;
      std::memcpy(&out.means[3 * g], &rest_->means[3 * g], 3 * sizeof(float));
      if (part == ApplyPart::Positions) continue;
      std::memcpy(&out.rotations[4 * g], &rest_->rotations[4 * g], 4 * sizeof(float));
      std::memcpy(&out.log_scales[3 * g], &rest_->log_scales[3 * g], 3 * sizeof(float));
      if (m && part == ApplyPart::All) std::memcpy(&out.f_rest[size_t(g) * m], &rest_->f_rest[size_t(g) * m], m * sizeof(float));
    }
  }
  const bool full = part == ApplyPart::All;
  interpolate_gaussians(binding_, motions_, recipe_.interpolation, *rest_, out, part,
                        full ? displacement_.data() : nullptr);
  json& r = report_->data;
  static const char* const kTiming[] = {"interpolation_positions", "interpolation_pose", "interpolation"};
  r["timings_s"][kTiming[static_cast<int>(part)]] = t.seconds();
  if (full) {
    const double threshold = moved_threshold_;
    int64_t moved = 0;
    double max_d = 0;
    for (float d : displacement_) {
      moved += d > threshold;
      max_d = std::max(max_d, double(d));
    }
    r["moved_gaussians"] = moved;
    r["moved_threshold"] = threshold;
    r["max_displacement"] = max_d;
  }
}

void Deformer::transform_points(const double* points, int64_t n, double* out) const {
  std::vector<uint8_t> follows;
  if (recipe_.has_region) {
    follows.resize(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) {
      bool inside = true;
      for (int a = 0; a < 3; ++a)
        inside &= points[3 * i + a] >= recipe_.box_min[a] && points[3 * i + a] <= recipe_.box_max[a];
      follows[i] = inside;
    }
  }
  interpolate_points(points, n, follows.empty() ? nullptr : follows.data(), *node_index_, motions_, recipe_.k_interp,
                     recipe_.interpolation, recipe_.temperature, out);
}

std::string Deformer::report() const { return report_->data.dump(); }

}  // namespace arapgs
