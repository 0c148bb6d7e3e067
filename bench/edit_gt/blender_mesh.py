"""(Runs inside Blender.) The benchmark's textured mesh, written as an .npz of triangles with UVs.

    blender -b --factory-startup --python bench/edit_gt/blender_mesh.py -- OUT.npz [--mesh PATH]
            [--up z|y|x|-z|-y|-x|longest] [--texels-per-unit K]

Without --mesh: a figure built from Blender primitives (bmesh's cube and cylinder): a flat box base
and a cylinder "limb" standing on it, its side subdivided into rings so that a bend or twist of
its vertices is smooth; the cylinder's bottom cap (inside the box) is removed. Its UVs are laid
out here, every chart (the limb's side unrolled, its top cap and each box face projected flat) at
K texels per scene unit, so the generated texture has one scale everywhere. With --mesh: an OBJ
or glTF file, joined into one mesh, with its own UVs and first image texture (smart UV project
when it has no UVs; then the generated texture is used). The given mesh is imported alone (the
factory scene's Cube, Camera and Light are removed first), its texture read where the file names it
(a path relative to the OBJ / MTL or the glTF, or the image packed in a .glb, written out as its
bytes), and turned so that its limb axis is +z: --up names the file's axis after Blender's import
(which already turns a Y-up OBJ or glTF to Blender's Z-up; default z), or `longest` takes the
longest side of its bounding box.

Writes: vertices (V, 3), triangles (F, 3), corner_uv (F, 3, 2), part (V,) (1: limb, 0: base;
all 0 for a given mesh), texture (a PNG path, or "" for the generated texture), and the limb's
axis: limb_bottom, limb_top (3,) and limb_radius (the figure; for a given mesh, its bounding
box's upper 60 % around the vertical axis through its centre).
"""

import os
import sys

import bmesh
import bpy
import numpy as np
from mathutils import Matrix

FIGURE = {"base_size": (1.0, 1.0, 0.3), "limb_radius": 0.28, "limb_length": 1.2, "segments": 96, "rings": 60}


UP_AXES = ("z", "y", "x", "-z", "-y", "-x", "longest")


def arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    out, mesh, k, up = argv[0], None, 200.0, "z"
    i = 1
    while i < len(argv):
        if argv[i] == "--mesh":
            mesh = argv[i + 1]
        elif argv[i] == "--texels-per-unit":
            k = float(argv[i + 1])
        elif argv[i] == "--up":
            up = argv[i + 1]
            if up not in UP_AXES:
                raise SystemExit(f"blender_mesh.py: --up: expected one of {', '.join(UP_AXES)}, got {up!r}")
        else:
            raise SystemExit(f"blender_mesh.py: unknown argument {argv[i]!r}")
        i += 2
    return out, mesh, k, up


def turn_to_z(up, vertices):
    """The rotation (3, 3) that takes the axis `up` (or, for 'longest', the bounding box's longest
    side, pointing up) to +z."""
    if up == "longest":
        up = "xyz"[int(np.argmax(vertices.max(axis=0) - vertices.min(axis=0)))]
    sign = -1.0 if up.startswith("-") else 1.0
    turns = {"z": np.eye(3), "y": np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], float),
             "x": np.array([[0, 0, -1], [0, 1, 0], [1, 0, 0]], float)}
    R = turns[up.lstrip("-")]
    if sign < 0:  # half a turn about an axis across the limb first: -axis -> +axis
        flip = np.diag([1.0, -1.0, -1.0]) if up == "-z" else np.diag([-1.0, -1.0, 1.0])
        R = R @ flip
    return R


def figure_bmesh():
    f = FIGURE
    bm = bmesh.new()
    bx, by, bz = f["base_size"]
    bmesh.ops.create_cube(bm, size=1.0, matrix=Matrix.Diagonal((bx, by, bz, 1.0)))
    bmesh.ops.translate(bm, vec=(0, 0, bz / 2), verts=bm.verts[:])
    part_layer = bm.verts.layers.int.new("part")  # 0 on the base; subdivision copies it to new verts
    limb = bmesh.ops.create_cone(bm, cap_ends=True, cap_tris=False, segments=f["segments"], radius1=f["limb_radius"],
                                 radius2=f["limb_radius"], depth=f["limb_length"])["verts"]
    # Its bottom rim sits a little inside the box, so no face of it is coplanar with the box top.
    bmesh.ops.translate(bm, vec=(0, 0, bz - 0.02 + f["limb_length"] / 2), verts=limb)
    for v in limb:
        v[part_layer] = 1
    vertical = [e for e in bm.edges if e.verts[0][part_layer] == 1 and abs(e.verts[0].co.z - e.verts[1].co.z) > 1e-6]
    bmesh.ops.subdivide_edges(bm, edges=vertical, cuts=f["rings"] - 1, use_grid_fill=True)
    bottom = [fc for fc in bm.faces if len(fc.verts) > 4 and fc.calc_center_median().z < bz]
    bmesh.ops.delete(bm, geom=bottom, context="FACES_ONLY")
    bmesh.ops.triangulate(bm, faces=bm.faces[:], quad_method="FIXED", ngon_method="BEAUTY")
    part = np.array([v[part_layer] for v in bm.verts], np.int32)
    bottom_z = bz - 0.02
    return bm, part, {"limb_bottom": [0.0, 0.0, bottom_z], "limb_top": [0.0, 0.0, bottom_z + f["limb_length"]],
                      "limb_radius": f["limb_radius"]}


def arrays(bm):
    bm.verts.index_update()
    vertices = np.array([v.co[:] for v in bm.verts], np.float64)
    triangles = np.array([[v.index for v in f.verts] for f in bm.faces], np.int64)
    return vertices, triangles


def chart_uvs(vertices, triangles, part, k):
    """UVs in texels: each triangle's chart, charts shelf-packed with gaps, then divided by the size."""
    p = vertices[triangles]  # (F, 3, 3)
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    limb = part[triangles].max(axis=1) == 1
    side = limb & (np.abs(n[:, 2]) < 0.5)
    chart = np.where(side, 0, np.where(limb, 1, 2 + np.argmax(np.abs(n), axis=1) * 2 + (n[np.arange(len(n)),
                     np.argmax(np.abs(n), axis=1)] < 0)))
    uv = np.zeros(p.shape[:2] + (2,))
    theta = np.arctan2(p[..., 1], p[..., 0])
    wrap = (theta.max(axis=1) - theta.min(axis=1)) > np.pi  # a triangle across the seam: unwrap it
    theta[wrap] = np.where(theta[wrap] < 0, theta[wrap] + 2 * np.pi, theta[wrap])
    radius = np.median(np.hypot(p[side][..., 0], p[side][..., 1])) if side.any() else 1.0
    uv[side] = np.stack([(theta[side] + np.pi) * radius, p[side][..., 2]], axis=-1)
    for c in range(1, 8):
        sel = chart == c
        if not sel.any():
            continue
        axis = 2 if c == 1 else (c - 2) // 2
        keep = [i for i in range(3) if i != axis]
        uv[sel] = p[sel][..., keep]
    uv *= k
    size, gap, x, y, shelf = 1024, 8, 8, 8, 0
    for c in range(8):
        sel = chart == c
        if not sel.any():
            continue
        lo, hi = uv[sel].reshape(-1, 2).min(axis=0), uv[sel].reshape(-1, 2).max(axis=0)
        w, h = hi - lo
        if x + w + gap > size:
            x, y, shelf = 8, y + shelf + gap, 0
        uv[sel] += np.array([x, y]) - lo
        x, shelf = x + w + gap, max(shelf, h)
    if y + shelf > size:
        raise SystemExit(f"blender_mesh.py: the charts need {y + shelf:.0f} texel rows, the texture has {size}")
    return uv / size


def clear_scene():
    """--factory-startup opens the default scene, whose Cube would be imported with the mesh."""
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o, do_unlink=True)


def allow_gltf_importer_numpy():
    """Blender 3.4's glTF importer calls np.bool, an alias numpy 1.24 removed (Debian 12's numpy):
    give it back the builtin it stood for, as numpy 1.20-1.23 did."""
    if not hasattr(np, "bool"):
        np.bool = bool


def texture_file(image, mesh_path, out):
    """A file holding the image's pixels: a packed image's bytes written beside `out`, else the file
    it was loaded from (a relative name resolved against the mesh's folder, as the importers do)."""
    if image.packed_file is not None:
        ext = {"JPEG": ".jpg", "PNG": ".png"}.get(image.file_format, ".png")
        path = os.path.splitext(out)[0] + "_texture" + ext
        with open(path, "wb") as f:
            f.write(image.packed_file.data)
        return path
    for candidate in (bpy.path.abspath(image.filepath), os.path.join(os.path.dirname(mesh_path), image.filepath)):
        if candidate and os.path.isfile(candidate):
            return os.path.abspath(candidate)
    raise SystemExit(f"--mesh: {mesh_path}: its texture {image.filepath!r} was not found")


def imported_mesh(path, out, up):
    ext = os.path.splitext(path)[1].lower()
    clear_scene()
    if ext == ".obj":
        bpy.ops.wm.obj_import(filepath=path)
    elif ext in (".gltf", ".glb"):
        allow_gltf_importer_numpy()
        bpy.ops.import_scene.gltf(filepath=path)
    else:
        raise SystemExit(f"--mesh: expected an .obj, .gltf or .glb file, got {path}")
    objects = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    if not objects:
        raise SystemExit(f"--mesh: {path} holds no mesh")
    texture = ""
    for o in objects:
        for slot in o.material_slots:
            if texture or not slot.material or not slot.material.use_nodes:
                continue
            for node in slot.material.node_tree.nodes:
                if node.type == "TEX_IMAGE" and node.image:
                    texture = texture_file(node.image, path, out)
                    break
    bpy.ops.object.select_all(action="DESELECT")
    for o in objects:
        o.select_set(True)
    bpy.context.view_layer.objects.active = objects[0]
    if len(objects) > 1:
        bpy.ops.object.join()
    obj = bpy.context.view_layer.objects.active
    bpy.ops.object.transform_apply(location=True, rotation=True, scale=True)
    if not obj.data.uv_layers:
        bpy.ops.object.mode_set(mode="EDIT")
        bpy.ops.mesh.select_all(action="SELECT")
        bpy.ops.uv.smart_project()
        bpy.ops.object.mode_set(mode="OBJECT")
        texture = ""
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    bmesh.ops.triangulate(bm, faces=bm.faces[:])
    uv_layer = bm.loops.layers.uv.active
    corner_uv = np.array([[l[uv_layer].uv[:] for l in f.loops] for f in bm.faces], np.float64)
    vertices, triangles = arrays(bm)
    vertices = vertices @ turn_to_z(up, vertices).T
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    centre = 0.5 * (lo + hi)
    limb = {"limb_bottom": [centre[0], centre[1], lo[2] + 0.4 * (hi[2] - lo[2])],
            "limb_top": [centre[0], centre[1], hi[2]], "limb_radius": 0.5 * float(min(hi[:2] - lo[:2]))}
    return vertices, triangles, corner_uv, np.zeros(len(vertices), np.int32), texture, limb


def main():
    out, mesh, k, up = arguments()
    if mesh:
        vertices, triangles, corner_uv, part, texture, limb = imported_mesh(os.path.abspath(mesh), out, up)
    else:
        bm, part, limb = figure_bmesh()
        vertices, triangles = arrays(bm)
        corner_uv = chart_uvs(vertices, triangles, part, k)
        texture = ""
    np.savez(out, vertices=vertices, triangles=triangles, corner_uv=corner_uv, part=part, texture=texture,
             **{key: np.asarray(v, np.float64) for key, v in limb.items()})
    print(f"blender_mesh.py: {len(vertices)} vertices, {len(triangles)} triangles -> {out}")


main()
