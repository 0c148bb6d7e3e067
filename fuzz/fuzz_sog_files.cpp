// SOG as a folder and as a level-of-detail set: the files read_scene finds beside
// meta.json or lod-meta.json. The first input byte picks the form, the rest is split
// into files with kFileSeparator:
//   even: a scene folder: meta.json, then the images it names by splat-transform's
//         names (means_l, means_u, scales, quats, sh0, shN_centroids, shN_labels .webp);
//   odd:  a LOD set: lod-meta.json, then the scenes it may name, as 0.sog, 1.sog and
//         2.sog (zips) and 3/meta.json with its images as a folder.
// fuzz_scene_file reaches the .sog zip alone; this harness reaches the folder form, the
// LOD set's tree, file list and joining, and the memory rule across several files.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "formats/scene_file.hpp"
#include "fuzz/fuzz_harness.hpp"

namespace {
arapgs::fuzz::ScratchFolder& scratch() {
  static arapgs::fuzz::ScratchFolder folder("sog_files");
  return folder;
}
const char* const kSceneFiles[] = {"meta.json",   "means_l.webp",       "means_u.webp",   "scales.webp",
                                   "quats.webp",  "sh0.webp",           "shN_centroids.webp", "shN_labels.webp"};
const char* const kLodFiles[] = {"lod-meta.json", "0.sog",           "1.sog",        "2.sog",
                                 "3/meta.json",   "3/means_l.webp",  "3/means_u.webp", "3/scales.webp",
                                 "3/quats.webp",  "3/sh0.webp"};
constexpr size_t kSceneCount = sizeof(kSceneFiles) / sizeof(kSceneFiles[0]);
constexpr size_t kLodCount = sizeof(kLodFiles) / sizeof(kLodFiles[0]);
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  auto& folder = scratch();
  folder.clear();
  const bool lod = data[0] & 1;
  const auto parts = arapgs::fuzz::split_files(data + 1, size - 1, lod ? kLodCount : kSceneCount);
  if (lod) std::filesystem::create_directories(folder.path() + "/3");
  for (size_t i = 0; i < parts.size(); ++i) folder.write(lod ? kLodFiles[i] : kSceneFiles[i], parts[i]);
  const std::string path = lod ? folder.path() + "/lod-meta.json" : folder.path();
  arapgs::fuzz::expect_clean_refusal(folder.path(), [&] {
    arapgs::SceneReadInfo info;
    const arapgs::GaussianScene scene = arapgs::read_scene(path, {}, &info);
    scene.check_consistent("fuzz_sog_files");
  });
  return 0;
}
