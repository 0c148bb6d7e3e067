"""Which render engine a scene gets when a splat is imported into it (pure logic).

Below Blender 5.3 a splat is a mesh with the add-on's Geometry Nodes display: EEVEE below 4.2
draws no point cloud, so with EEVEE, Blender's default engine, the Points display rendered
nothing (F12) and the Rendered view showed only the selection outline; EEVEE's shards of the
Quality display and Workbench's grey points are previews, not the 3DGS image. The Gaussian
Splat engine draws the real image, in F12 and in Rendered and Material Preview shading, but
only splats: a scene with other geometry would lose it. So import sets the scene's engine to
Gaussian Splat when the engine is EEVEE or Workbench and nothing but splats would render;
otherwise the scene keeps its engine (the colour overlay then shows the Points display in
EEVEE's Rendered and Material Preview views, bridge/colour_overlay.py). Cycles renders the
display's points and shards in their colours and is left as chosen. Blender's own splat point
clouds (5.3+) are drawn by every engine: nothing changes for them.
"""

SPLAT_ENGINE = "ARAPGS_SPLAT"
# The engines an import replaces: EEVEE (3.x and 5.0 name it BLENDER_EEVEE, 4.2-4.5 BLENDER_EEVEE_NEXT)
# and Workbench.
REPLACED = ("BLENDER_EEVEE", "BLENDER_EEVEE_NEXT", "BLENDER_WORKBENCH")
# Object types that render something (lights, cameras, empties and speakers do not draw geometry).
RENDERED_TYPES = frozenset({"MESH", "CURVE", "CURVES", "SURFACE", "META", "FONT", "VOLUME", "GPENCIL",
                            "GREASEPENCIL", "POINTCLOUD"})


def renders_geometry(object_type, hide_render, is_splat):
    """Whether an object other than a splat would draw something in F12."""
    return object_type in RENDERED_TYPES and not hide_render and not is_splat


def engine_after_import(engine, other_geometry, native):
    """The engine a scene should get after a splat import, or None to keep ``engine``.

    ``other_geometry``: how many objects other than splats would render; ``native``: the splat is
    Blender's own splat point cloud (5.3+)."""
    if native or engine == SPLAT_ENGINE or other_geometry or engine not in REPLACED:
        return None
    return SPLAT_ENGINE
