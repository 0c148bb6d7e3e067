// kNN search.
#include "bindings/bind.hpp"
#include "bindings/numpy_views.hpp"
#include "spatial/knn.hpp"

namespace arapgs::py_bind {

void bind_spatial(py::module_& m) {
  m.def(
      "knn",
      [](CArray<float> points, CArray<float> queries, int k) {
        check_shape(points, "points", -1, 3);
        check_shape(queries, "queries", -1, 3);
        const py::ssize_t n = queries.shape(0);
        py::array_t<int32_t> idx({n, py::ssize_t(k > 0 ? k : 0)});
        py::array_t<float> d2({n, py::ssize_t(k > 0 ? k : 0)});
        {
          py::gil_scoped_release release;
          KnnIndex index(points.data(), points.shape(0));
          index.query(queries.data(), n, k, idx.mutable_data(), d2.mutable_data());
        }
        return py::make_tuple(idx, d2);
      },
      py::arg("points"), py::arg("queries"), py::arg("k"),
      "k nearest points of each query: (indices (M,k) int32, squared distances (M,k) float32), ascending; "
      "equal distances list the lower index first.");
}

}  // namespace arapgs::py_bind
