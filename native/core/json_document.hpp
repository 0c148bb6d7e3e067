// Parsing JSON that comes from strangers (SOG meta.json and lod-meta.json, recipes, tracks,
// camera files, model files), one way everywhere: nesting bounded before anything parses it
// (json_limits.hpp), and a parse error reported as one line naming the input, with nlohmann's
// own message cut and escaped (it quotes the token it stopped at, which can be megabytes, or
// bytes that are not UTF-8). Header-only: every area that reads JSON links nlohmann_json.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

#include "core/errors.hpp"
#include "core/json_limits.hpp"
#include "core/quoted.hpp"

namespace arapgs {

// nlohmann's message without its "[json.exception.parse_error.101] " tag.
inline std::string json_error_text(const char* what) {
  const std::string text(what);
  const size_t close = text.find("] ");
  return excerpt(close == std::string::npos ? text : text.substr(close + 2));
}

// The document in `size` bytes at `data`; throws InputError "WHERE: not valid JSON (...)" or the
// nesting limit's message. A number beyond double (nlohmann's out_of_range) is a parse error too.
inline nlohmann::json parse_json_document(const char* data, size_t size, const std::string& where) {
  check_json_nesting(data, size, where);
  try {
    return nlohmann::json::parse(data, data + size);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": not valid JSON (" + json_error_text(e.what()) + ")");
  }
}

inline nlohmann::json parse_json_document(const std::string& text, const std::string& where) {
  return parse_json_document(text.data(), text.size(), where);
}

}  // namespace arapgs
