// read_scene: detection by content, then whichever format reader it picks (PLY,
// compressed PLY, .splat, SPZ v1-v4, SOG zip). The first input byte picks the file
// name, because .splat is recognised by its name alone and the other names let a
// reader that looks at the name see each one; the rest of the input is the file.
#include <cstddef>
#include <cstdint>

#include "formats/scene_file.hpp"
#include "fuzz/fuzz_harness.hpp"

namespace {
arapgs::fuzz::ScratchFolder& scratch() {
  static arapgs::fuzz::ScratchFolder folder("scene_file");
  return folder;
}
const char* const kNames[] = {"input.ply", "input.splat", "input.spz", "input.sog", "input.compressed.ply"};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  auto& folder = scratch();
  folder.clear();
  const char* name = kNames[data[0] % (sizeof(kNames) / sizeof(kNames[0]))];
  const std::string path = folder.write(name, data + 1, size - 1);
  arapgs::fuzz::expect_clean_refusal(path, [&] {
    arapgs::SceneReadInfo info;
    const arapgs::GaussianScene scene = arapgs::read_scene(path, {}, &info);
    scene.check_consistent("fuzz_scene_file");
  });
  return 0;
}
