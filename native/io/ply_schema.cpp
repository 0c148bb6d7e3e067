#include "io/ply_schema.hpp"

#include <charconv>

namespace arapgs {

int attribute_width(const GaussianScene& s, Attribute a) {
  switch (a) {
    case Attribute::Means: case Attribute::Normals: case Attribute::FDc: case Attribute::LogScales:
      return 3;
    case Attribute::FRest: return 3 * s.sh_rest_per_channel();
    case Attribute::Opacity: return 1;
    case Attribute::Rotations: return 4;
  }
  return 0;
}

float* attribute_data(GaussianScene& s, Attribute a) {
  switch (a) {
    case Attribute::Means: return s.means.data();
    case Attribute::Normals: return s.normals.data();
    case Attribute::FDc: return s.f_dc.data();
    case Attribute::FRest: return s.f_rest.data();
    case Attribute::Opacity: return s.opacity.data();
    case Attribute::LogScales: return s.log_scales.data();
    case Attribute::Rotations: return s.rotations.data();
  }
  return nullptr;
}

const float* attribute_data(const GaussianScene& s, Attribute a) {
  return attribute_data(const_cast<GaussianScene&>(s), a);
}

std::optional<AttributeSlot> standard_slot(const std::string& name) {
  struct Fixed { const char* name; Attribute a; int c; };
  static const Fixed fixed[] = {
      {"x", Attribute::Means, 0},       {"y", Attribute::Means, 1},
      {"z", Attribute::Means, 2},       {"nx", Attribute::Normals, 0},
      {"ny", Attribute::Normals, 1},    {"nz", Attribute::Normals, 2},
      {"f_dc_0", Attribute::FDc, 0},    {"f_dc_1", Attribute::FDc, 1},
      {"f_dc_2", Attribute::FDc, 2},    {"opacity", Attribute::Opacity, 0},
      {"scale_0", Attribute::LogScales, 0}, {"scale_1", Attribute::LogScales, 1},
      {"scale_2", Attribute::LogScales, 2}, {"rot_0", Attribute::Rotations, 0},
      {"rot_1", Attribute::Rotations, 1},   {"rot_2", Attribute::Rotations, 2},
      {"rot_3", Attribute::Rotations, 3},
  };
  for (const auto& f : fixed)
    if (name == f.name) return AttributeSlot{f.a, f.c};
  const std::string prefix = "f_rest_";
  if (name.size() > prefix.size() && name.compare(0, prefix.size(), prefix) == 0) {
    int idx = 0;
    const char* b = name.data() + prefix.size();
    const char* e = name.data() + name.size();
    auto [ptr, ec] = std::from_chars(b, e, idx);
    // Canonical decimal only: "f_rest_07" is an extra property, not coefficient 7.
    if (ec == std::errc() && ptr == e && idx >= 0 && (idx == 0 ? e - b == 1 : *b != '0'))
      return AttributeSlot{Attribute::FRest, idx};
  }
  return std::nullopt;
}

std::vector<PlyLayout::Property> standard_vertex_properties(int sh_degree, bool has_normals) {
  std::vector<PlyLayout::Property> p;
  auto add = [&](const std::string& n) { p.push_back({n, ScalarType::Float32}); };
  add("x"); add("y"); add("z");
  if (has_normals) { add("nx"); add("ny"); add("nz"); }
  add("f_dc_0"); add("f_dc_1"); add("f_dc_2");
  for (int i = 0; i < kRestCountForDegree[sh_degree]; ++i) add("f_rest_" + std::to_string(i));
  add("opacity");
  add("scale_0"); add("scale_1"); add("scale_2");
  add("rot_0"); add("rot_1"); add("rot_2"); add("rot_3");
  return p;
}

}  // namespace arapgs
