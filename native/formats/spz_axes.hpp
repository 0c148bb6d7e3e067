// SPZ's axes and the engine's. SPZ stores RUB (x right, y up, z back) unless a
// v4 coordinate-system extension names another of its 16 systems; the engine's
// scenes keep the PLY's RDF (x right, y down, z forward). Reading converts from
// the file's system to RDF, writing from RDF to RUB, as the reference library
// does with `to: RDF` / `from: RDF` (which is what splat-transform asks of it):
//   positions    p' = M p
//   quaternions  a flip F = diag(fx, fy, fz) turns (w, x, y, z) into
//                (w, fy fz x, fx fz y, fx fy z) (the rotation conjugated by F);
//                the 90-degree turn of the rotated family multiplies from the left
//   SH           a flip multiplies each real basis function by its parity in x, y
//                and z (band 1: y, z, x; band 2: xy, yz, 1, xz, 1; band 3: y, xyz,
//                y, z, x, z, x); the 90-degree turn rotates the bands (rotate_sh).
// RUB <-> RDF is the flip diag(1, -1, -1) (the 180-degree turn about x), its own
// inverse.
#pragma once

#include <cstdint>
#include <string>

#include "core/gaussian_scene.hpp"

namespace arapgs::spz {

constexpr uint32_t kRUB = 4;
constexpr uint32_t kRDF = 6;
constexpr uint32_t kMaxCoordinateSystem = 16;

// "LDB", "RDB", ... "RBU" for 1..16, "UNSPECIFIED" for 0.
const char* coordinate_system_name(uint32_t system);

// From a system to RDF: first the flip, then (rotated family, systems 9-16) the
// turn (x, y, z) -> (x, z, -y), exactly as the reference composes them.
struct AxisChange {
  float flip[3] = {1, 1, 1};
  bool turn = false;
  bool identity() const { return !turn && flip[0] == 1 && flip[1] == 1 && flip[2] == 1; }
};

// The change from `system` (1-16; 0, unspecified, counts as RUB) to RDF.
AxisChange change_to_rdf(uint32_t system);

// The change from RDF to RUB (what the writer applies): the flip diag(1, -1, -1).
AxisChange change_rdf_to_rub();

// Applies `change` to every Gaussian of `scene` in place (positions, rotations,
// SH; scales, opacity and colour do not depend on the axes).
void change_axes(GaussianScene& scene, const AxisChange& change);

// The sign a flip gives SH coefficient k (0-based, band 1 first, k < 15).
float sh_flip_sign(int k, const float flip[3]);

}  // namespace arapgs::spz
