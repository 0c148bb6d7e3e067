"""Two refinements at once, and edits while they run, in a real Blender window (run under
Xvfb by tests/test_blender.py):

    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup --enable-event-simulate \
        SAMPLE.blend --python tests/blender/window_two_edits.py -- --out DIR

The sample's Figure and Bar are both deformed and the file saved (DIR/deformed.blend);
then Refine (modal, a worker thread each) is started on the Figure and at once on the Bar.
While both run, a second Refine, a Deform and a Reset of the Figure, from the operators and
from the Python API, must be refused with a message that names the Figure, and leave both
splats as they were. When both have finished, their
splats are digested; the deformed file is opened again and each object refined alone,
synchronously, with the same settings: the digests must agree bit for bit with the
concurrent ones (the two jobs do not disturb each other). Writes DIR/results.json.
"""

import hashlib
import os
import sys
import threading

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from window_steps import enable_addon, in_view, run_steps, slow_refine  # noqa: E402

ARGS = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
OUT = ARGS[ARGS.index("--out") + 1]
RESULTS = {"steps": []}
SPLATS = ("Figure", "Bar")


def digest(name):
    """sha256 of every point attribute of the object's mesh (positions included), by name."""
    mesh = bpy.data.objects[name].data
    h = hashlib.sha256()
    co = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    h.update(co.tobytes())
    for attr in sorted(mesh.attributes, key=lambda a: a.name):
        if attr.domain != "POINT" or attr.name == "position" or attr.data_type != "FLOAT":
            continue
        values = np.empty(len(attr.data), dtype=np.float32)
        attr.data.foreach_get("value", values)
        h.update(attr.name.encode() + values.tobytes())
    return h.hexdigest()


def refine_threads():
    return sorted(t.name for t in threading.enumerate() if t.name == "arap_gs refine" and t.is_alive())


def refused(function, active):
    """The message with which ``function`` (an operator call or an API call) is refused, or None."""
    try:
        in_view(function, active)
    except (RuntimeError, ValueError) as exc:
        return str(exc)
    return None


def deform_both_and_save():
    # Seconds each (both still running when the edits below are tried), no prior to load.
    enable_addon(**slow_refine(1500))
    bpy.data.objects["Figure.drag"].location.z += 0.15
    bpy.data.objects["Bar.drag"].location.z += 0.1
    for name in SPLATS:
        assert in_view(lambda: bpy.ops.arap_gs.deform(), name) == {"FINISHED"}
    RESULTS["deformed"] = {name: digest(name) for name in SPLATS}
    path = os.path.join(OUT, "deformed.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path, copy=True)
    RESULTS["deformed_file"] = path


def start_two_refinements_and_edit():
    from arap_gs.blender import api
    from arap_gs.blender.ui_state import REFINE_STATES

    for name in SPLATS:
        RESULTS[f"invoke_{name}"] = list(in_view(lambda: bpy.ops.arap_gs.refine("INVOKE_DEFAULT",
                                                                                cameras="ORBIT"), name))
    RESULTS["states_while_running"] = {name: REFINE_STATES.get(name) for name in SPLATS}
    RESULTS["threads_while_running"] = refine_threads()
    figure = bpy.data.objects["Figure"]
    RESULTS["refusals"] = {
        "operator refine": refused(lambda: bpy.ops.arap_gs.refine("INVOKE_DEFAULT", cameras="ORBIT"), "Figure"),
        "operator deform": refused(lambda: bpy.ops.arap_gs.deform(), "Figure"),
        "operator reset": refused(lambda: bpy.ops.arap_gs.reset(), "Figure"),
        "api deform": refused(lambda: api.deform(figure), "Figure"),
        "api reset": refused(lambda: api.reset(figure), "Figure"),
        "api live step": refused(lambda: api.live_update(figure, full=False), "Figure"),
        "api refine": refused(lambda: api.refine(figure), "Figure"),
    }
    RESULTS["digests_while_running"] = {name: digest(name) for name in SPLATS}


def wait_for_both():
    from arap_gs.blender.ui_state import REFINE_STATES

    if any(REFINE_STATES.get(name) == "running" for name in SPLATS):
        return False
    RESULTS["states_after"] = {name: REFINE_STATES.get(name) for name in SPLATS}
    RESULTS["threads_after"] = refine_threads()
    RESULTS["concurrent"] = {name: digest(name) for name in SPLATS}


def open_deformed():
    bpy.ops.wm.open_mainfile(filepath=RESULTS["deformed_file"])


def refine_each_alone():
    from arap_gs.blender import api

    RESULTS["reopened"] = {name: digest(name) for name in SPLATS}
    for name in SPLATS:
        api.refine(bpy.data.objects[name], "ORBIT")
    RESULTS["alone"] = {name: digest(name) for name in SPLATS}


run_steps([(0.5, deform_both_and_save), (0.5, start_two_refinements_and_edit), (0.2, wait_for_both),
           (0.2, open_deformed), (0.5, refine_each_alone)], RESULTS, OUT, persistent=True)
