"""(Runs inside Blender.) Renders a sequence of vertex positions of one mesh (the frames of an animated
edit) from the cameras of a transforms.json, in one Blender process.

    blender -b --factory-startup --python bench/edit_gt/blender_render_frames.py -- MESH.npz TEXTURE.png
            TRANSFORMS.json FRAMES.npz OUT_DIR [--samples N] [--mask-samples N] [--threads T]

FRAMES.npz: vertices (F, V, 3), names (F,) str, highlight (V, 2) 0/1. Per frame and camera it
writes OUT_DIR/<name>_<file_path>.png (the textured mesh, as blender_render.py renders it: Cycles
on the CPU, emission only, Standard view, 16-bit) and OUT_DIR/<name>_mask_<file_path>.png, whose
red channel is 1 on the triangles holding a vertex of highlight[:, 0] and green on those of
highlight[:, 1], occluded by the whole mesh like the textured render.
"""

import json
import os
import sys

import bpy
import numpy as np
from mathutils import Matrix

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from blender_render import build_object, set_intrinsics, set_up_scene  # noqa: E402


def arguments():
    argv = sys.argv[sys.argv.index("--") + 1:]
    args = {"mesh": argv[0], "texture": argv[1], "transforms": argv[2], "frames": argv[3], "out": argv[4],
            "samples": 64, "mask-samples": 16, "threads": 2}
    i = 5
    while i < len(argv):
        key = argv[i].lstrip("-")
        if key not in args or i + 1 >= len(argv):
            raise SystemExit(f"blender_render_frames.py: unknown argument {argv[i]!r}")
        args[key] = int(argv[i + 1])
        i += 2
    return args


def two_mask_material(obj, highlight):
    """An emission of (highlight 0 > 0, highlight 1 > 0, 0) per triangle (any highlighted vertex counts)."""
    attr = obj.data.color_attributes.new("highlight2", "FLOAT_COLOR", "POINT")
    colours = np.zeros((len(highlight), 4), np.float32)
    colours[:, :2] = highlight
    colours[:, 3] = 1
    attr.data.foreach_set("color", colours.ravel())
    mat = bpy.data.materials.new("highlight2")
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    a = nodes.new("ShaderNodeAttribute")
    a.attribute_name = "highlight2"
    split = nodes.new("ShaderNodeSeparateColor")
    join = nodes.new("ShaderNodeCombineColor")
    links.new(a.outputs["Color"], split.inputs["Color"])
    for channel in ("Red", "Green"):
        gt = nodes.new("ShaderNodeMath")
        gt.operation = "GREATER_THAN"
        gt.inputs[1].default_value = 1e-4
        links.new(split.outputs[channel], gt.inputs[0])
        links.new(gt.outputs["Value"], join.inputs[channel])
    join.inputs["Blue"].default_value = 0.0
    emit = nodes.new("ShaderNodeEmission")
    out = nodes.new("ShaderNodeOutputMaterial")
    links.new(join.outputs["Color"], emit.inputs["Color"])
    links.new(emit.outputs["Emission"], out.inputs["Surface"])
    return mat


def main():
    args = arguments()
    mesh = np.load(args["mesh"])
    frames = np.load(args["frames"])
    stack, names = frames["vertices"], [str(n) for n in frames["names"]]
    if stack.ndim != 3 or stack.shape[1:] != mesh["vertices"].shape or len(names) != len(stack):
        raise SystemExit(f"blender_render_frames.py: {args['frames']}: vertices {stack.shape} do not fit the mesh's "
                         f"{mesh['vertices'].shape} and {len(names)} names")
    with open(args["transforms"]) as f:
        transforms = json.load(f)
    scene, cam = set_up_scene(int(transforms["w"]), int(transforms["h"]), args["samples"], args["threads"])
    obj, textured = build_object(mesh, stack[0], args["texture"])
    masks = two_mask_material(obj, np.asarray(frames["highlight"], np.float32))
    set_intrinsics(cam, transforms)
    os.makedirs(args["out"], exist_ok=True)
    for name, vertices in zip(names, stack):
        obj.data.vertices.foreach_set("co", np.ascontiguousarray(vertices, np.float32).ravel())
        obj.data.update()
        for view in transforms["frames"]:
            cam.matrix_world = Matrix(view["transform_matrix"])
            for material, samples, stem in ((textured, args["samples"], f"{name}_{view['file_path']}"),
                                            (masks, args["mask-samples"], f"{name}_mask_{view['file_path']}")):
                obj.data.materials[0] = material
                scene.cycles.samples = samples
                scene.render.filepath = os.path.join(args["out"], stem + ".png")
                bpy.ops.render.render(write_still=True)


main()
