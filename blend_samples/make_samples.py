"""Makes the sample scenes blend_samples/figure_and_bar.blend and figure_nod.blend from Blender's own
primitives.

    blender -b --factory-startup --python blend_samples/make_samples.py [-- --out blend_samples]

Deterministic: the same Gaussians every run (numpy seed 0; Blender primitives
with fixed segment counts). No third-party data. Two splat objects:

  Figure  a head (UV sphere) on a neck (cylinder) on a body (box); an anchor
          holds the body, a drag handle sits on the head. Demo edit: tilt the
          head back by 35 degrees about the top of the neck.
  Bar     a striped bar (box); an anchor at its left end, a drag handle at the
          right end. Demo edit: pull the right end 0.6 to the right (stretch,
          with affine interpolation so the Gaussians stretch with it).

figure_nod.blend holds the same Figure rigged: its head's drag handle is parented to the bone of a
small armature (a neck bone from the neck's top to the top of the head) whose action nods the head
over frames 1-24 (down 25 degrees, back, up 15 degrees, back); the anchor holds the body. Playing the
timeline, rendering (-a) or Bake Animation deform the splat frame by frame.

Gaussians are flat discs on the surfaces (the smallest axis along the normal),
coloured per part, with a small band-1 SH term. Each drag handle stores its demo
target pose (``arapgs_demo_target``, a 4x4 in the splat's frame) for run_sample.py.
"""

import argparse
import os
import sys

import bmesh
import bpy
import numpy as np
from mathutils import Matrix, Vector

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sample_addon  # noqa: E402
SH_C0 = 0.28209479177387814
SEED = 0


# --- surfaces --------------------------------------------------------------------------------


def primitive_triangles(kind, matrix):
    """(T, 3, 3) triangles of a Blender primitive, placed by ``matrix`` (a mathutils Matrix)."""
    bm = bmesh.new()
    if kind == "sphere":
        bmesh.ops.create_uvsphere(bm, u_segments=48, v_segments=24, radius=1.0)
    elif kind == "cylinder":
        bmesh.ops.create_cone(bm, cap_ends=True, segments=32, radius1=1.0, radius2=1.0, depth=1.0)
    elif kind == "box":
        bmesh.ops.create_cube(bm, size=1.0)
        bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=4, use_grid_fill=True)
    else:
        raise ValueError(kind)
    # FIXED / EAR_CLIP: the BEAUTY default varies between runs on the sphere's quads.
    bmesh.ops.triangulate(bm, faces=bm.faces[:], quad_method="FIXED", ngon_method="EAR_CLIP")
    bmesh.ops.transform(bm, matrix=matrix, verts=bm.verts[:])
    tris = np.array([[v.co[:] for v in face.verts] for face in bm.faces], dtype=np.float64)
    bm.free()
    return canonical_order(tris)


def canonical_order(tris):
    """Triangles sorted by centroid, each starting at its smallest vertex (orientation kept),
    so that the sampling does not depend on the order bmesh produced them in."""
    keys = np.round(tris, 6)
    first = np.array([min(range(3), key=lambda i: tuple(t[i])) for t in keys])
    tris = np.stack([np.roll(t, -f, axis=0) for t, f in zip(tris, first)])
    centroids = np.round(tris.mean(axis=1), 6)
    return tris[np.lexsort(centroids.T[::-1])]


def sample_surface(tris, count, rng):
    """(positions (count, 3), unit normals (count, 3)) uniformly by area."""
    e1, e2 = tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
    cross = np.cross(e1, e2)
    area = 0.5 * np.linalg.norm(cross, axis=1)
    face = rng.choice(len(tris), size=count, p=area / area.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    points = tris[face, 0] + u[:, None] * e1[face] + v[:, None] * e2[face]
    normals = cross[face] / np.linalg.norm(cross[face], axis=1, keepdims=True)
    return points, normals, area.sum()


def disc_rotations(normals, rng):
    """(N, 4) quaternions w, x, y, z turning local +Z onto each normal, with a random spin about it."""
    n = normals
    align = np.stack([1 + n[:, 2], -n[:, 1], n[:, 0], np.zeros(len(n))], axis=1)
    down = align[:, 0] < 1e-6
    align[down] = [0.0, 1.0, 0.0, 0.0]
    align /= np.linalg.norm(align, axis=1, keepdims=True)
    half = rng.uniform(0, np.pi, len(n))
    spin = np.stack([np.cos(half), np.zeros(len(n)), np.zeros(len(n)), np.sin(half)], axis=1)
    return quaternion_product(align, spin)


def quaternion_product(a, b):
    aw, ax, ay, az = a.T
    bw, bx, by, bz = b.T
    return np.stack([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw], axis=1)


def part(kind, matrix, count, color_of, rng):
    tris = primitive_triangles(kind, matrix)
    points, normals, area = sample_surface(tris, count, rng)
    return {"points": points, "normals": normals, "colors": color_of(points, normals),
            "spacing": np.full(count, np.sqrt(area / count)), "rotations": disc_rotations(normals, rng)}


def splat_scene(parts, rng):
    import arap_gs

    merged = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    n = len(merged["points"])
    tangential, normal = np.log(0.75 * merged["spacing"]), np.log(0.12 * merged["spacing"])
    log_scales = np.stack([tangential, tangential, normal], axis=1)
    rgb = np.clip(merged["colors"], 0.02, 0.98)
    f_rest = np.zeros((n, 3, 3))
    f_rest[:, :, 1] = -0.15 * (rgb - rgb.mean(axis=1, keepdims=True))  # a slight view-dependent tint
    f_rest += 0.02 * rng.normal(size=f_rest.shape)
    return arap_gs.scene_from_arrays(
        means=merged["points"], f_dc=(rgb - 0.5) / SH_C0, opacity=np.full(n, 3.0), log_scales=log_scales,
        rotations=merged["rotations"], f_rest=f_rest.reshape(n, 9), normals=merged["normals"])


# --- the two objects -------------------------------------------------------------------------

HEAD_CENTRE = np.array([-1.0, 0.0, 1.45])
BODY_CENTRE = np.array([-1.0, 0.0, 0.42])
NECK_TOP = np.array([-1.0, 0.0, 1.18])  # the head turns about this point


def figure_colors(points, normals):
    skin = np.array([0.93, 0.72, 0.55])
    c = np.tile(skin, (len(points), 1))
    head = points[:, 2] > 1.15
    body = points[:, 2] < 0.84
    c[body] = [0.20, 0.35, 0.75]
    stripe = body & (np.abs(points[:, 2] - 0.55) < 0.06)
    c[stripe] = [0.95, 0.85, 0.25]
    rel = points - HEAD_CENTRE
    for side in (-1, 1):  # eyes on the front (-Y) of the head
        eye = HEAD_CENTRE + np.array([0.12 * side, -0.28, 0.08])
        c[head & (np.linalg.norm(points - eye, axis=1) < 0.065)] = [0.05, 0.05, 0.08]
    mouth = head & (rel[:, 1] < -0.2) & (np.abs(rel[:, 2] + 0.12) < 0.03) & (np.abs(rel[:, 0]) < 0.12)
    c[mouth] = [0.75, 0.12, 0.12]
    hair = head & (rel[:, 2] > 0.2)
    c[hair] = [0.35, 0.2, 0.1]
    return c


def bar_colors(points, normals):
    t = (points[:, 0] - 0.3) / 1.6
    bands = (np.floor(t * 8) % 2).astype(bool)
    c = np.where(bands[:, None], [0.9, 0.45, 0.1], [0.15, 0.7, 0.55])
    return c * (0.85 + 0.15 * np.abs(normals[:, 2:3]))


def make_figure(rng):
    T, S = Matrix.Translation, Matrix.Diagonal
    parts = [
        part("sphere", T(HEAD_CENTRE.tolist()) @ S((0.3, 0.3, 0.3, 1)), 4500, figure_colors, rng),
        part("cylinder", T((-1.0, 0.0, 1.0)) @ S((0.11, 0.11, 0.36, 1)), 1500, figure_colors, rng),
        part("box", T(BODY_CENTRE.tolist()) @ S((0.8, 0.5, 0.84, 1)), 4500, figure_colors, rng),
    ]
    return splat_scene(parts, rng)


def make_bar(rng):
    box = Matrix.Translation((1.1, 0.0, 0.6)) @ Matrix.Diagonal((1.6, 0.22, 0.22, 1))
    return splat_scene([part("box", box, 5000, bar_colors, rng)], rng)


def add_handles(obj, placements):
    from arap_gs.blender import api

    for kind, centre, radius, target in placements:
        world = obj.matrix_world @ Vector([float(c) for c in centre])
        empty = api.add_handle(obj, kind, location=tuple(world), radius=radius)
        if target is not None:
            empty["arapgs_demo_target"] = [float(v) for v in np.asarray(target).reshape(-1)]


def turned_about_x(degrees, rest_position, pivot):
    """The pose of a handle at ``rest_position`` turned about the X axis through ``pivot``."""
    a = np.radians(degrees)
    R = np.eye(4)
    R[1:3, 1:3] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
    to_pivot, back = np.eye(4), np.eye(4)
    to_pivot[:3, 3], back[:3, 3] = -np.asarray(pivot), pivot
    rest = np.eye(4)
    rest[:3, 3] = rest_position
    return back @ R @ to_pivot @ rest


def set_camera_and_render(scene, location, target, lens, resolution):
    """The samples' camera (at ``location``, looking at ``target``), dark world and splat render settings."""
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location = location
    camera.rotation_euler = (Vector(target) - camera.location).to_track_quat("-Z", "Y").to_euler()
    camera.data.lens = lens
    scene.camera = camera
    scene.world = bpy.data.worlds.new("World")
    scene.world.color = (0.02, 0.025, 0.035)
    scene.render.engine = "ARAPGS_SPLAT"
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    scene.render.dither_intensity = 0.0
    scene.view_settings.view_transform = "Standard"


def build_scene():
    from arap_gs.blender import api

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    rng = np.random.default_rng(SEED)
    figure = api.new_splat_object(make_figure(rng), "Figure")
    figure.arap_gs.nodes, figure.arap_gs.iterations = 3000, 30
    add_handles(figure, [("ANCHOR", BODY_CENTRE, 0.62, None),
                         ("DRAG", HEAD_CENTRE, 0.36, turned_about_x(-35.0, HEAD_CENTRE, NECK_TOP))])
    bar = api.new_splat_object(make_bar(rng), "Bar")
    bar.arap_gs.nodes, bar.arap_gs.iterations, bar.arap_gs.interpolation = 2000, 30, "affine"
    right = np.array([1.78, 0.0, 0.6])
    target = np.eye(4)
    target[:3, 3] = right + [0.6, 0.0, 0.0]
    add_handles(bar, [("ANCHOR", [0.42, 0.0, 0.6], 0.25, None), ("DRAG", right, 0.25, target)])

    # from the front right: the face, and the head's tilt in profile
    set_camera_and_render(scene, (1.5, -4.6, 1.6), (0.6, 0.0, 0.8), 33, (640, 400))
    bpy.context.view_layer.objects.active = figure
    return scene


NOD_DEGREES = ((1, 0.0), (7, -25.0), (13, 0.0), (19, 15.0), (24, 0.0))  # (frame, neck bone angle about X)


def build_rigged_figure():
    """The Figure, its head's handle on the neck bone of an armature that nods over frames 1-24."""
    from arap_gs.blender import api

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end, scene.render.fps = 1, 24, 24
    rng = np.random.default_rng(SEED)
    figure = api.new_splat_object(make_figure(rng), "Figure")
    figure.arap_gs.nodes, figure.arap_gs.iterations = 3000, 30
    add_handles(figure, [("ANCHOR", BODY_CENTRE, 0.62, None), ("DRAG", HEAD_CENTRE, 0.36, None)])
    drag = next(h for h in api.handles(figure) if h.arap_gs_handle.kind == "DRAG")
    rig = bpy.data.objects.new("Rig", bpy.data.armatures.new("Rig"))
    scene.collection.objects.link(rig)
    rig.location = figure.matrix_world @ Vector(NECK_TOP.tolist())
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    bone = rig.data.edit_bones.new("Neck")
    bone.head, bone.tail = (0.0, 0.0, 0.0), (0.0, 0.0, 0.6)
    bpy.ops.object.mode_set(mode="OBJECT")
    world = drag.matrix_world.copy()
    drag.parent, drag.parent_type, drag.parent_bone = rig, "BONE", "Neck"
    bpy.context.view_layer.update()
    drag.matrix_world = world  # the bone at rest moves nothing
    pose = rig.pose.bones["Neck"]
    pose.rotation_mode = "XYZ"
    for frame, degrees in NOD_DEGREES:
        pose.rotation_euler = (np.radians(degrees), 0.0, 0.0)
        pose.keyframe_insert("rotation_euler", frame=frame)
    figure.arap_gs.animate = True
    # the nod half in profile, from the front right
    set_camera_and_render(scene, (0.9, -3.1, 1.2), (-1.0, 0.0, 0.85), 36, (480, 360))
    scene.frame_set(1)
    bpy.context.view_layer.objects.active = figure
    return scene


def save(path):
    bpy.context.preferences.filepaths.save_version = 0  # no .blend1 backup beside it
    bpy.ops.wm.save_as_mainfile(filepath=path, compress=True)
    print(f"make_samples.py: wrote {path} ({os.path.getsize(path) / 1e6:.1f} MB)")


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="make_samples.py")
    parser.add_argument("--out", default=HERE)
    args = parser.parse_args(argv)
    sample_addon.enable_addon("make_samples.py")
    build_scene()
    save(os.path.join(args.out, "figure_and_bar.blend"))
    build_rigged_figure()
    save(os.path.join(args.out, "figure_nod.blend"))


main()
