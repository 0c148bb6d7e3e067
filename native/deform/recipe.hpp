// An edit as data: the JSON recipe (docs/recipes.md) and its validation.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "deform/arap_solver.hpp"
#include "deform/handles.hpp"
#include "deform/interpolation.hpp"
#include "deform/node_graph.hpp"

namespace arapgs {

struct EditRecipe {
  int64_t nodes = 16384;   // size of the representative subset
  int k = 32;              // graph neighbours
  int k_interp = 8;        // nodes per Gaussian in the interpolation
  int iterations = 16;     // ARAP iterations at most
  uint64_t seed = 0;
  EdgeWeights weights = EdgeWeights::Gaussian;
  InterpolationMode interpolation = InterpolationMode::Adaptive;  // measured: deformation.md
  double temperature = 1.0;  // paper mode: softmax temperature, scene units
  double tolerance = 1e-4;   // early stop on relative energy decrease
  RotationFit rotation_fit = RotationFit::Iterative;
  ArapStart start = ArapStart::Harmonic;
  FreePieces free_pieces = FreePieces::Pin;
  bool has_region = false;
  Eigen::Vector3d box_min = Eigen::Vector3d::Zero(), box_max = Eigen::Vector3d::Zero();
  std::vector<Handle> handles;
};

// Parses and validates a recipe. Errors are InputError messages that start
// with `source` (a file name, or "recipe") and name the offending key.
EditRecipe parse_recipe(const std::string& json_text, const std::string& source = "recipe");

// A JSON array of handles, as in the recipe's "handles".
std::vector<Handle> parse_handles(const std::string& json_text, const std::string& source = "handles");

// The recipe with every field spelled out (rotations as quaternions).
std::string recipe_to_json(const EditRecipe& recipe);

const char* interpolation_name(InterpolationMode m);

}  // namespace arapgs
