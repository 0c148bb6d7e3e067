"""The Blender API differences this add-on meets, in one place.

Tested in Debian's Blender 3.4.1 and the official 4.2 LTS, 4.5 LTS, 5.0 and 5.3
builds. Each function names the version where the API changed; the rest of the
add-on calls these and never checks versions itself. Facts behind each entry:
docs/blender.md ("Versions").
"""

import bpy


def new_group_socket(group, in_out, name, socket_type):
    """Adds an input ('INPUT') or output ('OUTPUT') socket to a node group.

    4.0 moved sockets to ``group.interface.new_socket``; 3.x has
    ``group.inputs.new`` / ``group.outputs.new``.
    """
    if hasattr(group, "interface"):
        return group.interface.new_socket(name=name, in_out=in_out, socket_type=socket_type)
    sockets = group.inputs if in_out == "INPUT" else group.outputs
    return sockets.new(socket_type, name)


def group_input_identifier(group, name):
    """Key of a group input on a Geometry Nodes modifier (``Input_N`` in 3.x, ``Socket_N`` in 4.x)."""
    if hasattr(group, "interface"):
        for item in group.interface.items_tree:
            if getattr(item, "in_out", None) == "INPUT" and item.name == name:
                return item.identifier
    else:
        for socket in group.inputs:
            if socket.name == name:
                return socket.identifier
    raise KeyError(f"node group {group.name!r} has no input {name!r}")


def _modifier_inputs(modifier):
    """5.3's ``modifier.properties.inputs`` (one struct per socket, with ``value``), or None.

    Up to 5.0 the inputs are ID properties of the modifier (``modifier[identifier]``).
    """
    properties = getattr(modifier, "properties", None)
    return getattr(properties, "inputs", None)


def set_modifier_input(modifier, name, value):
    identifier = group_input_identifier(modifier.node_group, name)
    inputs = _modifier_inputs(modifier)
    if inputs is not None:
        getattr(inputs, identifier).value = value
    else:
        modifier[identifier] = value


def mark_as_modifier(group):
    """4.1+ lists only node groups flagged as modifiers in the Add Modifier menu."""
    if hasattr(group, "is_modifier"):
        group.is_modifier = True


def set_material_transparent(material):
    """Order-independent transparency: HASHED (3.x-4.1) or DITHERED (4.2+)."""
    if hasattr(material, "surface_render_method"):
        material.surface_render_method = "DITHERED"
    else:
        material.blend_method = "HASHED"
        if hasattr(material, "shadow_method"):
            material.shadow_method = "HASHED"


def eevee_engine_id():
    """EEVEE's engine id: BLENDER_EEVEE (3.x, 5.0) or BLENDER_EEVEE_NEXT (4.2-4.5)."""
    items = bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items.keys()
    return "BLENDER_EEVEE_NEXT" if "BLENDER_EEVEE_NEXT" in items else "BLENDER_EEVEE"


def link_euler_to_instance_rotation(tree, euler_socket, instance_node):
    """Instance on Points takes an XYZ Euler vector in 3.x and a Rotation socket in 4.x.

    4.x converts a vector into a rotation through "Euler to Rotation".
    """
    target = instance_node.inputs["Rotation"]
    if getattr(target, "type", "VECTOR") == "ROTATION":
        convert = tree.nodes.new("FunctionNodeEulerToRotation")
        tree.links.new(euler_socket, convert.inputs[0])
        euler_socket = convert.outputs[0]
    tree.links.new(euler_socket, target)


def switch_geometry_node(tree):
    """A Switch node for geometry with (switch, false, true, output) sockets.

    3.x has one Switch node with typed socket pairs; 4.x has ``input_type``.
    """
    node = tree.nodes.new("GeometryNodeSwitch")
    node.input_type = "GEOMETRY"
    # 3.x keeps a socket per type and disables the unused ones (two "Switch" inputs among them).
    enabled = [s for s in node.inputs if s.enabled]
    switch = [s for s in enabled if s.type == "BOOLEAN"][0]
    geometry_inputs = [s for s in enabled if s.type == "GEOMETRY"]
    output = [s for s in node.outputs if s.enabled and s.type == "GEOMETRY"][0]
    return node, switch, geometry_inputs[0], geometry_inputs[1], output


def enabled_output(node, name):
    """The output socket called ``name`` that is in use (3.x nodes keep one per data type)."""
    return [s for s in node.outputs if s.name == name and s.enabled][0]


def enabled_input(node, name):
    """The input socket called ``name`` that is in use (3.x nodes keep one per data type)."""
    return [s for s in node.inputs if s.name == name and s.enabled][0]


def set_vertex_positions(mesh, positions):
    """(N, 3) float32 -> vertex positions; 3.4 has no writable 'position' attribute API."""
    mesh.vertices.foreach_set("co", positions.reshape(-1))


def get_vertex_positions(mesh, out):
    """Fills ``out`` (N*3 float32) with vertex positions."""
    mesh.vertices.foreach_get("co", out)
    return out


def has_native_splats():
    """Blender draws Gaussian splats itself: point clouds of type GAUSSIAN_SPLAT (5.3+).

    Below 5.3 splats are meshes (3.4 cannot even add points to a point cloud from Python).
    """
    pointcloud = getattr(bpy.types, "PointCloud", None)
    if pointcloud is None or "type" not in pointcloud.bl_rna.properties:
        return False
    return "GAUSSIAN_SPLAT" in pointcloud.bl_rna.properties["type"].enum_items.keys()


def object_settings(obj, attribute):
    """A registered property group of an object, by attribute access.

    From 5.0 ``bpy.props`` properties are not readable as ``obj["name"]``.
    """
    return getattr(obj, attribute)


def set_font_size(font_id, points, ui_scale):
    """``blf.size`` at the interface scale: (font, pixels) in 4.0+, (font, points, dpi) in 3.x."""
    import blf

    try:
        blf.size(font_id, points * ui_scale)
    except TypeError:
        blf.size(font_id, points, int(72 * ui_scale))


def draw_progress_bar(layout, settings, fraction, label):
    """A progress bar reading "LABEL ... N %": UILayout.progress (4.0+); below, the splat settings'
    read-only ``refine_progress`` drawn as a slider, which fills to the same fraction and shows the
    percentage itself."""
    if hasattr(layout, "progress"):
        layout.progress(factor=fraction, type="BAR", text=f"{label}: {100 * fraction:.0f} %")
    else:
        layout.prop(settings, "refine_progress", text=label, slider=True)


def declare_depth_write(shader_info):
    """A shader that writes gl_FragDepth declares it where the API can: GPUShaderCreateInfo.depth_write
    (in 5.0; not in 3.4 or 4.2, whose OpenGL shaders write it undeclared)."""
    if hasattr(shader_info, "depth_write"):
        shader_info.depth_write("ANY")
