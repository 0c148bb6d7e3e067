"""The benchmark's edits as recipes (docs/recipes.md), built from the limb's axis, and applying one
solved deformation to both the splat (Deformer.apply) and the mesh (Deformer.transform_points).

Every edit anchors the limb's foot and drags a handle at its top; the region is the limb above the
base, so the base's Gaussians and vertices are copied bit for bit.
  bend     the top handle turned by 60 degrees about the x axis and carried to where a circular
           arc of the limb's length would put it
  stretch  the top handle pulled along the limb by half its length (x 1.5)
  twist    the top handle turned by 90 degrees about the limb's axis
The extended set (EXTENDED; interpolations.py measures all of them, so no setting is chosen on one
figure): stretch_x1.25, stretch_x2 and compress_x0.7 (the top pulled or pushed along the limb to
that factor of its length above the foot), bend_90 (the bend at 90 degrees), and two_handles (the
top stretched x 1.25 while a second handle at mid-height is carried sideways by 0.15 of the length).
"""

import numpy as np

import arap_gs

EDITS = ("bend", "stretch", "twist")
EXTENDED = EDITS + ("stretch_x1.25", "stretch_x2", "compress_x0.7", "bend_90", "two_handles")


def limb_frame(mesh):
    bottom, top = np.asarray(mesh["limb_bottom"], float), np.asarray(mesh["limb_top"], float)
    return bottom, top, float(top[2] - bottom[2]), float(mesh["limb_radius"])


def recipe(name, mesh, nodes=2048, degrees=None):
    """The edit's recipe; ``degrees`` replaces the bend's 60 or the twist's 90 (animated.py's frames)."""
    bottom, top, length, radius = limb_frame(mesh)
    foot = bottom + [0, 0, 0.06 * length]       # above the base's top, so the base is outside the region
    anchor = foot + [0, 0, 0.06 * length]
    grip = top - [0, 0, 0.08 * length]
    ball = radius + 0.05 * length
    d = float(grip[2] - anchor[2])
    drag = {"kind": "drag", "center": grip.tolist(), "radius": 0.12 * length + 0.5 * radius}
    handles = [{"kind": "anchor", "center": anchor.tolist(), "radius": ball}, drag]
    if name == "bend_90":
        name, degrees = "bend", 90.0
    if name == "bend":
        degrees = 60.0 if degrees is None else float(degrees)
        theta = np.radians(degrees)
        # The arc through the anchor with the handle's distance as its length (radius d / theta;
        # at theta = 0 its limit, the straight limb).
        rho = d / theta if theta else 0.0
        moved = anchor + [0, -rho * (1 - np.cos(theta)), rho * np.sin(theta)] if theta else grip
        drag.update(translate=(moved - grip).tolist(), rotate={"axis": [1, 0, 0], "degrees": degrees})
    elif name == "stretch" or name.startswith(("stretch_x", "compress_x")):
        factor = 1.5 if name == "stretch" else float(name.partition("_x")[2])
        drag.update(translate=[0.0, 0.0, (factor - 1.0) * (float(grip[2]) - float(foot[2]))])
    elif name == "two_handles":
        drag.update(translate=[0.0, 0.0, 0.25 * (float(grip[2]) - float(foot[2]))])
        middle = 0.5 * (anchor + grip)
        handles.append({"kind": "drag", "center": middle.tolist(), "radius": ball,
                        "translate": [0.15 * length, 0.0, 0.125 * (float(grip[2]) - float(foot[2]))]})
    elif name == "twist":
        drag.update(translate=[0.0, 0.0, 0.0], rotate={"axis": [0, 0, 1], "degrees": 90.0 if degrees is None
                                                        else float(degrees)})
    else:
        raise ValueError(f"edit: expected one of {EXTENDED}, got {name!r}")
    reach = 3 * radius + length
    return {"nodes": nodes, "k": 16, "k_interp": 8, "iterations": 30, "interpolation": "rigid",
            "region": {"box_min": [top[0] - reach, top[1] - reach, float(foot[2])],
                       "box_max": [top[0] + reach, top[1] + reach, float(top[2]) + length]},
            "handles": handles}


def handle_points(rec):
    """(handles (n, 3), targets (n, 3)): each handle's centre before the edit and where it goes (DAI)."""
    h = np.array([x["center"] for x in rec["handles"]], float)
    t = h + np.array([x.get("translate", [0, 0, 0]) for x in rec["handles"]], float)
    return h, t


def apply_edit(splat, mesh, rec):
    """(deformed splat, deformed mesh vertices (V, 3), moved vertices (V,) bool, deform report)."""
    d = arap_gs.Deformer(splat, rec)
    d.solve()
    deformed = splat.copy()
    d.apply(deformed)
    vertices = d.transform_points(np.ascontiguousarray(mesh["vertices"], np.float64))
    # "Moved" by refinement's own rule: 1e-3 x the diagonal of the original splat's box.
    threshold = 1e-3 * float(np.linalg.norm(splat.means.max(axis=0) - splat.means.min(axis=0)))
    moved = np.linalg.norm(vertices - mesh["vertices"], axis=1) > threshold
    return deformed, vertices, moved, d.report()
