"""Writes every point attribute (and handle rest pose) of the splat objects of the open
.blend into the .npz file named after "--", keyed "<object>/<attribute>"."""

import sys

import bpy
import numpy as np

arrays = {}
for obj in bpy.data.objects:
    if obj.type == "MESH" and "arap_gs" in obj.keys():
        mesh = obj.data
        co = np.empty(3 * len(mesh.vertices), dtype=np.float32)
        mesh.vertices.foreach_get("co", co)
        arrays[f"{obj.name}/position"] = co
        for attr in mesh.attributes:
            if attr.name == "position":
                continue
            width = {"FLOAT_VECTOR": 3, "FLOAT_COLOR": 4}.get(attr.data_type, 1)
            key = {"FLOAT_VECTOR": "vector", "FLOAT_COLOR": "color"}.get(attr.data_type, "value")
            values = np.empty(width * len(attr.data), dtype=np.float32)
            attr.data.foreach_get(key, values)
            arrays[f"{obj.name}/{attr.name}"] = values
    elif obj.type == "EMPTY" and "arap_gs_handle" in obj.keys():
        arrays[f"{obj.name}/rest"] = np.array(obj["arap_gs_handle"]["rest_matrix"], dtype=np.float64)
        arrays[f"{obj.name}/world"] = np.array(obj.matrix_world, dtype=np.float64).reshape(-1)
np.savez(sys.argv[sys.argv.index("--") + 1], **arrays)
