"""(Runs inside Blender.) Renders a mesh .npz (blender_mesh.py's) from the cameras of a transforms.json.

    blender -b --factory-startup --python bench/edit_gt/blender_render.py -- MESH.npz TEXTURE.png
            TRANSFORMS.json OUT_DIR [--vertices V.npy] [--highlight H.npy [--masks-only 1]] [--samples N]
            [--threads T]

Cycles on the CPU with an emission-only material (the image texture straight into an Emission
shader of strength 1: no light, so the colour is the same from every direction), a black world,
the Standard view transform, no dither and 16-bit PNGs: a texel's stored value comes out as the
pixel's value, as in a splat render. --vertices replaces the vertex positions (the deformed mesh;
same triangles and UVs). --highlight (V,) 0/1 also renders OUT_DIR/mask_<name>.png per camera: the
triangles holding a highlighted vertex white, all others black, with the same occlusion
(--masks-only 1: those alone).
transforms.json's transform_matrix is Blender's camera matrix_world (OpenGL camera axes), so it is
used as it is; the focal length fl_x sets the lens for a 36 mm sensor fitted horizontally.
"""

import json
import os
import sys

import bpy
import numpy as np
from mathutils import Matrix


def arguments():
    argv = sys.argv[sys.argv.index("--") + 1:]
    args = {"mesh": argv[0], "texture": argv[1], "transforms": argv[2], "out": argv[3], "vertices": None,
            "highlight": None, "samples": 128, "threads": 2, "masks-only": 0}
    i = 4
    while i < len(argv):
        key = argv[i].lstrip("-")
        if key not in args:
            raise SystemExit(f"blender_render.py: unknown argument {argv[i]!r}")
        args[key] = int(argv[i + 1]) if key in ("samples", "threads", "masks-only") else argv[i + 1]
        i += 2
    return args


def build_object(mesh, vertices, texture):
    tris = mesh["triangles"]
    me = bpy.data.meshes.new("edit_gt")
    me.from_pydata(vertices.tolist(), [], tris.tolist())
    uv = me.uv_layers.new(name="UVMap")
    uv.data.foreach_set("uv", mesh["corner_uv"].astype(np.float32).ravel())  # loops are the corners in order
    obj = bpy.data.objects.new("edit_gt", me)
    bpy.context.scene.collection.objects.link(obj)
    mat = bpy.data.materials.new("emission_texture")
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    tex = nodes.new("ShaderNodeTexImage")
    tex.image = bpy.data.images.load(texture)
    tex.image.colorspace_settings.name = "sRGB"  # linearised here, encoded back by the Standard view
    tex.interpolation = "Linear"
    emit = nodes.new("ShaderNodeEmission")
    emit.inputs["Strength"].default_value = 1.0
    out = nodes.new("ShaderNodeOutputMaterial")
    links.new(tex.outputs["Color"], emit.inputs["Color"])
    links.new(emit.outputs["Emission"], out.inputs["Surface"])
    me.materials.append(mat)
    return obj, mat


def highlight_material(obj, highlight):
    me = obj.data
    attr = me.color_attributes.new("highlight", "FLOAT_COLOR", "POINT")
    colours = np.repeat(np.asarray(highlight, np.float32)[:, None], 4, axis=1)
    colours[:, 3] = 1
    attr.data.foreach_set("color", colours.ravel())
    # A triangle is highlighted when any of its vertices is: the attribute is interpolated, so any
    # positive value counts (Greater Than 0).
    mat = bpy.data.materials.new("highlight")
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    a = nodes.new("ShaderNodeAttribute")
    a.attribute_name = "highlight"
    gt = nodes.new("ShaderNodeMath")
    gt.operation = "GREATER_THAN"
    gt.inputs[1].default_value = 1e-4
    emit = nodes.new("ShaderNodeEmission")
    out = nodes.new("ShaderNodeOutputMaterial")
    links.new(a.outputs["Fac"], gt.inputs[0])
    links.new(gt.outputs["Value"], emit.inputs["Color"])
    links.new(emit.outputs["Emission"], out.inputs["Surface"])
    return mat


def set_up_scene(width, height, samples, threads):
    scene = bpy.context.scene
    for o in list(scene.objects):
        bpy.data.objects.remove(o)
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.use_denoising = False
    scene.cycles.max_bounces = 0
    scene.cycles.seed = 0
    scene.render.threads_mode = "FIXED"
    scene.render.threads = threads
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.dither_intensity = 0.0
    scene.render.film_transparent = False
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.image_settings.color_depth = "16"
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    scene.display_settings.display_device = "sRGB"
    world = bpy.data.worlds.new("black")
    world.use_nodes = False
    world.color = (0.0, 0.0, 0.0)
    scene.world = world
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    scene.collection.objects.link(cam)
    scene.camera = cam
    return scene, cam


def set_intrinsics(cam, transforms):
    """The lens and shift of a transforms.json's pinhole (fl_x for a 36 mm sensor fitted horizontally)."""
    w, h = int(transforms["w"]), int(transforms["h"])
    cam.data.sensor_fit = "HORIZONTAL"
    cam.data.sensor_width = 36.0
    cam.data.lens = float(transforms["fl_x"]) * 36.0 / w
    cam.data.shift_x = -(float(transforms["cx"]) - w / 2) / max(w, h)
    cam.data.shift_y = (float(transforms["cy"]) - h / 2) / max(w, h)
    cam.data.clip_start, cam.data.clip_end = 0.05, 1000.0


def main():
    args = arguments()
    mesh = np.load(args["mesh"])
    vertices = np.load(args["vertices"]) if args["vertices"] else mesh["vertices"]
    with open(args["transforms"]) as f:
        transforms = json.load(f)
    w, h = int(transforms["w"]), int(transforms["h"])
    scene, cam = set_up_scene(w, h, args["samples"], args["threads"])
    obj, textured = build_object(mesh, vertices, args["texture"])
    highlighted = highlight_material(obj, np.load(args["highlight"])) if args["highlight"] else None
    set_intrinsics(cam, transforms)
    os.makedirs(args["out"], exist_ok=True)
    for frame in transforms["frames"]:
        cam.matrix_world = Matrix(frame["transform_matrix"])
        name = frame["file_path"]
        if not args["masks-only"]:
            obj.data.materials[0] = textured
            scene.cycles.samples = args["samples"]
            scene.render.filepath = os.path.join(args["out"], name + ".png")
            bpy.ops.render.render(write_still=True)
        if highlighted is not None:
            obj.data.materials[0] = highlighted
            scene.cycles.samples = 16
            scene.render.filepath = os.path.join(args["out"], "mask_" + name + ".png")
            bpy.ops.render.render(write_still=True)


if __name__ == "__main__":  # blender --python runs it as __main__; blender_render_frames.py imports it
    main()
