// The COLMAP binary model reader: cameras.bin, images.bin and points3D.bin, packed into
// one input with kFileSeparator (fewer parts leave the later files missing), read
// by read_colmap_model with its reference checks and turned into cameras by
// cameras_from_colmap, as load_cameras does.
#include <cstddef>
#include <cstdint>

#include "camera/colmap_cameras.hpp"
#include "camera/colmap_model.hpp"
#include "fuzz/fuzz_harness.hpp"

namespace {
arapgs::fuzz::ScratchFolder& scratch() {
  static arapgs::fuzz::ScratchFolder folder("colmap_binary");
  return folder;
}
const char* const kFiles[] = {"cameras.bin", "images.bin", "points3D.bin"};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto& folder = scratch();
  folder.clear();
  const auto parts = arapgs::fuzz::split_files(data, size, 3);
  for (size_t i = 0; i < parts.size(); ++i) folder.write(kFiles[i], parts[i]);
  arapgs::fuzz::expect_clean_refusal(folder.path(), [&] {
    const arapgs::ColmapModel model = arapgs::read_colmap_model(folder.path(), true);
    (void)arapgs::cameras_from_colmap(model);
  });
  return 0;
}
