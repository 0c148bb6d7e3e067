"""The selection in the splat engine's Rendered shading, in a real Blender window (run under Xvfb
by tests/test_blender.py):

    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup --enable-event-simulate \
        SAMPLE.blend --python tests/blender/window_selection_outline.py -- --out DIR

The sample's Figure (Quality display) is selected and the view switched to Rendered shading:
Blender's selection outline, drawn along every shard, must be off and the Figure's bounding box
drawn instead (DIR/rendered_selected.png); back in Solid shading the outline is on again; in
Rendered shading once more it is off, and an artist who switches it on there keeps it
(DIR/rendered_outline_on.png). Writes DIR/results.json.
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


run_steps([(0.5, select_figure_in_rendered_shading), (2.0, rendered_shot), (0.2, to_solid), (1.0, solid_state),
           (1.5, rendered_again_and_artist_switches_it_on), (1.5, artist_choice_kept)], RESULTS, OUT)
