#include "core/json_limits.hpp"

#include "core/errors.hpp"

namespace arapgs {

void check_json_nesting(const char* data, size_t size, const std::string& where) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (size_t i = 0; i < size; ++i) {
    const char c = data[i];
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        throw InputError(where + ": JSON nested more than " + std::to_string(kMaxJsonDepth) +
                         " levels deep (at byte " + std::to_string(i) + "); no valid file of this kind nests so deep");
    } else if (c == ']' || c == '}') {
      if (depth > 0) --depth;  // an unbalanced bracket is the parser's to report
    }
  }
}

}  // namespace arapgs
