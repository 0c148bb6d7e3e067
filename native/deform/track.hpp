// An animated edit as data: the track (docs/animation.md), one JSON file holding the rest
// scene's SHA-256, the edit's parameters and handles at rest (kind, centre, radius, name:
// what a Deformer precomputes from) and, per frame, the transform of every drag handle.
// A frame's recipe is the edit with those transforms; its handles are parsed by the
// recipe's own parser, so a bad frame gets the recipe's message, prefixed with where it is:
// `track.json: frames[12] (frame 13).handles[1].rotate: ...`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "deform/recipe.hpp"

namespace arapgs {

// Blender's frame numbers (MINAFRAME, MAXFRAME): every frame a scene can have.
constexpr int64_t kMinTrackFrame = -1048574;
constexpr int64_t kMaxTrackFrame = 1048574;

struct TrackFrame {
  int64_t frame = 0;
  std::vector<Handle> handles;  // every handle of the edit, in its order; drags moved for this frame
};

struct EditTrack {
  std::string scene_sha256;                // 64 lowercase hex digits
  int64_t scene_count = -1;                // Gaussians of the rest scene; -1 when the track does not say
  EditRecipe edit;                         // the parameters, and the handles at rest (no motion)
  std::vector<std::string> handle_names;   // per handle of the edit; "" where it has none
  std::vector<TrackFrame> frames;          // in the file's order; frame numbers distinct
};

// Parses and validates a track. Errors are InputError messages that start with `source`
// (the file's name) and say where: `edit.handles[1].radius`, `frames[3] (frame 7).handles[0]`.
EditTrack parse_track(const std::string& json_text, const std::string& source = "track");

// The recipe of frames[index]: the edit with that frame's handles.
EditRecipe frame_recipe(const EditTrack& track, size_t index);

}  // namespace arapgs
