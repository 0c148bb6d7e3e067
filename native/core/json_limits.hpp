// Bounds every JSON input of the engine meets before it is parsed (SOG meta.json and
// lod-meta.json, recipes, camera files, tracks, model files): nlohmann's parser keeps
// its own stack, but what follows a parse (dump, comparison, a message quoting a value)
// recurses once per level, so a value nested 65,000 levels deep would overflow the
// stack. No JSON the engine reads needs more than a few levels.
#pragma once

#include <cstddef>
#include <string>

namespace arapgs {

constexpr int kMaxJsonDepth = 256;

// Throws InputError naming `where` when arrays and objects in the text nest deeper
// than kMaxJsonDepth (brackets inside strings do not count). Linear in the size, no
// recursion, nothing allocated.
void check_json_nesting(const char* data, size_t size, const std::string& where);

}  // namespace arapgs
