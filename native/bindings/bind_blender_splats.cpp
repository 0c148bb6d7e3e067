// Blender 5.3's built-in splat attributes <-> Scene (io/blender_splats.hpp).
#include <string>
#include <vector>

#include "bindings/bind.hpp"
#include "bindings/numpy_views.hpp"
#include "io/blender_splats.hpp"
#include "io/scene_columns.hpp"

namespace arapgs::py_bind {

namespace {

// The float32 data of an optional C-contiguous array of exactly `shape`, or null for None.
float* float_buffer(const py::object& value, const char* name, const std::vector<py::ssize_t>& shape, bool writable) {
  if (value.is_none()) return nullptr;
  if (!py::isinstance<py::array>(value))
    throw InputError(std::string(name) + ": expected a numpy array, got " + std::string(py::str(value.get_type())));
  py::array a = value.cast<py::array>();
  if (!a.dtype().is(py::dtype::of<float>()))
    throw InputError(std::string(name) + ": expected float32, got " + std::string(py::str(a.dtype())));
  if (!(a.flags() & py::array::c_style)) throw InputError(std::string(name) + ": expected a C-contiguous array");
  if (writable && !a.writeable()) throw InputError(std::string(name) + ": the array is read-only");
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (size_t d = 0; ok && d < shape.size(); ++d) ok = a.shape(d) == shape[d];
  if (!ok) {
    std::string want = "(";
    for (size_t d = 0; d < shape.size(); ++d) want += (d ? ", " : "") + std::to_string(shape[d]);
    throw InputError(std::string(name) + ": expected shape " + want + (shape.size() == 1 ? ",)" : ")") + ", got " +
                     shape_string(a));
  }
  return static_cast<float*>(writable ? a.mutable_data() : const_cast<void*>(a.data()));
}

struct Buffers {
  BlenderSplatArrays builtin;
  ExactSplatColumns exact;
};

Buffers buffers(const GaussianScene& s, const py::object& position, const py::object& rotation, const py::object& scale,
                const py::object& base, const py::object& sh, const py::object& exact_rotation,
                const py::object& exact_log_scale, const py::object& exact_opacity, const py::object& sh_first_arg,
                bool writable) {
  const py::ssize_t n = s.count;
  const int m = s.sh_rest_per_channel();
  // Without sh_first, `sh` holds every plane; with it, the planes from sh_first on, as many as it has.
  const int sh_first = sh_first_arg.is_none() ? 0 : sh_first_arg.cast<int>();
  if (sh_first < 0 || sh_first > m)
    throw InputError("sh_first: expected 0.." + std::to_string(m) + ", got " + std::to_string(sh_first));
  py::ssize_t planes = m - sh_first;
  if (!sh_first_arg.is_none() && !sh.is_none() && py::isinstance<py::array>(sh)) {
    py::array a = sh.cast<py::array>();
    if (a.ndim() == 3 && a.shape(0) <= planes) planes = a.shape(0);
  }
  Buffers b;
  b.builtin.count = s.count;
  b.builtin.sh_coefficients = m;
  b.builtin.sh_first = sh_first;
  b.builtin.sh_planes = static_cast<int>(planes);
  b.builtin.position = float_buffer(position, "position", {n, 3}, writable);
  b.builtin.rotation = float_buffer(rotation, "rotation", {n, 4}, writable);
  b.builtin.scale = float_buffer(scale, "scale", {n, 3}, writable);
  b.builtin.base = float_buffer(base, "base", {n, 4}, writable);
  b.builtin.sh = float_buffer(sh, "sh", {planes, n, 3}, writable);
  b.exact.rotation = float_buffer(exact_rotation, "exact_rotation", {n, 4}, writable);
  b.exact.log_scale = float_buffer(exact_log_scale, "exact_log_scale", {n, 3}, writable);
  b.exact.opacity = float_buffer(exact_opacity, "exact_opacity", {n}, writable);
  return b;
}

Attribute attribute_named(const std::string& name) {
  static const std::pair<const char*, Attribute> names[] = {
      {"means", Attribute::Means},         {"normals", Attribute::Normals},     {"f_dc", Attribute::FDc},
      {"f_rest", Attribute::FRest},        {"opacity", Attribute::Opacity},     {"log_scales", Attribute::LogScales},
      {"rotations", Attribute::Rotations}};
  for (const auto& [n, a] : names)
    if (name == n) return a;
  throw InputError("attribute: expected means, normals, f_dc, f_rest, opacity, log_scales or rotations, got '" +
                   name + "'");
}

// The (count, N) float32 rows of a column copy, and the attribute and range they stand for.
struct Rows {
  float* data;
  Attribute attribute;
  int count;
};

Rows rows_of(const GaussianScene& s, const std::string& attribute, int first, const py::object& rows, bool writable,
             const char* what) {
  const Attribute a = attribute_named(attribute);
  if (!py::isinstance<py::array>(rows) || rows.cast<py::array>().ndim() != 2)
    throw InputError(std::string(what) + ": rows: expected a 2-D float32 array");
  const py::ssize_t count = rows.cast<py::array>().shape(0);
  check_column_range(s, a, first, static_cast<int>(count), what);
  return {float_buffer(rows, "rows", {count, static_cast<py::ssize_t>(s.count)}, writable), a,
          static_cast<int>(count)};
}

}  // namespace

void bind_blender_splats(py::module_& m) {
  m.def(
      "scene_to_blender_splats",
      [](const GaussianScene& s, py::object position, py::object rotation, py::object scale, py::object base,
         py::object sh, py::object exact_rotation, py::object exact_log_scale, py::object exact_opacity,
         py::object sh_first) {
        Buffers b = buffers(s, position, rotation, scale, base, sh, exact_rotation, exact_log_scale, exact_opacity,
                            sh_first, true);
        py::gil_scoped_release release;
        scene_to_blender_splats(s, b.builtin, b.exact);
      },
      py::arg("scene"), py::kw_only(), py::arg("position") = py::none(), py::arg("rotation") = py::none(),
      py::arg("scale") = py::none(), py::arg("base") = py::none(), py::arg("sh") = py::none(),
      py::arg("exact_rotation") = py::none(), py::arg("exact_log_scale") = py::none(),
      py::arg("exact_opacity") = py::none(), py::arg("sh_first") = py::none());
  m.def(
      "blender_splats_to_scene",
      [](GaussianScene& s, py::object position, py::object rotation, py::object scale, py::object base, py::object sh,
         py::object exact_rotation, py::object exact_log_scale, py::object exact_opacity, py::object sh_first) {
        Buffers b = buffers(s, position, rotation, scale, base, sh, exact_rotation, exact_log_scale, exact_opacity,
                            sh_first, false);
        ExactColumnsIgnored ignored;
        {
          py::gil_scoped_release release;
          ignored = blender_splats_to_scene(b.builtin, b.exact, s);
        }
        py::dict out;
        out["rotation"] = ignored.rotation;
        out["log_scale"] = ignored.log_scale;
        out["opacity"] = ignored.opacity;
        return out;
      },
      py::arg("scene"), py::kw_only(), py::arg("position") = py::none(), py::arg("rotation") = py::none(),
      py::arg("scale") = py::none(), py::arg("base") = py::none(), py::arg("sh") = py::none(),
      py::arg("exact_rotation") = py::none(), py::arg("exact_log_scale") = py::none(),
      py::arg("exact_opacity") = py::none(), py::arg("sh_first") = py::none());
  m.def(
      "scene_columns_to_rows",
      [](const GaussianScene& s, const std::string& attribute, int first, py::object rows) {
        const Rows r = rows_of(s, attribute, first, rows, true, "scene_columns_to_rows");
        py::gil_scoped_release release;
        scene_columns_to_rows(s, r.attribute, first, r.count, r.data);
      },
      py::arg("scene"), py::arg("attribute"), py::arg("first"), py::arg("rows"));
  m.def(
      "rows_to_scene_columns",
      [](GaussianScene& s, const std::string& attribute, int first, py::object rows) {
        const Rows r = rows_of(s, attribute, first, rows, false, "rows_to_scene_columns");
        py::gil_scoped_release release;
        rows_to_scene_columns(r.data, r.attribute, first, r.count, s);
      },
      py::arg("scene"), py::arg("attribute"), py::arg("first"), py::arg("rows"));
}

}  // namespace arapgs::py_bind
