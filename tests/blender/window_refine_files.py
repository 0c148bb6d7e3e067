"""Files and a running refinement, in a real Blender window (run under Xvfb by
tests/test_blender.py):

    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup --enable-event-simulate \
        SAMPLE.blend --python tests/blender/window_refine_files.py -- --out DIR

The refinement writes its result back on the main thread only when it has finished, so
whatever the user does with files meanwhile sees a whole splat: the sample's Figure is
deformed and saved (DIR/deformed.blend); a Refine (modal, worker thread) is started;
while it runs the file is saved again (DIR/during.blend, which must hold the deformed,
unrefined splat) and then the deformed file is opened over the session, which ends the
modal operator: its job must stop (no worker thread left), the state must say
"cancelled", and the opened splat must be the saved one, untouched afterwards. Writes
digests of the Figure's attributes into DIR/results.json; the outer test reads the
saved files back in another Blender and compares.
"""

import hashlib
import os
import sys
import threading
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from window_steps import deform_figure_and_save, enable_addon, run_steps, slow_refine  # noqa: E402
from window_steps import start_refine as start_figure_refine  # noqa: E402

ARGS = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
OUT = ARGS[ARGS.index("--out") + 1]
RESULTS = {"steps": []}
ATTRIBUTES = ("f_dc_0", "f_dc_1", "f_dc_2", "opacity")


def figure_digest():
    """sha256 of the Figure's positions and colour/opacity columns, as stored in the .blend."""
    mesh = bpy.data.objects["Figure"].data
    h = hashlib.sha256()
    co = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    h.update(co.tobytes())
    for name in ATTRIBUTES:
        values = np.empty(len(mesh.vertices), dtype=np.float32)
        mesh.attributes[name].data.foreach_get("value", values)
        h.update(values.tobytes())
    return h.hexdigest()


def refine_threads():
    return [t.name for t in threading.enumerate() if t.name == "arap_gs refine" and t.is_alive()]


def deform_and_save():
    enable_addon(**slow_refine())
    RESULTS["deformed_file"] = deform_figure_and_save(OUT)
    RESULTS["deformed"] = figure_digest()


def start_refine():
    RESULTS["refine_invoke"] = start_figure_refine("Figure")
    RESULTS["refine_started"] = time.monotonic()


def save_while_refining():
    from arap_gs.blender.ui_state import REFINE_STATES

    RESULTS["state_while_saving"] = REFINE_STATES.get("Figure")
    RESULTS["threads_while_saving"] = refine_threads()
    path = os.path.join(OUT, "during.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path, copy=True)
    RESULTS["during_file"] = path
    RESULTS["during"] = figure_digest()


def open_file_while_refining():
    RESULTS["threads_before_open"] = refine_threads()
    bpy.ops.wm.open_mainfile(filepath=RESULTS["deformed_file"])


def after_open():
    from arap_gs.blender.ui_state import REFINE_STATES

    RESULTS["threads_after_open"] = refine_threads()
    RESULTS["state_after_open"] = REFINE_STATES.get("Figure")
    RESULTS["opened"] = figure_digest()
    RESULTS["seconds_after_start"] = time.monotonic() - RESULTS["refine_started"]


def still_untouched():
    """A while later: nothing wrote into the opened splat (no job finished behind its back)."""
    RESULTS["opened_later"] = figure_digest()


run_steps([(0.5, deform_and_save), (0.5, start_refine), (1.5, save_while_refining), (0.5, open_file_while_refining),
           (0.5, after_open), (2.0, still_untouched)], RESULTS, OUT, persistent=True)
