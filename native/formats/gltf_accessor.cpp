#include "formats/gltf_accessor.hpp"

#include <algorithm>
#include <cstring>
#include <type_traits>

#include "core/quoted.hpp"
#include "formats/gltf_json.hpp"

namespace arapgs::gltf {
namespace {

size_t component_bytes(int type) {
  switch (type) {
    case kByte:
    case kUnsignedByte: return 1;
    case kShort:
    case kUnsignedShort: return 2;
    case kUnsignedInt:
    case kFloat: return 4;
  }
  return 0;
}

int components_of(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

const char* type_name(int components) {
  switch (components) {
    case 1: return "SCALAR";
    case 3: return "VEC3";
    case 4: return "VEC4";
  }
  return "?";
}

std::string encoding_name(int type, bool normalized) {
  return std::string(normalized ? "normalized " : "") + component_type_name(type);
}

template <typename T>
float normalized_value(T v) {
  if constexpr (std::is_same_v<T, int8_t>) return std::max(float(v) / 127.0f, -1.0f);
  if constexpr (std::is_same_v<T, uint8_t>) return float(v) / 255.0f;
  if constexpr (std::is_same_v<T, int16_t>) return std::max(float(v) / 32767.0f, -1.0f);
  if constexpr (std::is_same_v<T, uint16_t>) return float(v) / 65535.0f;
  return float(v);
}

template <typename T>
void read_typed(const AccessorView& view, float* out, size_t out_stride, const size_t* slots) {
  const int64_t n = view.count;
  const int k = view.components;
  const bool norm = view.normalized;
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) {
    const uint8_t* e = view.first + size_t(i) * view.stride;
    float* o = out + size_t(i) * out_stride;
    for (int c = 0; c < k; ++c) {
      T v;
      std::memcpy(&v, e + size_t(c) * sizeof(T), sizeof(T));
      o[slots[c]] = norm ? normalized_value(v) : float(v);
    }
  }
}

}  // namespace

const char* component_type_name(int type) {
  switch (type) {
    case kByte: return "signed byte";
    case kUnsignedByte: return "unsigned byte";
    case kShort: return "signed short";
    case kUnsignedShort: return "unsigned short";
    case kUnsignedInt: return "unsigned int";
    case kFloat: return "float";
  }
  return "unknown component type";
}

AccessorView locate_accessor(const json& doc, const GltfBuffers& buffers, int64_t index, const std::string& semantic,
                             int components, std::initializer_list<Encoding> allowed, const std::string& path) {
  const std::string where = at("accessors", index);
  const json& accessor = indexed(doc, "accessors", index, path, semantic);
  if (find_member(accessor, "sparse", path, where))
    fail(path, where + " (" + semantic + ") is sparse, which this reader does not take");
  const json* view_ref = find_member(accessor, "bufferView", path, where);
  if (!view_ref) fail(path, where + " (" + semantic + ") has no bufferView (an all-zero attribute), which this reader does not take");
  AccessorView out;
  out.component_type = int(integer(member(accessor, "componentType", path, where), path, where + ".componentType", 0, 1 << 20));
  const json* norm = find_member(accessor, "normalized", path, where);
  if (norm && !norm->is_boolean()) fail(path, "'" + where + ".normalized' must be true or false");
  out.normalized = norm && norm->get<bool>();
  const int declared = components_of(string_value(member(accessor, "type", path, where), path, where + ".type"));
  if (declared != components)
    fail(path, where + " (" + semantic + ") must be " + type_name(components) + ", not " +
                   quote_bytes(accessor["type"].get<std::string>()));
  bool ok = false;
  std::string expected;
  for (const Encoding& e : allowed) {
    ok = ok || (e.component_type == out.component_type && e.normalized == out.normalized);
    expected += (expected.empty() ? "" : ", ") + encoding_name(e.component_type, e.normalized);
  }
  if (!ok)
    fail(path, where + " (" + semantic + ") is stored as " + encoding_name(out.component_type, out.normalized) +
                   "; the extension allows " + expected);
  out.components = components;
  out.count = integer(member(accessor, "count", path, where), path, where + ".count", 1, int64_t(1) << 40);
  const int64_t accessor_offset = integer_member(accessor, "byteOffset", path, where, 0, int64_t(1) << 50, 0);

  const int64_t view_index = integer(*view_ref, path, where + ".bufferView", 0, int64_t(1) << 40);
  const std::string view_where = at("bufferViews", view_index);
  const json& view = indexed(doc, "bufferViews", view_index, path, where + ".bufferView");
  const int64_t buffer_index = integer(member(view, "buffer", path, view_where), path, view_where + ".buffer", 0,
                                       int64_t(1) << 40);
  if (size_t(buffer_index) >= buffers.count())
    fail(path, "'" + view_where + ".buffer' refers to buffers[" + std::to_string(buffer_index) +
                   "], but the file has " + std::to_string(buffers.count()));
  const BufferBytes& buffer = buffers[size_t(buffer_index)];
  const int64_t view_offset = integer_member(view, "byteOffset", path, view_where, 0, int64_t(1) << 50, 0);
  const int64_t view_length = integer(member(view, "byteLength", path, view_where), path, view_where + ".byteLength", 1,
                                      int64_t(1) << 50);
  if (uint64_t(view_offset) + uint64_t(view_length) > buffer.size)
    fail(path, view_where + " spans bytes " + std::to_string(view_offset) + ".." +
                   std::to_string(view_offset + view_length) + " of buffers[" + std::to_string(buffer_index) +
                   "], which holds " + std::to_string(buffer.size));
  const size_t element = component_bytes(out.component_type) * size_t(components);
  const json* stride_ref = find_member(view, "byteStride", path, view_where);
  out.stride = element;
  if (stride_ref) {
    const int64_t stride = integer(*stride_ref, path, view_where + ".byteStride", 4, 252);
    if (stride % 4 != 0) fail(path, view_where + ".byteStride is " + std::to_string(stride) + ", not a multiple of 4");
    if (size_t(stride) < element)
      fail(path, view_where + ".byteStride is " + std::to_string(stride) + " bytes, less than one element of " +
                     where + " (" + std::to_string(element) + " bytes): elements would overlap");
    out.stride = size_t(stride);
  }
  // The last element's end, in 64 bits: count < 2^40, stride <= 252, offsets < 2^50.
  const uint64_t end = uint64_t(accessor_offset) + uint64_t(out.count - 1) * out.stride + element;
  if (end > uint64_t(view_length))
    fail(path, where + " (" + semantic + ", " + std::to_string(out.count) + " elements) ends at byte " +
                   std::to_string(end) + " of " + view_where + ", which holds " + std::to_string(view_length));
  out.first = buffer.data + size_t(view_offset) + size_t(accessor_offset);
  return out;
}

void read_accessor(const AccessorView& view, float* out, size_t out_stride, const size_t* slots) {
  switch (view.component_type) {
    case kByte: return read_typed<int8_t>(view, out, out_stride, slots);
    case kUnsignedByte: return read_typed<uint8_t>(view, out, out_stride, slots);
    case kShort: return read_typed<int16_t>(view, out, out_stride, slots);
    case kUnsignedShort: return read_typed<uint16_t>(view, out, out_stride, slots);
    case kFloat: return read_typed<float>(view, out, out_stride, slots);
  }
}

}  // namespace arapgs::gltf
