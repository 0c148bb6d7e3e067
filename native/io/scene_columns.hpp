// A scene attribute's per-Gaussian components as rows of one property each (N values per
// row): the layout of storages that keep one array per PLY property (Blender meshes, whose
// point attributes foreach_get / foreach_set fill one at a time). The copies are blocked
// over Gaussians so that each pass reads the attribute once, whatever the row count.
#pragma once

#include "core/gaussian_scene.hpp"
#include "io/ply_schema.hpp"

namespace arapgs {

// rows[r * N + g] = component (first + r) of attribute `a` of Gaussian g, for r < count.
void scene_columns_to_rows(const GaussianScene& scene, Attribute a, int first, int count, float* rows);

// The inverse: component (first + r) of attribute `a` of every Gaussian from rows[r * N + g].
void rows_to_scene_columns(const float* rows, Attribute a, int first, int count, GaussianScene& scene);

// Throws InputError unless components first .. first + count - 1 exist in `a` of `scene`.
void check_column_range(const GaussianScene& scene, Attribute a, int first, int count, const char* what);

}  // namespace arapgs
