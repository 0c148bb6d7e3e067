// One registration function per engine area.
#pragma once

#include <pybind11/pybind11.h>

namespace arapgs::py_bind {
void bind_scene(pybind11::module_& m);
void bind_camera(pybind11::module_& m);
void bind_render(pybind11::module_& m);
void bind_spatial(pybind11::module_& m);
void bind_deform(pybind11::module_& m);
void bind_camera_io(pybind11::module_& m);
void bind_metrics(pybind11::module_& m);
void bind_blender_splats(pybind11::module_& m);
void bind_scene_file(pybind11::module_& m);
}  // namespace arapgs::py_bind
