#include "deform/track.hpp"

#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/errors.hpp"
#include "core/json_document.hpp"
#include "core/quoted.hpp"

namespace arapgs {

using nlohmann::json;

namespace {

constexpr const char* kFormat = "arap_gs.track";
constexpr int64_t kVersion = 1;

[[noreturn]] void fail(const std::string& where, const std::string& what) { throw InputError(where + ": " + what); }

std::string listed(const std::set<std::string>& names) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  return list;
}

void check_keys(const json& j, const std::string& where, const std::set<std::string>& allowed) {
  if (!j.is_object()) fail(where, "must be a JSON object, got " + quote_bytes(j.dump()));
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!allowed.count(it.key())) fail(where, "unknown key " + quote_bytes(it.key()) + " (known: " + listed(allowed) + ")");
}

const json& required(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key)) fail(where, std::string("needs '") + key + "'");
  return j[key];
}

int64_t get_integer(const json& j, const std::string& where, int64_t lo, int64_t hi) {
  if (!j.is_number_integer() && !j.is_number_unsigned()) fail(where, "must be an integer, got " + quote_bytes(j.dump()));
  if (j.is_number_unsigned() && j.get<uint64_t>() > uint64_t(INT64_MAX)) fail(where, "must be at most " + std::to_string(hi));
  const int64_t v = j.get<int64_t>();
  if (v < lo || v > hi) fail(where, "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + std::to_string(v));
  return v;
}

json parse_text(const std::string& text, const std::string& source) { return parse_json_document(text, source); }

void parse_header(const json& j, const std::string& source) {
  const json& format = required(j, "format", source);
  if (!format.is_string() || format.get<std::string>() != kFormat)
    fail(source + ": format", std::string("must be \"") + kFormat + "\", got " + quote_bytes(format.dump()));
  const int64_t version = get_integer(required(j, "version", source), source + ": version", 1, INT64_MAX);
  if (version > kVersion)
    fail(source + ": version", "is " + std::to_string(version) + ": the track was written by a newer ARAP-GS (this one reads version " +
                                  std::to_string(kVersion) + ")");
}

void parse_scene(const json& j, const std::string& where, EditTrack& t) {
  check_keys(j, where, {"sha256", "count"});
  const json& hash = required(j, "sha256", where);
  std::string hex = hash.is_string() ? hash.get<std::string>() : std::string();
  bool ok = hex.size() == 64;
  for (char& c : hex) {
    if (c >= 'A' && c <= 'F') c = static_cast<char>(c - 'A' + 'a');
    ok &= (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
  }
  if (!ok) fail(where + ".sha256", "must be 64 hexadecimal digits (the rest scene's SHA-256), got " + quote_bytes(hash.dump()));
  t.scene_sha256 = hex;
  if (j.contains("count")) t.scene_count = get_integer(j["count"], where + ".count", 0, INT64_MAX);
}

// The edit is a recipe whose handles are at rest: their motion is each frame's.
void parse_edit(const json& j, const std::string& where, EditTrack& t) {
  if (!j.is_object()) fail(where, "must be a JSON object (a recipe without handle motion), got " + quote_bytes(j.dump()));
  const json& handles = required(j, "handles", where);
  if (handles.is_array())
    for (size_t i = 0; i < handles.size(); ++i) {
      const json& h = handles[i];
      const std::string at = where + ".handles[" + std::to_string(i) + "]";
      if (!h.is_object()) continue;  // the recipe's parser says what is wrong with it
      for (const char* key : {"translate", "rotate", "scale"})
        if (h.contains(key))
          fail(at + "." + key, "a handle's motion belongs to each frame (frames[].handles), not to the edit");
      t.handle_names.push_back(h.contains("name") && h["name"].is_string() ? h["name"].get<std::string>() : "");
    }
  t.edit = parse_recipe(j.dump(), where);
  t.handle_names.resize(t.edit.handles.size());
  bool any_drag = false;
  for (const Handle& h : t.edit.handles) any_drag |= h.kind == Handle::Kind::Drag;
  if (!any_drag) fail(where + ".handles", "has no drag handle: a track animates drag handles");
}

std::string drag_names(const EditTrack& t) {
  std::string list;
  for (size_t i = 0; i < t.edit.handles.size(); ++i)
    if (t.edit.handles[i].kind == Handle::Kind::Drag)
      list += (list.empty() ? "" : ", ") + (t.handle_names[i].empty() ? "handles[" + std::to_string(i) + "]"
                                                                       : quote_bytes(t.handle_names[i]));
  return list;
}

// One frame: its number, and an entry per drag handle of the edit (in the edit's order)
// with that handle's translate / rotate / scale, parsed by the recipe's handle parser.
TrackFrame parse_frame(const json& j, const std::string& where_index, const EditTrack& t) {
  check_keys(j, where_index, {"frame", "handles"});
  TrackFrame f;
  f.frame = get_integer(required(j, "frame", where_index), where_index + ".frame", kMinTrackFrame, kMaxTrackFrame);
  const std::string where = where_index + " (frame " + std::to_string(f.frame) + ")";
  const json& entries = required(j, "handles", where);
  if (!entries.is_array()) fail(where + ".handles", "must be an array (one entry per drag handle of the edit)");
  std::vector<size_t> drags;
  for (size_t i = 0; i < t.edit.handles.size(); ++i)
    if (t.edit.handles[i].kind == Handle::Kind::Drag) drags.push_back(i);
  if (entries.size() != drags.size())
    fail(where + ".handles", "lists " + std::to_string(entries.size()) + " handles; the edit has " +
                                 std::to_string(drags.size()) + " drag handles (" + drag_names(t) +
                                 "), one entry each, in the edit's order");
  json moved = json::array();
  for (size_t k = 0; k < drags.size(); ++k) {
    const json& e = entries[k];
    const std::string at = where + ".handles[" + std::to_string(k) + "]";
    check_keys(e, at, {"translate", "rotate", "scale", "name"});
    const Handle& rest = t.edit.handles[drags[k]];
    const std::string& name = t.handle_names[drags[k]];
    if (e.contains("name") && !(e["name"].is_string() && e["name"].get<std::string>() == name))
      fail(at + ".name", "is " + quote_bytes(e["name"].is_string() ? e["name"].get<std::string>() : e["name"].dump()) + " but the edit's drag handle " + std::to_string(k) + " is " +
                             (name.empty() ? "unnamed" : quote_bytes(name)) + " (entries follow the edit's drag handles in order)");
    json h = e;
    h["kind"] = "drag";
    h["center"] = json::array({rest.center.x(), rest.center.y(), rest.center.z()});
    h["radius"] = rest.radius;
    moved.push_back(std::move(h));
  }
  // The recipe's own parser: its messages, prefixed with this frame's place in the track.
  const std::vector<Handle> parsed = parse_handles(moved.dump(), where + ".handles");
  f.handles = t.edit.handles;
  for (size_t k = 0; k < drags.size(); ++k) f.handles[drags[k]] = parsed[k];
  return f;
}

}  // namespace

EditTrack parse_track(const std::string& text, const std::string& source) {
  const json j = parse_text(text, source);
  check_keys(j, source, {"format", "version", "scene", "edit", "frames"});
  parse_header(j, source);
  EditTrack t;
  parse_scene(required(j, "scene", source), source + ": scene", t);
  parse_edit(required(j, "edit", source), source + ": edit", t);
  const json& frames = required(j, "frames", source);
  if (!frames.is_array() || frames.empty()) fail(source + ": frames", "must be a non-empty array of frames");
  std::map<int64_t, size_t> seen;
  for (size_t i = 0; i < frames.size(); ++i) {
    const std::string where = source + ": frames[" + std::to_string(i) + "]";
    TrackFrame f = parse_frame(frames[i], where, t);
    const auto [it, fresh] = seen.emplace(f.frame, i);
    if (!fresh)
      fail(where, "frame " + std::to_string(f.frame) + " is listed twice (also frames[" + std::to_string(it->second) + "])");
    t.frames.push_back(std::move(f));
  }
  return t;
}

EditRecipe frame_recipe(const EditTrack& track, size_t index) {
  if (index >= track.frames.size())
    throw InputError("track: frame index " + std::to_string(index) + " is outside 0.." +
                     std::to_string(track.frames.size() - 1));
  EditRecipe r = track.edit;
  r.handles = track.frames[index].handles;
  return r;
}

}  // namespace arapgs
