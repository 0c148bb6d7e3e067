// The JSON camera files through load_cameras: its detection by content, then the
// NeRF transforms.json reader (frames, intrinsics at both levels, distortion
// warnings, poses) or the 3DGS cameras.json reader. The first input byte picks the
// file name (transforms.json or cameras.json); the rest is the file.
#include <cstddef>
#include <cstdint>

#include "camera/load_cameras.hpp"
#include "fuzz/fuzz_harness.hpp"

namespace {
arapgs::fuzz::ScratchFolder& scratch() {
  static arapgs::fuzz::ScratchFolder folder("camera_json");
  return folder;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  auto& folder = scratch();
  folder.clear();
  const std::string path = folder.write(data[0] & 1 ? "cameras.json" : "transforms.json", data + 1, size - 1);
  arapgs::fuzz::expect_clean_refusal(path, [&] { (void)arapgs::load_cameras(path); });
  return 0;
}
