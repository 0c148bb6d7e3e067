// Scene container and PLY I/O.
#include <pybind11/stl.h>

#include <cstring>

#include "bindings/bind.hpp"
#include "bindings/numpy_views.hpp"
#include "core/gaussian_scene.hpp"
#include "core/moved_gaussians.hpp"
#include "io/ply_io.hpp"
#include "io/ply_schema.hpp"

namespace arapgs::py_bind {

namespace {

using Scene = GaussianScene;

// Exposes one float attribute as a numpy view that keeps the scene alive, with a copying setter:
// opacity as (N,), every other attribute as (N, width) with the PLY schema's width (f_rest: 3M, which
// is 0 for SH degree 0); normals are None when the scene has none.
void def_attribute(py::class_<Scene, std::shared_ptr<Scene>>& cls, const char* name, Attribute attribute,
                   const char* doc) {
  const bool one_per_gaussian = attribute == Attribute::Opacity;
  const bool optional = attribute == Attribute::Normals;
  cls.def_property(
      name,
      [attribute, one_per_gaussian, optional](py::object self) -> py::object {
        Scene& s = self.cast<Scene&>();
        if (optional && !s.has_normals) return py::none();
        const py::ssize_t n = s.count;
        float* data = attribute_data(s, attribute);
        if (one_per_gaussian) return view<float>(self, data, {n});
        return view<float>(self, data, {n, attribute_width(s, attribute)});
      },
      [attribute, one_per_gaussian, optional, name](Scene& s, CArray<float> values) {
        if (optional && !s.has_normals) throw InputError(std::string(name) + ": this scene has no normals");
        const py::ssize_t w = attribute_width(s, attribute);
        if (one_per_gaussian) {
          check_shape(values, name, s.count, 0);
        } else if (w == 0) {  // f_rest of an SH-degree-0 scene: (N, 0)
          if (!(values.ndim() == 2 && values.shape(0) == s.count && values.shape(1) == 0))
            throw InputError(std::string(name) + ": expected an array of shape (" + std::to_string(s.count) +
                             ", 0), got " + shape_string(values));
        } else {
          check_shape(values, name, s.count, w);
        }
        const size_t bytes = sizeof(float) * size_t(s.count) * size_t(w);
        if (bytes) std::memcpy(attribute_data(s, attribute), values.data(), bytes);  // an empty array has no data
      },
      doc);
}

py::dtype numpy_dtype(ScalarType t) { return py::dtype(scalar_numpy_name(t)); }

ScalarType scalar_from_dtype(const py::dtype& d, const std::string& name) {
  for (ScalarType t : {ScalarType::Int8, ScalarType::UInt8, ScalarType::Int16, ScalarType::UInt16,
                       ScalarType::Int32, ScalarType::UInt32, ScalarType::Float32, ScalarType::Float64})
    if (d.is(numpy_dtype(t)) || d.equal(numpy_dtype(t))) return t;
  throw InputError("extra property '" + name + "': unsupported dtype " + std::string(py::str(static_cast<py::handle>(d))));
}

ExtraProperty* find_extra(Scene& s, const std::string& name) {
  for (auto& e : s.extras)
    if (e.name == name) return &e;
  return nullptr;
}

void bind_extras(py::class_<Scene, std::shared_ptr<Scene>>& cls) {
  cls.def_property_readonly(
      "extra_names",
      [](const Scene& s) {
        std::vector<std::string> n;
        for (const auto& e : s.extras) n.push_back(e.name);
        return n;
      },
      "Names of the per-Gaussian properties kept verbatim (in file order).");
  cls.def(
      "extra",
      [](py::object self, const std::string& name) {
        Scene& s = self.cast<Scene&>();
        ExtraProperty* e = find_extra(s, name);
        if (!e) throw InputError("extra property '" + name + "' does not exist");
        return py::array(numpy_dtype(e->type), {static_cast<py::ssize_t>(s.count)}, {}, e->data.data(), self);
      },
      py::arg("name"), "View (N,) of an extra property, in its own dtype.");
  cls.def(
      "set_extra",
      [](Scene& s, const std::string& name, py::array values) {
        if (standard_slot(name).has_value())
          throw InputError("set_extra: '" + name + "' is a standard 3DGS property");
        check_shape(values, ("extra property '" + name + "'").c_str(), s.count, 0);
        const ScalarType t = scalar_from_dtype(values.dtype(), name);
        py::array c = py::array::ensure(values, py::array::c_style);
        ExtraProperty* e = find_extra(s, name);
        if (!e) {
          s.extras.push_back(ExtraProperty{name, t, {}});
          e = &s.extras.back();
        }
        e->type = t;
        e->data.resize(static_cast<size_t>(s.count) * scalar_size(t));
        std::memcpy(e->data.data(), c.data(), e->data.size());
      },
      py::arg("name"), py::arg("values"), "Adds or replaces an extra property (N,).");
  cls.def(
      "remove_extra",
      [](Scene& s, const std::string& name) {
        for (auto it = s.extras.begin(); it != s.extras.end(); ++it)
          if (it->name == name) {
            s.extras.erase(it);
            return;
          }
        throw InputError("extra property '" + name + "' does not exist");
      },
      py::arg("name"));
}


// The source file's layout as plain Python data, so that a scene rebuilt from
// arrays elsewhere (e.g. from Blender attributes) can be written like its source:
//   {"header_lines": [str, ...], "properties": [(name, ply_type_name), ...]} or None.
void bind_source_layout(py::class_<Scene, std::shared_ptr<Scene>>& cls) {
  cls.def_property(
      "source_layout",
      [](const Scene& s) -> py::object {
        if (!s.layout.valid) return py::none();
        py::list props;
        for (const auto& p : s.layout.vertex_properties)
          props.append(py::make_tuple(p.name, scalar_ply_name(p.type)));
        py::dict d;
        d["header_lines"] = s.layout.header_lines;
        d["properties"] = props;
        return d;
      },
      [](Scene& s, py::object value) {
        if (value.is_none()) {
          s.layout = PlyLayout{};
          return;
        }
        PlyLayout layout;
        py::dict d = value.cast<py::dict>();
        for (auto line : d["header_lines"]) layout.header_lines.push_back(line.cast<std::string>());
        for (auto item : d["properties"]) {
          auto pair = item.cast<std::pair<std::string, std::string>>();
          auto type = scalar_from_ply_name(pair.second);
          if (!type) throw InputError("source_layout: property '" + pair.first + "' has unknown type '" + pair.second + "'");
          layout.vertex_properties.push_back({pair.first, *type});
        }
        layout.valid = true;
        s.layout = std::move(layout);
      },
      "The source file's header comments and property order/types (None: standard layout).\n"
      "Writing uses it only when it names exactly the scene's attributes.");
}

}  // namespace

void bind_scene(py::module_& m) {
  py::class_<Scene, std::shared_ptr<Scene>> cls(m, "Scene", "A 3DGS scene (attributes as stored in PLY).");
  cls.def(py::init([](int64_t count, int sh_degree, bool has_normals) {
            auto s = std::make_shared<Scene>();
            s->allocate(count, sh_degree, has_normals);
            std::fill(s->means.begin(), s->means.end(), 0.f);
            std::fill(s->normals.begin(), s->normals.end(), 0.f);
            std::fill(s->f_dc.begin(), s->f_dc.end(), 0.f);
            std::fill(s->f_rest.begin(), s->f_rest.end(), 0.f);
            std::fill(s->opacity.begin(), s->opacity.end(), 0.f);
            std::fill(s->log_scales.begin(), s->log_scales.end(), 0.f);
            for (int64_t i = 0; i < count; ++i) {
              float* q = s->rotations.data() + 4 * i;
              q[0] = 1.f; q[1] = q[2] = q[3] = 0.f;
            }
            return s;
          }),
          py::arg("count"), py::arg("sh_degree") = 0, py::arg("has_normals") = false,
          "An all-zero scene of `count` Gaussians (identity rotations).");
  cls.def_property_readonly("count", [](const Scene& s) { return s.count; });
  cls.def("__len__", [](const Scene& s) { return s.count; });
  cls.def_property_readonly("sh_degree", [](const Scene& s) { return s.sh_degree; });
  cls.def_property_readonly("has_normals", [](const Scene& s) { return s.has_normals; });
  cls.def_property_readonly("memory_bytes", &Scene::memory_bytes);
  def_attribute(cls, "means", Attribute::Means, "(N,3) float32 centres, world frame of the file.");
  def_attribute(cls, "normals", Attribute::Normals, "(N,3) float32 normals, or None.");
  def_attribute(cls, "f_dc", Attribute::FDc, "(N,3) float32 SH band 0 (RGB).");
  def_attribute(cls, "f_rest", Attribute::FRest, "(N,3M) float32 SH bands 1..deg, channel-major: [:, c*M + k].");
  def_attribute(cls, "opacity", Attribute::Opacity, "(N,) float32 opacity logits.");
  def_attribute(cls, "log_scales", Attribute::LogScales, "(N,3) float32 log standard deviations.");
  def_attribute(cls, "rotations", Attribute::Rotations, "(N,4) float32 quaternions w,x,y,z (as stored).");
  bind_extras(cls);
  bind_source_layout(cls);
  cls.def("copy", [](const Scene& s) { return std::make_shared<Scene>(s); }, "A deep copy.");
  cls.def_property_readonly("has_source_layout", [](const Scene& s) { return s.layout.valid; });
  cls.def("forget_source_layout", [](Scene& s) { s.layout = PlyLayout{}; },
          "Write this scene in the standard layout from now on.");

  m.def(
      "read_ply",
      [](const std::string& path, bool drop_nonfinite, int64_t max_gaussians) {
        PlyReadInfo info;
        std::shared_ptr<Scene> s;
        {
          py::gil_scoped_release release;
          s = std::make_shared<Scene>(read_ply(path, PlyReadOptions{drop_nonfinite, max_gaussians}, &info));
        }
        py::dict d;
        d["format"] = info.format;
        d["dropped_nonfinite"] = info.dropped_nonfinite;
        return py::make_tuple(s, d);
      },
      py::arg("path"), py::arg("drop_nonfinite") = false, py::arg("max_gaussians") = -1);
  m.def(
      "moved_rows",
      [](const Scene& original, const Scene& deformed, double threshold) {
        if (original.count != deformed.count)
          throw InputError("moved_rows: the scenes have " + std::to_string(original.count) + " and " +
                           std::to_string(deformed.count) + " Gaussians; they must be the same scene before and "
                           "after an edit");
        std::vector<int64_t> rows;
        {
          py::gil_scoped_release release;
          rows = moved_rows(original, deformed, threshold);
        }
        return py::array_t<int64_t>(py::ssize_t(rows.size()), rows.data());
      },
      py::arg("original"), py::arg("deformed"), py::arg("threshold") = -1.0,
      "Rows whose centre moved by more than `threshold` (negative: 1e-3 of the diagonal of the original's "
      "bounding box), ascending: the rows refinement trains.");
  m.def(
      "write_ply",
      [](const Scene& s, const std::string& path, bool ascii, bool keep_source_layout) {
        py::gil_scoped_release release;
        write_ply(s, path, PlyWriteOptions{ascii, keep_source_layout});
      },
      py::arg("scene"), py::arg("path"), py::arg("ascii") = false, py::arg("keep_source_layout") = true);
}

}  // namespace arapgs::py_bind
