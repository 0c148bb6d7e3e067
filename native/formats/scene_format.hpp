// The splat file formats the engine reads and writes, and how a file's format is
// recognised: by its first bytes when reading (a name can lie), by its name when
// writing (the name is all there is).
#pragma once

#include <string>

namespace arapgs {

enum class SceneFormat {
  Ply,            // the standard 3DGS PLY (binary or ASCII), native/io
  CompressedPly,  // PlayCanvas / SuperSplat "compressed.ply": 256-splat chunks, packed fields
  Splat,          // antimatter15 ".splat": 32 bytes per splat, no header, no SH
  Spz,            // Niantic SPZ: v1-v3 one gzip stream, v4 "NGSP" header + zstd streams
  Sog,            // PlayCanvas SOG v2: meta.json + WebP images, a folder or a .sog zip
  Gltf,           // glTF 2.0 with KHR_gaussian_splatting: .glb, or .gltf (+ .bin or data URIs)
};

// "ply", "compressed-ply", "splat", "spz", "sog", "gltf": the names the API and the CLI use.
const char* scene_format_name(SceneFormat format);

// Parses a name from scene_format_name; throws InputError naming `what` otherwise.
SceneFormat parse_scene_format(const std::string& name, const std::string& what);

// The format of an existing file or folder, from its contents: a PLY header with a
// chunk element (or packed vertex properties) means compressed PLY, any other PLY
// header the standard PLY, gzip or "NGSP" means SPZ, a zip or a folder holding
// meta.json or lod-meta.json (or either file itself) means SOG, "glTF" (GLB) or a
// .gltf name with JSON text means glTF, and a size that is a
// multiple of 32 bytes with a ".splat" name means .splat (that format has no magic).
// Only regular files and folders are looked at (a FIFO is refused, never opened).
// Throws InputError naming the path when nothing matches.
SceneFormat detect_scene_format(const std::string& path);

// A regular file named *.splat whose size is a positive multiple of 32 bytes: what a
// .splat file is, whatever its first bytes look like (read_scene falls back to it when
// the format those bytes suggest cannot read the file).
bool looks_like_splat_file(const std::string& path);

// The format an output name asks for: ".compressed.ply", ".ply", ".splat", ".spz",
// ".sog", "meta.json" (a SOG folder), ".glb", ".gltf". Throws InputError naming the path otherwise.
SceneFormat scene_format_for_output(const std::string& path);

}  // namespace arapgs
