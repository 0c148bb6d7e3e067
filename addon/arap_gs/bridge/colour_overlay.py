"""The splat's colours in Solid and Material Preview shading below Blender 5.3 (pure logic).

Below 5.3 a splat is a mesh shown through a Geometry Nodes display (points or shards). Solid
shading draws that display grey (Workbench knows no per-point colour of a point cloud or of
instances). The colour overlay (blender/colour_overlay.py) draws every visible splat's Gaussians
there as round, depth-tested discs in their colours over that display. This module holds
its rules:

- **where it draws** (:func:`draws_overlay`): in Solid shading, over both displays; in Material
  Preview and Rendered shading over the Points display, when EEVEE draws that view (Material
  Preview: the scene's engine is not Gaussian Splat, whose own rasterizer draws it; Rendered: the
  scene's engine is EEVEE) in a Blender whose EEVEE draws no point cloud (3.x to 4.1: measured in
  3.4.1, the Points display is not drawn at all; EEVEE Next, 4.2+, draws point clouds). Quality's
  shards are drawn by EEVEE in their colours (the display's emission material). Rendered shading
  of other engines is theirs (Gaussian Splat's image; Cycles renders the points), Wireframe is wires;
- **what it draws**: the colour is the SH band-0 colour ``0.5 + C0 * f_dc`` clipped to [0, 1]
  (sRGB-encoded, as the rasterizer and F12 have it); the mesh keeps it scene-linear in
  ``arapgs_color`` (bridge.display), and :func:`framebuffer_colour` is what the overlay's shader
  writes from it, into an sRGB framebuffer (the 3D view's) or a plain one;
  Gaussians under :data:`MIN_ALPHA` opacity are left out (faint floaters would be opaque discs);
- **how big** (:func:`disc_radii`): a disc covers the display it is drawn over: the point's radius
  (Points) or the shard's largest half-axis (Quality: the icosahedron at ``SIGMA_EXTENT`` standard
  deviations), times the object's Splat Size. Its depth is taken that much nearer the eye, so the
  grey geometry drawn at the same place does not hide it, while other objects still do;
- **when its cached batch is stale** (:class:`BatchCache`): the batch of an object is rebuilt only
  when its mesh's geometry changed (a live step writes positions: the depsgraph reports it), after
  Undo or Redo, or when what the batch holds changed (another mesh, count, display or size).
"""

import numpy as np

from .display import linear_to_srgb

MIN_ALPHA = 0.05
SIGMA_EXTENT = 2.0  # the Quality display's shard: an icosahedron at this many standard deviations
DISC_LIMIT_PX = 64.0  # the largest disc drawn, in pixels (very near or huge Gaussians)


def draws_overlay(shading_type, quality=False, eevee_draws_view=False, eevee_draws_points=False):
    """Whether a splat with the Points display (``quality`` False) or the Quality display gets the
    colour overlay in a 3D view in ``shading_type`` ('SOLID', 'MATERIAL', 'RENDERED', ...).

    ``eevee_draws_view``: EEVEE draws this view in this shading (see :func:`eevee_draws`);
    ``eevee_draws_points``: that EEVEE draws point clouds (4.2+).
    """
    if shading_type == "SOLID":
        return True
    return (shading_type in ("MATERIAL", "RENDERED") and not quality and eevee_draws_view
            and not eevee_draws_points)


def eevee_draws(shading_type, scene_engine, splat_engine="ARAPGS_SPLAT"):
    """Whether EEVEE draws a view in ``shading_type`` for a scene rendered by ``scene_engine``:
    Material Preview is EEVEE's unless the engine is Gaussian Splat (which then draws it), Rendered
    is the scene engine's own."""
    if shading_type == "MATERIAL":
        return scene_engine != splat_engine
    return shading_type == "RENDERED" and scene_engine in ("BLENDER_EEVEE", "BLENDER_EEVEE_NEXT")


def eevee_draws_point_clouds(version):
    """EEVEE Next (Blender 4.2+) draws point clouds; EEVEE Legacy (below 4.2) does not."""
    return tuple(version[:2]) >= (4, 2)


def framebuffer_colour(linear_rgb, srgb_target):
    """What the overlay writes for a scene-linear colour: the linear value where the framebuffer
    encodes to sRGB itself (the 3D view's does), else the sRGB-encoded value. Either way the screen
    shows the sRGB colour ``0.5 + C0 * f_dc``, the colour the rasterizer draws, as F12 does with the
    Standard view transform. (The shader does the same; this is its reference.)"""
    rgb = np.asarray(linear_rgb, dtype=np.float32)
    return rgb if srgb_target else linear_to_srgb(rgb)


def disc_radii(radius=None, scale=None, quality=False, splat_size=1.0):
    """(N,) float32 disc radii in the object's units: ``radius`` (``arapgs_radius``) for Points,
    the largest of ``scale`` (``arapgs_scale``, (N, 3)) times SIGMA_EXTENT for Quality; times the
    Splat Size. Non-finite radii become 0 (nothing drawn)."""
    if quality:
        r = np.asarray(scale, dtype=np.float32).max(axis=1) * np.float32(SIGMA_EXTENT)
    else:
        r = np.asarray(radius, dtype=np.float32).copy()
    r *= np.float32(splat_size)
    r[~np.isfinite(r)] = 0.0
    return r


def pixel_size(radius_view, projection_11, viewport_height, clip_w, limit=DISC_LIMIT_PX):
    """The disc's diameter in pixels (what the shader computes): a sphere of ``radius_view`` (view
    units) at clip-space depth ``clip_w`` under a projection whose [1][1] entry is
    ``projection_11``, in a view ``viewport_height`` pixels tall; at least 1 pixel, at most
    ``limit``. Perspective and orthographic alike (clip_w is 1 for orthographic)."""
    size = np.asarray(radius_view, dtype=np.float64) * projection_11 * viewport_height / np.asarray(clip_w)
    return np.clip(size, 1.0, limit)


class BatchCache:
    """Per splat object (by name): its batch and what it was built from.

    ``get(name, signature)`` returns the cached batch while the object's signature (mesh, count,
    display, size) is the same and nothing marked it changed since; otherwise None, and the caller
    builds one and ``put``s it. ``geometry_changed`` marks objects or meshes by name (the depsgraph's
    geometry updates), ``all_changed`` every object (Undo, Redo), ``forget`` drops everything (a
    file opened)."""

    def __init__(self):
        self._entries = {}  # object name -> (signature, mesh name, batch)
        self._changed = set()

    def get(self, name, signature):
        entry = self._entries.get(name)
        if entry is None or entry[0] != signature or name in self._changed:
            return None
        return entry[2]

    def put(self, name, signature, mesh_name, batch):
        self._entries[name] = (signature, mesh_name, batch)
        self._changed.discard(name)

    def geometry_changed(self, names):
        names = set(names)
        for name, (_, mesh_name, _) in self._entries.items():
            if name in names or mesh_name in names:
                self._changed.add(name)

    def all_changed(self):
        self._changed.update(self._entries)

    def keep_only(self, names):
        """Drops the entries of objects no longer drawn (deleted or renamed)."""
        for name in set(self._entries) - set(names):
            del self._entries[name]
            self._changed.discard(name)

    def forget(self):
        self._entries.clear()
        self._changed.clear()

    def __len__(self):
        return len(self._entries)
