// The PLY header parser on raw bytes (no file): every header line, the element and
// property declarations, the end_header search and its size limit.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_harness.hpp"
#include "io/ply_header.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string name = "fuzz-input.ply";
  arapgs::fuzz::expect_clean_refusal(name, [&] {
    const arapgs::PlyHeader h = arapgs::parse_ply_header(reinterpret_cast<const char*>(data), size, name);
    // What read_ply asks of a parsed header next.
    if (h.data_offset > size) std::abort();
    for (const auto& e : h.elements) {
      (void)e.row_bytes();
      (void)e.has_list();
    }
  });
  return 0;
}
