"""Viewport display of splat objects: one shared Geometry Nodes group and one
shared material, added to each splat object as a modifier.

    Group input (mesh of Gaussian centres, in the object's local frame)
      -> Mesh to Points, radius = arapgs_radius * Splat Size          ("points": fast)
      -> Instance on Points of an ico sphere, rotation = arapgs_rotation,
         scale = arapgs_scale * Splat Size (not realised)              ("quality")
      -> Switch on "Quality", joined with a face of no area across the box of the centres (bounds)
      -> Group output

The material reads ``arapgs_color`` (linear RGB, alpha = sigmoid(opacity)) from
the point (GEOMETRY) or the instance (INSTANCER) and fades the sphere edges as
a Gaussian would: alpha * exp(-k^2/2 * (1 - (N.V)^2)) with the sphere at k
standard deviations.
"""

import bpy

from ...bridge import display as disp
from .. import compat

GROUP_NAME = "ARAP-GS Splat Display"
MATERIAL_NAME = "ARAP-GS Splat"
MODIFIER_NAME = "ARAP-GS Display"
GROUP_VERSION = 4  # bump when the node layout changes, to rebuild old groups
SIGMA_EXTENT = 2.0  # the quality-mode sphere is drawn at this many standard deviations


def ensure_material():
    mat = bpy.data.materials.get(MATERIAL_NAME)
    if mat is not None and mat.get("arapgs_version") == GROUP_VERSION:
        return mat
    if mat is None:
        mat = bpy.data.materials.new(MATERIAL_NAME)
    mat["arapgs_version"] = GROUP_VERSION
    mat.use_nodes = True
    compat.set_material_transparent(mat)
    build_material_nodes(mat.node_tree)
    return mat


def _attribute_sum(nodes, links, name):
    """(colour socket, alpha socket): the attribute from the point plus from the instancer.

    Only one of the two exists for a given shading point; the other reads zero.
    """
    geometry = nodes.new("ShaderNodeAttribute")
    geometry.attribute_type = "GEOMETRY"
    geometry.attribute_name = name
    instancer = nodes.new("ShaderNodeAttribute")
    instancer.attribute_type = "INSTANCER"
    instancer.attribute_name = name
    rgb = nodes.new("ShaderNodeVectorMath")
    rgb.operation = "ADD"
    links.new(geometry.outputs["Color"], rgb.inputs[0])
    links.new(instancer.outputs["Color"], rgb.inputs[1])
    alpha = _math(nodes, links, "ADD", geometry.outputs["Alpha"], instancer.outputs["Alpha"])
    return rgb.outputs["Vector"], alpha


def _math(nodes, links, operation, a, b=None, value=None):
    node = nodes.new("ShaderNodeMath")
    node.operation = operation
    for i, source in enumerate((a, b)):
        if source is None:
            if value is not None and i == 1:
                node.inputs[1].default_value = value
        elif isinstance(source, (int, float)):
            node.inputs[i].default_value = source
        else:
            links.new(source, node.inputs[i])
    return node.outputs[0]


def _gaussian_falloff(nodes, links):
    """exp(-k^2/2 * (1 - d^2)), d = |N.V| from Layer Weight's linear "Facing" (1 - d)."""
    weight = nodes.new("ShaderNodeLayerWeight")
    weight.inputs["Blend"].default_value = 0.5
    d = _math(nodes, links, "SUBTRACT", 1.0, weight.outputs["Facing"])
    one_minus_d2 = _math(nodes, links, "SUBTRACT", 1.0, _math(nodes, links, "MULTIPLY", d, d))
    exponent = _math(nodes, links, "MULTIPLY", one_minus_d2, -0.5 * SIGMA_EXTENT**2)
    return _math(nodes, links, "POWER", 2.718281828459045, exponent)


def build_material_nodes(tree):
    nodes, links = tree.nodes, tree.links
    nodes.clear()
    color, alpha = _attribute_sum(nodes, links, disp.COLOR)
    coverage = _math(nodes, links, "MULTIPLY", alpha, _gaussian_falloff(nodes, links))
    emission = nodes.new("ShaderNodeEmission")
    emission.inputs["Strength"].default_value = 1.0
    links.new(color, emission.inputs["Color"])
    transparent = nodes.new("ShaderNodeBsdfTransparent")
    mix = nodes.new("ShaderNodeMixShader")
    links.new(coverage, mix.inputs["Fac"])
    links.new(transparent.outputs[0], mix.inputs[1])
    links.new(emission.outputs[0], mix.inputs[2])
    output = nodes.new("ShaderNodeOutputMaterial")
    links.new(mix.outputs[0], output.inputs["Surface"])


def _named_attribute(tree, name, data_type):
    node = tree.nodes.new("GeometryNodeInputNamedAttribute")
    node.data_type = data_type
    node.inputs["Name"].default_value = name
    return compat.enabled_output(node, "Attribute")


def ensure_node_group():
    group = bpy.data.node_groups.get(GROUP_NAME)
    if group is not None and group.get("arapgs_version") == GROUP_VERSION:
        return group
    if group is not None:
        bpy.data.node_groups.remove(group)
    group = bpy.data.node_groups.new(GROUP_NAME, "GeometryNodeTree")
    group["arapgs_version"] = GROUP_VERSION
    compat.mark_as_modifier(group)
    compat.new_group_socket(group, "INPUT", "Geometry", "NodeSocketGeometry")
    compat.new_group_socket(group, "INPUT", "Quality", "NodeSocketBool")
    size = compat.new_group_socket(group, "INPUT", "Splat Size", "NodeSocketFloat")
    size.default_value = 1.0
    compat.new_group_socket(group, "OUTPUT", "Geometry", "NodeSocketGeometry")
    build_group_nodes(group, ensure_material())
    return group


def build_group_nodes(tree, material):
    nodes, links = tree.nodes, tree.links
    group_in = nodes.new("NodeGroupInput")
    group_out = nodes.new("NodeGroupOutput")
    size = group_in.outputs["Splat Size"]

    radius = nodes.new("ShaderNodeMath")
    radius.operation = "MULTIPLY"
    links.new(_named_attribute(tree, disp.RADIUS, "FLOAT"), radius.inputs[0])
    links.new(size, radius.inputs[1])
    points = nodes.new("GeometryNodeMeshToPoints")
    links.new(group_in.outputs["Geometry"], points.inputs["Mesh"])
    links.new(radius.outputs[0], points.inputs["Radius"])
    point_material = nodes.new("GeometryNodeSetMaterial")
    point_material.inputs["Material"].default_value = material
    links.new(points.outputs[0], point_material.inputs["Geometry"])

    sphere = nodes.new("GeometryNodeMeshIcoSphere")
    sphere.inputs["Radius"].default_value = SIGMA_EXTENT
    sphere.inputs["Subdivisions"].default_value = 1
    sphere_material = nodes.new("GeometryNodeSetMaterial")
    sphere_material.inputs["Material"].default_value = material
    links.new(sphere.outputs["Mesh"], sphere_material.inputs["Geometry"])
    instances = nodes.new("GeometryNodeInstanceOnPoints")
    links.new(points.outputs[0], instances.inputs["Points"])
    links.new(sphere_material.outputs[0], instances.inputs["Instance"])
    compat.link_euler_to_instance_rotation(tree, _named_attribute(tree, disp.ROTATION, "FLOAT_VECTOR"), instances)
    scale = nodes.new("ShaderNodeVectorMath")
    scale.operation = "SCALE"
    links.new(_named_attribute(tree, disp.SCALE, "FLOAT_VECTOR"), scale.inputs[0])
    links.new(size, scale.inputs["Scale"])
    links.new(scale.outputs["Vector"], instances.inputs["Scale"])

    switch, flag, when_false, when_true, result = compat.switch_geometry_node(tree)
    links.new(group_in.outputs["Quality"], flag)
    links.new(point_material.outputs[0], when_false)
    links.new(instances.outputs[0], when_true)
    join = nodes.new("GeometryNodeJoinGeometry")
    links.new(result, join.inputs["Geometry"])
    links.new(_bounds_vertices(tree, group_in.outputs["Geometry"]), join.inputs["Geometry"])
    links.new(join.outputs["Geometry"], group_out.inputs["Geometry"])


def _bounds_vertices(tree, geometry):
    """A face of no area spanning the box around the Gaussians' centres (from its lowest to its
    highest corner). The display's points and instances give the object no bounds of their own in
    Blender 3.x and 4.x (Dimensions read 0 x 0 x 0); this face gives it the box and draws nothing: no
    pixel in any shading, no outline, no dot (Blender draws loose vertices as dots in Object Mode:
    two loose corner vertices once showed as selection-coloured dots) and no line (3.x draws an edge
    flagged loose as a line: an edge extruded from a loose one keeps the flag). It is a 2 x 2 grid of
    no height whose columns are moved onto the two corners. (The Bounding Box node reads the mesh's
    cached bounds; an Attribute Statistic of the positions, which also sorts them for its median,
    tripled a 1M-Gaussian live update.)"""
    nodes, links = tree.nodes, tree.links
    box = nodes.new("GeometryNodeBoundBox")
    links.new(geometry, box.inputs["Geometry"])
    grid = nodes.new("GeometryNodeMeshGrid")  # x in {-0.5, 0.5}, y = z = 0: one quad of no area
    grid.inputs["Size X"].default_value, grid.inputs["Size Y"].default_value = 1.0, 0.0
    grid.inputs["Vertices X"].default_value = grid.inputs["Vertices Y"].default_value = 2
    along = nodes.new("ShaderNodeSeparateXYZ")
    links.new(nodes.new("GeometryNodeInputPosition").outputs["Position"], along.inputs["Vector"])
    t = _math(nodes, links, "ADD", along.outputs["X"], 0.5)  # 0 at the lowest corner, 1 at the highest
    span = _vector_math(nodes, links, "SUBTRACT", box.outputs["Max"], box.outputs["Min"])
    scaled = nodes.new("ShaderNodeVectorMath")
    scaled.operation = "SCALE"
    links.new(span, scaled.inputs[0])
    links.new(t, scaled.inputs["Scale"])
    corner = _vector_math(nodes, links, "ADD", box.outputs["Min"], scaled.outputs["Vector"])
    place = nodes.new("GeometryNodeSetPosition")
    links.new(grid.outputs["Mesh"], place.inputs["Geometry"])
    links.new(corner, place.inputs["Position"])
    return place.outputs["Geometry"]


def _vector_math(nodes, links, operation, a, b):
    node = nodes.new("ShaderNodeVectorMath")
    node.operation = operation
    links.new(a, node.inputs[0])
    links.new(b, node.inputs[1])
    return node.outputs["Vector"]


def add_display(obj, quality=False, splat_size=1.0):
    """Adds (or refreshes) the display modifier and material of a splat object."""
    group = ensure_node_group()
    modifier = obj.modifiers.get(MODIFIER_NAME)
    if modifier is None:
        modifier = obj.modifiers.new(MODIFIER_NAME, "NODES")
    modifier.node_group = group
    compat.set_modifier_input(modifier, "Quality", bool(quality))
    compat.set_modifier_input(modifier, "Splat Size", float(splat_size))
    material = ensure_material()
    if material.name not in obj.data.materials:
        obj.data.materials.append(material)
    return modifier


def upgrade_old_displays():
    """Rebuilds the display node group and material of a file made by an older add-on (a smaller
    ``arapgs_version``) and hands the new group to every splat object that used the old one, with
    its own Quality and Splat Size. Returns how many objects it re-pointed (0: nothing was old)."""
    old = bpy.data.node_groups.get(GROUP_NAME)
    if old is None or old.get("arapgs_version") == GROUP_VERSION:
        return 0
    users = [obj for obj in bpy.data.objects for m in obj.modifiers
             if m.type == "NODES" and m.name == MODIFIER_NAME and m.node_group == old]
    ensure_node_group()  # removes the old group: the users' modifiers lose it until re-pointed below
    for obj in users:
        add_display(obj, obj.arap_gs.display_quality, obj.arap_gs.splat_size)
    return len(users)


def set_display(obj, quality, splat_size):
    """Sets the display mode and size; re-evaluates the object."""
    modifier = obj.modifiers.get(MODIFIER_NAME)
    if modifier is None or modifier.node_group is None:
        add_display(obj, quality, splat_size)
        return
    compat.set_modifier_input(modifier, "Quality", bool(quality))
    compat.set_modifier_input(modifier, "Splat Size", float(splat_size))
    obj.update_tag()
