// parse_recipe on JSON text: the JSON parser, every key's type and range checks, the
// handles and rotations. A recipe that parses must come back from recipe_to_json as
// a recipe that parses again (the CLI and the add-on store recipes that way).
#include <cstddef>
#include <cstdint>
#include <string>

#include "deform/recipe.hpp"
#include "fuzz/fuzz_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string source = "fuzz-recipe.json";
  arapgs::EditRecipe recipe;
  bool parsed = false;
  arapgs::fuzz::expect_clean_refusal(source, [&] {
    recipe = arapgs::parse_recipe(text, source);
    parsed = true;
  });
  if (!parsed) return 0;
  const arapgs::EditRecipe again = arapgs::parse_recipe(arapgs::recipe_to_json(recipe), "normalised recipe");
  if (again.handles.size() != recipe.handles.size() || again.nodes != recipe.nodes) std::abort();
  return 0;
}
