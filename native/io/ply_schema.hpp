// The standard 3DGS PLY schema: which property name maps to which scene array.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/gaussian_scene.hpp"

namespace arapgs {

enum class Attribute { Means, Normals, FDc, FRest, Opacity, LogScales, Rotations };

struct AttributeSlot {
  Attribute attribute;
  int component;  // index within the attribute's per-Gaussian values
};

// Per-Gaussian float count of an attribute in a scene.
int attribute_width(const GaussianScene& s, Attribute a);
float* attribute_data(GaussianScene& s, Attribute a);
const float* attribute_data(const GaussianScene& s, Attribute a);

// Maps a standard property name to its slot ("f_rest_12" -> FRest, 12).
// Returns nullopt for names that are not standard 3DGS properties.
std::optional<AttributeSlot> standard_slot(const std::string& name);

// Standard property order as the reference 3DGS writer emits it.
std::vector<PlyLayout::Property> standard_vertex_properties(int sh_degree, bool has_normals);

// Number of f_rest properties for each SH degree 0..3.
constexpr int kRestCountForDegree[4] = {0, 9, 24, 45};

}  // namespace arapgs
