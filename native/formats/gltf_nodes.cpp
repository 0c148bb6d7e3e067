#include "formats/gltf_nodes.hpp"

#include <Eigen/Geometry>

#include "formats/gltf_json.hpp"

namespace arapgs::gltf {
namespace {

Eigen::Matrix4d local_matrix(const json& node, const std::string& path, const std::string& where) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (const json* matrix = find_member(node, "matrix", path, where)) {
    if (!matrix->is_array() || matrix->size() != 16) fail(path, "'" + where + ".matrix' must be 16 numbers");
    for (int i = 0; i < 16; ++i)  // column-major
      m(i % 4, i / 4) = finite_number((*matrix)[size_t(i)], path, where + ".matrix");
    return m;
  }
  Eigen::Vector3d t(0, 0, 0), s(1, 1, 1);
  Eigen::Quaterniond q(1, 0, 0, 0);
  auto vec = [&](const char* key, int n, double* out) {
    if (const json* v = find_member(node, key, path, where)) {
      if (!v->is_array() || v->size() != size_t(n))
        fail(path, "'" + where + "." + key + "' must be " + std::to_string(n) + " numbers");
      for (int i = 0; i < n; ++i) out[i] = finite_number((*v)[size_t(i)], path, where + "." + key);
    }
  };
  vec("translation", 3, t.data());
  vec("scale", 3, s.data());
  double r[4] = {0, 0, 0, 1};  // glTF: x, y, z, w
  vec("rotation", 4, r);
  q = Eigen::Quaterniond(r[3], r[0], r[1], r[2]);
  const double norm = q.norm();
  if (!(norm > 0)) fail(path, "'" + where + ".rotation' is a zero quaternion");
  q.coeffs() /= norm;
  m.topLeftCorner<3, 3>() = q.toRotationMatrix() * s.asDiagonal();
  m.topRightCorner<3, 1>() = t;
  return m;
}

std::vector<int64_t> root_nodes(const json& doc, const std::string& path) {
  const json& scenes = top_array(doc, "scenes", path);
  const json& nodes = top_array(doc, "nodes", path);
  std::vector<int64_t> roots;
  if (!scenes.empty()) {
    const int64_t index = integer_member(doc, "scene", path, "(top level)", 0, int64_t(scenes.size()) - 1, 0);
    const std::string where = at("scenes", index);
    const json* list = find_member(scenes[size_t(index)], "nodes", path, where);
    if (!list) return roots;
    if (!list->is_array()) fail(path, "'" + where + ".nodes' must be an array");
    for (size_t i = 0; i < list->size(); ++i)
      roots.push_back(integer((*list)[i], path, where + ".nodes", 0, int64_t(nodes.size()) - 1));
    return roots;
  }
  std::vector<uint8_t> is_child(nodes.size(), 0);
  for (size_t n = 0; n < nodes.size(); ++n)
    if (const json* children = find_member(nodes[n], "children", path, at("nodes", int64_t(n))))
      if (children->is_array())
        for (const json& c : *children) {
          const int64_t k = integer(c, path, at("nodes", int64_t(n)) + ".children", 0, int64_t(nodes.size()) - 1);
          is_child[size_t(k)] = 1;
        }
  for (size_t n = 0; n < nodes.size(); ++n)
    if (!is_child[n]) roots.push_back(int64_t(n));
  return roots;
}

}  // namespace

std::vector<MeshInstance> mesh_instances(const json& doc, const std::string& path) {
  const json& nodes = top_array(doc, "nodes", path);
  const json& meshes = top_array(doc, "meshes", path);
  std::vector<MeshInstance> out;
  if (nodes.empty()) {
    for (size_t m = 0; m < meshes.size(); ++m) out.push_back(MeshInstance{int64_t(m), -1, Eigen::Matrix4d::Identity()});
    return out;
  }
  std::vector<uint8_t> seen(nodes.size(), 0);
  std::vector<std::pair<int64_t, Eigen::Matrix4d>> stack;
  const std::vector<int64_t> roots = root_nodes(doc, path);
  for (size_t r = roots.size(); r-- > 0;) stack.emplace_back(roots[r], Eigen::Matrix4d::Identity());  // in order
  while (!stack.empty()) {
    const auto [index, parent] = stack.back();
    stack.pop_back();
    const std::string where = at("nodes", index);
    if (seen[size_t(index)])
      fail(path, where + " is reached twice from the scene (a cycle, or a node with two parents)");
    seen[size_t(index)] = 1;
    const json& node = nodes[size_t(index)];
    const Eigen::Matrix4d world = parent * local_matrix(node, path, where);
    if (const json* mesh = find_member(node, "mesh", path, where))
      out.push_back(MeshInstance{integer(*mesh, path, where + ".mesh", 0, int64_t(meshes.size()) - 1), index, world});
    if (const json* children = find_member(node, "children", path, where)) {
      if (!children->is_array()) fail(path, "'" + where + ".children' must be an array");
      for (size_t c = children->size(); c-- > 0;)
        stack.emplace_back(integer((*children)[c], path, where + ".children", 0, int64_t(nodes.size()) - 1), world);
    }
  }
  return out;
}

}  // namespace arapgs::gltf
