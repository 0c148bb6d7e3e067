"""The selection in the splat engine's Rendered shading, in a real Blender window (run under Xvfb
by tests/test_blender.py):

    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup --enable-event-simulate \
        SAMPLE.blend --python tests/blender/window_selection_outline.py -- --out DIR

The sample's Figure (Quality display) is selected and the view switched to Rendered shading:
Blender's selection outline, drawn along every shard, must be off and the Figure's bounding box
drawn instead (DIR/rendered_selected.png); back in Solid shading the outline is on again; in
Rendered shading once more it is off, and an artist who switches it on there keeps it
(DIR/rendered_outline_on.png). Then, with nothing selected and the Points display, the floor grid
seen behind the Figure in Rendered shading with the overlays on and off (DIR/grid_on.png,
grid_off.png: the grid must not be drawn over the splat, whose depth the engine writes), and
Material Preview with EEVEE as the engine and the Figure selected: the outline off and the box
drawn (DIR/material_selected.png), then the outline switched on by the artist
(DIR/material_outline_on.png). Writes DIR/results.json.
"""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from window_steps import run_steps, screenshot, view3d  # noqa: E402

ARGS = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
OUT = ARGS[ARGS.index("--out") + 1]
RESULTS = {"steps": []}


def space():
    return view3d()[1].spaces.active


def select_figure_in_rendered_shading():
    import addon_utils

    assert addon_utils.enable("arap_gs", default_set=True) is not None
    window, area, regions = view3d()
    RESULTS["outline_at_start"] = space().overlay.show_outline_selected
    space().shading.type = "RENDERED"
    for name in ("Figure", "Bar"):
        bpy.data.objects[name].arap_gs.display_quality = True
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj.name == "Figure")
    bpy.context.view_layer.objects.active = bpy.data.objects["Figure"]
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        bpy.ops.view3d.view_selected()
    region = regions["WINDOW"]
    RESULTS["view_region"] = [region.x, region.y, region.width, region.height]


def rendered_shot():
    RESULTS["outline_in_rendered"] = space().overlay.show_outline_selected
    RESULTS["rendered_selected"] = screenshot(os.path.join(OUT, "rendered_selected.png"))


def to_solid():
    space().shading.type = "SOLID"


def solid_state():
    RESULTS["outline_in_solid"] = space().overlay.show_outline_selected
    space().shading.type = "RENDERED"


def rendered_again_and_artist_switches_it_on():
    RESULTS["outline_in_rendered_again"] = space().overlay.show_outline_selected
    space().overlay.show_outline_selected = True


def artist_choice_kept():
    RESULTS["outline_after_artist"] = space().overlay.show_outline_selected
    RESULTS["rendered_outline_on"] = screenshot(os.path.join(OUT, "rendered_outline_on.png"))


def floor_behind_the_figure():
    """Rendered shading, Points display, nothing selected, only the grid and axes as overlays, seen
    from above the floor so that the grid lies behind the Figure's body."""
    from mathutils import Euler

    window, area, regions = view3d()
    s = space()
    s.overlay.show_outline_selected = True
    s.shading.type = "RENDERED"
    for name in ("Figure", "Bar"):
        bpy.data.objects[name].arap_gs.display_quality = False
    s.overlay.show_extras = s.overlay.show_cursor = s.overlay.show_text = s.overlay.show_relationship_lines = False
    s.show_gizmo = False
    s.region_3d.view_rotation = Euler((1.35, 0.0, 0.3)).to_quaternion()
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj.name == "Figure")
    with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
        bpy.ops.view3d.view_selected()
    for obj in bpy.context.view_layer.objects:
        obj.select_set(False)


def grid_shots(overlays):
    def shot():
        RESULTS["grid_on" if overlays else "grid_off"] = screenshot(
            os.path.join(OUT, "grid_on.png" if overlays else "grid_off.png"))
        space().overlay.show_overlays = not overlays
    shot.__name__ = "grid_overlays_on" if overlays else "grid_overlays_off"
    return shot


def material_preview_with_eevee_selected():
    s = space()
    s.overlay.show_overlays = True
    s.overlay.show_extras = s.overlay.show_cursor = s.overlay.show_text = s.overlay.show_relationship_lines = True
    s.show_gizmo = True
    bpy.context.scene.render.engine = "BLENDER_EEVEE"
    s.shading.type = "MATERIAL"
    bpy.data.objects["Figure"].select_set(True)
    bpy.context.view_layer.objects.active = bpy.data.objects["Figure"]


def material_shot():
    RESULTS["outline_in_material"] = space().overlay.show_outline_selected
    RESULTS["material_selected"] = screenshot(os.path.join(OUT, "material_selected.png"))
    space().overlay.show_outline_selected = True  # the artist wants it


def material_outline_shot():
    RESULTS["outline_in_material_after_artist"] = space().overlay.show_outline_selected
    RESULTS["material_outline_on"] = screenshot(os.path.join(OUT, "material_outline_on.png"))


run_steps([(0.5, select_figure_in_rendered_shading), (2.0, rendered_shot), (0.2, to_solid), (1.0, solid_state),
           (1.5, rendered_again_and_artist_switches_it_on), (1.5, artist_choice_kept),
           (0.2, floor_behind_the_figure), (2.0, grid_shots(True)), (1.0, grid_shots(False)),
           (0.2, material_preview_with_eevee_selected), (6.0, material_shot), (1.0, material_outline_shot)],
          RESULTS, OUT)
