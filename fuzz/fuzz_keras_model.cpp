// The TensorFlow.js layers-model reader of the ESRGAN prior: model.json (topology,
// layer configs, weights manifest) and one weight shard, packed into one input with
// kFileSeparator; the manifest names the shard "group1-shard1of1.bin". Reading needs
// no libtorch, so the harness builds without it.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_harness.hpp"
#include "refine/priors/keras_model.hpp"

namespace {
arapgs::fuzz::ScratchFolder& scratch() {
  static arapgs::fuzz::ScratchFolder folder("keras_model");
  return folder;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto& folder = scratch();
  folder.clear();
  const auto parts = arapgs::fuzz::split_files(data, size, 2);
  const std::string path = folder.write("model.json", parts[0]);
  if (parts.size() > 1) folder.write("group1-shard1of1.bin", parts[1]);
  arapgs::fuzz::expect_clean_refusal(path, [&] { (void)arapgs::read_keras_model(path); });
  return 0;
}
