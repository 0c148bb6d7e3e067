// read_ply on a file: header, schema checks, the size checks against the file, the
// binary (both byte orders) and ASCII decoders, the non-finite screen. A scene that
// reads must be consistent and survive write_ply and a second read_ply unchanged in
// size: the writer is fed everything the reader accepts.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_harness.hpp"
#include "io/ply_io.hpp"

namespace {
arapgs::fuzz::ScratchFolder& scratch() {
  static arapgs::fuzz::ScratchFolder folder("ply");
  return folder;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto& folder = scratch();
  folder.clear();
  const std::string path = folder.write("input.ply", data, size);
  arapgs::GaussianScene scene;
  bool read = false;
  arapgs::fuzz::expect_clean_refusal(path, [&] {
    scene = arapgs::read_ply(path);
    read = true;
  });
  if (!read) return 0;
  scene.check_consistent("fuzz_ply");
  const std::string copy = folder.path() + "/copy.ply";
  arapgs::write_ply(scene, copy);
  const arapgs::GaussianScene back = arapgs::read_ply(copy);
  if (back.count != scene.count || back.sh_degree != scene.sh_degree || back.extras.size() != scene.extras.size())
    std::abort();
  return 0;
}
