"""Point attributes of a mesh or point cloud as flat numpy arrays (``foreach_set`` /
``foreach_get`` only: no per-point loops), shared by both splat storages."""

import numpy as np

# Blender attribute data type -> the property foreach_set/foreach_get read and write.
VALUE_KEY = {"FLOAT": "value", "INT": "value", "INT8": "value", "BOOLEAN": "value", "FLOAT_VECTOR": "vector",
             "FLOAT4": "vector", "QUATERNION": "value", "FLOAT_COLOR": "color"}


def write_attribute(data, name, data_type, values):
    """Creates (or replaces, when its type or domain differs) a point attribute and fills it."""
    attr = data.attributes.get(name)
    if attr is not None and (attr.data_type != data_type or attr.domain != "POINT"):
        data.attributes.remove(attr)
        attr = None
    if attr is None:
        attr = data.attributes.new(name, data_type, "POINT")
    attr.data.foreach_set(VALUE_KEY[data_type], np.ascontiguousarray(values).reshape(-1))


def read_attribute(data, name, out):
    """Fills ``out`` (the attribute's storage dtype) from a point attribute; False when there is none."""
    attr = data.attributes.get(name)
    if attr is None:
        return False
    attr.data.foreach_get(VALUE_KEY[attr.data_type], out.reshape(-1))
    return True
