#include "deform/recipe.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>
#include <limits>
#include <set>

#include "core/errors.hpp"
#include "core/json_document.hpp"
#include "core/quoted.hpp"

namespace arapgs {

using nlohmann::json;

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) { throw InputError(where + ": " + what); }

void check_keys(const json& j, const std::string& where, const std::set<std::string>& allowed) {
  if (!j.is_object()) fail(where, "must be a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!allowed.count(it.key())) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(where, "unknown key " + quote_bytes(it.key()) + " (known: " + list + ")");
    }
}

double get_number(const json& j, const std::string& where) {
  if (!j.is_number()) fail(where, "must be a number, got " + excerpt(j.dump(), kMaxQuotedBytes));
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(where, "must be finite");
  return v;
}

int64_t get_integer(const json& j, const std::string& where, int64_t lo, int64_t hi) {
  if (!j.is_number_integer() && !j.is_number_unsigned()) fail(where, "must be an integer, got " + excerpt(j.dump(), kMaxQuotedBytes));
  const int64_t v = j.get<int64_t>();
  if (v < lo || v > hi) fail(where, "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + std::to_string(v));
  return v;
}

Eigen::Vector3d get_vec3(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) fail(where, "must be an array of 3 numbers, got " + excerpt(j.dump(), kMaxQuotedBytes));
  return Eigen::Vector3d(get_number(j[0], where + "[0]"), get_number(j[1], where + "[1]"), get_number(j[2], where + "[2]"));
}

std::string get_choice(const json& j, const std::string& where, const std::set<std::string>& choices) {
  if (!j.is_string() || !choices.count(j.get<std::string>())) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    fail(where, "must be one of " + list + ", got " + excerpt(j.dump(), kMaxQuotedBytes));
  }
  return j.get<std::string>();
}

// A quaternion already unit to rounding is kept as given, so that normalising is
// idempotent: a recipe written back by normalized_recipe reads as the same rotation.
Eigen::Quaterniond unit_quaternion(Eigen::Quaterniond q) {
  if (std::abs(q.squaredNorm() - 1.0) > 8 * std::numeric_limits<double>::epsilon()) q.normalize();
  return q;
}

Eigen::Quaterniond parse_rotation(const json& j, const std::string& where) {
  if (j.is_object() && j.contains("quaternion")) {
    check_keys(j, where, {"quaternion"});
    const json& q = j["quaternion"];
    if (!q.is_array() || q.size() != 4) fail(where + ".quaternion", "must be [w, x, y, z]");
    Eigen::Quaterniond qq(get_number(q[0], where + ".quaternion[0]"), get_number(q[1], where + ".quaternion[1]"),
                          get_number(q[2], where + ".quaternion[2]"), get_number(q[3], where + ".quaternion[3]"));
    if (!(qq.norm() > 1e-12)) fail(where + ".quaternion", "must not be zero");
    return unit_quaternion(qq);
  }
  check_keys(j, where, {"axis", "degrees"});
  if (!j.contains("axis") || !j.contains("degrees")) fail(where, "needs 'axis' and 'degrees' (or 'quaternion')");
  const Eigen::Vector3d axis = get_vec3(j["axis"], where + ".axis");
  if (!(axis.norm() > 1e-12)) fail(where + ".axis", "must not be zero");
  const double deg = get_number(j["degrees"], where + ".degrees");
  return unit_quaternion(Eigen::Quaterniond(Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized())));
}

Handle parse_handle(const json& j, const std::string& where) {
  check_keys(j, where, {"kind", "center", "radius", "translate", "rotate", "scale", "name"});
  Handle h;
  if (!j.contains("kind")) fail(where, "needs 'kind' (\"drag\" or \"anchor\")");
  h.kind = get_choice(j["kind"], where + ".kind", {"drag", "anchor"}) == "drag" ? Handle::Kind::Drag : Handle::Kind::Anchor;
  if (!j.contains("center")) fail(where, "needs 'center'");
  h.center = get_vec3(j["center"], where + ".center");
  if (!j.contains("radius")) fail(where, "needs 'radius'");
  h.radius = get_number(j["radius"], where + ".radius");
  if (!(h.radius >= 0)) fail(where + ".radius", "must be >= 0, got " + std::to_string(h.radius));
  const bool has_motion = j.contains("translate") || j.contains("rotate") || j.contains("scale");
  if (h.kind == Handle::Kind::Anchor && has_motion)
    fail(where, "an anchor keeps its nodes fixed; it cannot have translate, rotate or scale");
  if (j.contains("translate")) h.translate = get_vec3(j["translate"], where + ".translate");
  if (j.contains("rotate")) {
    h.quaternion = parse_rotation(j["rotate"], where + ".rotate");
    h.rotation = h.quaternion.toRotationMatrix();
  }
  if (j.contains("scale")) {
    h.scale = get_vec3(j["scale"], where + ".scale");
    if (!(h.scale.minCoeff() > 0)) fail(where + ".scale", "must be positive in every axis");
  }
  return h;
}

std::vector<Handle> parse_handle_list(const json& j, const std::string& where) {
  if (!j.is_array()) fail(where, "must be an array of handles");
  std::vector<Handle> out;
  for (size_t i = 0; i < j.size(); ++i) out.push_back(parse_handle(j[i], where + "[" + std::to_string(i) + "]"));
  return out;
}

json parse_text(const std::string& text, const std::string& source) { return parse_json_document(text, source); }

void parse_region(const json& j, const std::string& where, EditRecipe& r) {
  if (j.is_null()) return;
  check_keys(j, where, {"box_min", "box_max"});
  if (!j.contains("box_min") || !j.contains("box_max")) fail(where, "needs 'box_min' and 'box_max'");
  r.box_min = get_vec3(j["box_min"], where + ".box_min");
  r.box_max = get_vec3(j["box_max"], where + ".box_max");
  if (!(r.box_min.array() <= r.box_max.array()).all()) fail(where, "box_min must be <= box_max in every axis");
  r.has_region = true;
}

}  // namespace

const char* interpolation_name(InterpolationMode m) {
  switch (m) {
    case InterpolationMode::Paper: return "paper";
    case InterpolationMode::Rigid: return "rigid";
    case InterpolationMode::Affine: return "affine";
    case InterpolationMode::Adaptive: return "adaptive";
  }
  return "?";
}

EditRecipe parse_recipe(const std::string& text, const std::string& source) {
  const json j = parse_text(text, source);
  check_keys(j, source, {"nodes", "k", "k_interp", "iterations", "seed", "weights", "interpolation", "temperature",
                         "tolerance", "rotation_fit", "start", "free_pieces", "region", "handles"});
  EditRecipe r;
  auto at = [&](const char* key) { return source + "." + key; };
  if (j.contains("nodes")) r.nodes = get_integer(j["nodes"], at("nodes"), 2, int64_t(1) << 31);
  if (j.contains("k")) r.k = static_cast<int>(get_integer(j["k"], at("k"), 1, 256));
  if (j.contains("k_interp")) r.k_interp = static_cast<int>(get_integer(j["k_interp"], at("k_interp"), 1, 64));
  if (j.contains("iterations")) r.iterations = static_cast<int>(get_integer(j["iterations"], at("iterations"), 0, 10000));
  if (j.contains("seed")) r.seed = static_cast<uint64_t>(get_integer(j["seed"], at("seed"), 0, INT64_MAX));
  if (j.contains("weights"))
    r.weights = get_choice(j["weights"], at("weights"), {"uniform", "gaussian"}) == "uniform" ? EdgeWeights::Uniform
                                                                                               : EdgeWeights::Gaussian;
  if (j.contains("interpolation")) {
    const std::string m = get_choice(j["interpolation"], at("interpolation"), {"paper", "rigid", "affine", "adaptive"});
    r.interpolation = m == "paper"    ? InterpolationMode::Paper
                      : m == "rigid"  ? InterpolationMode::Rigid
                      : m == "affine" ? InterpolationMode::Affine
                                      : InterpolationMode::Adaptive;
  }
  if (j.contains("temperature")) {
    r.temperature = get_number(j["temperature"], at("temperature"));
    if (!(r.temperature > 0)) fail(at("temperature"), "must be > 0");
  }
  if (j.contains("tolerance")) {
    r.tolerance = get_number(j["tolerance"], at("tolerance"));
    if (!(r.tolerance >= 0)) fail(at("tolerance"), "must be >= 0");
  }
  if (j.contains("rotation_fit"))
    r.rotation_fit = get_choice(j["rotation_fit"], at("rotation_fit"), {"svd", "iterative"}) == "svd" ? RotationFit::Svd
                                                                                                   : RotationFit::Iterative;
  if (j.contains("start")) {
    const std::string s = get_choice(j["start"], at("start"), {"rest", "harmonic"});
    r.start = s == "rest" ? ArapStart::Rest : ArapStart::Harmonic;
  }
  if (j.contains("free_pieces"))
    r.free_pieces = get_choice(j["free_pieces"], at("free_pieces"), {"pin", "follow"}) == "pin" ? FreePieces::Pin
                                                                                              : FreePieces::Follow;
  if (j.contains("region")) parse_region(j["region"], at("region"), r);
  if (j.contains("handles")) r.handles = parse_handle_list(j["handles"], at("handles"));
  return r;
}

std::vector<Handle> parse_handles(const std::string& text, const std::string& source) {
  return parse_handle_list(parse_text(text, source), source);
}

std::string recipe_to_json(const EditRecipe& r) {
  auto vec = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json j;
  j["nodes"] = r.nodes;
  j["k"] = r.k;
  j["k_interp"] = r.k_interp;
  j["iterations"] = r.iterations;
  j["seed"] = r.seed;
  j["weights"] = r.weights == EdgeWeights::Uniform ? "uniform" : "gaussian";
  j["interpolation"] = interpolation_name(r.interpolation);
  j["temperature"] = r.temperature;
  j["tolerance"] = r.tolerance;
  j["rotation_fit"] = r.rotation_fit == RotationFit::Svd ? "svd" : "iterative";
  j["start"] = r.start == ArapStart::Rest ? "rest" : "harmonic";
  j["free_pieces"] = r.free_pieces == FreePieces::Pin ? "pin" : "follow";
  j["region"] = r.has_region ? json{{"box_min", vec(r.box_min)}, {"box_max", vec(r.box_max)}} : json(nullptr);
  j["handles"] = json::array();
  for (const Handle& h : r.handles) {
    json hj{{"kind", h.kind == Handle::Kind::Drag ? "drag" : "anchor"}, {"center", vec(h.center)}, {"radius", h.radius}};
    if (h.kind == Handle::Kind::Drag) {
      const Eigen::Quaterniond& q = h.quaternion;
      hj["translate"] = vec(h.translate);
      hj["rotate"] = {{"quaternion", json::array({q.w(), q.x(), q.y(), q.z()})}};
      hj["scale"] = vec(h.scale);
    }
    j["handles"].push_back(hj);
  }
  return j.dump(2);
}

}  // namespace arapgs
