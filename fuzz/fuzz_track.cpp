// parse_track on JSON text: the track's own keys (format, version, scene, frames, each
// frame's entries) and, through the recipe's parser, the edit and every frame's handles.
// A track that parses must give every frame a recipe that comes back from recipe_to_json
// as the same handles (the CLI hands frames to workers that way), and every frame number
// once.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>

#include "deform/recipe.hpp"
#include "deform/track.hpp"
#include "fuzz/fuzz_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string source = "fuzz-track.json";
  arapgs::EditTrack track;
  bool parsed = false;
  arapgs::fuzz::expect_clean_refusal(source, [&] {
    track = arapgs::parse_track(text, source);
    parsed = true;
  });
  if (!parsed) return 0;
  std::set<int64_t> frames;
  for (size_t i = 0; i < track.frames.size(); ++i) {
    if (!frames.insert(track.frames[i].frame).second) std::abort();
    const arapgs::EditRecipe recipe = arapgs::frame_recipe(track, i);
    if (recipe.handles.size() != track.edit.handles.size()) std::abort();
    const arapgs::EditRecipe again = arapgs::parse_recipe(arapgs::recipe_to_json(recipe), "frame recipe");
    for (size_t h = 0; h < recipe.handles.size(); ++h)
      if (again.handles[h].quaternion.coeffs() != recipe.handles[h].quaternion.coeffs() ||
          again.handles[h].translate != recipe.handles[h].translate || again.handles[h].scale != recipe.handles[h].scale)
        std::abort();
  }
  return 0;
}
