"""Steps of a window session (window_session.py) in the file browsers of File > Export and File >
Import > Gaussian Splat, as an artist meets them:

- the export browser's sidebar draws the operator's options (it was blank: a property named
  ``layout`` hid ``Operator.layout`` and draw() failed on every redraw), for PLY and for SPZ
  (whose SPZ Version appears) and for glTF, screenshot each;
- the import browser lists a SOG folder's meta.json and a set's lod-meta.json (its filter once
  hid them: Blender matches the patterns against whole paths) beside .ply files, and .glb / .gltf
  files, and not other files; meta.json picked in the browser imports the folder as an object named after it.

Each step takes the session's results dict and its output folder (see make_steps).
"""

import os
import time

import bpy

from window_steps import view3d

WAIT_S = 30  # a guard: the browser opens and lists a folder within a second or two
ANCHOR = "figure.ply"  # a PLY in each folder browsed: listed once the browser has read the folder


def file_browser():
    """(window, area) of the open file browser (a window of its own), or (None, None)."""
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "FILE_BROWSER":
                return window, area
    return None, None


def region(area, kind):
    """The area's region of that type, or None (the browser drops its sidebar when the
    operator's draw() fails)."""
    return next((r for r in area.regions if r.type == kind), None)


def screenshot_of(window, area, path):
    with bpy.context.temp_override(window=window, area=area):
        bpy.ops.screen.screenshot(filepath=path)
    return path


def browse(directory):
    """Shows ``directory`` in the open browser, as typing it in the path field does."""
    _, area = file_browser()
    area.spaces.active.params.directory = os.fspath(directory).encode()


def listed(name):
    """Whether the browser lists ``name`` in its folder: activating a file by its path works only
    for a file the filter shows (the browser searches its filtered list)."""
    window, area = file_browser()
    space = area.spaces.active
    space.deselect_all()
    space.activate_file_by_relative_path(relative_path=name)
    with bpy.context.temp_override(window=window, area=area, region=region(area, "WINDOW")):
        active = bpy.context.active_file
        shown = active is not None and active.relative_path == name
    return shown


def make_steps(results, out):
    """[(delay before, step)] for run_steps (window_steps.py); ``results`` gets what they find."""
    browse_root = os.path.join(out, "browse")
    started = {}

    def waited(what):
        """False while ``what`` is not there yet (the step runs again), an error after WAIT_S."""
        started.setdefault(what, time.monotonic())
        if time.monotonic() - started[what] > WAIT_S:
            raise RuntimeError(f"waited {WAIT_S} s for {what}")
        return False

    def open_export_browser():
        window, area, regions = view3d()
        bpy.context.view_layer.objects.active = bpy.data.objects["Figure"]
        with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
            results["export_invoke"] = list(bpy.ops.arap_gs.export_ply("INVOKE_DEFAULT"))

    def export_options_ply():
        window, area = file_browser()
        if area is None:
            return waited("the export browser")
        area.spaces.active.active_operator.file_format = "ply"
        area.tag_redraw()

    def export_options_ply_screenshot():
        window, area = file_browser()
        props = region(area, "TOOL_PROPS")
        results["export_sidebar"] = None if props is None else {
            "window_height": window.height, "region": [props.x, props.y, props.width, props.height]}
        results["export_ply"] = screenshot_of(window, area, os.path.join(out, "export_options_ply.png"))
        results["export_ply_layout"] = getattr(area.spaces.active.active_operator, "ply_layout", None)
        area.spaces.active.active_operator.file_format = "spz"
        area.tag_redraw()

    def export_options_spz_screenshot():
        window, area = file_browser()
        results["export_spz"] = screenshot_of(window, area, os.path.join(out, "export_options_spz.png"))
        results["export_spz_path"] = area.spaces.active.params.filename
        area.spaces.active.active_operator.file_format = "gltf"
        area.tag_redraw()

    def export_options_gltf_screenshot():
        window, area = file_browser()
        results["export_gltf"] = screenshot_of(window, area, os.path.join(out, "export_options_gltf.png"))
        results["export_gltf_path"] = area.spaces.active.params.filename
        with bpy.context.temp_override(window=window, area=area):
            bpy.ops.file.cancel()

    def make_folders():
        """A SOG folder (robot/meta.json and its images), a set's lod-meta.json, a PLY and a text file;
        each folder holds a PLY too, whose listing says the browser has read the folder."""
        import arap_gs
        from arap_gs import samples

        scene = samples.head_on_neck(2000)
        for folder in ("robot", "set"):
            os.makedirs(os.path.join(browse_root, folder), exist_ok=True)
        arap_gs.save_splats(scene, os.path.join(browse_root, "robot", "meta.json"))
        for folder in ("", "robot", "set"):
            arap_gs.save_splats(scene, os.path.join(browse_root, folder, ANCHOR))
        arap_gs.save_splats(scene, os.path.join(browse_root, "scene.glb"))
        arap_gs.save_splats(scene, os.path.join(browse_root, "text.gltf"))  # and text.bin beside it
        with open(os.path.join(browse_root, "set", "lod-meta.json"), "w") as f:
            f.write("{}")  # listed, not read
        with open(os.path.join(browse_root, "notes.txt"), "w") as f:
            f.write("not a splat")

    def open_import_browser():
        if file_browser()[1] is not None:
            return waited("the export browser to close")
        window, area, regions = view3d()
        with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
            results["import_invoke"] = list(bpy.ops.arap_gs.import_ply("INVOKE_DEFAULT"))

    def list_top_folder():
        if file_browser()[1] is None:
            return waited("the import browser")
        browse(browse_root)

    def listed_in(folder, names):
        def step():
            if not listed(ANCHOR):  # the browser reads a folder in a job of its own
                return waited(f"{folder} to be read")
            results.setdefault("import_listed", {}).update({f"{folder}/{n}": listed(n) for n in names})
            return True
        step.__name__ = f"import_lists_{folder}"
        return step

    def list_sog_folder():
        browse(os.path.join(browse_root, "robot"))

    def list_set_folder():
        window, area = file_browser()
        results["import_robot"] = screenshot_of(window, area, os.path.join(out, "import_sog_folder.png"))
        browse(os.path.join(browse_root, "set"))

    def import_sog_folder():
        browse(os.path.join(browse_root, "robot"))

    def pick_meta_json():
        if not listed("meta.json"):
            return waited("robot/meta.json to be listed")
        window, area = file_browser()
        area.spaces.active.params.filename = "meta.json"
        started["objects"] = set(bpy.data.objects.keys())
        with bpy.context.temp_override(window=window, area=area, region=region(area, "WINDOW")):
            bpy.ops.file.execute()
        return True

    def imported():
        new = set(bpy.data.objects.keys()) - started["objects"]
        if file_browser()[1] is not None or not new:
            return waited("the import")
        obj = bpy.data.objects[new.pop()]
        results["imported_name"], results["imported_count"] = obj.name, len(obj.data.vertices)
        bpy.data.objects.remove(obj)
        return True

    # Delays only let the window redraw between steps; each step waits for what it needs itself.
    return [(0.2, open_export_browser), (0.2, export_options_ply), (0.3, export_options_ply_screenshot),
            (0.3, export_options_spz_screenshot), (0.3, export_options_gltf_screenshot), (0.2, make_folders), (0.2, open_import_browser),
            (0.2, list_top_folder), (0.2, listed_in("browse", ["notes.txt", "robot", "scene.glb", "text.gltf", "text.bin"])),
            (0.2, list_sog_folder), (0.2, listed_in("robot", ["meta.json", "means_l.webp"])),
            (0.2, list_set_folder), (0.2, listed_in("set", ["lod-meta.json"])),
            (0.2, import_sog_folder), (0.2, pick_meta_json), (0.2, imported)]
