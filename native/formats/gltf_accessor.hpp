// glTF accessors (glTF 2.0 spec, "Accessors" and "Buffer Views"): where an attribute's
// elements lie in a buffer, checked before a byte is read. A view must lie inside its
// buffer, an accessor's last element inside its view, and a byteStride must hold a whole
// element (4..252, a multiple of 4); sparse accessors and accessors without a buffer view
// are refused. Elements are read as floats with the spec's normalisation of integers
// (signed: max(c / (2^(b-1) - 1), -1); unsigned: c / (2^b - 1)).
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>

#include <nlohmann/json.hpp>

#include "formats/gltf_buffers.hpp"

namespace arapgs::gltf {

enum ComponentType : int {
  kByte = 5120,
  kUnsignedByte = 5121,
  kShort = 5122,
  kUnsignedShort = 5123,
  kUnsignedInt = 5125,
  kFloat = 5126,
};

// What an attribute may be stored as: a component type and whether it is normalised.
struct Encoding {
  int component_type;
  bool normalized;
};

struct AccessorView {
  const uint8_t* first = nullptr;  // the first element's first byte
  size_t stride = 0;               // bytes from one element to the next
  int64_t count = 0;
  int components = 0;
  int component_type = kFloat;
  bool normalized = false;
};

// Locates accessors[index] for the attribute `semantic`: `components` values per element
// (1 SCALAR, 3 VEC3, 4 VEC4), stored as one of `allowed`. Throws InputError naming `path`,
// the accessor and the problem.
AccessorView locate_accessor(const nlohmann::json& doc, const GltfBuffers& buffers, int64_t index,
                             const std::string& semantic, int components, std::initializer_list<Encoding> allowed,
                             const std::string& path);

// Element i's components, as floats (normalised as the accessor says), into
// out[i * out_stride + slots[c]] for c < view.components. Rows split across threads.
void read_accessor(const AccessorView& view, float* out, size_t out_stride, const size_t* slots);

const char* component_type_name(int component_type);

}  // namespace arapgs::gltf
