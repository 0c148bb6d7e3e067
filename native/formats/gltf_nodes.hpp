// Where a glTF file places its meshes: the nodes of its scene (`scene`, else scenes[0];
// a file without scenes: every node no other node names as a child), each node's global
// matrix (its parents' matrices times its own `matrix` or translation * rotation * scale).
// A node reached twice (a cycle, or a node with two parents) is refused; the walk keeps
// its own stack, so no depth of nesting can overflow the reader's.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace arapgs::gltf {

struct MeshInstance {
  int64_t mesh = 0;
  int64_t node = -1;  // -1: a file with meshes and no nodes (each mesh placed once, unmoved)
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();
};

std::vector<MeshInstance> mesh_instances(const nlohmann::json& doc, const std::string& path);

}  // namespace arapgs::gltf
