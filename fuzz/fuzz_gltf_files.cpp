// glTF splats (KHR_gaussian_splatting) as read_scene finds them. The first input byte picks
// the form, the rest is the file or is split into files with kFileSeparator:
//   even: a .glb alone (its BIN chunk, data URIs);
//   odd:  a .gltf (JSON), then scene.bin and sub/part.bin, the buffers a URI may name beside
//         it (a URI that climbs out must be refused before any file outside is opened).
// fuzz_scene_file does not reach glTF (its name byte picks among the other formats' names).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "formats/scene_file.hpp"
#include "fuzz/fuzz_harness.hpp"

namespace {
arapgs::fuzz::ScratchFolder& scratch() {
  static arapgs::fuzz::ScratchFolder folder("gltf_files");
  return folder;
}
const char* const kFiles[] = {"scene.gltf", "scene.bin", "sub/part.bin"};
constexpr size_t kFileCount = sizeof(kFiles) / sizeof(kFiles[0]);
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  auto& folder = scratch();
  folder.clear();
  std::string path;
  if (data[0] & 1) {
    std::filesystem::create_directories(folder.path() + "/sub");
    const auto parts = arapgs::fuzz::split_files(data + 1, size - 1, kFileCount);
    for (size_t i = 0; i < parts.size(); ++i) folder.write(kFiles[i], parts[i]);
    path = folder.path() + "/scene.gltf";
  } else {
    path = folder.write("scene.glb", data + 1, size - 1);
  }
  arapgs::fuzz::expect_clean_refusal(folder.path(), [&] {
    arapgs::SceneReadInfo info;
    const arapgs::GaussianScene scene = arapgs::read_scene(path, {}, &info);
    scene.check_consistent("fuzz_gltf_files");
  });
  return 0;
}
