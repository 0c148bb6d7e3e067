// Reading values out of a glTF document (a JSON tree from strangers): every lookup checks
// the value's type and range and fails with one line naming the file and the value's place
// in the document ("accessors[3].count"), so no reader of glTF trusts a field unchecked.
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <string>

#include "core/errors.hpp"

namespace arapgs::gltf {

using nlohmann::json;

// "PATH: WHAT" as an InputError.
[[noreturn]] inline void fail(const std::string& path, const std::string& what) {
  throw InputError(path + ": " + what);
}

// The member `key` of the object at `where`, or nullptr when it is absent.
inline const json* find_member(const json& object, const char* key, const std::string& path,
                               const std::string& where) {
  if (!object.is_object()) fail(path, "'" + where + "' must be a JSON object");
  auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

inline const json& member(const json& object, const char* key, const std::string& path, const std::string& where) {
  const json* v = find_member(object, key, path, where);
  if (!v) fail(path, "missing '" + (where.empty() ? std::string(key) : where + "." + key) + "'");
  return *v;
}

// An integer in [lo, hi] (a float with no fraction counts: JSON has one number type).
inline int64_t integer(const json& value, const std::string& path, const std::string& where, int64_t lo,
                       int64_t hi) {
  double d = 0;
  if (value.is_number_unsigned()) {
    const uint64_t u = value.get<uint64_t>();
    d = u > uint64_t(INT64_MAX) ? 9.3e18 : double(u);
    if (u <= uint64_t(INT64_MAX)) {
      const int64_t v = int64_t(u);
      if (v < lo || v > hi)
        fail(path, "'" + where + "' is " + std::to_string(v) + ", outside " + std::to_string(lo) + ".." +
                       std::to_string(hi));
      return v;
    }
  } else if (value.is_number_integer()) {
    const int64_t v = value.get<int64_t>();
    if (v < lo || v > hi)
      fail(path, "'" + where + "' is " + std::to_string(v) + ", outside " + std::to_string(lo) + ".." +
                     std::to_string(hi));
    return v;
  } else if (value.is_number_float()) {
    d = value.get<double>();
    if (!(std::floor(d) == d)) fail(path, "'" + where + "' must be an integer");
  } else {
    fail(path, "'" + where + "' must be an integer");
  }
  if (!(d >= double(lo) && d <= double(hi)))
    fail(path, "'" + where + "' is outside " + std::to_string(lo) + ".." + std::to_string(hi));
  return int64_t(d);
}

inline int64_t integer_member(const json& object, const char* key, const std::string& path,
                              const std::string& where, int64_t lo, int64_t hi, int64_t fallback) {
  const json* v = find_member(object, key, path, where);
  return v ? integer(*v, path, where + "." + key, lo, hi) : fallback;
}

inline const std::string& string_value(const json& value, const std::string& path, const std::string& where) {
  if (!value.is_string()) fail(path, "'" + where + "' must be a string");
  return value.get_ref<const std::string&>();
}

inline double finite_number(const json& value, const std::string& path, const std::string& where) {
  if (!value.is_number() || !std::isfinite(value.get<double>()))
    fail(path, "'" + where + "' must be a finite number");
  return value.get<double>();
}

// The array `key` of the document's top level, or an empty array when absent.
inline const json& top_array(const json& doc, const char* key, const std::string& path) {
  static const json empty = json::array();
  const json* v = find_member(doc, key, path, "(top level)");
  if (!v) return empty;
  if (!v->is_array()) fail(path, "'" + std::string(key) + "' must be an array");
  return *v;
}

// Element `index` of the top-level array `key` ("accessors", "bufferViews", ...).
inline const json& indexed(const json& doc, const char* key, int64_t index, const std::string& path,
                           const std::string& referrer) {
  const json& list = top_array(doc, key, path);
  if (index < 0 || size_t(index) >= list.size())
    fail(path, "'" + referrer + "' refers to " + key + "[" + std::to_string(index) + "], but the file has " +
                   std::to_string(list.size()));
  return list[size_t(index)];
}

inline std::string at(const char* list, int64_t index) { return std::string(list) + "[" + std::to_string(index) + "]"; }

}  // namespace arapgs::gltf
